"""Turbulent wind at hub height: the IEC 61400-1 Kaimal spectrum and a seeded synthesis.

The longitudinal wind at hub height is V(t) = V_mean + u(t), u zero-mean Gaussian
turbulence with the one-sided Kaimal spectrum of IEC 61400-1 Ed. 3, Annex B ([1], as
quoted in [2] Eqs. (21)-(23)):

.. math::
    S_1(f) = \\frac{4 \\sigma_1^2 L_1 / V_{hub}}{(1 + 6 f L_1 / V_{hub})^{5/3}}, \\qquad
    L_1 = 8.1 \\Lambda_1, \\qquad
    \\Lambda_1 = 0.7 z_{hub} \\; (z_{hub} < 60 \\text{ m}), \\; 42 \\text{ m otherwise},

whose integral over all frequencies is sigma_1^2 ([2] Eq. (20)). The normal turbulence
model gives sigma_1 = I_ref (0.75 V_hub + b), b = 5.6 m/s, I_ref = 0.16 / 0.14 / 0.12 for
classes A / B / C ([1], as quoted in [3]); geardiag takes sigma_1 = I V_mean from a
turbulence intensity I, and :func:`ntm_standard_deviation` gives the standard's value.

Synthesis (:func:`turbulent_wind`) is the spectral representation of [4]: a sum of
cosines at the harmonics k / T of the record length T with independent uniformly random
phases (from the ``rng`` argument) and deterministic amplitudes sqrt(2 P_k), P_k the
spectrum's variance in the band of harmonic k, ((k - 1/2) / T, (k + 1/2) / T), the first
band from 0 (so the series carries the variance below 1 / T too) and the last one ending at
the Nyquist frequency 1 / (2 dt). The series is periodic in T and its variance over T is
exactly sum(P_k) = sigma^2 (1 - (1 + 6 f_N L / V)^(-2/3)): sigma^2 less the tail above
the Nyquist frequency f_N (0.5 % of it at 10 Hz, 7.7 m/s, L = 340 m).

The rotor does not feel the wind at one point: its torque follows the turbulence averaged
over its disc, the rotor-effective wind speed ([5] Sec. 5.2.2). With the coherence of
IEC 61400-1 Ed. 3 ([1] Annex B, the exponential coherence model, as used in [5]) between
two points r apart,

.. math::
    \\mathrm{Coh}(r, f) = \\exp\\left(-12 \\sqrt{(f r / V_{hub})^2 + (0.12 r / L_c)^2}\\right),
    \\qquad L_c = 8.1 \\Lambda_1,

the disc average of radius R has the spectrum S_1(f) gamma(f) with the disc's mean
coherence gamma(f) = E[Coh(|x - y|, f)] over two points x, y uniform on the disc
(:func:`disc_coherence`). The distance between them has the density of disc line picking
([6]), p(r) = (16 / pi) s (arccos s - s sqrt(1 - s^2)) / (2 R), s = r / (2 R), so gamma is
a one-dimensional integral. gamma falls as 2 / (kappa R)^2 once kappa R >> 1 (kappa the
exponent's factor of r), above about V / (12 R): a 66 m rotor at 7.7 m/s keeps 0.88 of the
turbulence's power at 0 Hz (the IEC coherence is below 1 even there), 0.057 at 0.1 Hz and
2.1e-5 at 6 Hz. Without it the point wind's fluctuation at a few hertz drives the
drivetrain's lowest torsional modes as no rotor would (docs/operating.md: the reference's
6.09 Hz mode parted the parallel stages' teeth for 11-14 % of a TI 0.1 wind).
:func:`turbulent_wind` synthesises the point wind, or with a rotor radius the
rotor-effective wind; :func:`geardiag.operating.rigid.wind_profile` drives the rotor with
the second. Still left out: rotational sampling (the blades sweep the field and see its
variance at 1P, 3P, ... [5]), wind shear and tower shadow.

References
----------
[1] IEC 61400-1 Ed. 3 (2005) Wind turbines - Part 1: Design requirements. Sec. 6.3
    (normal turbulence model, turbulence scale parameter), Annex B (Kaimal spectrum).
[2] Jonkman BJ, TurbSim User's Guide, Version 1.06.00. NREL. Eqs. (20)-(23): the IEC
    Kaimal model of IEC 61400-1 Ed. 2 and Ed. 3.
[3] pyiecwind documentation, Theory: I_ref, Lambda_1 and sigma_1 of IEC 61400-1.
[4] Shinozuka M, Deodatis G (1991) Simulation of stochastic processes by spectral
    representation. Appl Mech Rev 44(4):191-204.
[5] Schlipf D (2015) Lidar-assisted control concepts for wind turbines. PhD thesis,
    University of Stuttgart. Sec. 5.2.2 (the rotor-effective wind speed's spectrum from the
    IEC coherence; read as cited in the WISDEM/RAFT issue 49 thread).
[6] Weisstein EW, Disk Line Picking. MathWorld (the distance between two random points of
    a disc: its density and mean 128 R / (45 pi)).
"""

from __future__ import annotations

import math

import numpy as np

from geardiag.errors import ParameterError

__all__ = ["TURBULENCE_CLASSES", "NTM_OFFSET", "COHERENCE_DECAY", "turbulence_scale", "kaimal_length",
           "ntm_standard_deviation", "kaimal_spectrum", "kaimal_variance", "coherence", "disc_coherence",
           "turbulent_wind", "synthesis_bytes"]

TURBULENCE_CLASSES = {"A": 0.16, "B": 0.14, "C": 0.12}
"""I_ref of the IEC 61400-1 Ed. 3 turbulence categories ([1] Table 1; [3])."""
NTM_OFFSET = 5.6
"""b [m/s] of the normal turbulence model sigma_1 = I_ref (0.75 V_hub + b) ([1]; [3])."""
COHERENCE_DECAY = 12.0
"""The decay constant a = 12 of the IEC exponential coherence model ([1] Annex B)."""
_DISC_NODES = 256
"""Gauss-Legendre nodes of :func:`disc_coherence`'s integral over s = r / 2R in [0, 1]."""


def turbulence_scale(hub_height: float) -> float:
    """Lambda_1 [m]: 0.7 z_hub below 60 m, 42 m at and above ([1] Ed. 3; [2] Eq. (23))."""
    return 0.7 * min(hub_height, 60.0)  # [2] Eq. (23), edition 3


def kaimal_length(hub_height: float) -> float:
    """Integral scale L_1 = 8.1 Lambda_1 [m] of the longitudinal component ([1] Annex B; [2] Eq. (22))."""
    return 8.1 * turbulence_scale(hub_height)  # [2] Eq. (22)


def ntm_standard_deviation(mean_speed, reference_intensity: float):
    """sigma_1 = I_ref (0.75 V_hub + b) [m/s], the normal turbulence model of [1] ([3])."""
    return reference_intensity * (0.75 * np.asarray(mean_speed, dtype=float) + NTM_OFFSET)


def kaimal_spectrum(frequency, sigma: float, mean_speed: float, length: float):
    """One-sided Kaimal spectrum S_1(f) [(m/s)^2/Hz] ([1] Annex B; [2] Eq. (21)).

    .. math:: S_1(f) = \\frac{4 \\sigma^2 L / V}{(1 + 6 f L / V)^{5/3}}
    """
    f = np.asarray(frequency, dtype=float)
    tau = length / mean_speed
    return 4.0 * sigma**2 * tau / (1.0 + 6.0 * f * tau) ** (5.0 / 3.0)  # [2] Eq. (21)


def kaimal_variance(frequency, sigma: float, mean_speed: float, length: float):
    """Variance [(m/s)^2] of the Kaimal spectrum from 0 to ``frequency`` [Hz].

    .. math:: \\int_0^f S_1 = \\sigma^2 \\left[1 - (1 + 6 f L / V)^{-2/3}\\right]

    (the closed-form integral of :func:`kaimal_spectrum`; sigma^2 as f -> infinity, [2] Eq. (20)).
    """
    f = np.asarray(frequency, dtype=float)
    return sigma**2 * (1.0 - (1.0 + 6.0 * f * length / mean_speed) ** (-2.0 / 3.0))


def coherence(separation, frequency, mean_speed: float, length: float):
    """Coh(r, f) of the IEC exponential model between two points ``separation`` [m] apart (module docstring, [1]).

    ``length`` is the coherence scale L_c [m] (:func:`kaimal_length`, 8.1 Lambda_1).
    """
    r = np.asarray(separation, dtype=float)
    f = np.asarray(frequency, dtype=float)
    return np.exp(-COHERENCE_DECAY * r * np.sqrt((f / mean_speed) ** 2 + (0.12 / length) ** 2))


def disc_coherence(frequency, radius: float, mean_speed: float, length: float) -> np.ndarray:
    """gamma(f): the mean coherence of two random points of a disc of ``radius`` [m] (module docstring).

    The rotor-effective wind's spectrum is gamma(f) S_1(f) ([5]). Integrated over the disc
    line picking density ([6]) by Gauss-Legendre quadrature on s = r / (2 R); 1 for a
    radius of 0.
    """
    f = np.asarray(frequency, dtype=float)
    if radius == 0:
        return np.ones_like(f)
    s, w = np.polynomial.legendre.leggauss(_DISC_NODES)
    s, w = 0.5 * (s + 1.0), 0.5 * w
    density = (16.0 / math.pi) * s * (np.arccos(s) - s * np.sqrt(1.0 - s * s))  # [6], per unit s
    coh = coherence(2.0 * radius * s, f[..., None], mean_speed, length)
    return np.sum(coh * (w * density), axis=-1)


def synthesis_bytes(duration: float, dt: float) -> float:
    """Peak bytes :func:`turbulent_wind` holds for a rotor-effective wind of ``duration`` [s] at step ``dt`` [s].

    The disc coherence is evaluated at every harmonic and quadrature node at once: about
    2 x 256 + 8 values of 8 bytes per harmonic (measured with tracemalloc: 517 values per
    harmonic at 24,000 and at 120,000 samples).
    """
    harmonics = max(2, round(duration / dt)) / 2
    return 8.0 * harmonics * (2 * _DISC_NODES + 8)


def turbulent_wind(mean_speed: float, turbulence_intensity: float, length: float, duration: float, dt: float,
                   rng: np.random.Generator, rotor_radius: float = 0.0) -> np.ndarray:
    """Hub-height wind speed [m/s] at t = 0, dt, ..., a record of ``duration`` [s].

    Kaimal turbulence of standard deviation ``turbulence_intensity * mean_speed`` and
    integral scale ``length`` [m] (:func:`kaimal_length`), synthesised as in the module
    docstring ([4]) with phases drawn from ``rng``. With ``rotor_radius`` [m] > 0, the
    rotor-effective wind: each harmonic's power times :func:`disc_coherence` at its
    frequency (the same phases, so the point wind and its disc average share their slow
    course). Raises :class:`ParameterError` when the turbulence would make the wind
    negative somewhere.
    """
    n = max(2, int(round(duration / dt)))
    n += n % 2  # an even count: harmonics 1 .. n/2 - 1, the Nyquist bin left empty
    sigma = turbulence_intensity * mean_speed
    period = n * dt
    k = np.arange(1, n // 2)
    edges = np.concatenate(([0.0], (k + 0.5) / period))
    edges[-1] = 0.5 / dt  # the last band ends at the Nyquist frequency
    power = np.diff(kaimal_variance(edges, sigma, mean_speed, length))  # [(m/s)^2] per harmonic
    if rotor_radius > 0:
        power = power * disc_coherence(k / period, rotor_radius, mean_speed, length)  # [5]
    phase = rng.uniform(0.0, 2.0 * math.pi, size=k.size)  # [4]: independent uniform phases
    spectrum = np.zeros(n // 2 + 1, dtype=complex)
    spectrum[1:n // 2] = 0.5 * n * np.sqrt(2.0 * power) * np.exp(1j * phase)  # irfft's 1/n and two-sidedness
    wind = mean_speed + np.fft.irfft(spectrum, n)
    if np.any(wind <= 0):
        raise ParameterError("operating.wind.turbulence_intensity", turbulence_intensity,
                             f"makes the synthesised wind negative (min {wind.min():.2f} m/s around a mean of "
                             f"{mean_speed} m/s); lower it")
    return wind
