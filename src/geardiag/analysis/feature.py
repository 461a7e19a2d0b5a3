"""The severity feature of a fault comb, which lines enter it, and its model reference curve.

Feature (:func:`fault_ratio`). Over a set of fault lines J (chosen with the model,
:func:`select_lines`), with A_m the amplitude of a steady reference line of the same signal
(a mesh line),

.. math::
    F = \\frac{\\sqrt{\\hat P}}{A_m}, \\qquad \\hat P = \\sum_{j \\in J} (A_j^2 - \\sigma_j^2),

the RMS-like sum of the fault lines relative to the mesh line: dimensionless, so the gain
of a measurement chain (and, the model being linear, the load) cancels. A line of
amplitude a in complex Gaussian noise of mean power sigma^2 reads A^2 with mean a^2 +
sigma^2 and variance sigma^4 + 2 a^2 sigma^2 (Rice, [1]), which gives P's variance; the
floor itself is a median of M bins with a relative spread 1 / (2 ln 2 sqrt(M / ENBW)) ([2],
as in :func:`geardiag.analysis.peaks.detection_threshold_db`), taken as common to all
lines. The 95 % interval of F is sqrt(P +/- 1.96 sd) / A_m (lower end at least 0).

Which lines count (:func:`select_lines`): a fault line is left out of the feature when
another line of the drivetrain coincides with it (in a record resampled to constant rotor
angle, when it lies in the band a natural frequency sweeps), when a nearby peak can leak into
it, when the model says it is uninformative, or when its noise floor would widen the
feature's interval more than the fault's power there narrows it; the diagnosis also sets aside a line whose peak
lies off j f_rep by more than noise explains (:func:`position_tolerance`): another line,
since the fault lines are exact harmonics of f_rep.

Reference curve (:func:`reference_curve`). The model, simulated at the signal's operating
point over a grid of severities and read the same way, gives F(severity); it is made
monotone (pool-adjacent-violators, [3]) and inverted by monotone cubic interpolation
(PCHIP, [4]); the interval of F maps to an interval of the severity, each end widened by the
difference between cubic and linear interpolation there (the interpolation's share of the
uncertainty). The interval covers the measurement noise and the interpolation, not the
model's own error against a real gearbox.

References
----------
[1] Papoulis A, Pillai SU (2002) Probability, Random Variables and Stochastic Processes,
    4th edn. McGraw-Hill (Rayleigh and Rice distributions).
[2] Stuart A, Ord JK (1994) Kendall's Advanced Theory of Statistics, vol. 1, 6th edn.
    Arnold (standard error of the sample median, 1 / (2 sqrt(n) f(m))).
[3] Barlow RE, Bartholomew DJ, Bremner JM, Brunk HD (1972) Statistical Inference under
    Order Restrictions. Wiley (pool-adjacent-violators algorithm).
[4] Fritsch FN, Carlson RE (1980) Monotone piecewise cubic interpolation. SIAM J Numer
    Anal 17(2):238-246 (scipy.interpolate.PchipInterpolator).
[5] Rife DC, Boorstyn RR (1974) Single-tone parameter estimation from discrete-time
    observations. IEEE Trans Inf Theory 20(5):591-598 (Cramer-Rao bound of a tone's
    frequency).
[6] Harris FJ (1978) On the use of windows for harmonic analysis with the discrete
    Fourier transform. Proc IEEE 66(1):51-83 (6-dB bandwidth).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import numpy as np
import scipy.interpolate

from geardiag.analysis.spectra import window_properties
from geardiag.errors import SignalError

if TYPE_CHECKING:  # pragma: no cover
    from geardiag.frequencies import Line


class CombLine(Protocol):
    """A fault line of a comb: its index j (frequency j x f_rep) and frequency [Hz]."""

    harmonic: int
    frequency_hz: float

__all__ = ["FeatureValue", "position_tolerance", "line_noise", "fault_power", "floor_spread", "fault_ratio",
           "LineSelection", "select_lines", "ReferenceCurve", "reference_curve", "Z95", "near_resonance",
           "RESONANCE_MARGIN", "REFERENCE_SNR_DB"]

RESONANCE_MARGIN = 0.1
"""A reference line whose frequency comes within this fraction of a natural frequency is passed over
(:func:`near_resonance`). A choice: for one mode of damping ratio zeta the response's logarithmic slope
d ln|H| / d ln f is about 1 / delta at a detuning delta >> zeta, so a line 10 % from its mode moves by about
10 % per 1 % of speed, and within zeta of it by up to 1 / (2 zeta) (25 at the 2 % mesh damping)."""
REFERENCE_SNR_DB = 20.0
"""A line taken as the reference instead of one near a natural frequency must stand this far over its floor [dB].
A line s dB over its median floor m reads its amplitude A with a standard deviation sigma / sqrt(2) =
m / sqrt(2 ln 2), a relative 0.85 * 10^(-s / 20) of it: 8.5 % at 20 dB, which the feature's interval
(:func:`fault_ratio`, the fault lines' noise only) does not hold. A choice: below the bias a resonant
reference put on the features measured (a third to a half of them, docs/operating.md)."""
REFERENCE_LEVEL = 0.25
"""Severity at which the model's contrast of each line is judged (:func:`select_lines`)."""
CONTRAST = 2.0
"""A line is informative when the model's amplitude at REFERENCE_LEVEL is at least this times its healthy one."""
RELATIVE_STRENGTH = 0.1
"""... and at least this fraction of the model's strongest fault line at that level."""
GROWTH_FRACTION = 0.5
"""... and what the crack adds to it grows from REFERENCE_LEVEL to the grid's deepest level at least this
fraction as much as the severity does (:func:`select_lines` (e))."""
POSITION_SPREAD = 5.0
"""Multiple of 1 / (pi A / r) bins a detected line's peak may lie off j f_rep (:func:`position_tolerance`)."""
POSITION_FLOOR = 0.15
"""... but at least this many bins (speed and model uncertainty)."""
LEAKAGE_FRACTION = 0.1
"""A line is left out where a nearby peak may leak more than this fraction (-20 dB) of its reading."""
Z95 = 1.959963984540054  # two-sided 95 % point of the standard normal distribution


@dataclass(frozen=True, slots=True)
class FeatureValue:
    """Value of the feature with its 95 % interval (``low``, ``high``)."""

    value: float
    low: float
    high: float


def position_tolerance(snr_db: float) -> float:
    """How far [bins] the interpolated peak of a line with ``snr_db`` over its median floor may lie off its frequency.

    .. math:: \\delta_{max} = \\max\\left(0.15, \\frac{5}{\\pi (A / r)}\\right), \\qquad
              A / r = 10^{\\mathrm{SNR}/20} \\sqrt{\\ln 2}

    r the RMS noise amplitude of a bin (the median floor is sqrt(ln 2) r, [1]). The
    interpolated frequency of a Hann-windowed tone in white noise errs by about
    1 / (pi A / r) bins (the order of the Cramer-Rao bound, [5]); measured over
    400 tones each at 12, 15, 20 and 30 dB, 99 % of the errors are below 5 times that
    (0.46, 0.38, 0.20, 0.065 bins). The floor of 0.15 bin allows for the speed estimate.
    """
    ratio = 10 ** (snr_db / 20) * math.sqrt(math.log(2))
    return max(POSITION_FLOOR, POSITION_SPREAD / (math.pi * ratio)) if ratio > 0 else math.inf


def near_resonance(line_hz: float, natural_hz, speed_range: tuple[float, float] = (1.0, 1.0),
                   margin: float = RESONANCE_MARGIN) -> bool:
    """Whether a line locked to the rotation comes within ``margin`` of a natural frequency over a record's speeds.

    ``line_hz`` [Hz] at the mean speed; over ``speed_range`` (lowest and highest speed over the
    mean) it covers line_hz * lowest .. line_hz * highest in time, where the natural frequencies
    ``natural_hz`` [Hz] stay. A feature's reference line there is read through the resonance's
    flank: its amplitude follows the speed steeply (:data:`RESONANCE_MARGIN`), so a model at
    the mean speed, or at a speed a little off the record's, gives it another amplitude than the
    record, and every fault line divided by it with it.
    """
    low, high = speed_range
    f = np.asarray(natural_hz, dtype=float)
    return bool(np.any((f >= line_hz * low * (1 - margin)) & (f <= line_hz * high * (1 + margin))))


def line_noise(floor, power) -> tuple[np.ndarray, np.ndarray]:
    """The noise power under each line and the variance it gives the estimate of the line's power.

    sigma_j^2 = m_j^2 / ln 2 under a median floor m_j; var_j = sigma_j^4 + 2 max(P_j, 0) sigma_j^2
    for a noise-corrected line power P_j ([1], [2]; :func:`fault_power` sums them).
    """
    sigma2 = np.asarray(floor, dtype=float) ** 2 / math.log(2)
    return sigma2, sigma2**2 + 2 * np.maximum(np.asarray(power, dtype=float), 0) * sigma2


def fault_power(amplitude, floor, floor_points: float) -> tuple[float, float]:
    """Noise-corrected power of a set of lines and its standard deviation [unit^2].

    .. math::
        \\hat P = \\sum_j (A_j^2 - \\sigma_j^2), \\quad \\sigma_j^2 = m_j^2 / \\ln 2, \\quad
        \\mathrm{var} = \\sum_j (\\sigma_j^4 + 2 \\max(A_j^2 - \\sigma_j^2, 0) \\sigma_j^2)
        + \\Big(\\sum_j \\sigma_j^2 \\cdot 2 \\epsilon\\Big)^2

    m_j the median floor of line j, epsilon = 1 / (2 ln 2 sqrt(M / ENBW)) the relative
    spread of a median of M correlated Hann bins (module docstring, [1], [2]).
    """
    a = np.asarray(amplitude, dtype=float)
    sigma2 = np.asarray(floor, dtype=float) ** 2 / math.log(2)
    excess = a**2 - sigma2
    power = float(np.sum(excess))
    var = float(np.sum(line_noise(floor, excess)[1]) + (2 * floor_spread(floor_points) * np.sum(sigma2)) ** 2)
    return power, math.sqrt(var)


def floor_spread(floor_points: float) -> float:
    """Relative spread of a median floor of ``floor_points`` Hann bins, 1 / (2 ln 2 sqrt(M / ENBW)) ([2])."""
    return 1.0 / (2 * math.log(2) * math.sqrt(max(floor_points, 1) / window_properties("hann").enbw))


def fault_ratio(amplitude, floor, mesh_amplitude: float, floor_points: float) -> FeatureValue:
    """F = sqrt(P) / A_m with its 95 % interval (module docstring); P below 0 reads 0."""
    if not (math.isfinite(mesh_amplitude) and mesh_amplitude > 0):
        raise SignalError("mesh_amplitude", mesh_amplitude, "must be > 0: the signal has no first-stage mesh line")
    power, sd = fault_power(amplitude, floor, floor_points)
    value = math.sqrt(max(power, 0.0)) / mesh_amplitude
    low = math.sqrt(max(power - Z95 * sd, 0.0)) / mesh_amplitude
    high = math.sqrt(max(power + Z95 * sd, 0.0)) / mesh_amplitude
    return FeatureValue(value, low, high)


@dataclass(frozen=True, slots=True)
class LineSelection:
    """Which fault lines enter the feature and the evidence, and why the others do not.

    ``used`` are comb indices; ``reasons`` maps each left-out index to a short reason.
    """
    lines: tuple[CombLine, ...]
    used: tuple[int, ...]
    reasons: dict[int, str] = field(default_factory=dict)


def select_lines(
    lines: Sequence[CombLine],
    nonfault: Sequence[Line],
    tolerance: float,
    model_levels: Sequence[float],
    model_ratio: np.ndarray,
    measured: np.ndarray | None = None,
    leakage: np.ndarray | None = None,
    speed_range: tuple[float, float] = (1.0, 1.0),
    floor: np.ndarray | None = None,
    mesh_amplitude: float | None = None,
) -> LineSelection:
    """Keep the fault lines that are informative and not confused with other lines.

    A line is left out when (a) it lies within ``tolerance`` [Hz] of a non-fault catalogue
    line (shaft, mesh or natural frequency, or a mesh line's natural sideband; the
    tolerance :func:`evaluate` uses is the window's 6-dB half width, inside which two
    lines cannot be told apart, [6]): its amplitude there is not the crack's, e.g.
    2 f_s^d on the 6.09 Hz natural frequency; in a record resampled to constant rotor angle
    whose speed spans ``speed_range`` (lowest and highest over the mean), a line that does
    not turn with the shafts is a band, the one :meth:`~geardiag.frequencies.Line.swept`
    gives (a turbulent wind rings the 6.09 Hz mode and the tracking smears it over +/- 12 %
    of its order at a 23 % speed swing, onto two of the reference sun comb's lines); or
    (b) the model says it is uninformative: at the grid level nearest REFERENCE_LEVEL its
    model amplitude is below CONTRAST times the healthy model's (a line the healthy
    drivetrain also has), or what the crack adds to it, sqrt(A_ref^2 - A_0^2) (the least of
    that at the reference level and every deeper one: what a deeper crack does not keep is
    not the fault's), is below
    RELATIVE_STRENGTH times the most the crack adds to any line left by (a) and (c) that
    passes the contrast test and (e) (it would only add noise); or (e) what the crack adds to
    it does not keep growing with the crack: from REFERENCE_LEVEL to the grid's deepest level
    it grows by less than GROWTH_FRACTION (half, the factor 2 of CONTRAST) of the severity's own
    growth (0.8 / 0.25 = 3.2 on the default grid: a line that grows at least 1.6 times). A
    crack's lines grow at least as the severity: with the tooth's stiffness loss, on the
    reference sun 4.1 times from 0.25 to 0.8 (the mesh table's RMS loss), its comb's lines
    in the order domain 4.2 times (median of the orders below 500 of four grids, 4.2-4.7); a
    line that steps up at one grid case and stays flat (one grid case of a housing
    accelerometer's record at a +/- 3 % sine raised orders 2353-4245 of the sun's averages,
    2.7-4.9 kHz, from 0.07 to 0.23 of the reference at 0.25 and left them there up to 0.8:
    growth 1.0) is something of the grid's operation, not the crack, and it read the healthy
    record of that sine as a crack of 0.18 (docs/operating.md). ``model_ratio`` is the model's line amplitude over
    its mesh amplitude, shape (levels, comb index - 1). With ``measured`` and
    ``leakage`` (the signal's comb amplitudes and :meth:`CombReading.leakage`, index
    j - 1), (c) a line onto which a detected peak off the comb may leak more than
    LEAKAGE_FRACTION of what the line reads is left out too: a strong natural-frequency
    line near a fault line (the paper's start from rest excites f1n and f2n to tens of kN)
    would otherwise read as the crack.
    With ``floor`` (the signal's median floor at each comb line, index j - 1) and
    ``mesh_amplitude`` (its reference mesh line), (d) a line is left out when the power the
    model says the fault adds there at REFERENCE_LEVEL, s_j = (added_j A_m)^2, is below the
    standard deviation its noise gives the power estimate, sqrt(sigma_j^4 + 2 s_j sigma_j^2)
    (:func:`fault_power`), unless the weak lines together raise the sum's power over its
    spread (:func:`_least_noisy`: many weak lines, as a housing accelerometer's windowed
    averages hold, are read by their sum; before, each was left out on its own and a sun crack
    of 0.15 there was "not observable" at 10 dB). A line on a raised floor (a natural frequency
    swept by the speed's variation beyond the band (a) knows, its harmonics) is left out so;
    the test uses the model and the floors, not the lines' own amplitudes, so it does not
    favour lines that noise raised. (Keeping only the lines that maximise the sum's
    signal-to-noise ratio from scratch would do better against noise alone, but on a clean
    record it keeps two or three lines of the highest orders, where the model is least sure:
    the lines that clear their own noise are always kept.)
    """
    levels = np.asarray(model_levels, dtype=float)
    ratio = np.asarray(model_ratio, dtype=float)
    healthy = int(np.argmin(levels))
    ref = int(np.argmin(np.abs(levels - REFERENCE_LEVEL) + (levels == levels[healthy]) * 1e9))
    spans = np.array([ln.swept(speed_range) for ln in nonfault]).reshape(-1, 2)
    # what the crack adds to each line: at the reference level, as far as every deeper level of the grid keeps it
    # (a line that one case raises and the deeper cracks do not is no fault line: one grid case of a swept record
    # raised the top orders of a housing accelerometer's averages by a third, the cases at 0.15 and 0.35 did not)
    by_level = np.sqrt(np.maximum(ratio ** 2 - ratio[healthy] ** 2, 0.0))  # what the crack adds, at each level
    added = np.min(by_level[levels >= levels[ref]], axis=0)
    reasons: dict[int, str] = {}
    for ln in lines:  # (a) and (c): the signal cannot show this line as the crack's
        i = ln.harmonic - 1
        off = np.maximum(spans[:, 0] - ln.frequency_hz, ln.frequency_hz - spans[:, 1])  # <= 0 inside a band
        near = np.flatnonzero(off <= tolerance)
        if len(near):
            k = int(near[np.argmin(off[near])])
            other, (low, high) = nonfault[k], spans[k]
            swept = f", swept over {low:.4g}-{high:.4g} Hz by the speed's variation" if high - low > tolerance else ""
            reasons[ln.harmonic] = f"coincides with {other.label} ({other.frequency_hz:.4g} Hz, {other.kind}{swept})"
        elif leakage is not None and measured is not None and leakage[i] > LEAKAGE_FRACTION * measured[i]:
            reasons[ln.harmonic] = (f"leakage of a nearby peak may explain it (up to {leakage[i]:.3g}, "
                                    f"{leakage[i] / measured[i]:.0%} of the line)")
    left = [ln for ln in lines if ln.harmonic not in reasons]
    contrasted = [ln for ln in left if ratio[ref, ln.harmonic - 1] >= CONTRAST * ratio[healthy, ln.harmonic - 1]]
    growth, least_growth = _growth(levels, by_level, ref)
    strongest = max((added[ln.harmonic - 1] for ln in contrasted if growth[ln.harmonic - 1] >= least_growth),
                    default=0.0)
    used = []
    for ln in left:  # (b) and (e): the model says whether the line is worth reading
        i = ln.harmonic - 1
        r_ref, r_0 = float(ratio[ref, i]), float(ratio[healthy, i])
        if not r_ref >= CONTRAST * r_0:
            reasons[ln.harmonic] = (f"model: the healthy drivetrain has this line too ({r_0:.3g} of the reference "
                                    f"line, {r_ref:.3g} at crack {levels[ref]:g})")
        elif not growth[i] >= least_growth:
            reasons[ln.harmonic] = (f"model: what the crack adds does not keep growing with it ({growth[i]:.2f} times "
                                    f"from {levels[ref]:g} to {levels.max():g}, at least {least_growth:.2f} needed)")
        elif not added[i] >= RELATIVE_STRENGTH * strongest:
            reasons[ln.harmonic] = f"model: too weak to matter ({added[i] / strongest:.1%} of the strongest fault line)"
        else:
            used.append(ln.harmonic)
    if floor is not None and mesh_amplitude is not None:
        used = _least_noisy(used, added, np.asarray(floor, dtype=float), float(mesh_amplitude), reasons)
    return LineSelection(tuple(lines), tuple(used), reasons)


def _growth(levels: np.ndarray, by_level: np.ndarray, ref: int) -> tuple[np.ndarray, float]:
    """(e) of :func:`select_lines`: each line's growth of what the crack adds, and the least a line may have.

    The growth is what the crack adds (``by_level``, per level and line) at the grid's deepest
    level over what it adds at ``ref``
    (infinite where it adds nothing at ``ref``: (b) judges such a line); the least is
    GROWTH_FRACTION of the levels' own ratio. A grid with no level deeper than ``ref`` sets
    no bound (least 0).
    """
    deepest = int(np.argmax(levels))
    at_ref, at_deepest = by_level[ref], by_level[deepest]
    with np.errstate(divide="ignore", invalid="ignore"):
        growth = np.where(at_ref > 0, at_deepest / at_ref, np.inf)
    if not levels[deepest] > levels[ref] > 0:
        return growth, 0.0
    return growth, GROWTH_FRACTION * float(levels[deepest] / levels[ref])


def _least_noisy(used: list[int], added: np.ndarray, floor: np.ndarray, mesh_amplitude: float,
                 reasons: dict[int, str]) -> list[int]:
    """(d) of :func:`select_lines`: ``used`` without the lines whose noise outweighs what they tell.

    A line whose fault power s_j clears its own noise spread sd_j is kept. The others are weighed
    together: taken in order of s_j / sd_j^2 (what each adds to the sum's power per unit of the
    variance it adds), each is kept while it raises the kept lines' sum over its spread,
    sum s / sqrt(sum sd^2), the ratio the feature's interval is read with. A comb of many weak
    lines (a housing accelerometer's windowed averages: thousands of orders, each under its noise)
    is read by their sum; a line on a raised floor lowers that ratio and is left out.
    """
    if not used:
        return []
    index = np.asarray(used, dtype=int) - 1
    power = (added[index] * mesh_amplitude) ** 2
    var = line_noise(floor[index], power)[1]
    strong = power >= np.sqrt(var)
    total, spread2 = float(np.sum(power[strong])), float(np.sum(var[strong]))
    keep = strong.copy()
    weak = np.flatnonzero(~strong)
    with np.errstate(divide="ignore", invalid="ignore"):
        order = weak[np.argsort(-(power[weak] / var[weak]), kind="stable")]
    for i in order:
        if not (var[i] > 0 and power[i] > 0):
            break
        if spread2 > 0 and (total + power[i]) / math.sqrt(spread2 + var[i]) <= total / math.sqrt(spread2):
            break
        keep[i] = True
        total, spread2 = total + float(power[i]), spread2 + float(var[i])
    for i, j in enumerate(used):
        if not keep[i]:
            reasons[j] = (f"noise: its floor ({floor[j - 1]:.3g}) spreads the line's power by {math.sqrt(var[i]):.3g}, "
                          f"more than the {power[i]:.3g} the fault adds there at severity {REFERENCE_LEVEL:g}, and "
                          "it would lower the kept lines' power over its spread")
    return [j for j, k in zip(used, keep) if k]


@dataclass(frozen=True, slots=True, eq=False)
class ReferenceCurve:
    """The model's feature against crack level, made monotone, and its inverse.

    ``levels``/``values`` as simulated; ``monotone`` the pool-adjacent-violators fit ([3]).
    """
    levels: np.ndarray
    values: np.ndarray
    monotone: np.ndarray

    def level(self, feature: float) -> float:
        """Crack level whose model feature is ``feature``: 0 below the healthy value, NaN above the grid."""
        if feature <= self.monotone[0]:
            return float(self.levels[0])
        if feature > self.monotone[-1]:
            return math.nan
        keep = np.concatenate(([True], np.diff(self.monotone) > 0))
        if np.count_nonzero(keep) < 2:
            return float(self.levels[0])
        inverse = scipy.interpolate.PchipInterpolator(self.monotone[keep], self.levels[keep])  # [4]
        return float(np.clip(inverse(feature), self.levels[0], self.levels[-1]))

    def interpolation_error(self, feature: float) -> float:
        """How far monotone cubic and linear interpolation of the inverse disagree at ``feature`` [crack level].

        An indicator of the interpolation error between grid levels (the cubic's own error is
        smaller for a smooth curve); 0 outside the grid.
        """
        cubic = self.level(feature)
        if math.isnan(cubic) or feature <= self.monotone[0]:
            return 0.0
        keep = np.concatenate(([True], np.diff(self.monotone) > 0))
        linear = float(np.interp(feature, self.monotone[keep], self.levels[keep]))
        return abs(cubic - linear)

    def feature(self, level) -> np.ndarray:
        """Model feature at ``level`` (monotone cubic through the monotone fit)."""
        return scipy.interpolate.PchipInterpolator(self.levels, self.monotone)(level)

    @property
    def sensitive(self) -> bool:
        """Whether the deepest crack of the grid at least doubles the healthy feature."""
        return bool(self.monotone[-1] >= 2 * self.monotone[0] and self.monotone[-1] > 0)

    def as_dict(self) -> dict:
        return {"levels": self.levels.tolist(), "values": self.values.tolist(), "monotone": self.monotone.tolist()}


def _isotonic(y: np.ndarray) -> np.ndarray:
    """Non-decreasing least-squares fit to ``y`` (pool adjacent violators, [3])."""
    blocks: list[list[float]] = []  # [mean, count]
    for v in y:
        blocks.append([float(v), 1.0])
        while len(blocks) > 1 and blocks[-2][0] > blocks[-1][0]:
            m2, c2 = blocks.pop()
            m1, c1 = blocks.pop()
            blocks.append([(m1 * c1 + m2 * c2) / (c1 + c2), c1 + c2])
    return np.concatenate([[m] * int(c) for m, c in blocks])


def reference_curve(levels, values) -> ReferenceCurve:
    """:class:`ReferenceCurve` of the model features ``values`` at crack ``levels`` (sorted here)."""
    levels = np.asarray(levels, dtype=float)
    values = np.asarray(values, dtype=float)
    if levels.size < 2 or levels.shape != values.shape:
        raise SignalError("levels", levels.tolist(), "needs at least two crack levels with one feature value each")
    order = np.argsort(levels)
    levels, values = levels[order], values[order]
    if np.any(np.diff(levels) <= 0):
        raise SignalError("levels", levels.tolist(), "must be distinct")
    return ReferenceCurve(levels, values, _isotonic(values))

