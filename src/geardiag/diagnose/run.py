"""The diagnosis of a signal over every gear: check -> speed -> each gear's comb against its model -> verdict.

:func:`diagnose` checks the signal and finds the speed (:func:`speed_of`), keeps the gears
whose comb the record can read (the others are reported as unchecked, with the record length
they need), simulates the model grid once for all of them (the healthy case and a fault of
``kind`` on each gear, :mod:`geardiag.diagnose.grid`), judges each gear's comb
(:func:`geardiag.diagnose.gear.read_gear`, then :func:`~geardiag.diagnose.gear.judge_gear` with
the lines two gears' models share set aside) and concludes (:func:`conclude`): the gear whose
comb carries the evidence is named; two gears that both carry it, the runner-up with at least
half the best one's evidence lines, are named together ("the evidence cannot separate them");
every planet of a stage is judged on the one planet comb a signal holds (:func:`candidate_combs`):
the planet whose model fits the lines' pattern best is named, and the planets the pattern cannot
rule out are named with it, each with its severity;
no gear with evidence or a raised feature is healthy when at least one gear is ruled out; the
gears this signal's noise cannot rule out are listed ("not ruled out", with the severity they
leave possible). A gear the model says a fault barely changes in this signal (its most severe
case less than doubles the healthy feature) is reported as not observable here, not as healthy.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from geardiag.analysis import indicators
from geardiag.analysis.spectra import Spectrum, amplitude_spectrum, record_length
from geardiag.analysis.speed import SpeedEstimate, SpeedWarning, estimate_rotor_speed, estimate_rotor_speed_in_parts
from geardiag.channels import Quantity, parse_quantity, quantity_choices, quantity_of_channel, standard_channels
from geardiag.condition import (Conditioned, Tacho, check_ring_reading, check_speed_reference, condition,
                                confirm_tracked, follow_mesh_line, read_tacho)
from geardiag.diagnose.gear import judge_gear, lines_looked_at, read_gear, same_comb, separate_planets, shared_lines
from geardiag.diagnose.grid import (
    DEFAULT_LEVELS,
    gear_grid,
    grid_cases,
    grid_speed,
    record_operation,
    record_torque,
    run_grid,
    steady_record,
)
from geardiag.diagnose.result import FAULT_ADJECTIVE, Diagnosis, GearResult, fault_phrase
from geardiag.errors import ParameterError, SignalError
from geardiag.features import (
    METRICS,
    GearComb,
    gear_combs,
    labelled_peaks,
    per_planet,
    readable,
    ring_sensor,
    synchronous_shortfall,
)
from geardiag.frequencies import characteristic_frequencies
from geardiag.io import store
from geardiag.io.signals import Signal, as_signal, check_signal, read_signal
from geardiag.params import Case
from geardiag.limits import check_resources

__all__ = ["KINDS", "candidate_combs", "speed_of", "conditioned_record", "evaluate", "conclude",
           "diagnose", "case_of_file", "quantity_of_file", "diagnose_file"]

KINDS = ("crack", "spall", "missing")
FOLLOW_SPEED = ("acceleration",)
"""Quantities whose model grid follows a varying record's speed in time (docs/operating.md).

A housing accelerometer hears the meshes through the housing's resonances, fixed in Hz: only
a grid swept through them as the record was reproduces what the sweep does to its comb. A
model channel (a contact force, a shaft's speed) is read against the grid at the constant
mean speed: measured better there (benchmarks/bench_varspeed_diagnosis.py, eight cracked
records: mean absolute severity error 0.0018 at the mean speed, 0.011 following the speed,
whose grid puts the load of an assumed region-2 torque on lines of the healthy model)."""


def candidate_combs(case: Case, quantity: Quantity, gears: Sequence[str] | None = None) -> tuple[GearComb, ...]:
    """The combs to read for ``quantity``: every gear's (:func:`geardiag.features.gear_combs`), or those named.

    A planetary stage's planet comb comes once per planet, the planet ``quantity`` belongs to
    (its own mesh force or speed, :func:`geardiag.features.per_planet`) first: each is the one
    planet comb the signal and the model summary hold (``summary_name``: for a ring
    accelerometer, the first planet's windowed averages, :func:`geardiag.features.comb_reading`),
    judged against the model with the fault on that planet. What a fault on another planet does
    to this signal is thus the model's, not assumed, and :func:`conclude` names every planet the
    evidence cannot separate. Measured on kumar-roy-2022 (0.2 cracks, no noise): a planet_2
    crack raises the sun-planet_1 force's planet comb 0.47 times as much as a planet_1 crack, in
    the same shape (the two combs' excess over the healthy one at cosine 0.98), so that force
    reads it as planet_1 at 0.11; through the housing sensor's planet_1 windows it reads as
    planet_1 at 0.17, and through planet_k's windows every planet's crack shows about equally
    (the excess through the faulty planet's windows 0.8-1.2 times that through the others', for
    windows of 1/6 to 2/3 revolution), while a healthy record's comb differs from one planet's
    windows to another's by up to 10 % (the stage does not assemble with equal spacing): the
    first planet's model does not serve another planet's windows.
    """
    drivetrain = case.drivetrain
    combs = []
    for comb in gear_combs(drivetrain):
        if comb.role != "planet":
            combs.append(comb)
            continue
        planets = next(p for p in drivetrain.layout() if p.key == comb.stage).dofs[1:-1]
        own = per_planet(quantity, comb, drivetrain)
        combs += [comb.on_planet(p) for p in sorted(planets, key=lambda p: p != own)]
    if gears is None:
        return tuple(combs)
    by_gear = {c.gear: c for c in combs}
    names = [name for parts in drivetrain.layout() for name in parts.gears]
    for g in gears:
        if g not in by_gear:
            raise SignalError("gears", g, f"must name gears of {drivetrain.name}: {', '.join(names)}")
    return tuple(by_gear[g] for g in gears)


def speed_of(signal: Signal, case: Case, rotor_hz: float | None = None,
             combs: Sequence[GearComb] | None = None) -> SpeedEstimate:
    """The rotor speed of ``signal``: ``rotor_hz`` as given, else read off its mesh lines.

    The signal must be able to read at least one of ``combs`` (default every gear's): resolve
    its f_rep / 4 and hold its top, 4 f_m, at that speed
    (:meth:`geardiag.features.GearComb.needed_record`); when it can read none, the error is the
    first comb's (the first sun's on a planetary drivetrain) and says how long and how fast the
    record must be. An estimate that the other stages' mesh lines do not confirm raises a
    :class:`~geardiag.analysis.speed.SpeedWarning` saying so
    (:meth:`geardiag.analysis.speed.SpeedEstimate.inconsistency`; the estimate's ``consistent``
    is false in the result): a far stage's line can be lost in a channel's noise, so this warns
    rather than refuses.
    """
    drivetrain = case.drivetrain
    combs = tuple(combs) if combs else gear_combs(drivetrain)

    def check(rotor: float, highest: bool = True) -> None:
        if highest and any(readable(c, rotor, signal.duration, signal.sample_rate) for c in combs):
            return
        if not highest and any(signal.duration >= record_length(c.needed_record(rotor)[0]) for c in combs):
            return
        resolution, top = combs[0].needed_record(rotor)
        check_signal(signal, resolution_hz=resolution, highest_hz=top if highest else None)

    ratios = characteristic_frequencies(drivetrain, 1.0).mesh_hz
    if rotor_hz is not None:
        if not (isinstance(rotor_hz, (int, float)) and math.isfinite(rotor_hz) and rotor_hz > 0):
            raise SignalError("rotor_hz", rotor_hz, "must be a finite number > 0 Hz")
        check(rotor_hz)
        f1m = rotor_hz * ratios["stage1"]
        level = indicators.line_level(amplitude_spectrum(signal.samples, signal.sample_rate), f1m)
        return SpeedEstimate(float(rotor_hz), "given", f1m, level.amplitude, level.snr_db)
    nominal = case.operating.rotor_speed
    check(nominal, highest=False)
    speed = estimate_rotor_speed(signal.samples, signal.sample_rate, ratios, nominal)
    if not speed.consistent:  # perhaps a plausible false speed (analysis.speed module docstring): say so
        warnings.warn(f"rotor speed {speed.rotor_hz:.6g} Hz (estimated): {speed.inconsistency()}", SpeedWarning,
                      stacklevel=2)
    check(speed.rotor_hz)
    return speed


def _finest(combs: Sequence[GearComb], rotor_hz: float) -> tuple[float, float]:
    """The (resolution, top line) [Hz] of the comb with the smallest ratio of the two: the strictest threshold."""
    return min((c.needed_record(rotor_hz) for c in combs), key=lambda pair: pair[0] / pair[1])


def _segment_speed(signal: Signal, case: Case, whole: SignalError) -> SpeedEstimate:
    """The rotor speed read off the middle of a record whose whole spectrum shows none; none raises ``whole``.

    :func:`geardiag.analysis.speed.estimate_rotor_speed_in_parts`, ``unchecked``: in a swept
    record a higher stage's line can stay below the presence threshold in every stretch, so
    the least smeared stretch's estimate may lack the other stages' confirmation; it is only a
    start, checked by :func:`geardiag.condition.confirm_tracked` once the record is resampled
    to the angle it gives.
    """
    ratios = characteristic_frequencies(case.drivetrain, 1.0).mesh_hz
    speed = estimate_rotor_speed_in_parts(signal.samples, signal.sample_rate, ratios, case.operating.rotor_speed,
                                          unchecked=True)
    if speed is None:
        raise whole
    return speed


def _rewarn(caught) -> None:
    for w in caught:
        warnings.warn(w.message, w.category, stacklevel=3)


def conditioned_record(signal: Signal, case: Case, combs: Sequence[GearComb], *, rotor_hz: float | None = None,
                       tacho: Tacho | None = None, track: bool = True, segments: bool = True,
                       rotor_angle: np.ndarray | None = None) -> tuple[Conditioned, SpeedEstimate]:
    """The record the combs are read from, and its rotor speed (:mod:`geardiag.condition`).

    With a tachometer: the rotor angle from its pulses, the record resampled to constant
    angle steps when the speed varies more than the threshold, the mean speed. With a given
    constant ``rotor_hz``: the record as it is. With neither: the speed read off the mesh
    lines (:func:`speed_of`), then the angle tracked from the phase of the first stage's mesh
    line in a band of +/- TRACKING_BAND, widened to the speed's excursion if the tracked
    angle shows a wider one; a record whose line cannot be tracked stays in the time domain
    and says so. ``track=False`` skips the tracking: the record is known to run at the case's
    constant speed (a geardiag result simulated without a speed profile or a wind, whose grid
    is simulated the same way and read in Hz, start transient included). ``segments=False``:
    a record whose whole spectrum shows no mesh line is refused rather than searched on its
    middle parts (:func:`_segment_speed`, for swept records).
    """
    given = [n for n, v in (("rotor_hz", rotor_hz), ("tacho", tacho), ("rotor_angle", rotor_angle)) if v is not None]
    if len(given) > 1:
        raise SignalError(given[0], "given", f"give one speed reference: {', '.join(given)} given, not both")
    resolution, top = _finest(combs, case.operating.rotor_speed)
    if given:
        conditioned = condition(signal, case.drivetrain, resolution_hz=resolution, top_hz=top, tacho=tacho,
                                rotor_hz=rotor_hz, rotor_angle=rotor_angle)
        speed = speed_of(conditioned.signal, case, conditioned.rotor_hz, combs)  # checks a given speed first
        check_speed_reference(conditioned, case.drivetrain, case.operating.rotor_speed, tacho)
        return conditioned, speed if rotor_hz is not None else replace(speed, source=conditioned.source)
    unconfirmed = None  # the whole record's error, when the speed is a stretch's estimate no other stage confirmed
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SpeedWarning)
        try:
            speed = speed_of(signal, case, None, combs)
        except SignalError as whole:
            if whole.field != "rotor speed" or not segments:  # too short, too slowly sampled: said as it is
                raise
            speed = _segment_speed(signal, case, whole)
            unconfirmed = None if speed.consistent else whole
    if not track:
        if unconfirmed is not None:  # no tracking to check the stretch's estimate on
            raise unconfirmed
        _rewarn(caught)
        return Conditioned(signal, None, "time", math.nan, resolution / top,
                           "the record's own simulation runs at constant speed"), speed
    try:
        angle, band = follow_mesh_line(signal, case.drivetrain, speed.rotor_hz)
    except SignalError as e:
        if unconfirmed is not None:
            raise unconfirmed from None
        _rewarn(caught)
        return Conditioned(signal, None, "time", math.nan, resolution / top,
                           f"mesh line not tracked ({e}); spectrum in Hz"), speed
    conditioned = condition(signal, case.drivetrain, resolution_hz=resolution, top_hz=top, tracked=angle,
                            tracked_source=f"phase of the stage1 mesh line (+/- {100 * band:.3g} % band)")
    if conditioned.domain != "order" and unconfirmed is not None:  # nothing sharpened to check the start on
        raise unconfirmed
    if conditioned.domain == "order":  # the estimate in Hz read a smeared record: the tracked mean replaces it
        doubt = confirm_tracked(conditioned.signal, case.drivetrain, conditioned.rotor_hz,
                                f"{speed.source}, {speed.rotor_hz:.6g} Hz", confirmed_start=speed.consistent)
        if doubt:  # a start the whole record's stages confirmed: warned, as speed_of warns
            warnings.warn(doubt, SpeedWarning, stacklevel=2)
        speed = replace(speed_of(conditioned.signal, case, conditioned.rotor_hz, combs),
                        source="estimated: mean of the tracked mesh line's phase")
        caught = [w for w in caught if not issubclass(w.category, SpeedWarning)]
    _rewarn(caught)
    return conditioned, speed


def _levels(levels: Sequence[float]) -> tuple[float, ...]:
    levels = tuple(float(v) for v in levels)
    if not levels or min(levels) != 0.0 or any(not 0.0 <= v <= 1.0 for v in levels) or len(set(levels)) < 3:
        raise SignalError("levels", list(levels), "must hold 0 and at least two more distinct severities in [0, 1]")
    return levels


def _severity(r: GearResult) -> str:
    lo, hi = r.severity_interval
    if math.isnan(r.severity_estimate):
        return f"{r.gear} beyond the grid's most severe"
    return f"{r.gear} {r.severity_estimate:.3g} [{lo:.3g}, {hi:.3g}]"


def conclude(results: Sequence[GearResult]) -> tuple[str, GearResult, list[str], tuple[str, ...]]:
    """The verdict over every gear judged, the judgement it rests on, the reasons, the gears it cannot separate.

    Module docstring; besides, the planets of a stage that read the same comb
    (:func:`geardiag.diagnose.gear.same_comb`) and are judged faulty against their own models
    are separated by the lines' pattern (:func:`geardiag.diagnose.gear.separate_planets`): the
    planet whose model fits it best is named, the ones it fits significantly worse are ruled
    out, and those it cannot rule out are named with it, each with its severity ("cracked
    tooth on a planet of stage1, this signal cannot tell which: planet_1 0.112 [0.104, 0.12],
    planet_2 0.2 [...]").
    """
    faults = sorted((r for r in results if r.verdict == "fault"), key=lambda r: (r.evidence_count, r.strength),
                    reverse=True)
    reasons = []
    if faults:
        best = faults[0]
        planets = [r for r in faults[1:]
                   if best.comb is not None and r.comb is not None and same_comb(r.comb, best.comb)]
        group = [best, *planets]
        best, planets, ruled = separate_planets(group)  # a group of one is its own answer
        rivals = [r for r in faults if r not in group and r.evidence_count >= max(2, best.evidence_count / 2)]
        if planets:
            stage = best.comb.stage
            verdict = (f"{FAULT_ADJECTIVE[best.kind]} tooth on a planet of {stage}, this signal cannot tell which: "
                       + ", ".join(_severity(r) for r in (best, *planets)))
        else:
            verdict = fault_phrase(best.gear, best.kind)
        if rivals:
            verdict += ", or " + ", ".join(r.gear for r in rivals) + ": the evidence cannot separate them"
        reasons.append(f"{best.gear}: {best.reason}")
        reasons += [f"{r.gear} also: {r.reason}" for r in (*planets, *rivals)]
        reasons += [f"{r.gear} ruled out: its model at {r.severity_estimate:.3g} would raise the comb as much, but "
                    f"{best.gear}'s fits the lines' pattern better (Vuong z {z:.1f})" for r, z in ruled]
        return verdict, best, reasons, tuple(r.gear for r in (*planets, *rivals))
    suspicious = max(results, key=lambda r: (r.verdict == "inconclusive", r.evidence_count, r.strength))
    healthy = [r for r in results if r.verdict == "healthy"]
    open_ = [r for r in results if r.verdict == "not ruled out"]
    if any(r.verdict == "inconclusive" for r in results):
        reasons += [f"{r.gear}: {r.reason}" for r in results if r.verdict == "inconclusive"]
        verdict = "inconclusive"
    elif healthy:
        reasons.append("no fault found: " + "; ".join(f"{r.gear} at most {r.severity_interval[1]:.3f}"
                                                      for r in healthy))
        verdict = "healthy"
    else:
        verdict = "inconclusive"
    if open_:
        reasons.append("not ruled out by this signal's noise: " + "; ".join(
            f"{r.gear} up to {r.severity_interval[1]:.2f}" if math.isfinite(r.severity_interval[1])
            else f"{r.gear} (even the grid's most severe)" for r in open_))
    return verdict, suspicious, reasons, ()


def evaluate(signal: Signal, case: Case, quantity: Quantity, speed: SpeedEstimate, grid, *,
             combs: Sequence[GearComb] | None = None, kind: str = "crack",
             unchecked: Sequence[tuple[str, str]] = (), speed_range: tuple[float, float] = (1.0, 1.0)) -> Diagnosis:
    """Judge each comb of ``combs`` (default the first sun's) in ``signal`` against the model ``grid``; conclude.

    ``speed_range``: for a record in the order domain, its lowest and highest speed over the
    mean (:func:`geardiag.diagnose.gear.read_gear`).
    """
    drivetrain = case.drivetrain
    combs = tuple(combs) if combs else gear_combs(drivetrain)[:1]
    readings = [read_gear(signal, case, quantity, speed, gear_grid(grid, c.gear), c, kind, speed_range)
                for c in combs]
    judged_all = tuple(judge_gear(r, shared_lines(r, [o for o in readings if o is not r]), lines_looked_at(r, readings),
                                  len(readings)) for r in readings)
    results = tuple(r for r in judged_all if r.observable)
    unchecked = tuple(unchecked) + tuple(
        (r.gear, "the model says a fault there barely changes this signal") for r in judged_all if not r.observable)
    if not results:
        raise SignalError("quantity", quantity.name, "cannot show a fault on any gear read: the model says a fault on "
                          + ", ".join(r.gear for r in judged_all) + " would barely change this signal (its most "
                          "severe case less than doubles the healthy feature over the lines the noise leaves)")
    verdict, judged, reasons, alternatives = conclude(results)
    if verdict == "healthy" and not speed.consistent:  # its combs read where a speed no other stage confirms puts them
        verdict, reasons = "inconclusive", [f"healthy only at an unconfirmed speed: {speed.inconsistency()}", *reasons]
    if unchecked:
        reasons.append("not checked: " + "; ".join(f"{g} ({why})" for g, why in unchecked))
    spread = "" if math.isnan(speed.rotor_hz_std) else f" +/- {speed.rotor_hz_std:.2g} (standard error)"
    reasons.append(f"rotor speed {speed.rotor_hz:.6g} Hz{spread} ({speed.source})")
    primary = combs[0]
    healthy = gear_grid(grid, primary.gear)[0]
    channel = healthy.sel(channel=quantity.name)
    model_spectrum = Spectrum(healthy.spectrum_frequency.values, channel.spectrum.values,
                              float(healthy.attrs["sample_rate_hz"]), int(healthy.attrs["segment_length"]), 1,
                              "hann", signal.unit)
    named = verdict not in ("healthy", "inconclusive")
    spectrum = judged.reading.spectrum
    return Diagnosis(
        verdict, judged.gear if named else None, judged.kind if named else None, judged, results, tuple(unchecked),
        quantity, speed, tuple(reasons),
        indicators.gear_metrics(signal.samples, signal.sample_rate, primary.repetition_hz(speed.rotor_hz),
                                primary.teeth),
        {name: float(channel[name].values) for name in METRICS}, model_spectrum, signal.name,
        peaks=labelled_peaks(spectrum, case, speed.rotor_hz, (0.0, float(spectrum.frequency[-1]))),
        alternatives=alternatives if named else ())


def diagnose(
    signal: Signal,
    case: Case,
    quantity: Quantity | str | None = None,
    *,
    rotor_hz: float | None = None,
    tacho: Tacho | None = None,
    rotor_angle: np.ndarray | None = None,
    levels: Sequence[float] = DEFAULT_LEVELS,
    gears: Sequence[str] | None = None,
    kind: str = "crack",
    like_record: bool = False,
    cache: str | Path | None = None,
    record_s: float | None = None,
    workers: int | None = None,
    client=None,
    progress: Callable[[int, int], None] | None = None,
) -> Diagnosis:
    """Diagnose a tooth fault of ``kind`` on any gear of ``case``'s drivetrain in ``signal``.

    Parameters
    ----------
    signal : Signal
        Samples of ``quantity``; at constant speed, or at a varying one with a speed
        reference (``tacho``, or the mesh line's phase tracked without one).
    case : Case
        Drivetrain and model settings (its operating point gives the nominal speed the mesh
        lines are searched around, and the load; the features do not depend on the load, the
        model being linear). Its own faults are not the model's: the grid puts one fault at a
        time on each gear.
    quantity : Quantity or str
        What the signal is (``"contact_force:sun-planet_1"`` [N], ``"velocity:sun"``
        [rad/s], ``"acceleration:housing"`` [m/s^2]; :func:`geardiag.channels.parse_quantity`);
        required, nothing is assumed.
    rotor_hz : float, optional
        Constant rotor speed [Hz]; estimated from the mesh lines when omitted.
    tacho : Tacho, optional
        A tachometer of the same record (:func:`geardiag.condition.read_tacho`): the rotor
        angle from its pulses; a record whose speed varies more than the comb's threshold is
        read in the order domain (:func:`conditioned_record`). Not with ``rotor_hz``.
    rotor_angle : numpy.ndarray, optional
        The rotor angle [rev] at each sample, known (an encoder's, a simulation's), read as a tachometer's,
        from the model's origin (planet 1 under angle 0 at angle 0). Not with ``rotor_hz`` or ``tacho``.
    levels : sequence of float
        Severities of the model grid [-] in [0, 1]: 0 and at least two more (a crack's
        level, a spall's or a broken tooth's face-width fraction). Fewer levels simulate
        fewer cases: one healthy and one per level and gear.
    gears : sequence of str, optional
        The gears to judge (default every gear: sun, every planet and ring of each planetary
        stage, every parallel-stage gear; :func:`candidate_combs`).
    kind : str
        The fault the model puts on each gear: "crack", "spall" or "missing".
    like_record : bool
        ``case`` is the case the signal was simulated from: the grid is simulated the same
        way (:func:`geardiag.diagnose.grid_cases`).
    cache : str or Path, optional
        Folder of the cached grid cases (default :func:`geardiag.diagnose.grid.default_cache`).
    record_s : float, optional
        The steady-state grid's record length [s].
    workers, client
        As :func:`geardiag.diagnose.grid.run_grid`: LocalCluster processes, or a Dask client.
    progress : callable, optional
        ``progress(done, total)`` per grid case.

    Returns
    -------
    Diagnosis
        ``verdict`` ("healthy", "inconclusive", "cracked sun tooth", ...), ``fault_gear``,
        ``severity_estimate`` and its 95 % ``severity_interval`` [-, the fault's severity:
        a crack's level], ``reasons``, every gear's judgement (``gears``) and the evidence
        lines; :meth:`~geardiag.diagnose.result.Diagnosis.to_xarray` gives it as a Dataset.

    Raises
    ------
    SignalError
        For a signal too short or too slowly sampled for every gear's comb (the message says
        what is needed), a quantity the grid does not hold, or a rotor speed that cannot be
        found.
    """
    signal = as_signal(signal)
    if not isinstance(case, Case):
        raise ParameterError("case", type(case).__name__, "must be a Case: load_case(name or path)")
    drivetrain = case.drivetrain
    if quantity is None:
        raise SignalError("quantity", None, f"must say what the signal measures: say it with quantity, "
                          f"{quantity_choices(drivetrain, case.sensors)}")
    if isinstance(quantity, str):
        quantity = parse_quantity(quantity, drivetrain, case.sensors)
    if kind not in KINDS:
        raise SignalError("kind", kind, f"must be one of {', '.join(KINDS)}")
    levels = _levels(levels)
    if quantity.name not in standard_channels(drivetrain, case.sensors):
        raise SignalError("quantity", quantity.name, "has no model reference; the grid holds "
                          + ", ".join(standard_channels(drivetrain, case.sensors)))
    combs = candidate_combs(case, quantity, gears)
    steady = like_record and case.operating.speed_profile is None and case.operating.wind is None
    # a ring accelerometer's mesh lines are split by the planets' passing: where its whole record shows
    # none, its middle parts lock a false speed (measured: 0.366 Hz on a 0.3 Hz record)
    ring = any(ring_sensor(case, quantity, c) is not None for c in combs)
    conditioned, speed = conditioned_record(signal, case, combs, rotor_hz=rotor_hz, tacho=tacho, track=not steady,
                                            segments=not ring, rotor_angle=rotor_angle)
    if ring:
        check_ring_reading(conditioned, quantity.name, rotor_angle is not None or getattr(tacho, "knows_origin", False))
    signal = conditioned.signal
    readable_combs, unchecked = [], []
    for comb in combs:
        short = synchronous_shortfall(signal.samples, signal.sample_rate, comb, speed.rotor_hz, case, quantity,
                                      signal.start)  # a windowed synchronous average needs several passes of each angle
        resolution, top = comb.needed_record(speed.rotor_hz)
        spectrum = None if readable(comb, speed.rotor_hz, signal.duration, signal.sample_rate) else (
            f"its comb needs a record of at least {record_length(resolution):.3g} s sampled above {2 * top:.4g} Hz")
        if short is None and spectrum is None:
            readable_combs.append(comb)
        else:  # both said where both fall short: the longer is what the gear needs
            unchecked.append((comb.gear, "; ".join(why for why in (short, spectrum) if why)))
    if not readable_combs and unchecked:
        gear, why = unchecked[0]
        raise SignalError("record", f"{signal.duration:.3g} s", f"reads no comb of {quantity.name}; the {gear} "
                          f"comb: {why}")
    varying, operating, read_with = conditioned.domain == "order", None, None  # a varying record's mean speed:
    grid_hz = grid_speed(speed.rotor_hz, varying)  # to fewer digits (grid_speed)
    if record_s is None and (any(ring_sensor(case, quantity, c) is not None for c in readable_combs)
                             or signal.duration > steady_record(readable_combs, grid_hz)):
        # A windowed average keeps what does not repeat with the gear as 1 / its revolutions. And a comb line is
        # compared with the model's line at the record's resolution: lines of other stages lie within a short grid's
        # resolution of it, which a long record resolves (measured on the gear3 comb at 0.3 Hz: sun-shaft lines
        # 0.076 Hz apart; a 12.3 s grid read 162 f_g3 as 5.4 N where the noise-free 248 s record has 8.4 N: a "fault").
        record_s = signal.duration
    if varying and quantity.variable in FOLLOW_SPEED:  # grid.record_operation
        operating, record_s = record_operation(case, conditioned.history, speed.rotor_hz, cache,
                                               like_record=like_record)
        read_with = None if tacho is None else tacho.spec  # the model read as the record: at its tachometer's angle
    cases = grid_cases(case, grid_hz, levels, readable_combs, kind, record_s, like_record=like_record,
                       sensors=quantity.variable == "acceleration", operating=operating, tacho=read_with)
    try:  # before any case runs: a long record's grid, as long as the record, can exceed what a simulation may hold
        check_resources(cases[0])
    except ParameterError as error:
        raise SignalError("record", f"{signal.duration:.4g} s", f"needs a model grid as long as itself, whose "
                          f"simulation {error.expected}; diagnose a shorter part of the record") from None
    grid = run_grid(cases, cache=cache, workers=workers, client=client, progress=progress, tacho=read_with)
    result = evaluate(signal, case, quantity, speed, grid, combs=readable_combs, kind=kind, unchecked=unchecked,
                      speed_range=conditioned.speed_range)
    sim = cases[0].simulation
    at = (f"the record's speed in time ({cases[0].operating.speed_profile or 'its own operation'}), "
          f"{record_torque(case.operating)}" if operating is not None else f"{cases[0].operating.rotor_speed:g} Hz")
    how = ("as the record was simulated" if like_record else "steady state") + (
        f": from {sim.initial}, {sim.duration - sim.discard:g} s recorded at {at}")
    return replace(result, grid=how, reasons=result.reasons + (conditioned.note,), domain=conditioned.as_dict())


def case_of_file(path: str | Path) -> Case | None:
    """The case a geardiag NetCDF file stores, or None; an invalid one raises (:func:`store.stored_case`)."""
    return store.stored_case(path)


def quantity_of_file(path: str | Path, channel: str, case: Case, quantity: Quantity | str | None = None
                     ) -> tuple[Quantity | None, str]:
    """What ``channel`` of file ``path`` measures and how that is known: ``quantity`` ("given"), else the
    NetCDF channel name ("from the channel name"), else (None, "not said"). A NetCDF channel named as a
    model quantity says what it measures: a ``quantity`` that differs (``speed:sun`` is ``velocity:sun``) raises."""
    named = (quantity_of_channel(channel, case.drivetrain, case.sensors)
             if Path(path).suffix.lower() in store.NETCDF_SUFFIXES else None)
    if quantity is None:
        return named, "from the channel name" if named is not None else "not said"
    if isinstance(quantity, str):
        quantity = parse_quantity(quantity, case.drivetrain, case.sensors)
    if named is not None and quantity != named:
        raise SignalError("quantity", quantity.name, f"contradicts the channel {channel} of {Path(path).name}, which "
                          f"measures {named.name}: give quantity only for a channel that does not say it")
    return quantity, "given"


def diagnose_file(path: str | Path, channel: str | None = None, *, case: Case | None = None,
                  quantity: Quantity | str | None = None, fs: float | None = None, tacho: str | None = None,
                  tacho_shaft: str | None = None, tacho_ppr: int | None = None, phase_tacho: str | None = None,
                  **options) -> Diagnosis:
    """:func:`diagnose` one channel of a file (:func:`geardiag.io.signals.read_signal`); ``options`` as there.

    The case: ``case``, else the one a geardiag NetCDF stores (``case_toml``; the grid is then
    simulated like the record; an invalid one is an error), else the built-in reference
    (:func:`geardiag.io.store.case_for`). The quantity: ``quantity`` (one that contradicts the
    NetCDF channel name is an error, :func:`quantity_of_file`), else the NetCDF channel name
    (``"contact_force:sun-planet_1"``; one that is no model quantity is an error asking for
    ``quantity``); a CSV, WAV or TDMS file does not say
    what it measures, so it needs ``quantity`` (an error lists the choices; nothing is
    assumed). The result says where each came from (``case_source``, ``quantity_source``).

    Parameters
    ----------
    path : str or Path
        A NetCDF, CSV, WAV or TDMS file.
    channel : str, optional
        The channel to diagnose (``contact_force:sun-planet_1``, a CSV column).
    case : Case, optional
        The drivetrain (default: the file's stored case, else the built-in reference).
    quantity : Quantity or str, optional
        What the channel measures (required for a file that does not say).
    fs : float, optional
        Sample rate [Hz] of a file without a time base.
    tacho, tacho_shaft, tacho_ppr : optional
        The file's tachometer channel (``tacho:generator`` of a geardiag NetCDF, which says
        its shaft and pulses per revolution; a CSV or TDMS column needs ``tacho_shaft`` and
        ``tacho_ppr``), :func:`geardiag.condition.read_tacho`.
    phase_tacho : str, optional
        The file's once-per-revolution rotor mark (``tacho:rotor``): ``tacho``'s origin (``Tacho.phase``).
    **options
        As :func:`diagnose` (``gears``, ``levels``, ``rotor_hz`` [Hz], ``cache``, ...).

    Returns
    -------
    Diagnosis
        As :func:`diagnose`, with ``signal_name``, ``case_source`` and ``quantity_source``.
    """
    path = Path(path)
    signal = read_signal(path, channel, sample_rate=fs)
    if tacho is not None:
        options["tacho"] = read_tacho(path, tacho, shaft=tacho_shaft, pulses_per_rev=tacho_ppr, sample_rate=fs)
        if phase_tacho is not None:
            options["tacho"] = replace(options["tacho"], phase=read_signal(path, phase_tacho, sample_rate=fs))
    elif tacho_shaft is not None or tacho_ppr is not None or phase_tacho is not None:
        raise SignalError("tacho", None, "must name the tachometer channel when its shaft, pulses per revolution "
                                         "or phase mark are given")
    case, case_source, like_record = store.case_for(path, case)
    quantity, quantity_source = quantity_of_file(path, signal.name, case, quantity)
    if quantity is None and path.suffix.lower() in store.NETCDF_SUFFIXES:
        raise SignalError("channel", signal.name, "is not a model quantity (contact_force:MESH, velocity:DOF or "
                          "acceleration:SENSOR); say what it measures with quantity")
    if quantity is None:
        raise SignalError("quantity", None, f"{path.name} does not say what it measures: say it with quantity, "
                          f"{quantity_choices(case.drivetrain, case.sensors)}")
    result = diagnose(signal, case, quantity, like_record=like_record, **options)
    return replace(result, signal_name=signal.name, case_source=case_source, quantity_source=quantity_source)

