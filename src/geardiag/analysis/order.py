"""The angle domain: shaft angle, computed order tracking, order spectra, synchronous averages.

A signal sampled in time is resampled at constant steps of a shaft's angle
(:func:`shaft_angle`, :func:`angular_resample`, [1]), so a component locked to the shaft
keeps one frequency in orders (cycles per revolution) while the speed varies.
:func:`order_spectrum` hands the resampled signal to
:func:`geardiag.analysis.spectra.amplitude_spectrum`; :func:`synchronous_average`
averages it over whole revolutions, and :func:`residual_signal`,
:func:`difference_signal` and :func:`regular_signal` split the average into the parts
that FM4 and NA4 need.

Where the angle comes from. A tachometer channel: :func:`pulse_times` finds its rising
edges (Schmitt trigger, the crossing time interpolated linearly between the two samples
that straddle the threshold), and :func:`shaft_angle` puts a cubic spline through pulse j
at angle j / N. Without a tachometer: :func:`demodulated_angle` takes the phase of one
harmonic of the signal itself ([6]). :func:`angle_error` measures either against a known
angle. :func:`order_domain_threshold` says when a diagnosis must work in orders at all.

Interpolation and anti-aliasing of the resampling. The signal is interpolated by a cubic
spline at the new angles ([1] use quadratics; the spline is their smooth analogue). Its
rate in samples per revolution is at least fs over the slowest speed in the record
(:func:`order_spectrum` refuses fewer), so at the slowest speed the resampled rate is
still fs and every frequency the recording holds (below fs/2, the data acquisition's own
anti-alias filter having removed the rest) stays below the order-domain Nyquist order: the
resampling itself folds nothing. To resample at fewer samples per revolution, low-pass the
signal below (that rate / 2) x (slowest speed) first.

References
----------
[1] Fyfe KR, Munck EDS (1997) Analysis of computed order tracking. Mech Syst Signal
    Process 11(2):187-205.
[2] McFadden PD (1987) A revised model for the extraction of periodic waveforms by time
    domain averaging. Mech Syst Signal Process 1(1):83-95.
[3] Braun S (1975) The extraction of periodic waveforms by time domain averaging.
    Acustica 32(2):69-77.
[4] Lebold M, McClintic K, Campbell R, Byington C, Maynard K (2000) Review of vibration
    analysis methods for gearbox diagnostics and prognostics. Proc 54th Meeting of the
    Society for Machinery Failure Prevention Technology, Virginia Beach, pp 623-634.
[5] Zakrajsek JJ, Townsend DP, Decker HJ (1993) An analysis of gear fault detection
    methods as applied to pitting fatigue failure data. NASA TM-105950.
[6] Bonnardot F, El Badaoui M, Randall RB, Daniere J, Guillet F (2005) Use of the
    acceleration signal of a gearbox in order to perform angular resampling (with limited
    speed fluctuation). Mech Syst Signal Process 19(4):766-785.
[7] Harris FJ (1978) On the use of windows for harmonic analysis with the discrete
    Fourier transform. Proc IEEE 66(1):51-83 (6-dB bandwidth).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.interpolate

from geardiag.analysis.spectra import Spectrum, amplitude_spectrum, checked_positive, checked_samples
from geardiag.errors import SignalError

__all__ = ["shaft_angle", "pulse_times", "demodulated_angle", "angle_error", "speed_variation",
           "order_domain_threshold", "angular_resample", "order_spectrum", "SynchronousAverage",
           "synchronous_average", "residual_signal", "difference_signal", "regular_signal"]


def shaft_angle(
    n: int,
    fs: float,
    *,
    shaft_hz: float | None = None,
    speed_hz=None,
    tacho_times=None,
    pulses_per_rev: int = 1,
    angle=None,
) -> np.ndarray:
    """Angle [rev] of a shaft at the ``n`` sample times i / fs, from one speed reference.

    Give exactly one of: ``angle`` the angle itself [rev] at every sample (a simulation's
    integrated rotation, :func:`demodulated_angle`), checked and returned; ``shaft_hz`` a
    constant (nominal) speed [rev/s], theta = f t;
    ``speed_hz`` the instantaneous speed [rev/s] at every sample, integrated by the
    trapezoidal rule from theta(0) = 0; ``tacho_times`` the times [s, from the first
    sample] of a tachometer's pulses, ``pulses_per_rev`` per revolution: pulse j is at
    theta = j / pulses_per_rev, and theta(t) between pulses is the cubic spline through
    them ([1] fit the pulses piecewise by quadratics; a spline is the smooth analogue).
    Samples outside the first and last pulse get NaN: their angle is not known.

    For the sun of a planetary stage with a cracked tooth use the sun's rotation
    *relative to the carrier*, f_s - f_c = f_1^m / Z_s: the cracked tooth then meets
    each planet once per revolution, the sun-planet mesh is order Z_s and the fault
    frequency f_s^d = n_planets (f_s - f_c) is order n_planets.
    """
    fs = checked_positive(fs, "fs", " Hz")
    given = [name for name, v in (("shaft_hz", shaft_hz), ("speed_hz", speed_hz), ("tacho_times", tacho_times),
                                  ("angle", angle)) if v is not None]
    if len(given) != 1:
        raise SignalError("speed reference", given or None, "give exactly one of shaft_hz (nominal), speed_hz "
                          "(speed signal), tacho_times (pulses) or angle (the angle itself)")
    if angle is not None:
        theta = np.array(angle, dtype=float)
        if theta.shape != (n,):
            raise SignalError("angle.size", theta.size, f"must match the signal's {n} samples")
        known = theta[np.isfinite(theta)]
        if known.size < 4 or np.any(np.diff(known) <= 0):
            raise SignalError("angle", "not increasing", "the shaft angle must increase at every sample")
        return theta
    t = np.arange(n) / fs
    if shaft_hz is not None:
        return checked_positive(shaft_hz, "shaft_hz", " Hz") * t
    if speed_hz is not None:
        speed = checked_samples(speed_hz, "speed_hz")
        if speed.size != n:
            raise SignalError("speed_hz.size", speed.size, f"must match the signal's {n} samples")
        if np.any(speed <= 0):
            i = int(np.flatnonzero(speed <= 0)[0])
            raise SignalError(f"speed_hz[{i}]", float(speed[i]), "the shaft must turn forwards (speed > 0) throughout")
        return np.concatenate(([0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) / fs)))
    pulses = checked_samples(tacho_times, "tacho_times", min_length=4)
    if not (isinstance(pulses_per_rev, int) and pulses_per_rev >= 1):
        raise SignalError("pulses_per_rev", pulses_per_rev, "must be an integer >= 1")
    if np.any(np.diff(pulses) <= 0):
        i = int(np.flatnonzero(np.diff(pulses) <= 0)[0]) + 1
        raise SignalError(f"tacho_times[{i}]", float(pulses[i]), "pulse times must increase strictly")
    spline = scipy.interpolate.CubicSpline(pulses, np.arange(pulses.size) / pulses_per_rev)
    theta = spline(t)
    theta[(t < pulses[0]) | (t > pulses[-1])] = np.nan
    return theta


def pulse_times(tacho, fs: float, *, threshold: float | None = None, hysteresis: float = 0.1) -> np.ndarray:
    """Times [s, from the first sample] of the rising edges of a tachometer pulse train.

    The low and high levels are the 1st and 99th percentiles of ``tacho``; ``threshold``
    defaults to their midpoint c. A Schmitt trigger with half-width h = ``hysteresis``
    x (high - low) / 2 counts an edge once the signal, having been at or below c - h, reaches
    c + h, so noise on a level makes no edges. The edge's time is the threshold crossing
    interpolated linearly between the two samples x_{i-1} < c <= x_i that straddle it:

    .. math:: t = \\frac{1}{f_s}\\left(i - 1 + \\frac{c - x_{i-1}}{x_i - x_{i-1}}\\right)

    Exact for an edge that is straight over one sample; an edge smoothed by the data
    acquisition's anti-alias filter over a few samples is timed to a small fraction of a
    sample. An ideal, unfiltered square wave sampled directly has no samples on its edges:
    its edge times are then only known to within a sample (uniform error, RMS 1/(fs sqrt 12)).
    Only rising edges are used, so the duty cycle does not matter.
    """
    x = checked_samples(tacho, "tacho", min_length=3)
    fs = checked_positive(fs, "fs", " Hz")
    lo, hi = (float(v) for v in np.percentile(x, [1.0, 99.0]))
    if not hi > lo:
        raise SignalError("tacho", f"level {lo:g}", "is constant: it holds no pulses")
    c = 0.5 * (lo + hi) if threshold is None else float(threshold)
    if not lo < c < hi:
        raise SignalError("threshold", threshold, f"must lie between the pulse train's low and high levels "
                          f"({lo:g} and {hi:g})")
    if not (isinstance(hysteresis, (int, float)) and 0.0 <= hysteresis < 1.0):
        raise SignalError("hysteresis", hysteresis, "must be a fraction in [0, 1) of half the pulse height")
    h = hysteresis * 0.5 * (hi - lo)
    state = np.full(x.size, -1)
    state[x <= c - h] = 0
    state[x >= c + h] = 1
    known = np.where(state >= 0, np.arange(x.size), 0)
    filled = state[np.maximum.accumulate(known)]
    filled[: int(np.argmax(state >= 0))] = -1  # before the first definite level nothing is known
    rise = np.flatnonzero((filled[:-1] == 0) & (filled[1:] == 1)) + 1
    cross = np.flatnonzero((x[:-1] < c) & (x[1:] >= c)) + 1
    i = cross[np.searchsorted(cross, rise, side="right") - 1]
    times = (i - 1 + (c - x[i - 1]) / (x[i] - x[i - 1])) / fs
    if times.size < 2:
        raise SignalError("tacho", f"{times.size} pulse(s)", "needs at least 2 rising edges to give an angle")
    return times


def demodulated_angle(x, fs: float, order: float, band: tuple[float, float], *,
                      bandwidth_orders: float | None = 0.5) -> np.ndarray:
    """Shaft angle [rev] from the phase of one harmonic of the signal itself (no tachometer).

    A component locked to the shaft at ``order`` cycles per revolution (a mesh harmonic:
    the teeth on that shaft times the harmonic number) is A cos(2 pi order theta(t) + phi0)
    ([6]). Its analytic signal is formed in one FFT of the record: the one-sided spectrum
    is kept in ``band`` = (lo, hi) [Hz], with raised-cosine edges over 10 % of its width,
    and zeroed elsewhere; the unwrapped phase over 2 pi ``order`` is the angle
    theta(t) - theta(0).

    Band choice: the band must hold the harmonic's whole instantaneous frequency range,
    order x [f_min, f_max] of the shaft, with a margin (5 % suits a slow speed change), and
    no other strong line: it must stay clear of the neighbouring harmonics (order +/- the
    teeth). Lines a few orders from the harmonic (a planetary stage's sidebands at
    multiples of the planet count, the shaft-order sidebands of a fault) fall inside it
    whenever the speed range is wider than their spacing; they and the noise in the band
    modulate the phase at one order or more, while the shaft's speed changes far more
    slowly than it turns. So the angle's deviation from the straight line through its
    ends is then low-passed (FFT, raised-cosine transition from 0.8 to 1.2 times the
    cut-off) at ``bandwidth_orders`` x the mean speed [Hz]: the default 0.5 order lies
    half-way to the first shaft-order sideband and passes speed changes up to one cycle
    per 2.5 revolutions (a wind turbine rotor's follow the wind low-passed at about
    0.015 Hz, 0.05 order at 0.3 Hz). ``None`` skips the smoothing (the raw phase,
    torsional vibration and in-band lines included).

    The angle is known up to a constant: it is 0 at the first sample. The FFT treats the
    record as periodic, so the first and last cycles of the band's width (about
    1 / (hi - lo) s) are less accurate. Raises :class:`SignalError` when the band is out
    of range or the phase does not increase throughout (the band holds too little of the
    harmonic, or the harmonic is too weak against the noise in it).
    """
    x = checked_samples(x, "x", min_length=16)
    fs = checked_positive(fs, "fs", " Hz")
    order = checked_positive(order, "order", " cycles per revolution")
    try:
        lo, hi = (float(v) for v in band)
    except (TypeError, ValueError):
        raise SignalError("band", band, "must be two frequencies (lo, hi) in Hz") from None
    if not (0.0 < lo < hi < fs / 2):
        raise SignalError("band", band, f"needs 0 < lo < hi < fs/2 = {fs / 2:g} Hz")
    if bandwidth_orders is not None:
        bandwidth_orders = checked_positive(bandwidth_orders, "bandwidth_orders", " orders")
    n = x.size
    spectrum = np.fft.rfft(x - x.mean())
    f = np.fft.rfftfreq(n, 1.0 / fs)
    full = np.zeros(n, dtype=complex)
    full[: f.size] = 2.0 * spectrum * _raised_cosine(np.minimum(f - lo, hi - f), 0.1 * (hi - lo))  # analytic, [6]
    phase = np.unwrap(np.angle(np.fft.ifft(full)))
    theta = (phase - phase[0]) / (2 * math.pi * order)
    if bandwidth_orders is not None:
        t = np.arange(n) / fs
        line = theta[-1] * t / t[-1]  # deviation from the line through the ends: no jump where the FFT wraps
        cut = bandwidth_orders * theta[-1] / t[-1]  # [Hz]
        smooth = np.fft.irfft(np.fft.rfft(theta - line) * _raised_cosine(1.2 * cut - f, 0.4 * cut, centred=False), n)
        theta = line + smooth - smooth[0]
    if np.any(np.diff(theta) <= 0):
        i = int(np.flatnonzero(np.diff(theta) <= 0)[0])
        raise SignalError("band", band, f"gives a phase that stops increasing at sample {i}: the band holds too little "
                          "of the harmonic (widen or move it) or the harmonic is too weak against the noise in it")
    return theta


def _raised_cosine(distance: np.ndarray, width: float, *, centred: bool = True) -> np.ndarray:
    """0 -> 1 across a transition of ``width``: centred on distance 0, or starting there (``centred=False``)."""
    u = np.clip(distance / width + (0.5 if centred else 0.0), 0.0, 1.0)
    return 0.5 - 0.5 * np.cos(math.pi * u)


def angle_error(angle, true_angle) -> float:
    """RMS error [rad] of a shaft angle [rev] against the true angle [rev], their mean offset removed.

    .. math:: e = 2 \\pi \\sqrt{\\overline{(d - \\bar d)^2}}, \\qquad d = \\theta - \\theta_{true}

    over the samples where both are known (not NaN). The offset is removed because neither
    kind of tracking knows the absolute angle: a tachometer's angle starts at its first
    pulse, a demodulated one at an arbitrary phase. A constant delay (an edge timed late,
    a filter's group delay) is not removed: it shows as an error that grows with the speed.
    """
    a = np.asarray(angle, dtype=float)
    b = np.asarray(true_angle, dtype=float)
    if a.shape != b.shape or a.ndim != 1:
        raise SignalError("angle.shape", a.shape, f"must match the true angle's {b.shape}")
    ok = np.isfinite(a) & np.isfinite(b)
    if np.count_nonzero(ok) < 2:
        raise SignalError("angle", "NaN", "has fewer than 2 samples known in both angles")
    d = a[ok] - b[ok]
    return float(2 * math.pi * np.sqrt(np.mean((d - d.mean()) ** 2)))


def speed_variation(speed) -> float:
    """Relative speed variation over a record: (max - min) / mean of the speed samples [-]."""
    v = checked_samples(speed, "speed")
    if not np.mean(v) > 0:
        raise SignalError("speed", float(np.mean(v)), "must have a positive mean")
    return float((v.max() - v.min()) / v.mean())


def order_domain_threshold(resolution_hz: float, highest_hz: float) -> float:
    """Relative speed variation above which a spectrum must be taken in orders, not in Hz [-].

    Derivation. A line locked to a shaft at order o has the instantaneous frequency
    o f(t). While the shaft's speed spans f_min..f_max over the record, the line sweeps

    .. math:: \\Delta f_{line} = o (f_{max} - f_{min}) = f_{line}\\, \\delta, \\qquad
              \\delta = \\frac{f_{max} - f_{min}}{\\bar f}

    (:func:`speed_variation`): the smear grows with the line's frequency and is widest
    for the highest line the diagnosis reads, f_top = ``highest_hz``. The diagnosis tells
    its lines apart at the resolution Delta f = ``resolution_hz`` (the 6-dB bandwidth of
    its window over the record, [7]; for the reference diagnosis f_sc / 4, so four
    resolution cells lie between neighbouring comb lines). A line swept over less than
    one resolution cell reads as a line of the constant-speed spectrum; swept over more,
    it spreads into neighbouring cells, its peak falls and it leaks into the next comb
    lines. So the time-domain spectrum is good while f_top delta <= Delta f:

    .. math:: \\delta^* = \\frac{\\Delta f}{f_{top}}

    and above delta* the signal must be resampled in angle (order tracking), where every
    locked line stays one line whatever the speed. For the reference drivetrain's sun
    crack (Delta f = f_sc / 4, f_top = 4 f_1m = 4 Z_s f_sc) delta* = 1 / (16 Z_s) =
    0.28 % for Z_s = 22. At delta = delta*, with the record just long enough for Delta f
    (T = B_6dB / Delta f), the top line sweeps B_6dB = 2 Hann bins and its peak reads
    0.25 dB low; at 3 delta* 2.0 dB, at 10 delta* 7.0 dB, while its order spectrum reads it
    within 0.1 dB at any of them (tests/unit/test_order.py). A record longer than needed
    resolves finer: pass its own resolution
    (:func:`geardiag.analysis.spectra.frequency_resolution`) for the stricter threshold
    its finer cells need.
    """
    dr = checked_positive(resolution_hz, "resolution_hz", " Hz")
    top = checked_positive(highest_hz, "highest_hz", " Hz")
    return dr / top


MAX_RESAMPLE_GROWTH = 16
"""The most samples :func:`angular_resample` makes per sample of its record: a run-up from 1/16 of the mean
speed resamples; a record that stops (or an angle that stalls) is refused instead of allocating without bound."""


def _samples_per_rev(fs: float, theta: np.ndarray, samples_per_rev: int | None) -> int:
    ok = np.isfinite(theta)
    slowest = float(np.min(np.diff(theta[ok]))) * fs  # [rev/s]
    needed = fs / slowest
    needed = round(needed) if abs(needed - round(needed)) < 1e-6 else math.ceil(needed)
    if samples_per_rev is None:
        return int(needed)
    if not (isinstance(samples_per_rev, int) and not isinstance(samples_per_rev, bool) and samples_per_rev >= 8):
        raise SignalError("samples_per_rev", samples_per_rev, "must be an integer >= 8")
    if samples_per_rev < needed * (1 - 1e-9):
        raise SignalError(
            "samples_per_rev", samples_per_rev,
            f"must be at least fs / slowest speed = {needed} so the resampled signal keeps every frequency up to "
            "fs/2 without aliasing; low-pass filter and decimate the signal first to use fewer",
        )
    return samples_per_rev


def angular_resample(x, angle, samples_per_rev: int) -> np.ndarray:
    """``x`` resampled at constant angle steps of 1 / ``samples_per_rev`` revolution.

    Computed order tracking ([1]): x as a function of the shaft angle ``angle`` [rev]
    (:func:`shaft_angle`, same length, increasing; NaN where unknown) is interpolated by a
    cubic spline at theta_k = theta_0 + k / samples_per_rev, theta_0 the first whole
    revolution in the record, so resampled signals of one shaft share their phase.

    Refused before anything is allocated: a resampled record more than MAX_RESAMPLE_GROWTH
    times as long as ``x`` (``samples_per_rev`` set by a speed far below the mean, or an
    angle that all but stalls at one sample).
    """
    x = checked_samples(x, "x")
    theta = np.asarray(angle, dtype=float)
    if theta.shape != x.shape:
        raise SignalError("angle.size", theta.size, f"must match the signal's {x.size} samples")
    ok = np.isfinite(theta)
    theta, x = theta[ok], x[ok]
    if theta.size < 4 or np.any(np.diff(theta) <= 0):
        raise SignalError("angle", "not increasing", "the shaft angle must increase at every sample")
    start = math.ceil(theta[0] - 1e-9)
    count = int(math.floor((theta[-1] - start) * samples_per_rev + 1e-6)) + 1
    if count < 2:
        raise SignalError("record", f"{theta[-1] - theta[0]:.3g} rev",
                          "covers no whole revolution of the shaft; record longer")
    if count > MAX_RESAMPLE_GROWTH * max(x.size, 1):
        raise SignalError("angle", f"{samples_per_rev} samples/rev over {theta[-1] - start:.4g} rev",
                          f"would resample {x.size} samples into {count:.3g}, more than {MAX_RESAMPLE_GROWTH} times "
                          "as many: the shaft turns far slower somewhere than on average (a stop, or an angle that "
                          "stalls); analyse the part of the record where it turns at speed")
    grid = start + np.arange(count) / samples_per_rev
    return scipy.interpolate.CubicSpline(theta, x)(grid)


def order_spectrum(
    x,
    fs: float,
    *,
    shaft_hz: float | None = None,
    speed_hz=None,
    tacho_times=None,
    pulses_per_rev: int = 1,
    angle=None,
    samples_per_rev: int | None = None,
    window: str = "hann",
    segment_revs: float | None = None,
    overlap: float = 0.5,
    band: tuple[float, float] | None = None,
    points: int | None = None,
    detrend: bool = True,
    unit: str = "",
) -> Spectrum:
    """Amplitude spectrum over shaft orders (cycles per revolution) of a shaft.

    The signal is resampled at constant angle (:func:`shaft_angle`,
    :func:`angular_resample`, [1]) and passed to :func:`amplitude_spectrum` with
    ``samples_per_rev`` as its sample rate, so a component locked to the shaft stays one
    line of its amplitude while the speed varies. ``segment_revs`` and ``band`` are in
    revolutions and orders; ``samples_per_rev`` defaults to fs over the slowest speed
    (no aliasing; fewer are refused). The speed reference is one of ``shaft_hz``,
    ``speed_hz``, ``tacho_times`` or ``angle`` (:func:`shaft_angle`).
    """
    x = checked_samples(x, "x")
    theta = shaft_angle(x.size, fs, shaft_hz=shaft_hz, speed_hz=speed_hz, tacho_times=tacho_times,
                        pulses_per_rev=pulses_per_rev, angle=angle)
    per_rev = _samples_per_rev(float(fs), theta, samples_per_rev)
    y = angular_resample(x, theta, per_rev)
    segment = None if segment_revs is None else int(round(segment_revs * per_rev))
    spec = amplitude_spectrum(y, per_rev, window=window, segment=segment, overlap=overlap, band=band, points=points,
                              detrend=detrend, unit=unit)
    return Spectrum(spec.frequency, spec.amplitude, spec.sample_rate, spec.segment_length, spec.segments, window,
                    unit, axis="order")


@dataclass(frozen=True, slots=True, eq=False)
class SynchronousAverage:
    """Time synchronous average: one revolution of a shaft, ``samples_per_rev`` samples.

    ``revolutions`` were averaged; sample k is at angle k / samples_per_rev [rev] from
    the first whole revolution of the record.
    """

    samples: np.ndarray
    samples_per_rev: int
    revolutions: int
    unit: str = ""

    @property
    def angle(self) -> np.ndarray:
        """Angle of each sample [rev]."""
        return np.arange(self.samples_per_rev) / self.samples_per_rev


def synchronous_average(
    x,
    fs: float,
    *,
    shaft_hz: float | None = None,
    speed_hz=None,
    tacho_times=None,
    pulses_per_rev: int = 1,
    angle=None,
    samples_per_rev: int | None = None,
    revolutions: int | None = None,
    unit: str = "",
) -> SynchronousAverage:
    """Time synchronous average of ``x`` over whole revolutions of one shaft.

    .. math::
        \\bar x(\\theta_k) = \\frac1N \\sum_{j=0}^{N-1} x(\\theta_k + j), \\qquad
        \\theta_k = k / S

    on the angle-resampled signal (:func:`angular_resample`, speed reference as in
    :func:`shaft_angle`). Components locked to the shaft survive; anything else,
    including noise, shrinks: uncorrelated noise by 1/sqrt(N) in amplitude ([2], [3]).
    ``revolutions`` limits N (default: every whole revolution in the record).
    """
    x = checked_samples(x, "x")
    theta = shaft_angle(x.size, fs, shaft_hz=shaft_hz, speed_hz=speed_hz, tacho_times=tacho_times,
                        pulses_per_rev=pulses_per_rev, angle=angle)
    per_rev = _samples_per_rev(float(fs), theta, samples_per_rev)
    y = angular_resample(x, theta, per_rev)
    available = y.size // per_rev
    if available < 1:
        raise SignalError("record", f"{y.size / per_rev:.3g} rev", "covers less than one whole revolution of the "
                          "shaft; a synchronous average needs at least one (more for any noise reduction)")
    if revolutions is None:
        revolutions = available
    if not (isinstance(revolutions, int) and 1 <= revolutions <= available):
        raise SignalError("revolutions", revolutions, f"must be an integer from 1 to the {available} whole "
                          "revolutions in the record")
    average = y[: revolutions * per_rev].reshape(revolutions, per_rev).mean(axis=0)  # [2]
    return SynchronousAverage(average, per_rev, revolutions, unit)


def _mesh_bins(size: int, mesh_order: int, harmonics: int | None, sidebands: int) -> set[int]:
    if not (isinstance(mesh_order, (int, np.integer)) and mesh_order >= 1):
        raise SignalError("mesh_order", mesh_order, "must be a positive integer (teeth on the averaged shaft)")
    top = size // 2
    most = top // mesh_order
    if most < 1:
        raise SignalError("mesh_order", mesh_order, f"lies above the average's highest order {top}; "
                          "use more samples per revolution")
    h_max = most if harmonics is None else harmonics
    if not (isinstance(h_max, int) and 1 <= h_max):
        raise SignalError("harmonics", harmonics, "must be a positive integer or omitted (all)")
    bins = set()
    for h in range(1, min(h_max, most) + 1):
        for j in range(-sidebands, sidebands + 1):
            order = h * mesh_order + j
            if 0 < order <= top:
                bins.add(order)
    return bins


def _without_orders(tsa, orders: set[int]) -> np.ndarray:
    """The average with the listed orders (and the mean) set to zero in its DFT."""
    y = checked_samples(tsa, "tsa", min_length=8)
    spectrum = np.fft.rfft(y)
    spectrum[0] = 0.0
    spectrum[sorted(o for o in orders if o < spectrum.size)] = 0.0
    return np.fft.irfft(spectrum, n=y.size)


def _shaft_bins(shaft_orders) -> set[int]:
    orders = set(int(o) for o in shaft_orders)
    if any(o < 1 for o in orders):
        raise SignalError("shaft_orders", tuple(shaft_orders), "must be positive integers")
    return orders


def residual_signal(tsa, mesh_order: int, *, harmonics: int | None = None, shaft_orders=(1,)) -> np.ndarray:
    """Residual signal: the synchronous average without its regular meshing lines.

    Removes, in the DFT of one revolution (orders are exact bins there), the mean, the
    ``shaft_orders`` and the mesh order ``mesh_order`` (teeth of the averaged shaft)
    with ``harmonics`` harmonics (default all up to the average's Nyquist order); the
    sidebands stay ([4], [5]: the input of NA4). [4] remove "the shaft frequency and its
    harmonics" without fixing how many: pass ``shaft_orders`` to follow a given recipe.
    """
    y = checked_samples(tsa, "tsa", min_length=8)
    return _without_orders(y, _mesh_bins(y.size, mesh_order, harmonics, 0) | _shaft_bins(shaft_orders))


def difference_signal(tsa, mesh_order: int, *, harmonics: int | None = None, shaft_orders=(1,),
                      sidebands: int = 1) -> np.ndarray:
    """Difference signal: the residual signal without the first-order sidebands of the mesh harmonics.

    The synchronous average minus its regular signal (mean, ``shaft_orders``, mesh
    harmonics and ``sidebands`` sidebands on each side of every mesh harmonic) ([4],
    [5]: the input of FM4).
    """
    y = checked_samples(tsa, "tsa", min_length=8)
    if not (isinstance(sidebands, int) and sidebands >= 0):
        raise SignalError("sidebands", sidebands, "must be an integer >= 0")
    return _without_orders(y, _mesh_bins(y.size, mesh_order, harmonics, sidebands) | _shaft_bins(shaft_orders))


def regular_signal(tsa, mesh_order: int, *, harmonics: int | None = None, shaft_orders=(1,),
                   sidebands: int = 1) -> np.ndarray:
    """Regular signal: the mean, shaft orders, mesh harmonics and their sidebands of the average ([4]).

    Exactly ``tsa - difference_signal(tsa, ...)`` with the same settings.
    """
    y = checked_samples(tsa, "tsa", min_length=8)
    return y - difference_signal(y, mesh_order, harmonics=harmonics, shaft_orders=shaft_orders, sidebands=sidebands)
