"""Stages 2-4 of a baseline comparison (:mod:`geardiag.baseline`): segments, features, thresholds, verdict."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import xarray as xr

from geardiag import __version__
from geardiag.analysis import change, indicators
from geardiag.analysis.gear_combs import comb_amplitudes, comb_level_db, relative_levels_db
from geardiag.analysis.order import angular_resample, difference_signal, residual_signal, synchronous_average
from geardiag.analysis.spectra import amplitude_spectrum
from geardiag.analysis.speed import SpeedEstimate
from geardiag.channels import Quantity, parse_quantity
from geardiag.condition import Tacho, angle_speed, read_tacho
from geardiag.errors import ParameterError, SignalError
from geardiag.frequencies import characteristic_frequencies
from geardiag.io import store
from geardiag.io.signals import Signal, as_signal, read_signal
from geardiag.params import Case
from geardiag.baseline.angle import rotor_angle
from geardiag.baseline.plans import (
    DB_OF,
    DEFAULT_SEGMENTS,
    OPERATING_TOLERANCE,
    READ_BAND,
    SIDEBANDS,
    CombPlan,
    GearPlan,
    comb_plans,
    gear_plans,
    judged_gears,
)


MATCH_SPAN = 0.01
"""Least span of the reference segments' mean speeds, (highest - lowest) / mean, for a speed-matched
comparison (:func:`geardiag.analysis.change.compare_matched`): below it a line through the segments
is fitted to their speeds' jitter (0.002 % at a tachometer's constant speed), and the plain
comparison keeps the degree of freedom the line costs. A choice, not derived: a tenth of the
+/- 5 % sweeps the speed-matched comparison was measured on (docs/operating.md)."""


# -- 3. features of one segment --------------------------------------------------------------

def _tsa_metrics(y: np.ndarray, per_rev: int, gear: GearPlan) -> tuple[float, float, np.ndarray]:
    """FM0, FM4 and the residual signal of the synchronous average of ``gear``'s rotation over ``y``."""
    angle = gear.rotation * np.arange(y.size) / per_rev
    tsa = synchronous_average(y, per_rev, angle=angle).samples
    return (indicators.fm0(tsa, gear.teeth), indicators.fm4(difference_signal(tsa, gear.teeth)),
            residual_signal(tsa, gear.teeth))


def _segment_features(y: np.ndarray, per_rev: int, gears, combs, mesh_order: float, skip: dict[str, str]
                      ) -> tuple[dict[str, float], dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Features of one segment (:mod:`geardiag.baseline`), its comb lines [dB re the mesh line], and TSA residuals."""
    ac = y - y.mean()
    out = {"rms": 20 * math.log10(indicators.rms(ac)), "kurtosis": indicators.kurtosis(ac)}
    spec = amplitude_spectrum(y, per_rev, window="hann")
    reference = indicators.line_amplitude(spec, mesh_order)[1]
    residuals = {}
    for gear in gears:
        for name in (f"fm0:{gear.gear}", f"fm4:{gear.gear}", f"ser:{gear.gear}"):
            out[name] = math.nan
        if f"tsa:{gear.gear}" not in skip:
            try:
                out[f"fm0:{gear.gear}"], out[f"fm4:{gear.gear}"], residuals[gear.gear] = _tsa_metrics(y, per_rev, gear)
            except SignalError as exc:
                skip[f"tsa:{gear.gear}"] = str(exc)
        if f"ser:{gear.gear}" not in skip:
            try:
                out[f"ser:{gear.gear}"] = indicators.sideband_energy_ratio(spec, gear.mesh, gear.repetition, SIDEBANDS)
            except SignalError as exc:
                skip[f"ser:{gear.gear}"] = str(exc)
    lines = {}
    for comb in combs:
        amplitude = comb_amplitudes(y, per_rev, comb.repetition, comb.harmonics)
        out[f"level:{comb.name}"] = comb_level_db(amplitude, reference)
        lines[comb.name] = (amplitude / reference) ** 2
    return out, lines, residuals


def _features(y: np.ndarray, per_rev: int, segment_revs: int, count: int | None, gears, combs, mesh_order: float,
              skip: dict[str, str]):
    starts = change.segment_starts(y.size, segment_revs * per_rev, count)
    rows = [_segment_features(y[s:s + segment_revs * per_rev], per_rev, gears, combs, mesh_order, skip)
            for s in starts]
    values = {k: np.array([r[0][k] for r in rows]) for k in rows[0][0]}
    lines = {k: np.array([r[1][k] for r in rows]) for k in rows[0][1]}
    residuals = {g: [r[2][g] for r in rows] for g in rows[0][2] if all(g in r[2] for r in rows)}
    return values, lines, residuals


def _na4(residuals: list[np.ndarray], variance: float) -> np.ndarray:
    """NA4 of each residual over the reference's mean residual variance ([2] of indicators: the run history)."""
    return np.array([np.mean((r - r.mean()) ** 4) / variance**2 for r in residuals])


# -- 4. the comparison -----------------------------------------------------------------------

@dataclass(frozen=True, slots=True, eq=False)
class Comparison:
    """The verdict of a baseline comparison and its evidence.

    ``verdict`` is "changed" or "unchanged"; ``fault_gear`` the gear (or gears on one shaft,
    ``"gear2+gear3"``) whose comb rose most past its threshold, None when no comb rose;
    ``changes`` every feature judged (:class:`geardiag.analysis.change.Change`), ``lines``
    the comb lines of the combs that changed, each against its own threshold (evidence, not
    counted in the verdict); ``not_read`` the features that could not be read, with why;
    ``variations`` each record's speed variation, (highest - lowest) / mean over
    quarter-revolution cells (reference, test). Both records are always read at constant
    rotor angle (the order domain), whatever the variation.
    """

    verdict: str
    fault_gear: str | None
    changes: tuple[change.Change, ...]
    lines: tuple[change.Change, ...]
    reasons: tuple[str, ...]
    false_alarm: float
    feature_false_alarm: float
    segment_revs: int
    combs: tuple[CombPlan, ...]
    speeds: tuple[SpeedEstimate, SpeedEstimate]
    angle_sources: tuple[str, str]
    not_read: dict[str, str]
    quantity: str
    signal_name: str = ""
    reference_name: str = ""
    case_source: str = ""
    variations: tuple[float, float] = (math.nan, math.nan)
    segment_speeds: tuple[tuple[float, ...], tuple[float, ...]] = ((), ())
    speed_matched: bool = False

    @property
    def evidence(self) -> tuple[change.Change, ...]:
        """The features that moved past their thresholds, largest |shift| / threshold first."""
        return tuple(sorted((c for c in self.changes if c.changed), key=lambda c: -c.ratio))

    def as_dict(self) -> dict:
        return {
            "mode": "baseline", "signal": self.signal_name, "reference": self.reference_name,
            "config": self.case_source, "quantity": self.quantity, "verdict": self.verdict,
            "fault_gear": self.fault_gear, "reasons": list(self.reasons),
            "evidence": [c.as_dict() for c in self.evidence],
            "false_alarm": self.false_alarm, "feature_false_alarm": self.feature_false_alarm,
            "segment_revolutions": self.segment_revs,
            "speed": {"reference": self.speeds[0].as_dict(), "test": self.speeds[1].as_dict()},
            "angle": {"reference": self.angle_sources[0], "test": self.angle_sources[1]},
            "domain": {"domain": "order", "speed_variation": {"reference": self.variations[0],
                                                              "test": self.variations[1]},
                       "speed_matched": self.speed_matched,
                       "segment_speeds_hz": {"reference": list(self.segment_speeds[0]),
                                             "test": list(self.segment_speeds[1])}},
            "combs": [{"name": c.name, "repetition_orders": c.repetition, "top_order": c.top,
                       "lines": len(c.harmonics)} for c in self.combs],
            "features": [c.as_dict() for c in self.changes],
            "lines": [c.as_dict() for c in self.lines],
            "not_read": dict(self.not_read),
        }

    def to_xarray(self) -> xr.Dataset:
        """The comparison as a Dataset; the verdict, gear and reasons in its attributes.

        Dim ``feature``: every feature judged; dim ``line``: the comb lines of the combs that
        changed. Features differ in unit (dB of a level, dB of a ratio), so each row says its
        own (variables ``unit``, ``line_unit``).
        """
        data, coords = {}, {}
        for dim, rows, prefix in (("feature", self.changes, ""), ("line", self.lines, "line_")):
            coords[dim] = (dim, [c.name for c in rows], {"long_name": f"{dim} compared"})
            data[f"{prefix}unit"] = (dim, [c.unit for c in rows], {"long_name": "unit of the values of the row"})
            for name, attr, long_name in CHANGE_COLUMNS:
                data[f"{prefix}{name}"] = (dim, [getattr(c, attr) for c in rows], {"long_name": long_name})
        attrs = {"title": f"geardiag baseline comparison of {self.signal_name or 'a record'}",
                 "Conventions": "CF-1.10", "geardiag_version": __version__, "verdict": self.verdict,
                 "fault_gear": self.fault_gear or "", "reasons": "\n".join(self.reasons), "quantity": self.quantity,
                 "signal": self.signal_name, "reference": self.reference_name, "config": self.case_source,
                 "false_alarm": self.false_alarm, "feature_false_alarm": self.feature_false_alarm,
                 "segment_revolutions": self.segment_revs, "reference_rotor_speed_hz": self.speeds[0].rotor_hz,
                 "test_rotor_speed_hz": self.speeds[1].rotor_hz, "reference_angle": self.angle_sources[0],
                 "test_angle": self.angle_sources[1], "domain": "order",
                 "reference_speed_variation": self.variations[0], "test_speed_variation": self.variations[1],
                 "speed_matched": int(self.speed_matched)}
        return xr.Dataset(data, coords=coords, attrs=attrs)


CHANGE_COLUMNS = (
    ("reference_mean", "reference_mean", "mean over the reference segments"),
    ("reference_spread", "reference_spread", "sample standard deviation over the reference segments"),
    ("test_mean", "test_mean", "mean over the test segments"),
    ("mean_shift", "shift", "test mean - reference mean"),
    ("threshold", "threshold", "largest shift that is no change (allowance included)"),
    ("allowance", "allowance", "shift allowed for the load or gain (operating_tolerance)"),
    ("false_alarm", "false_alarm", "false-alarm probability the row is tested at"),
    ("changed", "changed", "whether |shift| exceeds the threshold"),
    ("speed_slope", "slope", "slope of the reference's line over its segments' relative speeds (NaN: not matched)"),
)
"""The variables of :meth:`Comparison.to_xarray`: name, attribute of
:class:`geardiag.analysis.change.Change`, long name."""


def _summed(quantity: Quantity | None) -> bool:
    return quantity is not None and quantity.planet is None and quantity.variable in ("contact_force", "velocity")


def compare(test: Signal, reference: Signal, case: Case, quantity: Quantity | str | None = None, *,
            rotor_hz: float | None = None, reference_rotor_hz: float | None = None,
            tacho: Tacho | None = None, reference_tacho: Tacho | None = None, segments: int = DEFAULT_SEGMENTS,
            false_alarm: float = change.DEFAULT_FALSE_ALARM,
            operating_tolerance: float = OPERATING_TOLERANCE, gears: Sequence[str] | None = None) -> Comparison:
    """Compare ``test`` with the healthy ``reference`` record of the same machine and sensor (:mod:`geardiag.baseline`).

    Parameters
    ----------
    test, reference : Signal
        The same channel of the same machine; sample rates may differ.
    case : Case
        Only its drivetrain's kinematics and its nominal rotor speed (the centre of the
        speed search) are used; a kinematics-only config is enough.
    quantity : Quantity or str, optional
        What the channel measures, when known: a summing quantity reads the summed combs.
    rotor_hz, reference_rotor_hz : float, optional
        Constant rotor speeds [Hz] of the test and the reference; else tracked from the records.
    tacho, reference_tacho : Tacho, optional
        Tachometers of the test and the reference (:func:`geardiag.condition.read_tacho`):
        each record's rotor angle from its pulses (not with that record's rotor speed).
    segments : int
        Reference segments K (>= 3); the test is cut into segments of the same length.
    false_alarm : float
        Probability that two healthy records are called "changed" (all features together).
    operating_tolerance : float
        Relative load difference that is no change (the RMS level's allowance).
    gears : sequence of str, optional
        The gears to judge (default every gear; :mod:`geardiag.baseline`).

    Returns
    -------
    Comparison
        "changed" or "unchanged", the gear whose comb rose, every feature against its
        threshold (:meth:`Comparison.to_xarray` gives them as a Dataset).
    """
    test, reference = as_signal(test, "test"), as_signal(reference, "reference")
    if not isinstance(case, Case):
        raise ParameterError("case", type(case).__name__, "must be a Case: load_case(name or path)")
    drivetrain = case.drivetrain
    if isinstance(quantity, str):
        quantity = parse_quantity(quantity, drivetrain, case.sensors)
    if not (isinstance(segments, int) and segments >= 3):
        raise SignalError("segments", segments, "must be an integer >= 3 (reference segments)")
    if not (isinstance(operating_tolerance, (int, float)) and 0 <= operating_tolerance < 1):
        raise SignalError("operating_tolerance", operating_tolerance, "must be a fraction in [0, 1)")
    change.per_feature(false_alarm, 1)  # checks the probability before any long computation
    plans = gear_plans(drivetrain, summed=_summed(quantity))
    judged = judged_gears(plans, drivetrain, gears)
    gears = tuple(g for g in plans if g.gear in judged)
    mesh_orders = characteristic_frequencies(drivetrain, 1.0).mesh_hz
    slowest = max([1 / g.repetition for g in gears] + [1 / g.rotation for g in gears])
    needed = math.ceil(3 * slowest)
    short = (f"is too short: {segments} segments need at least {needed} revolutions each (3 periods of the slowest "
             f"comb or gear), {segments * needed} in all")
    for s, hz, least in ((reference, reference_rotor_hz, segments * needed), (test, rotor_hz, needed)):
        if isinstance(hz, (int, float)) and 0 < hz * s.duration < least:  # a given speed: before resampling
            raise SignalError("rotor_hz", hz, f"gives {s.name} {hz * s.duration:.3g} rotor revolutions in "
                              f"{s.duration:.4g} s: at this speed it {short}")
    angles = [rotor_angle(s, case, hz, tach) for s, hz, tach in ((reference, reference_rotor_hz, reference_tacho),
                                                                  (test, rotor_hz, tacho))]
    per_rev = max(math.ceil(1 / float(np.nanmin(np.diff(a[0])))) for a in angles)  # fs over the slowest speed
    variations = tuple(angle_speed(a[0], s.sample_rate)[1] for a, s in zip(angles, (reference, test)))
    ref_y, test_y = (angular_resample(s.samples, a[0], per_rev) for s, a in zip((reference, test), angles))
    revs = ref_y.size // per_rev
    segment_revs = revs // segments
    if segment_revs < needed:
        raise SignalError(f"{reference.name}: reference", f"{revs} rotor revolutions", short)
    if test_y.size // per_rev < segment_revs:
        raise SignalError(f"{test.name}: record", f"{test_y.size // per_rev} rotor revolutions",
                          f"is shorter than one segment of the reference ({segment_revs} revolutions)")
    inside = {st: m for st, m in mesh_orders.items() if m < READ_BAND * per_rev}
    if not inside:
        raise SignalError("sample_rate", reference.sample_rate, "puts every mesh line above the band read")
    combs = tuple(c for c in comb_plans(plans, mesh_orders, READ_BAND * per_rev, segment_revs)  # lines of every gear
                  if c.harmonics and judged & set(c.gears))

    counts = (segments, test_y.size // (segment_revs * per_rev))
    speeds = tuple(change.segment_speeds(a[0], s.sample_rate, per_rev, segment_revs, n)
                   for a, s, n in zip(angles, (reference, test), counts))
    matched, match_reason = _speed_match(*speeds)
    v, u = (x / speeds[0].mean() for x in speeds)  # relative to the reference's mean speed

    def judge(ref, new, **kw) -> change.Change:  # each feature against the reference at the test's speed
        return change.compare_matched(ref, new, v, u, **kw) if matched else change.compare(ref, new, **kw)

    skip: dict[str, str] = {}
    spec = amplitude_spectrum(ref_y[: segment_revs * per_rev], per_rev)
    mesh_order = max(inside.values(), key=lambda m: indicators.line_amplitude(spec, m)[1])
    ref_values, ref_lines, ref_res = _features(ref_y, per_rev, segment_revs, segments, gears, combs, mesh_order, skip)
    test_values, test_lines, test_res = _features(test_y, per_rev, segment_revs, counts[1], gears, combs, mesh_order,
                                                  skip)  # the segments whose speeds were read
    for gear in ref_res:
        if gear in test_res:
            variance = float(np.mean([np.var(r) for r in ref_res[gear]]))
            ref_values[f"na4:{gear}"], test_values[f"na4:{gear}"] = _na4(ref_res[gear], variance), \
                _na4(test_res[gear], variance)
    for values in (ref_values, test_values):  # ratios in dB: closer to normal than the ratios (package docstring)
        for k in values:
            kind = k.split(":")[0]
            if kind in DB_OF:
                with np.errstate(divide="ignore", invalid="ignore"):
                    values[k] = DB_OF[kind] * np.log10(values[k])
    for comb in combs:
        ref_values[f"comb:{comb.name}"], test_values[f"comb:{comb.name}"] = relative_levels_db(
            ref_lines[comb.name], test_lines[comb.name])
    names = [k for k in ref_values if np.all(np.isfinite(ref_values[k])) and np.all(np.isfinite(test_values[k]))]
    for k in ref_values:
        if k not in names:
            skip.setdefault(k, "undefined on some segment")
    alpha = change.per_feature(false_alarm, len([k for k in names if not k.startswith("level:")]))
    load = 1 + operating_tolerance  # a level scales with the load: its allowance (package docstring)
    allowance = {"rms": 20 * math.log10(load), **{k: 40 * math.log10(load) for k in names if k.startswith("na4:")}}
    for k in [k for k in names if k.startswith("level:")]:
        allowance[k] = 0.0
    units = {"rms": f"dB re 1 {test.unit or 'unit'}", "comb": "dB re reference", "level": "dB re mesh line",
             **{kind: f"dB ({factor} log10 {kind.upper()})" for kind, factor in DB_OF.items()}}
    changes = tuple(judge(ref_values[k], test_values[k], false_alarm=alpha, allowance=allowance.get(k, 0.0),
                          name=k, unit=units.get(k.split(":")[0], "1")) for k in names if not k.startswith("level:"))
    levels = {k.split(":", 1)[1]: judge(ref_values[k], test_values[k], false_alarm=alpha, name=k,
                                        unit=units["level"]) for k in names if k.startswith("level:")}
    by_name = {c.name: c for c in changes}
    risen = [(by_name[f"comb:{c.name}"], c) for c in combs if by_name[f"comb:{c.name}"].rose]
    fault = max(risen, key=lambda item: item[0].ratio)[1].name if risen else None
    changed_combs = [c for c in combs if by_name[f"comb:{c.name}"].changed]
    line_alpha = change.per_feature(false_alarm, max(1, sum(len(c.harmonics) for c in changed_combs)))
    lines = []
    for c in changed_combs:
        lines.append(levels[c.name])
        ref_db, test_db = (10 * np.log10(np.maximum(v[c.name], 1e-300)) for v in (ref_lines, test_lines))
        found = [judge(ref_db[:, i], test_db[:, i], false_alarm=line_alpha,
                       name=f"{c.name} line {j} x {c.repetition:.6g} = order {j * c.repetition:.6g}",
                       unit="dB re mesh line") for i, j in enumerate(c.harmonics)]
        lines += sorted(found, key=lambda x: -x.ratio)[:10]
    verdict = "changed" if any(c.changed for c in changes) else "unchanged"
    moved = sorted((c for c in changes if c.changed), key=lambda c: -c.ratio)
    if verdict == "unchanged":
        reason = (f"no feature of {len(changes)} moved past its threshold (largest: {max(changes, key=lambda c: c.ratio).name}"
                  f" at {max(c.ratio for c in changes):.2f} of its threshold)")
    else:
        reason = "moved: " + "; ".join(f"{c.name} {c.shift:+.3g} {c.unit} (threshold {c.threshold:.3g})"
                                        for c in moved[:6]) + ("" if len(moved) <= 6 else f"; {len(moved) - 6} more")
    gear_reason = (f"the {fault} comb rose most past its threshold" if fault else
                   "no gear's comb rose past its threshold")
    how = (f"{segments} reference segments and {len(next(iter(test_values.values())))} test segments of "
           f"{segment_revs} rotor revolutions; {len(changes)} features each at false-alarm {alpha:.3g} "
           f"({false_alarm:g} for the comparison); {match_reason}")
    return Comparison(verdict, fault, changes, tuple(lines), (reason, gear_reason, how), float(false_alarm), alpha,
                      segment_revs, combs, (angles[0][1], angles[1][1]), (angles[0][2], angles[1][2]), skip,
                      quantity.name if quantity is not None else "not given (each planet's comb read)",
                      test.name, reference.name, variations=variations,
                      segment_speeds=tuple(tuple(float(x) for x in sp) for sp in speeds), speed_matched=matched)


def _speed_match(reference: np.ndarray, test: np.ndarray) -> tuple[bool, str]:
    """Whether to compare each feature against the reference's line over its segments' speeds [Hz], and why."""
    span = float(np.ptp(reference) / reference.mean())
    at = float(test.mean())
    if span < MATCH_SPAN:
        return False, (f"not speed-matched: the reference's segments span {100 * span:.3g} % of speed, under "
                       f"{100 * MATCH_SPAN:g} %")
    if not reference.min() <= at <= reference.max():
        return False, (f"not speed-matched: the test's mean speed {at:.6g} Hz lies outside the reference segments' "
                       f"{reference.min():.6g}-{reference.max():.6g} Hz; compared with the reference's mean")
    return True, (f"speed-matched: each feature against the reference's line over its segments' speeds "
                  f"({reference.min():.6g}-{reference.max():.6g} Hz, a {100 * span:.3g} % span), read at the "
                  f"test's mean {at:.6g} Hz")


def compare_files(path: str | Path, reference: str | Path, case: Case | None = None, channel: str | None = None, *,
                  quantity: Quantity | str | None = None, fs: float | None = None, rotor_hz: float | None = None,
                  tacho: str | None = None, tacho_shaft: str | None = None, tacho_ppr: int | None = None,
                  **options) -> Comparison:
    """:func:`compare` the ``channel`` of file ``path`` with the same channel of the ``reference`` file.

    ``fs`` [Hz] is the sample rate of both where the files have no time base; ``rotor_hz``
    the constant rotor speed of both (else tracked in each); ``tacho`` the tachometer channel
    of both files (with ``tacho_shaft`` and ``tacho_ppr`` where the file does not say them,
    :func:`geardiag.condition.read_tacho`); ``options`` go to :func:`compare`. The case and quantity
    are resolved as the model-based diagnosis resolves them (:func:`geardiag.io.store.case_for` with the
    reference, :func:`geardiag.diagnose.run.quantity_of_file`).
    """
    from geardiag.diagnose.run import quantity_of_file  # here: the model grid's imports (Dask) are not baseline's
    signals = [read_signal(p, channel, sample_rate=fs) for p in (path, reference)]
    case, case_source, _ = store.case_for(path, case, reference)
    quantity = quantity_of_file(path, signals[0].name, case, quantity)[0]
    tachos = [None, None] if tacho is None else [
        read_tacho(p, tacho, shaft=tacho_shaft, pulses_per_rev=tacho_ppr, sample_rate=fs) for p in (path, reference)]
    result = compare(signals[0], signals[1], case, quantity, rotor_hz=rotor_hz, reference_rotor_hz=rotor_hz,
                     tacho=tachos[0], reference_tacho=tachos[1], **options)
    return replace(result, signal_name=f"{Path(path).name}:{signals[0].name}",
                   reference_name=f"{Path(reference).name}:{signals[1].name}", case_source=case_source)


