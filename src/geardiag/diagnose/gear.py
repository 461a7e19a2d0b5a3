"""One gear's comb judged against its model: spectrum and comb -> feature -> verdict (stages 2, 4 and 5).

:func:`read_gear` reads a gear's comb in the signal (:func:`geardiag.analysis.comb.read_comb`)
and chooses the lines worth reading with the model (:func:`geardiag.analysis.feature.select_lines`).
:func:`judge_gear` sets aside the lines another gear's model also reads there
(:func:`shared_lines`: a line both a sun and a ring fault raise at 12.6 Hz on the reference
drivetrain tells neither apart) and a detected peak off its comb frequency (another line),
computes the feature, inverts the model's curve and weighs the evidence
(:mod:`geardiag.analysis.verdict`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import scipy.interpolate
import scipy.stats
import xarray as xr

from geardiag.analysis import indicators, peaks
from geardiag.analysis.comb import CombReading
from geardiag.analysis.feature import (
    REFERENCE_SNR_DB,
    LineSelection,
    fault_ratio,
    near_resonance,
    position_tolerance,
    reference_curve,
    select_lines,
)
from geardiag.analysis.spectra import window_properties
from geardiag.analysis.speed import SpeedEstimate
from geardiag.analysis.verdict import (
    EXCESS,
    Finding,
    comb_excess_probability,
    fitted_scale,
    line_loglikelihood,
    verdict_of,
    vuong_statistic,
    weigh_evidence,
)
from geardiag.channels import Quantity
from geardiag.diagnose.grid import ModelReference, model_orders, model_reference
from geardiag.diagnose.result import GearResult, fault_phrase
from geardiag.features import (
    SPECTRUM_TOP_HZ,
    FaultLine,
    GearComb,
    comb_reading,
    fault_lines,
    mesh_levels,
    natural_frequencies,
    nonfault_catalogue,
    synchronous_of,
)
from geardiag.frequencies import Line, characteristic_frequencies
from geardiag.io.signals import Signal
from geardiag.params import Case

__all__ = ["GearReading", "read_gear", "other_lines", "same_comb", "shared_lines", "lines_looked_at", "judge_gear",
           "evaluate_gear", "separate_planets"]

PATTERN_FALSE_SEPARATION = 0.01
"""Chance that :func:`separate_planets` rules out a planet whose model fits the lines as well as the named one's."""
SHARED_TOLERANCE_BINS = 0.15
"""Two combs' lines closer than this many bins are one line: read by both models, it tells neither gear apart."""
BEYOND_GRID = 10.0
"""Largest ratio of a feature's lower end to the model's at the grid's most severe fault that is read as a fault
at least that severe (20 dB). Above it the gear's model does not explain the lines (planet_2's model on a
planet_1 force that does not hear it reaches 2e-8 at 0.8 while planet_1's fault raises the comb to 0.04):
inconclusive, naming the ratio. A crack of 0.9 against a grid up to 0.5 (a pulse growing as level (1 + level))
is 2.3 times the grid's deepest."""


@dataclass(frozen=True, slots=True, eq=False)
class GearReading:
    """One gear's comb read in a signal, beside its model, with the lines the model finds worth reading."""

    comb: GearComb
    kind: str
    reading: CombReading
    measured_mesh: dict
    lines: tuple[FaultLine, ...]
    model: ModelReference
    selection: LineSelection

    def informative_hz(self) -> np.ndarray:
        """Frequencies [Hz] of the lines the model says respond to this gear's fault."""
        by_index = {ln.harmonic: ln for ln in self.lines}
        return np.array([by_index[j].frequency_hz for j in self.selection.used])


def read_gear(signal: Signal, case: Case, quantity: Quantity, speed: SpeedEstimate, grid: Sequence[xr.Dataset],
              comb: GearComb, kind: str = "crack", speed_range: tuple[float, float] = (1.0, 1.0)) -> GearReading:
    """Read ``comb`` in ``signal``; choose its lines with the model ``grid`` (:func:`geardiag.diagnose.gear_grid`).

    ``speed_range``: a record resampled to constant rotor angle, its lowest and highest
    speed over the mean (:attr:`geardiag.condition.Conditioned.speed_range`): the natural
    frequencies' lines sweep bands, and comb lines inside one are left out.
    """
    drivetrain = case.drivetrain
    f_rep = comb.repetition_hz(speed.rotor_hz)
    reading = comb_reading(signal.samples, signal.sample_rate, comb, speed.rotor_hz, case, quantity,
                           start=signal.start, band_hz=min(SPECTRUM_TOP_HZ, 0.999 * signal.sample_rate / 2),
                           unit=signal.unit)
    if reading.synchronous:  # the model's average reads as many orders as its own rounded speed allows
        available = model_orders(grid, quantity, comb)
        if 0 < available < reading.amplitude.size:
            reading = replace(reading, amplitude=reading.amplitude[:available], floor=reading.floor[:available],
                              snr_db=reading.snr_db[:available])
    measured_mesh = mesh_levels(reading, drivetrain, speed.rotor_hz)
    lines = fault_lines(drivetrain, speed.rotor_hz, quantity, comb, synchronous_of(reading))
    resonant = () if reading.synchronous else resonant_stages(case, speed.rotor_hz, speed_range)
    weak = tuple(st for st, level in measured_mesh.items() if not level.snr_db >= REFERENCE_SNR_DB)
    model = model_reference(grid, quantity, comb, tuple(measured_mesh), reading.amplitude.size, avoid=resonant,
                            weak=weak)
    tolerance = indicators.line_tolerance(reading.spectrum) + 1e-3 * f_rep  # 6-dB half width + speed uncertainty
    others = other_lines(case, reading, speed.rotor_hz, speed_range)
    selection = select_lines(lines, others, tolerance, model.levels, model.ratio, reading.amplitude,
                             reading.leakage(), speed_range, reading.floor, measured_mesh[model.stage].amplitude)
    return GearReading(comb, kind, reading, measured_mesh, lines, model, selection)


def resonant_stages(case: Case, rotor_hz: float, speed_range: tuple[float, float] = (1.0, 1.0)) -> tuple[str, ...]:
    """The stages whose mesh line f_l^m comes near a natural frequency over a varying record's speeds.

    ``speed_range``: the record's lowest and highest speed over its mean; none at a constant
    speed (1, 1). :func:`geardiag.analysis.feature.near_resonance` with the drivetrain's natural
    frequencies at the mean mesh stiffness. A spectrum's feature is referred to such a line only
    when no other stage's is in the band and stands :data:`~geardiag.analysis.feature.REFERENCE_SNR_DB`
    over the record's floor (:func:`geardiag.diagnose.grid.model_reference`).

    Measured (``benchmarks/bench_reference_line.py``, sun-planet force, generator tachometer,
    the steady grid at the mean speed; docs/operating.md, "Another gearbox in a wind"):
    nrel-grc-750kw's f2m lies 3.8 % above its 166.1 Hz mode, and on a +/- 3 % sine a sun crack
    of 0.3 read 0.171 [0.170, 0.172] against it, 0.299 [0.297, 0.301] against f1m (60 dB).
    two-stage-planetary's f2m lies 1.3 % below its 58.9 Hz mode in an 8 m/s wind; its sun2
    crack of 0.3 read 0.197 against it and 0.264 against f3m (60 dB), which at 10 dB stands
    9 dB over the floor and is too weak to take. A constant-speed record keeps its strongest
    line: its grid runs at its own speed (:func:`geardiag.diagnose.grid.grid_speed`), where the
    line reads as in the record however steep (two-stage at 0.133 Hz: 0.300 [0.298, 0.302]
    against f2m, 0.306 [0.304, 0.308] against f3m).
    """
    if tuple(speed_range) == (1.0, 1.0):
        return ()
    mesh = characteristic_frequencies(case.drivetrain, rotor_hz).mesh_hz
    natural = natural_frequencies(case)
    return tuple(stage for stage, f in mesh.items() if near_resonance(f, natural, speed_range))


def other_lines(case: Case, reading: CombReading, rotor_hz: float,
                speed_range: tuple[float, float] = (1.0, 1.0)) -> tuple[Line, ...]:
    """The drivetrain's lines that are no fault's and may lie on ``reading``'s comb lines (up to its last one).

    A spectrum holds every line of the drivetrain (:func:`geardiag.features.nonfault_catalogue`).
    A synchronous average holds only what turns with its gear: at constant speed nothing else;
    resampled at a varying speed (``speed_range`` not (1, 1)), the natural frequencies too, each
    a band of orders (:meth:`geardiag.frequencies.Line.swept`), which the averages need not
    average away (measured: a housing accelerometer's sun averages, a healthy wind of 14.8 %
    through a flat housing path, read order 1776, on f7n = 1743 Hz, at 0.029 where the healthy
    model at the mean speed has 0.00035). Their sidebands with the mesh harmonics are left in:
    they cover nearly every order of such a comb.
    """
    if reading.synchronous and tuple(speed_range) == (1.0, 1.0):
        return ()  # no modal analysis for a catalogue that is not used
    others = nonfault_catalogue(case, rotor_hz, reading.amplitude.size * reading.repetition_hz)
    return tuple(ln for ln in others if ln.kind == "natural") if reading.synchronous else others


def same_comb(a: GearComb, b: GearComb) -> bool:
    """Whether ``a`` and ``b`` are one stage's planet comb, read alike, judged for faults on two of its planets."""
    return a.role == b.role == "planet" and a.stage == b.stage and a.summary_name == b.summary_name


def shared_lines(gear: GearReading, others: Sequence[GearReading]) -> dict[int, str]:
    """Which of ``gear``'s informative lines another gear's model also finds informative there, with the reason.

    Such a line rises for a fault on either gear (a sun and a ring fault both at 12.6 Hz on the
    reference drivetrain; gears on one shaft share their whole comb), so it tells neither apart.
    Another planet of the stage is no such gear: its candidate reads the same comb
    (:func:`geardiag.diagnose.run.candidate_combs`), and whether the signal tells the planets
    apart is for their evidence and severities to say (:func:`geardiag.diagnose.run.conclude`).
    """
    tolerance = SHARED_TOLERANCE_BINS * gear.reading.spectrum.bin_width
    by_index = {ln.harmonic: ln for ln in gear.lines}
    others = [o for o in others if not same_comb(o.comb, gear.comb)]
    out = {}
    for j in gear.selection.used:
        f = by_index[j].frequency_hz
        for other in others:
            theirs = other.informative_hz()
            if theirs.size and np.min(np.abs(theirs - f)) <= tolerance:
                out[j] = f"the {other.comb.gear} model finds this line too: it tells neither gear apart"
                break
    return out


def average_reference(reading: CombReading, model: ModelReference, comb: GearComb,
                      used: np.ndarray) -> tuple[indicators.LineLevel, np.ndarray, str]:
    """The reference of a synchronous average's feature: the RMS of its mesh harmonics across the used lines' span.

    A housing accelerometer hears the fault where it hears the meshing, through the same
    resonances: the mesh harmonics among the fault lines (one harmonic beyond each end) make
    the feature independent of the path's gain and mostly of its shape, where the first mesh
    line, far below the resonances, would not be. Returns the record's level (frequency: the
    lowest harmonic's), the model's per severity, and the symbol.
    """
    z, size = comb.teeth, reading.amplitude.size
    lo, hi = (int(used.min()) + 1, int(used.max()) + 1) if used.size else (z, z)
    orders = np.arange(z, size + 1, z)
    inside = orders[(orders >= lo - z) & (orders <= hi + z)]
    inside = inside if inside.size else orders[:1]
    i = inside - 1
    amplitude, floor = float(np.sqrt(np.sum(reading.amplitude[i] ** 2))), float(np.sqrt(np.sum(reading.floor[i] ** 2)))
    snr = 20 * math.log10(amplitude / floor) if amplitude > 0 and floor > 0 else -math.inf
    level = indicators.LineLevel(float(inside[0] * reading.repetition_hz), float(inside[0] * reading.repetition_hz),
                                 amplitude, floor, snr)
    first, last = int(inside[0] // z), int(inside[-1] // z)
    symbol = comb.mesh_symbol if first == last == 1 else f"RMS of {first}-{last} {comb.mesh_symbol}"
    return level, np.sqrt(np.nansum(model.amplitude[:, i] ** 2, axis=1)), symbol


def lines_looked_at(gear: GearReading, others: Sequence[GearReading]) -> int:
    """How many lines of ``gear``'s comb any candidate that reads the same comb may count (:func:`same_comb`).

    The union of their informative lines: every planet of a stage is judged on one comb, each
    against its own model, which finds its own lines informative; a noise line any of them
    counts makes the verdict inconclusive, so the false-alarm rate is the union's.
    """
    used = set(gear.selection.used)
    for other in others:
        if other is not gear and same_comb(other.comb, gear.comb):
            used |= set(other.selection.used)
    return len(used)


def judge_gear(gear: GearReading, shared: dict[int, str] | None = None, looked_at: int = 0,
               judged: int = 1) -> GearResult:
    """The feature, the severity and the verdict of one gear's reading (module docstring).

    The detection threshold holds the false-alarm rate over the lines that can count as
    evidence (the model's informative lines, less the ``shared`` ones), or over ``looked_at``
    lines when more: those every candidate on the same comb may count (:func:`lines_looked_at`).
    The test of the comb's lines together (:func:`geardiag.analysis.verdict.comb_excess_probability`)
    holds its share of the same rate over the ``judged`` gears of the record.
    """
    reading, model, comb, kind = gear.reading, gear.model, gear.comb, gear.kind
    reasons = dict(gear.selection.reasons)
    reasons.update({j: why for j, why in (shared or {}).items() if j not in reasons})
    candidates = [j for j in gear.selection.used if j not in reasons]
    per_line = peaks.DEFAULT_FALSE_ALARMS / max(len(candidates), looked_at, 1)
    threshold = peaks.detection_threshold_db(per_line,
                                             floor_points=reading.floor_points / window_properties("hann").enbw)
    offsets = reading.peak_offsets()
    for j in candidates:  # a detected peak that is not where the fault line must be is another line
        if reading.snr_db[j - 1] >= threshold and offsets[j - 1] > position_tolerance(reading.snr_db[j - 1]):
            reasons[j] = f"the peak there is {offsets[j - 1]:.2f} bins off the fault frequency: another line"
    selection = replace(gear.selection, used=tuple(j for j in candidates if j not in reasons), reasons=reasons)
    used = np.array(selection.used, dtype=int) - 1
    if reading.synchronous:
        reference, model_mesh, symbol = average_reference(reading, model, comb, used)
    else:
        reference, model_mesh, symbol = gear.measured_mesh[model.stage], model.mesh, f"f{model.stage[5:]}m"
    curve = reference_curve(model.levels, [fault_ratio(a[used], f[used], m, p).value for a, f, m, p in
                                           zip(model.amplitude, model.floor, model_mesh, model.floor_points)])
    feature = fault_ratio(reading.amplitude[used], reading.floor[used], reference.amplitude, reading.floor_points)
    estimate = curve.level(feature.value)
    low, high = curve.level(feature.low), curve.level(feature.high)
    beyond = feature.low / curve.monotone[-1] if curve.monotone[-1] > 0 else math.inf
    unexplained = math.isnan(low) and not beyond <= BEYOND_GRID
    if math.isnan(low) and not unexplained:  # even the feature's lower end lies beyond the grid: at least its deepest
        low = float(model.levels[-1])
    interval = (max(0.0, low - curve.interpolation_error(feature.low)) if low > 0 else 0.0,
                high + curve.interpolation_error(feature.high))

    scaled = model.amplitude / model_mesh[:, None] * reference.amplitude  # the model's lines per level, signal unit
    healthy = scaled[0]
    fault_findings, evidence = weigh_evidence(gear.lines, reading, selection, threshold, healthy, per_line)
    together = comb_excess_probability(reading.amplitude[used], reading.floor[used], healthy[used],
                                       reading.floor_points)
    margin = comb_excess_probability(reading.amplitude[used], reading.floor[used], EXCESS * healthy[used],
                                     reading.floor_points) if evidence == 0 else 1.0
    findings = (Finding(symbol, reference.frequency, reference.amplitude, reference.floor, reference.snr_db, "mesh",
                        False, "reference line of the feature", float(model_mesh[0])), *fault_findings)
    verdict, reason = verdict_of(evidence, interval, mesh_found=bool(reference.snr_db >= threshold),
                                 sensitive=curve.sensitive, fault="fault", comb_probability=together,
                                 false_alarm_probability=peaks.DEFAULT_FALSE_ALARMS / max(judged, 1),
                                 comb_margin_probability=margin)
    if verdict == "inconclusive" and evidence == 0 and interval[0] == 0 and reference.snr_db >= threshold:
        verdict = "not ruled out"  # nothing stands out, the feature is not raised: only the noise is too high
    if unexplained and reference.snr_db >= threshold and curve.sensitive:
        verdict, reason = "inconclusive", (
            f"the feature's lower end is {beyond:.3g} times the model's at the grid's most severe fault "
            f"({model.levels[-1]:g}): more than this gear's fault explains (another gear's lines on its comb?), or a "
            "fault beyond the grid (give deeper levels)")
    summary = (f"{fault_phrase(comb.gear, kind)}? feature {feature.value:.4g} [{feature.low:.4g}, {feature.high:.4g}] "
               f"over {len(used)} lines relative to {symbol}{passed_over(model)}; healthy model "
               f"{curve.monotone[0]:.4g}, severity {model.levels[-1]:g}: {curve.monotone[-1]:.4g}")
    strength = float(sum(f.snr_db - threshold for f in fault_findings if f.counts_as_evidence))
    return GearResult(comb.gear, kind, verdict, f"{reason} ({summary})", estimate, interval, feature, curve, findings,
                      evidence, len(used), threshold, strength, symbol, reading, observable=curve.sensitive,
                      comb=comb, comb_probability=together, used_lines=selection.used,
                      line_power=at_level(model.levels, scaled**2, estimate))


def passed_over(model: ModelReference) -> str:
    """The stronger mesh lines the feature's reference is not, in words ("" when none)."""
    if not model.passed_over:
        return ""
    return " (not " + ", ".join(f"f{st[5:]}m" for st in model.passed_over) + ": near a natural frequency)"


def at_level(levels: np.ndarray, values: np.ndarray, level: float) -> np.ndarray | None:
    """Each column of ``values`` (one row per grid level) interpolated linearly at ``level``; None beyond the grid."""
    if not (math.isfinite(level) and levels[0] <= level <= levels[-1]):
        return None
    return scipy.interpolate.make_interp_spline(levels, values, k=1, axis=0)(level)


def separate_planets(group: Sequence[GearResult]
                     ) -> tuple[GearResult, list[GearResult], list[tuple[GearResult, float]]]:
    """Which of the faulty planets of one comb explains its lines' pattern: (named, not ruled out, ruled out with z).

    Every planet of a stage raises the one comb, each planet's model at its own severity; how
    the power is shared between the lines can differ. Over the lines any of them used, each
    model's power at its own estimate, its level fitted to the lines
    (:func:`geardiag.analysis.verdict.fitted_scale`: only the pattern is compared), gives
    per-line log-likelihoods (:func:`geardiag.analysis.verdict.line_loglikelihood`); the best
    fit is named, and another planet is ruled out when Vuong's z of the best over it exceeds
    the one-sided normal point of PATTERN_FALSE_SEPARATION (1 %, shared over the others). A
    planet whose estimate lies beyond the grid has no pattern and is not ruled out.
    """
    lines = np.array(sorted(set().union(*(r.used_lines for r in group))), dtype=int) - 1
    fits = {}
    for r in group:
        if r.line_power is not None and r.reading is not None and lines.size:
            a, m, p = r.reading.amplitude[lines], r.reading.floor[lines], r.line_power[lines]
            fits[r.gear] = line_loglikelihood(a, m, fitted_scale(a, m, p) * p)
    if len(fits) < 2:
        return group[0], list(group[1:]), []
    best = max((r for r in group if r.gear in fits), key=lambda r: float(np.sum(fits[r.gear])))
    limit = scipy.stats.norm.isf(PATTERN_FALSE_SEPARATION / max(len(group) - 1, 1))
    kept, ruled = [], []
    for r in group:
        if r is best:
            continue
        z = vuong_statistic(fits[best.gear], fits[r.gear]) if r.gear in fits else math.nan
        if z > limit:
            ruled.append((r, z))
        else:
            kept.append(r)
    return best, kept, ruled


def evaluate_gear(signal: Signal, case: Case, quantity: Quantity, speed: SpeedEstimate, grid: Sequence[xr.Dataset],
                  comb: GearComb, kind: str = "crack") -> GearResult:
    """:func:`judge_gear` of :func:`read_gear`: one gear on its own, no other gear's lines set aside."""
    return judge_gear(read_gear(signal, case, quantity, speed, grid, comb, kind))
