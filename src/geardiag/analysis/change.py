"""Has a feature moved from a healthy reference of the same machine? The statistics and the thresholds.

A baseline comparison (:mod:`geardiag.baseline`) reads each feature (a condition indicator,
a gear's comb level) on K segments of equal length of the healthy reference record and on L
segments of the same length of the record under test. The reference's own segments say how
much the feature wanders while nothing changes; the threshold follows from that spread.

Derivation. Take the segment values of one feature under the null hypothesis "nothing has
changed" as independent draws from one normal distribution N(mu, sigma^2): the reference's
x_1..x_K with mean m and sample standard deviation s, the test's y_1..y_L with mean y. Then

.. math::
    \\bar y - m \\sim N\\!\\left(0, \\sigma^2 \\left(\\tfrac1K + \\tfrac1L\\right)\\right), \\qquad
    \\frac{(K - 1) s^2}{\\sigma^2} \\sim \\chi^2_{K-1},

independent of each other (the sample variance of normal draws is independent of every
sample mean, [1] Sec. 7.4; the test's segments do not enter s), so

.. math:: T = \\frac{\\bar y - m}{s \\sqrt{1/K + 1/L}} \\sim t_{K-1}

exactly ([1] Sec. 7.4, Student's t). A feature has changed when |T| exceeds the two-sided
quantile t_{K-1}(1 - alpha/2): the probability that a healthy record is called changed is
then exactly alpha, whatever sigma is, and only the reference's own segments set the bound
(:func:`shift_threshold`, :func:`t_quantile`). The shift that counts is

.. math:: |\\bar y - m| > t_{K-1}(1 - \\alpha/2)\\, s \\sqrt{1/K + 1/L} + a,

where a >= 0 is a stated allowance for a feature that moves with the operating point
(a level that scales with the load: :mod:`geardiag.baseline`); an allowance only lowers the
false-alarm rate. Several features are judged at once: with M features each tested at
alpha / M, the probability that any of them fires on a healthy record is at most alpha
(Bonferroni's inequality, [1] Sec. 11.4; :func:`per_feature`), whatever their correlation.

Speed-matched. At a varying speed a feature also follows the speed (a mesh line moves along
the drivetrain's resonances, the load follows the speed), so the reference's spread over
segments at different speeds holds that course and a test record at other speeds is
compared with a mean of other speeds. With each segment's mean speed v_k (relative to the
reference's mean) the null hypothesis becomes x_k = a + b v_k + e_k, e_k ~ N(0, sigma^2),
and y_j = a + b u_j + e_j for the test's segments at u_j. Least squares on the reference
gives a, b and the residual variance s_r^2 = sum (x_k - a - b v_k)^2 / (K - 2), with
(K - 2) s_r^2 / sigma^2 ~ chi^2_{K-2} independent of a and b ([2]); the prediction
a + b u at the test's mean speed u has variance sigma^2 (1/K + (u - v_mean)^2 / S_vv),
S_vv = sum (v_k - v_mean)^2, and is independent of the test's mean (other segments), so

.. math:: T = \\frac{\\bar y - a - b \\bar u}{s_r \\sqrt{1/L + 1/K + (\\bar u - \\bar v)^2 / S_{vv}}}
          \\sim t_{K-2}

exactly ([2], the prediction of new observations), whatever the slope, 0 included
(:func:`compare_matched`). It costs one degree of freedom and grows with the distance of the
test's speed from the reference's mean, so :mod:`geardiag.baseline` uses it only where the
reference's segments span a speed range the test's mean speed lies in.

Limits. The segments are taken as independent and normal. Levels in dB of sums of many
spectrum bins and moment ratios over thousands of samples are close to normal; segments of
a stationary record separated by more than the correlation time of its noise are
independent. A machine whose features drift over the reference record (warming up, a load
that wanders) breaks the first assumption: its spread then includes the drift, which is what
a healthy reference should teach the comparison. Segments of a real record are not
exchangeable when the record is not stationary; a change then shows between two halves of
one healthy record, and that is a finding about the record, not a false alarm to tune away.

References
----------
[1] Papoulis A, Pillai SU (2002) Probability, Random Variables and Stochastic Processes,
    4th edn. McGraw-Hill (sampling distributions of the mean and variance of normal
    samples, Student's t; the union bound).
[2] Draper NR, Smith H (1998) Applied Regression Analysis, 3rd edn. Wiley (the straight line
    fitted by least squares: the distribution of its residual variance, and the variance
    of a prediction at a new value of the predictor).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.stats

from geardiag.errors import SignalError

__all__ = ["DEFAULT_FALSE_ALARM", "Change", "t_quantile", "shift_threshold", "per_feature", "compare",
           "compare_matched", "segment_starts", "segment_speeds"]

DEFAULT_FALSE_ALARM = 0.01
"""Probability that a comparison of two healthy records is called "changed" (all features together).

One in a hundred comparisons: a channel compared once a day raises about 3.7 false alarms
a year, few enough to be followed up, while the t quantile that detection pays for it grows
only slowly as alpha falls (for K - 1 = 7 and 40 features: 6.8 at 1 %, 9.8 at 0.1 %)."""


def _probability(p, name: str) -> float:
    if not (isinstance(p, (int, float)) and not isinstance(p, bool) and 0 < p < 1):
        raise SignalError(name, p, "must be a probability in (0, 1)")
    return float(p)


def t_quantile(false_alarm: float, dof: int) -> float:
    """Two-sided quantile t_dof(1 - alpha/2) of Student's t: |T| exceeds it with probability ``false_alarm``."""
    alpha = _probability(false_alarm, "false_alarm")
    if not (isinstance(dof, (int, np.integer)) and dof >= 1):
        raise SignalError("dof", dof, "must be an integer >= 1 (two or more reference segments)")
    return float(scipy.stats.t.ppf(1 - alpha / 2, int(dof)))  # [1] Sec. 7.4


def shift_threshold(spread: float, reference_segments: int, test_segments: int, false_alarm: float,
                    allowance: float = 0.0) -> float:
    """Largest |test mean - reference mean| that is no change: t_{K-1}(1 - alpha/2) s sqrt(1/K + 1/L) + a.

    ``spread`` s is the sample standard deviation of the K ``reference_segments``,
    ``test_segments`` L; ``allowance`` a >= 0 in the feature's unit (module docstring).
    """
    for name, count, least in (("reference_segments", reference_segments, 2), ("test_segments", test_segments, 1)):
        if not (isinstance(count, (int, np.integer)) and count >= least):
            raise SignalError(name, count, f"must be an integer >= {least}")
    if not (math.isfinite(spread) and spread >= 0):
        raise SignalError("spread", spread, "must be a finite standard deviation >= 0")
    if not (isinstance(allowance, (int, float)) and math.isfinite(allowance) and allowance >= 0):
        raise SignalError("allowance", allowance, "must be a finite number >= 0 in the feature's unit")
    k, n = int(reference_segments), int(test_segments)
    return t_quantile(false_alarm, k - 1) * spread * math.sqrt(1 / k + 1 / n) + float(allowance)


def per_feature(false_alarm: float, features: int) -> float:
    """The false-alarm probability of each of ``features`` tests so that any fires with at most ``false_alarm``."""
    alpha = _probability(false_alarm, "false_alarm")
    if not (isinstance(features, (int, np.integer)) and features >= 1):
        raise SignalError("features", features, "must be an integer >= 1")
    return alpha / int(features)  # Bonferroni, [1] Sec. 11.4


@dataclass(frozen=True, slots=True)
class Change:
    """One feature of a test record against the healthy reference's segments.

    ``reference_mean`` and ``reference_spread`` (sample standard deviation) over the
    ``reference_segments``, ``test_mean`` over the ``test_segments``, ``threshold`` the
    largest shift that is no change (:func:`shift_threshold`, the ``allowance`` included),
    tested at ``false_alarm``; values in ``unit``. Speed-matched (:func:`compare_matched`):
    ``reference_mean`` is the reference's line at the test's mean speed, ``reference_spread``
    its residual standard deviation and ``slope`` the line's slope [unit per unit relative
    speed]; NaN when not matched.
    """

    name: str
    unit: str
    reference_mean: float
    reference_spread: float
    test_mean: float
    threshold: float
    allowance: float
    false_alarm: float
    reference_segments: int
    test_segments: int
    slope: float = math.nan

    @property
    def matched(self) -> bool:
        """Compared against the reference's line over the segments' speeds (:func:`compare_matched`)."""
        return not math.isnan(self.slope)

    @property
    def shift(self) -> float:
        return self.test_mean - self.reference_mean

    @property
    def changed(self) -> bool:
        return abs(self.shift) > self.threshold

    @property
    def rose(self) -> bool:
        """Changed upwards (a comb that gained energy)."""
        return self.shift > self.threshold

    @property
    def ratio(self) -> float:
        """|shift| over the threshold: above 1 is a change."""
        if self.threshold > 0:
            return abs(self.shift) / self.threshold
        return math.inf if self.shift else 0.0

    def as_dict(self) -> dict:
        return {"name": self.name, "unit": self.unit, "reference_mean": self.reference_mean,
                "reference_spread": self.reference_spread, "test_mean": self.test_mean, "shift": self.shift,
                "threshold": self.threshold, "allowance": self.allowance, "false_alarm": self.false_alarm,
                "reference_segments": self.reference_segments, "test_segments": self.test_segments,
                "speed_slope": None if math.isnan(self.slope) else self.slope, "changed": self.changed}


def compare(reference, test, *, false_alarm: float = DEFAULT_FALSE_ALARM, allowance: float = 0.0, name: str = "",
            unit: str = "") -> Change:
    """The :class:`Change` of a feature's ``test`` segment values against its ``reference`` segment values.

    At least two finite reference values and one finite test value are needed.
    """
    ref = np.asarray(reference, dtype=float).ravel()
    new = np.asarray(test, dtype=float).ravel()
    for label, values, least in (("reference", ref, 2), ("test", new, 1)):
        if values.size < least or not np.all(np.isfinite(values)):
            raise SignalError(f"{name or 'feature'}.{label}", values.size,
                              f"needs at least {least} segment values, all finite")
    spread = float(np.std(ref, ddof=1))
    threshold = shift_threshold(spread, ref.size, new.size, false_alarm, allowance)
    return Change(name, unit, float(ref.mean()), spread, float(new.mean()), threshold, float(allowance),
                  float(false_alarm), int(ref.size), int(new.size))


def compare_matched(reference, test, reference_speed, test_speed, *, false_alarm: float = DEFAULT_FALSE_ALARM,
                    allowance: float = 0.0, name: str = "", unit: str = "") -> Change:
    """The :class:`Change` of ``test`` against the reference's least-squares line over the segments' speeds.

    ``reference_speed`` and ``test_speed`` are each segment's mean speed, relative to any
    common scale (module docstring, "Speed-matched"). At least three finite reference values
    at two or more speeds are needed.
    """
    ref, new = np.asarray(reference, dtype=float).ravel(), np.asarray(test, dtype=float).ravel()
    v, u = np.asarray(reference_speed, dtype=float).ravel(), np.asarray(test_speed, dtype=float).ravel()
    for label, values, speeds, least in (("reference", ref, v, 3), ("test", new, u, 1)):
        if values.size < least or speeds.size != values.size or not np.all(np.isfinite(values) & np.isfinite(speeds)):
            raise SignalError(f"{name or 'feature'}.{label}", values.size,
                              f"needs at least {least} segment values with their speeds, all finite")
    dv = v - v.mean()
    svv = float(dv @ dv)
    if not svv > 0:
        raise SignalError(f"{name or 'feature'}.reference_speed", float(v[0]), "is one speed: no line to fit")
    slope = float(dv @ (ref - ref.mean())) / svv
    residual = ref - ref.mean() - slope * dv
    spread = math.sqrt(float(residual @ residual) / (ref.size - 2))
    at = u.mean() - v.mean()
    k, n = ref.size, new.size
    threshold = (t_quantile(false_alarm, k - 2) * spread * math.sqrt(1 / n + 1 / k + at**2 / svv)
                 + float(allowance))  # [2]: the prediction of new observations
    return Change(name, unit, float(ref.mean() + slope * at), spread, float(new.mean()), threshold, float(allowance),
                  float(false_alarm), k, n, slope)


def segment_speeds(angle, sample_rate: float, samples_per_rev: int, segment_revs: int, count: int) -> np.ndarray:
    """Mean speed [rev/s] of each of ``count`` consecutive segments of ``segment_revs`` revolutions.

    The segments are those of a record resampled at ``samples_per_rev`` from its first whole
    revolution of ``angle`` [rev at each sample of a record at ``sample_rate``; NaN where
    unknown] (:func:`geardiag.analysis.order.angular_resample`, :func:`segment_starts`): each
    from its first sample to its last, segment_revs - 1 / samples_per_rev revolutions.
    """
    theta = np.asarray(angle, dtype=float)
    t = np.arange(theta.size) / float(sample_rate)
    ok = np.isfinite(theta)
    theta, t = theta[ok], t[ok]
    starts = math.ceil(theta[0] - 1e-9) + segment_revs * np.arange(int(count))
    span = segment_revs - 1 / samples_per_rev
    if starts[-1] + span > theta[-1] + 1e-6:
        raise SignalError("segments", count, f"of {segment_revs} revolutions reach beyond the record's "
                          f"{theta[-1] - theta[0]:.4g} revolutions")
    return span / (np.interp(starts + span, theta, t) - np.interp(starts, theta, t))


def segment_starts(length: int, segment: int, count: int | None = None) -> np.ndarray:
    """Start indices of ``count`` (default: as many as fit) non-overlapping segments of ``segment`` samples.

    Consecutive from index 0; the remainder at the end is left out.
    """
    if not (isinstance(segment, (int, np.integer)) and segment >= 1):
        raise SignalError("segment", segment, "must be an integer number of samples >= 1")
    fits = int(length) // int(segment)
    if count is None:
        count = fits
    if not (isinstance(count, (int, np.integer)) and 1 <= count <= fits):
        raise SignalError("segments", count, f"must be from 1 to the {fits} segments of {segment} samples that fit "
                          f"in {length}")
    return np.arange(int(count)) * int(segment)
