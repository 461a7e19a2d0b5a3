"""Windowed synchronous averages of the sun and of a planet from a sensor on the ring gear.

A sensor on the housing over the ring hears each planet's meshes loudest when that planet
passes under it; as the carrier turns, the transfer path changes and the sun's or a planet's
vibration reaches the sensor modulated at the carrier rate (McFadden & Smith 1985). McFadden's
technique ([1], [2]; in the angle domain [3]) separates them: the record is cut into the
stretches when each planet is near the sensor, weighted by a window of the carrier angle,
and each stretch is placed at the angle of the gear it informs on:

- the **sun**: when planet i (at psi_i on the carrier) meshes, the sun tooth in contact is
  the one at sun angle psi_i / 2 pi - theta_sc (theta_sc the sun's rotation relative to the
  carrier [rev], theta_c Z_r / Z_s); every planet informs on the sun, each at its own angle;
- **planet i**: its tooth in the ring mesh under the sensor is at planet angle theta_c Z_r / Z_p
  (its rotation relative to the carrier, opposite in sense; any constant offset would do);
  only planet i's stretches inform on it.

The average over many revolutions of that gear, per angle bin b (of B per revolution),

.. math::
    \\bar x(\\beta_b) = \\frac{\\sum_r \\sum_i w_i\\, x\\, |_{\\beta_i = r + (b + 1/2) / B}}
                         {\\sum_r \\sum_i w_i |_{\\beta_i = r + (b + 1/2) / B}},

each planet's stretch read where its gear angle beta_i crosses the bin's centre in
revolution r (a cubic spline of the record against beta_i, :func:`read_at_bins`),
holds one revolution of the gear's own vibration, the carrier-rate modulation of the path
divided out: a tooth fault of the gear repeats once per average, so its lines are the
average's orders (:func:`geardiag.analysis.comb.average_comb`). The windows are Hann lobes of the carrier angle
centred where planet i is under the sensor, of width 2 / n revolution by default: n of them,
1 / n apart, sum to 1 at every carrier angle (cos^2 + sin^2), so every sample counts once
([2] studies the choice of window; this partition of unity is the simplest with smooth
edges). The signal is low-passed first so that what lies above half the average's orders
cannot fold into them.

Noise: the record is averaged in K disjoint segments; the spread of a line across them
gives the noise power of the K-segment mean at that line (pooled over neighbouring orders),
expressed as the "floor" of a comb reading (:class:`geardiag.analysis.comb.CombReading`: the
median amplitude noise alone would give, sqrt(ln 2) times its RMS), so the feature and its
interval (:mod:`geardiag.analysis.feature`) read it as they read a spectrum.

References
----------
[1] McFadden PD (1991) A technique for calculating the time domain averages of the vibration
    of the individual planet gears and the sun gear in an epicyclic gearbox. J Sound Vib
    144(1):163-172.
[2] McFadden PD (1994) Window functions for the calculation of the time domain averages of
    the vibration of the individual planet gears and sun gear in an epicyclic gearbox.
    J Vib Acoust 116(2):179-187.
[3] A non-separation windowed synchronous averaging in the angular domain for sun gear fault
    detection, Adv Mech Eng 9 (2017), doi:10.1177/1687814017696412 (windowing, computed order
    tracking, then averaging; read in its abstract only, authors not at hand).
[4] McFadden PD, Smith JD (1985) An explanation for the asymmetry of the modulation sidebands
    about the tooth meshing frequency in epicyclic gear vibration. Proc IMechE C 199:65-70.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.interpolate
import scipy.signal

from geardiag.analysis.spectra import checked_samples
from geardiag.errors import SignalError

__all__ = ["planet_windows", "gear_angles", "WindowedAverages", "windowed_averages", "read_at_bins"]

MIN_SEGMENTS = 3
MAX_SEGMENTS = 8
COVERAGE = 0.2
"""A segment's average is usable when every angle bin holds at least this much window weight (one reading at the
window's top adds 1)."""


def planet_windows(carrier_rev: np.ndarray, planet_rev: np.ndarray, sensor_rev: float,
                   width_rev: float | None = None) -> np.ndarray:
    """Weight of each planet's samples, shape (planets, samples): a Hann lobe where it passes the sensor.

    ``carrier_rev`` is the carrier angle [rev] at each sample, ``planet_rev`` the planets'
    positions psi_i / 2 pi [rev] (planet i at carrier angle + psi_i), ``sensor_rev`` the
    sensor's angle [rev], all from the same origin. ``width_rev`` defaults to 2 / n: n
    equally spaced planets' windows then sum to 1 (module docstring).
    """
    planet_rev = np.asarray(planet_rev, dtype=float)
    width = 2.0 / planet_rev.size if width_rev is None else float(width_rev)
    if not (0 < width <= 1):
        raise SignalError("width_rev", width_rev, "must be in (0, 1] revolution")
    u = (np.asarray(carrier_rev)[None, :] + planet_rev[:, None] - sensor_rev + 0.5) % 1.0 - 0.5  # [rev] from the sensor
    return np.where(np.abs(u) < width / 2, np.cos(np.pi * u / width) ** 2, 0.0)


def gear_angles(carrier_rev: np.ndarray, planet_rev: np.ndarray, role: str, teeth_ring: int,
                teeth_gear: int) -> np.ndarray:
    """The angle [rev] of the gear tooth each planet meshes with at each sample, shape (planets, samples).

    ``role`` "sun": psi_i / 2 pi - theta_c Z_r / Z_s; "planet": theta_c Z_r / Z_p for every
    planet (module docstring).
    """
    carrier_rev = np.asarray(carrier_rev, dtype=float)
    planet_rev = np.asarray(planet_rev, dtype=float)
    if role == "sun":
        return planet_rev[:, None] - carrier_rev[None, :] * teeth_ring / teeth_gear
    if role == "planet":
        return np.broadcast_to(carrier_rev[None, :] * teeth_ring / teeth_gear, (planet_rev.size, carrier_rev.size))
    raise SignalError("role", role, "must be 'sun' or 'planet'")


@dataclass(frozen=True, slots=True, eq=False)
class WindowedAverages:
    """K segment averages of one revolution of a gear, ``samples_per_rev`` bins each.

    ``averages`` has shape (K, samples_per_rev); ``revolutions`` is how many revolutions of
    the gear the whole record covers.
    """

    averages: np.ndarray
    samples_per_rev: int
    revolutions: float

    @property
    def mean(self) -> np.ndarray:
        return self.averages.mean(axis=0)


def windowed_averages(x, fs: float, angles: np.ndarray, weights: np.ndarray, top_order: int,
                      segments: int = MAX_SEGMENTS) -> WindowedAverages:
    """The windowed synchronous averages of ``x`` [fs Hz] over K disjoint segments (module docstring).

    ``angles`` and ``weights`` (planets, samples) come from :func:`gear_angles` and
    :func:`planet_windows` (only the planets to average over have nonzero weight; each planet's
    angle strictly monotone); ``top_order`` is the highest order to be read: the bins per
    revolution are the power of two at least 2.5 times it (at least 32), and ``x`` is
    low-passed (8th-order Butterworth, zero phase) at 0.4 of the bins per revolution times the
    gear's mean rate, so the orders up to ``top_order`` pass and nothing folds onto them.

    Each planet's stretch is read at the bins' own angles: ``x`` as a function of that planet's
    gear angle, a cubic spline through the samples, at (b + 1/2) / bins of every revolution,
    weighted by its window interpolated there (:func:`read_at_bins`). Dropping each sample into
    the bin it falls in instead reads a sample up to half a bin from the bin's angle, and which
    samples fall where is a pattern of the sample rate: with fewer samples than bins per
    revolution (a sun at 10 kHz and 0.3 Hz rotor speed: 8,730 samples, 16,384 bins) it put
    lines into the averages that moved when the record was resampled at one sample per
    revolution more (docs/operating.md). K is the largest number of segments (at most
    ``segments``) in which every bin gets window weight; fewer than 3 is refused.
    """
    x = checked_samples(x, "x")
    angles = np.asarray(angles, dtype=float)
    weights = np.asarray(weights, dtype=float)
    if angles.shape != weights.shape or angles.shape[-1] != x.size:
        raise SignalError("angles", angles.shape, f"must match the weights and the signal's {x.size} samples")
    per_rev = 1 << max(5, math.ceil(math.log2(2.5 * top_order)))
    revolutions = float(abs(angles[0, -1] - angles[0, 0]))
    rate = revolutions / (x.size / fs)  # [rev/s] of the gear
    cutoff = 0.4 * per_rev * rate
    if cutoff < fs / 2:
        sos = scipy.signal.butter(8, cutoff, fs=fs, output="sos")
        x = scipy.signal.sosfiltfilt(sos, x)
    counts = range(min(segments, int(revolutions)), MIN_SEGMENTS - 1, -1)
    num = {k: np.zeros(k * per_rev) for k in counts}
    den = {k: np.zeros(k * per_rev) for k in counts}
    arrival = np.zeros(_ARRIVAL_CHUNKS * per_rev)  # window weight per bin in 1/64ths of the record, for the refusal
    for angle, weight in zip(angles, weights):
        if not np.any(weight > 0):
            continue
        bins, w, value, position = read_at_bins(x, angle, weight, per_rev)
        for k in counts:
            cell = np.minimum((position * k).astype(np.int64), k - 1) * per_rev + bins
            num[k] += np.bincount(cell, weights=w * value, minlength=k * per_rev)
            den[k] += np.bincount(cell, weights=w, minlength=k * per_rev)
        cell = np.minimum((position * _ARRIVAL_CHUNKS).astype(np.int64), _ARRIVAL_CHUNKS - 1) * per_rev + bins
        arrival += np.bincount(cell, weights=w, minlength=_ARRIVAL_CHUNKS * per_rev)
    for k in counts:  # a bin read once per revolution at the window's top holds weight 1 per revolution
        d = den[k].reshape(k, per_rev)
        if np.min(d) >= COVERAGE:
            return WindowedAverages(num[k].reshape(k, per_rev) / d, per_rev, revolutions)
    span = _covering_span(arrival.reshape(_ARRIVAL_CHUNKS, per_rev))
    need = (f"about {MIN_SEGMENTS * (span + 1) / _ARRIVAL_CHUNKS * x.size / fs:.3g} s (as far as this record shows "
            "the windows' pattern)" if span else f"more than {MIN_SEGMENTS * x.size / fs:.3g} s")  # + 1: a cut chunk
    raise SignalError("record", f"{x.size / fs:.3g} s",
                      f"covers {revolutions:.3g} revolutions of the gear, too few for {MIN_SEGMENTS} segment averages "
                      f"in which every angle is seen through the sensor's window: needs {need}")


_ARRIVAL_CHUNKS = 64
"""The refusal's resolution: how long a record must be is said to 1/64 of the record."""


def _covering_span(arrival: np.ndarray) -> int:
    """The fewest consecutive chunks that give every bin COVERAGE wherever they start in the record (0: none do).

    ``arrival``: the window weight per (chunk, bin). A segment must cover every bin on its own, and
    where it starts decides when the windows pass: the span is the longest, over the starts from
    which some run of chunks before the record's end covers, of the shortest such run (the span
    from the record's start alone once said 1.88 s for a 2 s record that three segments did not
    cover).
    """
    total = np.vstack([np.zeros(arrival.shape[1]), np.cumsum(arrival, axis=0)])
    longest = 0
    for start in range(arrival.shape[0]):
        reached = np.flatnonzero((total[start + 1:] - total[start]).min(axis=1) >= COVERAGE)
        if reached.size:
            longest = max(longest, int(reached[0]) + 1)
    return longest


def read_at_bins(x: np.ndarray, angle: np.ndarray, weight: np.ndarray,
                 per_rev: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``x`` read where ``angle`` [rev] crosses the bin centres (b + 1/2) / ``per_rev`` with ``weight`` > 0.

    Returns each reading's bin b, window weight (``weight`` interpolated linearly), value (a
    cubic spline of ``x`` against ``angle``) and position in the record (0 at its first
    sample, 1 at its end). ``angle`` must be strictly monotone, either way.
    """
    step = np.diff(angle)
    if not (np.all(step > 0) or np.all(step < 0)):
        raise SignalError("angles", "not monotone",
                          "each planet's gear angle must increase (or decrease) at every sample")
    position = np.arange(x.size) / max(x.size - 1, 1)
    if step[0] < 0:
        angle, x, weight, position = angle[::-1], x[::-1], weight[::-1], position[::-1]
    j = np.arange(math.ceil(angle[0] * per_rev - 0.5), math.floor(angle[-1] * per_rev - 0.5) + 1)
    at = (j + 0.5) / per_rev
    w = np.interp(at, angle, weight)
    keep = w > 0
    j, at, w = j[keep], at[keep], w[keep]
    value = scipy.interpolate.CubicSpline(angle, x)(at)
    return j % per_rev, w, value, np.interp(at, angle, position)
