"""The model reference: the drivetrain simulated over a grid of fault severities on each gear, and read back.

One healthy case serves every gear; each gear adds its severities (:func:`grid_cases`). The
cases run through :func:`geardiag.sweep.run_cases` (Dask, cached by content hash) and come
back as the features of :func:`geardiag.features.summarise` (:func:`run_grid`);
:func:`model_reference` takes one channel and one gear's comb out of them.

The grid is simulated the way the record was made when that is known (a record simulated by
geardiag carries its case: the grid starts as it started, from rest or from the static state,
and records as long), otherwise in the steady state (static start, :data:`GRID_DISCARD_S`
discarded): a record started from rest keeps the shaft modes it rang up for good (mesh
damping does not reach them), and their lines fall on the fault comb (measured on the
4-planet 22/32/86 drivetrain: 3.6 N at f1m - 7 f_sc in a healthy record from rest, 0.014 N
from the static state), so a steady-state model would read them as the fault's.

An accelerometer's record whose speed varies enough to be read in the order domain gets a grid
that follows its speed in time (:func:`record_operation`: the speed its tachometer or its mesh
line gave, as a profile): the housing's resonances are fixed in Hz, and only a model swept
through them as the record was reproduces what the sweep does to the comb (docs/operating.md,
:data:`geardiag.diagnose.run.FOLLOW_SPEED`). Each such grid case lasts as long as the record.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import xarray as xr

from geardiag import sweep
from geardiag.channels import Quantity
from geardiag.condition import parse_tacho_spec
from geardiag.errors import SignalError
from geardiag.features import FEATURES_VERSION, GearComb, comb_of
from geardiag.io import store
from geardiag.io.profile import write_profile
from geardiag.model.torsional import torsional_model
from geardiag.operating import OperatingProfile, equivalent_inertia, profile_state, region2_law
from geardiag.params import Case, Damping, OperatingPoint, Tachometer
from geardiag.params.operating import TORQUE_LAWS

__all__ = ["DEFAULT_LEVELS", "GRID_DISCARD_S", "GRID_MIN_RECORD_S", "STEADY_SPEED_DIGITS", "VARYING_SPEED_DIGITS",
           "grid_speed", "steady_record", "grid_cases",
           "default_cache", "lead_in", "record_profile", "record_torque", "record_operation",
           "run_grid", "gear_grid", "ModelReference", "model_orders", "model_reference"]

DEFAULT_LEVELS = (0.0, 0.05, 0.1, 0.15, 0.25, 0.35, 0.5, 0.65, 0.8)
"""Severities of the model grid: dense at small ones, where the verdict changes."""
GRID_DISCARD_S = 2.0
"""Seconds the steady-state grid discards after its static start (the slowest damped mode's settling)."""
GRID_MIN_RECORD_S = 8.0


STEADY_SPEED_DIGITS = 5
"""Significant digits of a steady record's grid speed (:func:`grid_speed`)."""
VARYING_SPEED_DIGITS = 3
"""Significant digits of the mean speed a record read in the order domain gets its grid at."""


def grid_speed(rotor_hz: float, varying: bool = False) -> float:
    """The rotor speed the grid is simulated at, rounded so that nearby estimates share a cache.

    A steady record's speed to :data:`STEADY_SPEED_DIGITS` significant digits, at most
    0.005 % from the signal's. Three digits (up to 0.5 %, 0.17 % at two-stage-planetary's
    0.201667 Hz) were not enough: that 0.17 % read sun2 cracks of 0.25 and 0.35 as 0.238
    and 0.334 on its noise-free sun2-planet2_1 force (a comb line near a mode moves with the
    speed); at 4 digits (0.016 % off) 0.2494 and 0.3492, at 5 (0.0015 %) 0.24994 and 0.34992.
    ``varying``: the mean speed of a record read in the order domain, whose grid stands for a
    sweep the mean speed only summarises, to :data:`VARYING_SPEED_DIGITS` digits. No rounding
    is right there: the mean-speed grid's reading moves with its speed at the 0.1 % level,
    and neither way won. The reference's must-show table (8 records) is the same to the third
    decimal at 3 and at 5 digits. The study's +/- 3 % case read a crack of 0.3 as 0.298 at
    3 digits (0.3 Hz, the steady grid shared) and as 0.314 [0.304, 0.322] at 5, its truth
    outside and a fresh grid costing 92 s. A two-stage-planetary wind record read 0.3 as 0.197
    at 3 digits and 0.218 at 5 (docs/operating.md, "Another gearbox in a wind").
    """
    return float(f"{rotor_hz:.{VARYING_SPEED_DIGITS if varying else STEADY_SPEED_DIGITS}g}")


def steady_record(combs: Sequence[GearComb], rotor_hz: float) -> float:
    """The steady-state grid's default record length [s]: the longer of GRID_MIN_RECORD_S and 10 slowest-comb periods.

    A record longer than this gets a grid as long as itself (:func:`geardiag.diagnose.diagnose`):
    the model's lines must be read at the record's resolution (the reason is there).
    """
    return max(GRID_MIN_RECORD_S, 10 / min(c.repetition_hz(rotor_hz) for c in combs))


def grid_cases(case: Case, rotor_hz: float, levels: Sequence[float] = DEFAULT_LEVELS,
               combs: Sequence[GearComb] = (), kind: str = "crack", record_s: float | None = None, *,
               like_record: bool = False, sensors: bool = False, operating: OperatingPoint | None = None,
               tacho: str | None = None) -> list[Case]:
    """The cases of the model reference grid for ``case`` at ``rotor_hz``: the healthy one, then each gear's.

    Each is ``case`` at the rotor speed rounded by :func:`grid_speed` (a steady record's; round
    a varying one's mean speed first, ``grid_speed(rotor_hz, varying=True)``), without its faults
    but for one fault of ``kind`` on the comb's gear at each nonzero level (tooth 0; a crack's
    angle from the case's own crack on that gear, if it has one), keeping velocity and contact
    force (and, with ``sensors``, the case's accelerometers); integration method, step, output
    rate and damping as in ``case``. ``combs`` defaults to the first sun's.

    ``like_record``: ``case`` is the one the record was simulated from (a geardiag result):
    each case starts, discards and lasts as it did, so the model holds whatever the record's
    start left ringing (module docstring). Otherwise the steady state: started in the static
    state, GRID_DISCARD_S s discarded, recording ``record_s`` s (default the longer of 8 s and
    10 periods of the slowest comb).

    ``operating``: the grid's operation, for a record read in the order domain: the record's
    own speed in time (:func:`record_operation`), so the model sweeps the drivetrain's and the
    housing's resonances, fixed in Hz, as the record did; each case then lasts its discard
    plus ``record_s``. Default: the constant speed ``rotor_hz``.

    ``tacho``: the tachometer the record was read with (:attr:`geardiag.condition.Tacho.spec`),
    which a grid following the record's speed reads its own cases with (:func:`run_grid`):
    each case keeps its tachometers, and gets that one (and the rotor's once-per-revolution
    mark with ``+rotor``) if the case has none like it.
    """
    from geardiag.features import gear_combs  # noqa: PLC0415 (the default only)

    combs = tuple(combs) or gear_combs(case.drivetrain)[:1]
    speed = grid_speed(rotor_hz)
    keep = ("velocity", "contact_force", "acceleration") if sensors else ("velocity", "contact_force")
    if tacho is not None:
        keep += ("tacho",)
        case = replace(case, sensors=_with_tachometers(case.sensors, tacho))
    if like_record:
        sim = replace(case.simulation, keep=keep)
        if operating is not None and record_s is not None:
            sim = replace(sim, duration=sim.discard + float(record_s))
    else:
        record = steady_record(combs, speed) if record_s is None else float(record_s)
        sim = replace(case.simulation, initial="static", discard=GRID_DISCARD_S, duration=GRID_DISCARD_S + record,
                      keep=keep, damping=case.simulation.damping or Damping(mesh_ratio=0.02))  # until the configs carry it
    # a torque law says how the torque follows a varying speed; at a constant one it says nothing, so it is not
    # carried into the cases (nor their cache keys: a varying-speed record's grid at its mean speed is the
    # constant-speed one)
    steady = replace(case.operating, rotor_speed=speed, speed_profile=None, wind=None, torque_law=TORQUE_LAWS[0])
    healthy = replace(case, faults=(), operating=steady if operating is None else operating, simulation=sim)
    cases = [healthy]
    for comb in combs:
        own = case.fault(comb.gear, kind)
        for level in levels:
            if level > 0:
                cases.append(replace(healthy, faults=(replace(own, severity=float(level)) if own is not None
                                                      else _fault(comb.gear, kind, float(level)),)))
    return cases


def _with_tachometers(sensors: tuple, spec: str) -> tuple:
    """``sensors`` with the tachometers ``spec`` (SHAFT/PPR[+rotor]) names, where none sits there with that count."""
    shaft, ppr, phase = parse_tacho_spec(spec)
    wanted = [(shaft, ppr)] + ([("rotor", 1)] if phase else [])
    have = {(s.shaft, s.pulses_per_rev) for s in sensors if isinstance(s, Tachometer)}
    taken = {s.shaft for s in sensors if isinstance(s, Tachometer)}
    for shaft_, ppr_ in wanted:
        if (shaft_, ppr_) in have:
            continue
        if shaft_ in taken:  # one tachometer per shaft: the record's replaces the case's
            sensors = tuple(s for s in sensors if not (isinstance(s, Tachometer) and s.shaft == shaft_))
        sensors += (Tachometer(shaft=shaft_, pulses_per_rev=ppr_),)
        taken.add(shaft_)
    return sensors


def _fault(gear: str, kind: str, severity: float):
    from geardiag.params import Fault  # noqa: PLC0415

    return Fault(gear=gear, kind=kind, severity=severity)


def record_profile(case: Case, history: tuple[np.ndarray, np.ndarray], rotor_hz: float,
                   discard: float) -> OperatingProfile:
    """A record's speed ``history`` (times [s], rotor speeds [Hz]) as the operating profile of its model grid.

    The history starts ``discard`` [s] into the profile, so a grid case that discards its first
    ``discard`` s records it; before it, the history's first ``discard`` s reflected through
    its first point (:func:`lead_in`), so the grid enters the record at the record's speed and
    acceleration. A lead-in at a constant speed would put a step of J_eq omega' (a TI 0.1
    wind's is 17 % of the mean torque RMS) at the record's start, which rings the shaft modes
    for the whole record: on a TI 0.1 wind's housing record that made the healthy grid case
    4 times further from the healthy record's sun averages than a crack of 0.17 moves them;
    with this lead-in, 1.2 times (docs/operating.md). The input torque is not measured.

    - A case that describes its rotor (``[operating.wind]``) is a turbine below rated: its
      generator holds the region-2 law u_gen T_gen = k omega^2 (k of that rotor,
      :func:`geardiag.operating.rigid.region2_law`), and the rotor's torque is what keeps the
      drivetrain on the record's speed as a rigid body, T_in = k omega^2 + J_eq omega'
      (:mod:`geardiag.operating.rigid`; omega' from the profile's own interpolation). On a
      simulated wind this is the aerodynamic torque itself (docs/operating.md: at the record's
      exact speed the law below put a TI 0.1 wind's healthy grid case 15 times further from
      the record's sun averages than a crack of 0.17 moves them; this law, 0.006 times).
    - Otherwise the torque follows the case's ``torque_law``
      (:attr:`geardiag.params.OperatingPoint.torque_law`) about its input torque T0: T0 (f /
      ``rotor_hz``)^2 (``"speed-squared"``, the default) or T0 (``"constant"``). On the +/- 3 %
      sine and ramp records of ``benchmarks/bench_varspeed_diagnosis.py``, which ran at a
      constant torque, the housing accelerometer's mean absolute severity error was 0.034 at
      60 dB under the square law and 0.018 under their own, before the windowed averages read
      each bin at its own angle (docs/operating.md, "The load a case without a rotor states").
    """
    t, f = lead_in(*(np.asarray(a, dtype=float) for a in history), discard)
    source = f"the record's speed, {f.min():.4g}-{f.max():.4g} Hz"
    op = case.operating
    if op.wind is None:
        scale = (f / rotor_hz) ** 2 if op.torque_law == "speed-squared" else np.ones_like(f)
        return OperatingProfile(t, f, op.input_torque * scale, source=f"{source}, {record_torque(op)}")
    _, gain = region2_law(op.wind)
    inertia = equivalent_inertia(torsional_model(case.drivetrain, case.operating))
    acceleration = profile_state(OperatingProfile(t, f, np.zeros_like(f)), t).acceleration  # [rev/s^2]
    torque = gain * (2 * np.pi * f) ** 2 + inertia * 2 * np.pi * acceleration
    return OperatingProfile(t, f, torque, source=f"{source}, {record_torque(op)}")


def record_torque(op: OperatingPoint) -> str:
    """How :func:`record_profile` loads a grid that follows a record's speed, in words."""
    if op.wind is not None:
        return "the torque of the region-2 generator and the rotor's torque balance"
    return f"{op.torque_law} input torque about {op.input_torque:.4g} N m"


def lead_in(t: np.ndarray, f: np.ndarray, lead: float) -> tuple[np.ndarray, np.ndarray]:
    """Speed samples (``t`` [s] from 0, ``f``) with ``lead`` [s] before them: their own first ``lead`` s reflected.

    The reflection through the first point, f(-s) = 2 f(0) - f(s), keeps the speed and its
    slope continuous where the samples start (the acceleration's own slope changes sign
    there). A history shorter than ``lead`` is held at its last speed beyond its end before
    it is reflected; the reflected speeds are kept above half the first one (a record whose
    speed doubles within ``lead`` s would otherwise reflect to a standstill). Times are shifted
    by ``lead``, so the result starts at 0.
    """
    if lead <= 0:
        return t, f
    s = np.union1d(t[(t > 0) & (t < lead)], [lead])
    back = np.maximum(2 * f[0] - np.interp(s, t, f), 0.5 * f[0])
    return np.concatenate([lead - s[::-1], lead + t]), np.concatenate([back[::-1], f])


def record_operation(case: Case, history: tuple[np.ndarray, np.ndarray], rotor_hz: float,
                     cache: str | Path | None = None, *, like_record: bool = False) -> tuple[OperatingPoint, float]:
    """The operation of the model grid for a record read in the order domain, and the record's length [s].

    A geardiag record whose case varies its speed (``like_record``, a speed profile or a
    wind) gives its own operation. Otherwise the record's speed ``history``
    (:attr:`geardiag.condition.Conditioned.history`) becomes a profile
    (:func:`record_profile`), written as CSV under ``cache/profiles`` by its content's hash,
    so the cached grid of one record is found again and the case key follows the content
    (:func:`geardiag.sweep.case_key`).
    """
    op = case.operating
    record = float(history[0][-1])
    if like_record and (op.speed_profile is not None or op.wind is not None):
        return op, record
    discard = case.simulation.discard if like_record else GRID_DISCARD_S
    folder = Path(default_cache() if cache is None else cache) / "profiles"
    folder.mkdir(parents=True, exist_ok=True)
    draft = folder / f".draft-{os.getpid()}.csv"
    write_profile(record_profile(case, history, rotor_hz, discard), draft)
    path = folder / f"{hashlib.sha256(draft.read_bytes()).hexdigest()[:20]}.csv"
    draft.replace(path)
    return replace(op, rotor_speed=grid_speed(rotor_hz, varying=True), speed_profile=str(path), wind=None), record


def default_cache() -> Path:
    """Where the model grid is cached by default: ``$XDG_CACHE_HOME/geardiag/grid`` (``~/.cache/geardiag/grid``)."""
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "geardiag" / "grid"


def run_grid(cases: Sequence[Case], *, cache: str | Path | None = None, workers: int | None = None, client=None,
             progress: Callable[[int, int], None] | None = None, tacho: str | None = None) -> list[xr.Dataset]:
    """Features (:func:`geardiag.features.summarise`) of the grid ``cases``, simulated or cached.

    Runs through :func:`geardiag.sweep.run_cases` (Dask; each case cached in
    ``cache/cases`` under a hash of the case and the features' version, so a second
    diagnosis at the same operating point simulates nothing); ``cache`` defaults to
    :func:`default_cache`. ``tacho``: a varying-speed case is read at its own tachometer's angle
    (:func:`geardiag.features.summarise`), part of the cache key.
    """
    cache = default_cache() if cache is None else cache
    options = {"summary": FEATURES_VERSION, "seed": 0} | ({} if tacho is None else {"tacho": tacho})
    report = sweep.run_cases(cases, cache, "simulate", options, client=client, workers=workers, progress=progress)
    if report.failed:
        first = next(iter(report.errors.values()))
        raise SignalError("model grid", f"{report.failed} of {len(cases)} cases failed",
                          f"the reference cannot be simulated: {first}")
    return [store.read(path) for path in report.files]


def gear_grid(grid: Sequence[xr.Dataset], gear: str) -> list[xr.Dataset]:
    """The healthy case and the cases with a fault on ``gear``, by ascending severity."""
    mine = [g for g in grid if g.attrs.get("fault_gear", "") in ("", gear)]
    return sorted(mine, key=lambda g: float(g.attrs.get("severity", 0.0)))


@dataclass(frozen=True, slots=True, eq=False)
class ModelReference:
    """The grid's reading of one channel and one comb, by severity (ascending), relative to one mesh line."""

    levels: np.ndarray
    amplitude: np.ndarray  # (levels, comb index - 1)
    floor: np.ndarray
    floor_points: np.ndarray
    mesh: np.ndarray  # amplitude of the reference mesh line, per level
    stage: str
    healthy: xr.Dataset
    attrs: dict
    passed_over: tuple[str, ...] = ()  # stronger stage lines not taken: near a natural frequency

    @property
    def ratio(self) -> np.ndarray:
        return self.amplitude / self.mesh[:, None]


def model_orders(grid: Sequence[xr.Dataset], quantity: Quantity, comb: GearComb) -> int:
    """How many lines of ``comb`` the healthy model's ``quantity`` reads (0 when the grid lacks either).

    A windowed synchronous average reads its orders up to a fixed frequency, so a grid simulated
    at the speed rounded to 3 digits can hold a few orders fewer than the record at its own speed.
    """
    g = grid[0]
    if "channel" not in g or quantity.name not in [str(c) for c in g.channel.values] or \
            comb.summary_name not in [str(c) for c in g.comb.values]:
        return 0
    return int(np.count_nonzero(np.isfinite(comb_of(g, quantity.name, comb.summary_name)[0])))


def model_reference(grid: Sequence[xr.Dataset], quantity: Quantity, comb: GearComb,
                    stages_in_band: Sequence[str], count: int | None = None,
                    avoid: Sequence[str] = (), weak: Sequence[str] = ()) -> ModelReference:
    """``quantity``'s reading of ``comb`` across ``grid`` (:func:`gear_grid`), relative to its strongest mesh line.

    The reference line is the stage mesh line strongest in the healthy model: any steady line
    makes the feature gain-independent, and the strongest is the least disturbed by noise
    (f1m for a sun-planet force, f2m for the sun's speed and the gear1-gear2 force, f3m behind
    the third stage). Where that line's stage is one ``avoid`` names (its mesh line near a
    natural frequency, :func:`geardiag.analysis.feature.near_resonance`), the strongest of the
    other stages in the band is taken instead, unless each of them is ``weak`` (too near the
    record's floor, :data:`geardiag.analysis.feature.REFERENCE_SNR_DB`). ``count``: the comb
    lines the record's reading has (a synchronous average's orders reach as far as the sample
    rate allows); the model's are cut to them.
    """
    names = [str(c) for c in grid[0].channel.values] if "channel" in grid[0] else []
    if quantity.name not in names:
        raise SignalError("quantity", quantity.name, f"is not in the model grid's channels: {', '.join(names)}")
    combs = [str(c) for c in grid[0].comb.values]
    if comb.summary_name not in combs:
        raise SignalError("record", f"{grid[0].attrs.get('record_s', 0):.3g} s",
                          f"the model grid's records are too short to read the {comb.gear} comb")
    rows = [comb_of(g, quantity.name, comb.summary_name) for g in grid]
    if count is not None:
        if np.isnan(rows[0][0][count - 1]):
            raise SignalError("sample_rate", "(signal)", f"reads {count} lines of the {comb.gear} comb, more than "
                              f"the model grid's {np.count_nonzero(np.isfinite(rows[0][0]))}: simulate the grid at "
                              "the record's sample rate")
        rows = [(a[:count], f[:count], p) for a, f, p in rows]
    channels = [g.sel(channel=quantity.name) for g in grid]
    stages = [str(s) for s in channels[0].stage.values]
    healthy_mesh = {st: float(v) for st, v in zip(stages, channels[0].mesh_amplitude.values)
                    if st in stages_in_band and np.isfinite(v)}
    if not healthy_mesh:
        raise SignalError("sample_rate", "(signal)", "leaves no mesh line inside the spectrum")
    stage = max(healthy_mesh, key=healthy_mesh.get)
    usable = {st: v for st, v in healthy_mesh.items() if st not in avoid and st not in weak}
    if stage in avoid and usable:
        stage = max(usable, key=usable.get)
    return ModelReference(
        levels=np.array([float(g.attrs.get("severity", 0.0)) for g in grid]),
        amplitude=np.array([a for a, _, _ in rows]), floor=np.array([f for _, f, _ in rows]),
        floor_points=np.array([p for _, _, p in rows]),
        mesh=np.array([float(c.mesh_amplitude.sel(stage=stage).values) for c in channels]), stage=stage,
        healthy=channels[0], attrs=dict(grid[0].attrs),
        passed_over=tuple(st for st, v in healthy_mesh.items() if st in avoid and v > healthy_mesh[stage]))
