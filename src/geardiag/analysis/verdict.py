"""The verdict: which comb lines count as evidence, and what they say together.

:func:`weigh_evidence` goes through the fault lines of a comb reading: a line counts as
evidence when it stands above the detection threshold, was not set aside
(:func:`geardiag.analysis.feature.select_lines`), exceeds the healthy model's line there
by EXCESS (6 dB), and exceeds it by more than the record's noise explains
(:func:`excess_threshold`). :func:`comb_excess_probability` asks the same of the comb's
lines together. :func:`verdict_of` turns the evidence count, the comb's probability and the
severity interval into the verdict, with its reason.

Why the third test. The detection threshold holds the false-alarm rate of a bin of noise
alone. Where the healthy drivetrain has a line of its own, amplitude a, the bin holds
a + noise: its amplitude is Rice distributed ([1]), and it passes the threshold and twice a
far more often than noise alone passes the threshold (measured, gear3 comb of the reference
drivetrain in its gear3-gear4 force, 248 s at 10 dB: a healthy line of 3.8 N over a floor
of 2.7 N read 9.6 N in one of 20 noise seeds, which made one of the two lines of a false
alarm). The Rice quantile at the same per-line probability as the detection threshold puts
that rate back where the threshold promises it.

Which of two models fits the lines' pattern (:func:`line_loglikelihood`, :func:`fitted_scale`,
:func:`vuong_statistic`). A fault on any planet of a stage raises the one planet comb a
signal holds, each planet's model at a severity of its own; the lines' pattern (how the power
is shared between them, each model's level fitted) can differ between the models, and Vuong's
test ([3]) says whether one fits it better than another beyond chance.

Why the comb's lines together. Each line passes its tests at a per-line probability, the
gear's false-alarm budget over its lines, so two lines must each stand out at about 1 % / n.
A fault that raises all of its n lines a little is missed line by line but not in their sum
(gear3 crack 0.2 in the reference drivetrain's gear3-gear4 force, 248 s at 10 dB: one of six
lines counts, and the six together have a chance of 4e-6 under the healthy model). The sum
of 2 |X_j|^2 / sigma_j^2 over the comb's lines is noncentral chi-square under the healthy
model ([2]), which makes the test exact but for the floors' estimation error.

When no single line counts, the comb's lines together may still name the fault, but only
against the healthy model's lines raised by EXCESS (6 dB), the margin each line must clear
on its own: a model that is low on every line by less than that does not make a fault of
the sum. This adds no false alarms to the rule for one line: the raised model's chance is
never below the healthy model's (a larger noncentrality), so the two tests together pass
a healthy record at most as often as the healthy model's comb test alone, the budget
(measured, a housing accelerometer's sun averages at 10 dB, crack 0.17, none of the lines past
the per-line threshold: on a -3 % -> +3 % ramp, 62 s, 24 lines together have a chance of 2e-6
under the healthy model and 8e-3 under it raised, within the 1 % budget, and the crack is
named, 0.191 [0.143, 0.228]; on a +/- 3 % sine, 124 s, 28 lines have 4e-4 and 0.18, and it
is not: the healthy model has lines of its own there, which the margin doubles).

References
----------
[1] Rice SO (1945) Mathematical analysis of random noise. Bell Syst Tech J 24(1):46-156
    (the envelope of a sinusoid in Gaussian noise; scipy.stats.rice).
[2] Johnson NL, Kotz S, Balakrishnan N (1995) Continuous Univariate Distributions, vol. 2,
    2nd edn. Wiley, ch. 29 (noncentral chi-square: a sum of squared normal variables of
    nonzero means; scipy.stats.ncx2).
[3] Vuong QH (1989) Likelihood ratio tests for model selection and non-nested hypotheses.
    Econometrica 57(2):307-333 (the normalised sum of pointwise log-likelihood differences of
    two non-nested models is standard normal when they fit equally well).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.stats

from geardiag.analysis.comb import CombReading
from geardiag.analysis.feature import LineSelection, floor_spread, line_noise

__all__ = ["VERDICTS", "EXCESS", "HEALTHY_BOUND", "Finding", "excess_threshold", "comb_excess_probability",
           "line_loglikelihood", "fitted_scale", "vuong_statistic", "weigh_evidence", "verdict_of"]

VERDICTS = ("healthy", "fault", "inconclusive")
"""What :func:`verdict_of` can say; the caller names "fault" after the gear and kind ("cracked sun tooth")."""
EXCESS = 2.0
"""A detected line counts as evidence when it exceeds the healthy model's line by this factor (6 dB)."""
HEALTHY_BOUND = 0.1
"""A healthy verdict needs the severity interval inside [0, 0.1]: the paper's smallest crack is ruled out."""
QUADRATURE_NODES = 41
"""Gauss-Hermite nodes over the floors' error in :func:`comb_excess_probability`."""


@dataclass(frozen=True, slots=True)
class Finding:
    """One line of the evidence: where, how strong, how far above the floor, and whether it counts."""

    label: str
    frequency_hz: float
    amplitude: float
    floor: float
    snr_db: float
    kind: str
    counts_as_evidence: bool
    note: str = ""
    model_healthy_amplitude: float = math.nan

    def as_dict(self) -> dict:
        return {"label": self.label, "frequency_hz": self.frequency_hz, "amplitude": self.amplitude,
                "floor": self.floor, "snr_db": self.snr_db, "kind": self.kind,
                "counts_as_evidence": self.counts_as_evidence, "note": self.note,
                "model_healthy_amplitude": None if math.isnan(self.model_healthy_amplitude)
                else self.model_healthy_amplitude}



def excess_threshold(healthy: float, floor: float, false_alarm_probability: float) -> float:
    """The amplitude a line of the healthy model's amplitude exceeds, in the record's noise, with the given probability.

    ``healthy`` [signal unit] is the healthy model's line, ``floor`` the median noise
    amplitude of its bin. A bin of complex Gaussian noise of mean power sigma^2 has a
    Rayleigh amplitude of median sigma sqrt(ln 2), so sigma = floor / sqrt(ln 2); a line a
    in it has a Rice amplitude with b = a / s and scale s = sigma / sqrt(2) ([1]). With
    ``healthy`` = 0 this is the known-floor detection threshold, floor sqrt(log2(1 / P))
    (:func:`geardiag.analysis.peaks.detection_threshold_db`).
    """
    if not (floor > 0 and math.isfinite(floor)):
        return math.inf
    s = floor / math.sqrt(2 * math.log(2))
    return float(scipy.stats.rice.isf(false_alarm_probability, max(healthy, 0.0) / s, scale=s))


def comb_excess_probability(amplitude, floor, healthy, floor_points: float) -> float:
    """The chance that the healthy model's lines in the record's noise read, together, at least these lines' power.

    ``amplitude``, ``floor`` (median) and ``healthy`` (the healthy model's line) [signal unit]
    over the lines of one comb. A line's bin holds the healthy line plus complex Gaussian
    noise of mean power sigma_j^2 = floor_j^2 / ln 2, so T = sum 2 A_j^2 / sigma_j^2 is
    noncentral chi-square with 2n degrees of freedom and noncentrality sum 2 a_j^2 / sigma_j^2
    ([2]). The floors are medians of ``floor_points`` bins: their error, common to all lines as
    in :func:`geardiag.analysis.feature.fault_power` (log-normal, relative spread twice
    :func:`geardiag.analysis.feature.floor_spread` in power), is averaged over by Gauss-Hermite
    quadrature. 1 for no line.
    """
    a, m = np.asarray(amplitude, dtype=float), np.asarray(floor, dtype=float)
    h = np.maximum(np.asarray(healthy, dtype=float), 0.0)
    ok = np.isfinite(a) & np.isfinite(m) & (m > 0) & np.isfinite(h)
    if not ok.any():
        return 1.0
    sigma2 = line_noise(m[ok], 0.0)[0]
    t, nc = float(np.sum(2 * a[ok] ** 2 / sigma2)), float(np.sum(2 * h[ok] ** 2 / sigma2))
    z, w = np.polynomial.hermite_e.hermegauss(QUADRATURE_NODES)
    g = np.exp(2 * floor_spread(floor_points) * z)  # true noise power over the estimated one
    return float(np.sum(w * scipy.stats.ncx2.sf(t * g, 2 * int(ok.sum()), nc * g)) / np.sum(w))


def line_loglikelihood(amplitude, floor, power) -> np.ndarray:
    """Each line's Gaussian log-likelihood of its noise-corrected power A^2 - sigma^2 under a model's power ``power``.

    ``amplitude`` and ``floor`` (median) [unit], ``power`` [unit^2] per line. The estimate has
    mean P and variance sigma^4 + 2 P sigma^2, sigma^2 = floor^2 / ln 2 (the moments
    :func:`geardiag.analysis.feature.fault_power` uses; [1]).
    """
    sigma2, var = line_noise(floor, power)
    excess = np.asarray(amplitude, dtype=float) ** 2 - sigma2
    return -0.5 * ((excess - np.asarray(power, dtype=float)) ** 2 / var + np.log(2 * math.pi * var))


def fitted_scale(amplitude, floor, power, iterations: int = 3) -> float:
    """The factor c >= 0 by which the model's powers ``power`` best fit the lines' noise-corrected powers.

    Weighted least squares of A_j^2 - sigma_j^2 on c P_j, with the weights of
    :func:`line_loglikelihood` at the current c (a few fixed-point iterations from c = 1): the
    pattern of a model, freed of its level (a severity estimate's interpolation error between
    grid levels moves every line alike).
    """
    p = np.asarray(power, dtype=float)
    excess = np.asarray(amplitude, dtype=float) ** 2 - line_noise(floor, 0.0)[0]
    c = 1.0
    for _ in range(iterations):
        var = line_noise(floor, c * p)[1]
        norm = float(np.sum(p**2 / var))
        if not norm > 0:
            return c
        c = max(float(np.sum(excess * p / var)) / norm, 0.0)
    return c


def vuong_statistic(first, second) -> float:
    """Vuong's z of the first model over the second from their per-line log-likelihoods ([3]).

    z = sqrt(n) mean(d) / sd(d), d the pointwise differences: standard normal when the two
    fit equally well; large and positive when the first fits better. NaN for fewer than 3
    lines or identical fits.
    """
    d = np.asarray(first, dtype=float) - np.asarray(second, dtype=float)
    d = d[np.isfinite(d)]
    if d.size < 3 or not np.std(d) > 0:
        return math.nan
    return float(math.sqrt(d.size) * np.mean(d) / np.std(d, ddof=1))


def weigh_evidence(lines: Sequence, reading: CombReading, selection: LineSelection, threshold_db: float,
                   model_healthy: np.ndarray, false_alarm_probability: float) -> tuple[tuple[Finding, ...], int]:
    """The findings among ``lines`` (with ``harmonic``, ``frequency_hz``, ``label``, ``kind``) and how many count.

    ``model_healthy`` is the healthy model's amplitude of each comb line in the signal's
    unit (index j - 1); ``false_alarm_probability`` the per-line probability the detection
    threshold ``threshold_db`` [dB over its floor] was set for, which :func:`excess_threshold`
    applies to the healthy model's line. Every line above the threshold becomes a
    :class:`Finding`, with why it counts or not; the second value is the evidence count.
    """
    findings, evidence = [], 0
    for ln in lines:
        i = ln.harmonic - 1
        snr = float(reading.snr_db[i])
        healthy = float(model_healthy[i])
        if ln.harmonic in selection.reasons:
            note, counts = selection.reasons[ln.harmonic], False
        elif snr < threshold_db:
            note, counts = "below the detection threshold", False
        elif reading.amplitude[i] < EXCESS * healthy:
            note, counts = "not above the healthy model's line by 6 dB", False
        elif reading.amplitude[i] < excess_threshold(healthy, float(reading.floor[i]), false_alarm_probability):
            note, counts = "within the noise of the healthy model's line", False
        else:
            note, counts = "fault line", True
        evidence += counts
        if snr >= threshold_db:
            findings.append(Finding(ln.label, ln.frequency_hz, float(reading.amplitude[i]), float(reading.floor[i]),
                                    snr, ln.kind, counts, note, healthy))
    return tuple(findings), evidence


def verdict_of(evidence: int, severity_interval: tuple[float, float], *, mesh_found: bool, sensitive: bool,
               fault: str = "fault", healthy_bound: float = HEALTHY_BOUND, comb_probability: float = 1.0,
               false_alarm_probability: float = 0.0, comb_margin_probability: float = 1.0) -> tuple[str, str]:
    """Verdict and the reason, from the evidence count, the comb's probability and the severity interval.

    - ``inconclusive`` when the mesh line was not found or the model curve is insensitive
      (the grid's most severe fault less than doubles the healthy feature);
    - ``fault`` (the caller's name for it, e.g. "cracked sun tooth"): the interval's lower end
      above 0 (the feature exceeds the healthy model's beyond its uncertainty; this includes
      features beyond the grid), and either at least 2 fault lines counted as evidence
      (detected above the threshold, not confused with another line, above the healthy model
      by 6 dB and by more than the noise explains), or 1 such line with the comb's lines
      together beyond the healthy model: ``comb_probability``
      (:func:`comb_excess_probability`) at most ``false_alarm_probability``, the gear's share
      of the record's false-alarm budget; or no single line but the comb's lines together
      beyond the healthy model's lines raised by EXCESS (6 dB, the margin every single line
      must clear over the healthy model): ``comb_margin_probability`` at most the same share
      (many weak lines, as a housing accelerometer's windowed averages hold, none of which
      clears the per-line threshold on its own);
    - ``healthy``: no fault line counted, the interval reaching down to 0 and its upper
      end at most ``healthy_bound`` (0.1, the paper's smallest crack: such a fault is
      ruled out, not just unseen);
    - ``inconclusive`` otherwise (one line only, its comb within the healthy model's noise;
      lines without a raised feature; a raised feature whose lines together are within the noise
      of the healthy model raised by 6 dB; noise too high to rule out the grid's most severe fault).
    """
    low, high = severity_interval
    if not mesh_found:
        return "inconclusive", "the mesh line the feature is relative to was not found above the floor"
    if not sensitive:
        return "inconclusive", "the model's feature for this quantity barely changes with the fault"
    if evidence >= 2 and low > 0:
        return fault, f"{evidence} fault lines above the floor and the healthy model, severity > 0"
    if evidence == 1 and low > 0 and comb_probability <= false_alarm_probability:
        return fault, (f"1 fault line above the floor and the healthy model, the comb's lines together too (chance "
                       f"{comb_probability:.1e} under the healthy model), severity > 0")
    if evidence == 0 and low > 0 and comb_margin_probability <= false_alarm_probability:
        return fault, (f"no single fault line stands out, but the comb's lines together exceed the healthy model's "
                       f"lines raised by 6 dB (chance {comb_margin_probability:.1e}), severity > 0")
    if evidence == 0 and low == 0 and not math.isnan(high) and high <= healthy_bound:
        return "healthy", f"no fault line stands out and the severity is at most {high:.3f}"
    if evidence == 0 and low == 0:
        if math.isnan(high):
            return "inconclusive", ("no fault line stands out, but the noise would hide even the grid's most severe "
                                    "fault")
        return "inconclusive", f"no fault line stands out, but the noise leaves severities up to {high:.2f} possible"
    if evidence >= 2:
        return "inconclusive", f"{evidence} fault lines stand out but the feature is consistent with no fault"
    if evidence == 1:
        return "inconclusive", (f"a single fault line stands out (at least 2 are needed, or the comb's lines together: "
                                f"chance {comb_probability:.2g} under the healthy model, at most "
                                f"{false_alarm_probability:.2g} needed)")
    return "inconclusive", (f"the feature is raised but no single fault line stands out, nor the comb's lines together "
                            f"over the healthy model's raised by 6 dB (chance {comb_margin_probability:.2g}, at most "
                            f"{false_alarm_probability:.2g} needed)")
