"""The main job: the paper's healthy-versus-cracked comparison, as a report a person reads.

:func:`run_study` takes one case (the built-in reference drivetrain by default), runs it
with a healthy sun and with each sun crack level (0, 10 %, 30 % as in Kumar & Roy 2022),
and writes ``OUT/report.html`` (self-contained, figures embedded) with the drivetrain's
parameters, its characteristic and natural frequencies (beside the paper's Table 3), the
TVMS curves (Figs. 3-6), contact forces and speed fluctuations in time (Figs. 7-9, 19-20),
their spectra in the paper's three bands with labelled lines (Figs. 10-18, 21-26), a
table of the lines found per case, geardiag's diagnosis of each case and the time each
step took. Simulations run as Dask tasks through :func:`geardiag.sweep.run_cases`, so
they run side by side where cores allow, are stored per case as NetCDF under
``OUT/cases`` the moment they finish, and are reused on a re-run with the same inputs
(content hash): an interrupted study loses no finished case.

Variable speed: the most cracked case is run once more with its rotor speed a sine of
+/- ``speed_swing`` (3 % by default, one period over the record, input torque constant;
``OUT/speed-profile.csv``), the way a turbine's speed follows the wind. Its spectra in Hz
show what a varying speed does to the lines (each spread over its share of the swing), and
its diagnosis reads it in the order domain with the generator's tachometer
(:mod:`geardiag.condition`). ``speed_swing=0`` (``--speed-swing 0``) leaves it out.

Damping: the paper's model has none. Undamped, every step of the mesh stiffness rings the
kHz planetary modes for good, the contact forces swing below zero (the teeth would
separate, which the linear model does not describe), and with a cracked sun the system is
parametrically unstable: the fault lines grow through the record (at 10 % crack, 15-20x in
20 s). So a case without damping gets a mesh damping ratio of 2 % (``mesh_damping``; a
typical value for spur gear meshes, e.g. Kahraman & Singh 1991 use 1-10 %). It acts along
the lines of action only, so the shaft modes the paper's spectra show, f1n = 0.603 Hz and
f2n = 6.09 Hz, still ring from the start at rest. ``mesh_damping=0`` (``geardiag study
--mesh-damping 0``) runs the paper's undamped model.

Default duration, 10 s: the lines to resolve lie closest around the first-stage mesh
frequency, f1m +/- f1n (0.603 Hz apart) and f1m +/- f_sc (1.145 Hz, the crack meeting
one planet). A Hann window separates two lines 1.3 x its 6-dB bandwidth 2/T apart, so
T >= 4.3 s is needed; 10 s gives 0.2 Hz resolution (a 3x margin on f1n), six periods of
the 0.603 Hz rotor mode and eleven repetitions of the crack's pattern on planet 1.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from geardiag.analysis.peaks import LabelledPeak, identify_peaks
from geardiag.analysis.spectra import amplitude_spectrum
from geardiag.diagnose import diagnose_file
from geardiag.errors import ParameterError, SignalError
from geardiag.frequencies import line_catalogue
from geardiag.io import store
from geardiag.model.torsional import dof_names, mean_mesh_stiffness, mesh_names, modes, torsional_model
from geardiag.params import Case, Damping, Tachometer
from geardiag.limits import check_resources
from geardiag.report.study_report import paper_topology, write_study_report
from geardiag.stiffness.mesh import mesh_curves, mesh_stiffness, mesh_summary
from geardiag.sweep import dask_client, run_cases

__all__ = ["DEFAULT_LEVELS", "DEFAULT_DURATION", "DEFAULT_MESH_DAMPING", "StudySignal", "study_signals", "StudyResult",
           "study_cases", "check_study", "run_study",
           "signal_spectrum", "study_catalogue", "labelled_lines"]

DEFAULT_LEVELS = (0.0, 0.1, 0.3)
DEFAULT_DURATION = 10.0
DEFAULT_MESH_DAMPING = 0.02
DEFAULT_SPEED_SWING = 0.03
"""Relative amplitude of the study's variable-speed case: the most cracked case again, its rotor speed a sine of
+/- 3 % with one period over the record (constant input torque), diagnosed in the order domain."""
MAX_HZ = 350.0  # the paper's highest band edge


@dataclass(frozen=True, slots=True)
class StudySignal:
    """One signal the study analyses: a variable and its label, and the paper's figure numbers where they apply."""

    variable: str
    label: str
    title: str
    unit: str
    figures: str = ""
    time_figure: str = ""

    @property
    def channel(self) -> str:
        return f"{self.variable}:{self.label}"

    @property
    def selector(self) -> dict:
        return {"mesh" if self.variable == "contact_force" else "dof": self.label}


# the paper's figures of its five signals, by role (Kumar & Roy 2022, Figs. 7-26)
_PAPER_FIGURES = {"first sun-planet": ("Figs. 10-12", "Fig. 7"), "parallel 1": ("Figs. 13-15", "Fig. 8"),
                  "parallel 2": ("Figs. 16-18", "Fig. 9"), "sun": ("Figs. 21-23", "Fig. 19"),
                  "last pinion": ("Figs. 24-26", "Fig. 20")}


def study_signals(case: Case) -> tuple[StudySignal, ...]:
    """The signals the paper analyses, found in ``case``'s drivetrain by role.

    The first planet's sun-planet force, every parallel stage's mesh force, the sun's speed
    and the last pinion's speed (the generator's when there is no parallel stage); the
    paper's figure numbers are attached only for a drivetrain of its topology.
    """
    meshes, dofs = mesh_names(case.drivetrain), dof_names(case.drivetrain)
    paper = paper_topology(case.drivetrain)
    roles = [("first sun-planet", "contact_force", next(m for m in meshes if m.startswith("sun-planet")))]
    parallel = [m for m in meshes if not m.startswith(("sun-planet", "ring-planet"))]
    roles += [(f"parallel {k + 1}", "contact_force", m) for k, m in enumerate(parallel)]
    roles += [("sun", "velocity", "sun"), ("last pinion", "velocity", dofs[-2] if parallel else "generator")]
    out = []
    for role, variable, label in roles:
        figures, time_figure = _PAPER_FIGURES.get(role, ("", "")) if paper else ("", "")
        what = "contact force" if variable == "contact_force" else "speed fluctuation"
        out.append(StudySignal(variable, label, f"{what}, {label.replace('_', ' ')}",
                               "N" if variable == "contact_force" else "rad/s", figures, time_figure))
    return tuple(out)


@dataclass(frozen=True, slots=True)
class StudyResult:
    """Where a study wrote its report, the result file of each case, and its timings [s]."""

    report: Path
    cases: tuple[Case, ...]
    files: tuple[Path, ...]
    timings: dict[str, float] = field(default_factory=dict)
    diagnoses: tuple[dict, ...] = ()


def _label(case: Case, swing: float = DEFAULT_SPEED_SWING) -> str:
    if not case.faults:
        label = "healthy"
    elif len(case.faults) == 1 and case.fault("sun", "crack") is not None:
        label = f"{case.severity('sun', 'crack'):.0%} crack"
    else:
        label = ", ".join(f.label for f in case.faults)
    return f"{label}, speed +/- {swing:.0%}" if _varying(case) else label


def swing_profile(path: Path, case: Case, duration: float, swing: float) -> Path:
    """Write the variable-speed case's profile: rotor speed f0 (1 + swing sin(2 pi t / duration)), torque constant.

    SCADA-like CSV (``time_s``, ``rotor_speed_hz``, ``input_torque_nm``; docs/operating.md),
    sampled every 10 ms over the record and 1 s beyond it.
    """
    t = np.arange(0.0, duration + 1.0, 0.01)
    speed = case.operating.rotor_speed * (1 + swing * np.sin(2 * np.pi * t / duration))
    rows = "".join(f"{a:.4f},{b:.9g},{case.operating.input_torque:.9g}\n" for a, b in zip(t, speed))
    path.write_text("time_s,rotor_speed_hz,input_torque_nm\n" + rows)
    return path


def study_cases(case: Case, levels: Sequence[float] = DEFAULT_LEVELS, duration: float | None = DEFAULT_DURATION,
                profile: Path | None = None) -> tuple[Case, ...]:
    """One case per crack level (0 = healthy), each as ``case`` otherwise; with ``profile`` (a speed-profile CSV
    at a constant input torque, :func:`swing_profile`) the most cracked level again at that varying speed, last,
    its ``torque_law`` "constant"."""
    if len(levels) == 0:
        raise ParameterError("crack_levels", list(levels), "needs at least one level, e.g. 0,0.1,0.3")
    if len(set(levels)) != len(levels):
        raise ParameterError("crack_levels", list(levels), "levels must be distinct")
    sim = case.simulation if duration is None else dataclasses.replace(case.simulation, duration=duration)
    keep = tuple(dict.fromkeys((*sim.keep, "contact_force", "velocity", "mesh_stiffness")))
    sim = dataclasses.replace(sim, keep=keep)
    out = []
    for level in levels:
        cracked = case.with_fault("sun", "crack", None if level == 0 else level)
        out.append(dataclasses.replace(cracked, simulation=sim))
    if profile is not None:  # the profile holds the input torque constant (swing_profile), and the case says so
        worst = out[int(np.argmax(levels))]
        out.append(dataclasses.replace(worst, operating=dataclasses.replace(worst.operating, speed_profile=str(profile),
                                                                            torque_law="constant")))
    return tuple(out)


def _varying(case: Case) -> bool:
    return case.operating.speed_profile is not None or case.operating.wind is not None


def signal_spectrum(ds: xr.Dataset, signal: StudySignal):
    """Hann amplitude spectrum of one signal of a result, over the whole record, up to 1.2 x 350 Hz.

    The record's DFT is kept only below 420 Hz: the lines the paper analyses, plus the margin
    the noise floor of a line near 350 Hz is estimated over.
    """
    x = ds[signal.variable].sel(signal.selector).values
    fs = 1.0 / float(ds.time.values[1] - ds.time.values[0])
    full = amplitude_spectrum(x, fs, window="hann", unit=signal.unit)
    keep = full.frequency <= 1.2 * MAX_HZ
    return dataclasses.replace(full, frequency=full.frequency[keep], amplitude=full.amplitude[keep])


def study_catalogue(case: Case, natural_hz):
    """The lines a study labels: the drivetrain's catalogue up to the paper's 350 Hz.

    Fault lines (and sidebands involving them) only for a case with a crack: a line of the
    healthy case that happens to fall on a fault-line frequency is not called a fault line.
    """
    return line_catalogue(case.drivetrain, case.operating.rotor_speed, natural_hz=natural_hz,
                          include_fault=bool(case.faults), max_hz=MAX_HZ * 1.1)


def labelled_lines(spectrum, catalogue) -> tuple[LabelledPeak, ...]:
    """Peaks of ``spectrum`` up to 350 Hz, labelled from ``catalogue`` (:func:`study_catalogue`)."""
    return tuple(p for p in identify_peaks(spectrum, catalogue) if p.frequency_hz <= MAX_HZ)


Progress = Callable[[str, float, float], None]


def check_study(case: Case, levels: Sequence[float] = DEFAULT_LEVELS, duration: float | None = DEFAULT_DURATION,
                speed_swing: float = DEFAULT_SPEED_SWING) -> None:
    """Refuse, before anything starts (and not in every worker), a study :func:`run_study` cannot run:
    a drivetrain without exactly one planetary stage (the study varies its sun's crack), bad levels or swing,
    a case beyond :func:`geardiag.limits.check_resources`."""
    stages = len(case.drivetrain.planetary)
    if stages != 1:
        raise ParameterError("config", case.drivetrain.name, f"has {stages} planetary stages; the study varies the "
                             "crack in the sun of a drivetrain with exactly one (diagnose or sweep take any)")
    if not (isinstance(speed_swing, (int, float)) and 0 <= speed_swing <= 0.1):
        raise ParameterError("speed_swing", speed_swing, "must be a fraction in [0, 0.1] (0: no variable-speed case)")
    for c in study_cases(case, levels, duration):
        check_resources(c)


def run_study(
    case: Case,
    out: str | Path = "study",
    levels: Sequence[float] = DEFAULT_LEVELS,
    duration: float | None = DEFAULT_DURATION,
    workers: int | None = None,
    progress: Progress | None = None,
    diagnose: bool = True,
    mesh_damping: float | None = DEFAULT_MESH_DAMPING,
    client=None,
    gears: Sequence[str] | None = None,
    speed_swing: float = DEFAULT_SPEED_SWING,
) -> StudyResult:
    """Run the study and write ``out/report.html``; see the module docstring.

    Parameters
    ----------
    case : Case
        The drivetrain (one planetary stage); its sun's crack is varied.
    out : str or Path
        Folder of the report, its figures and the simulated cases.
    levels : sequence of float
        Sun crack levels [-] of the constant-speed cases (0: healthy).
    duration : float or None
        Simulated time of each case [s]; None keeps the case's own.
    workers : int, optional
        Dask worker processes of the LocalCluster (default one per core).
    progress : callable, optional
        ``progress(step, done, total)``, called as steps advance (cases count one each).
    diagnose : bool
        Diagnose every case (a model grid per speed) and report the verdicts.
    mesh_damping : float or None
        Mesh damping ratio [-] given to a case that has no damping of its own (``None`` or
        0: the paper's undamped model).
    client : distributed.Client, optional
        A Dask client to run on instead of a LocalCluster.
    gears : sequence of str, optional
        The gears each case's diagnosis judges (default every gear, as
        :func:`geardiag.diagnose.diagnose`).
    speed_swing : float
        Relative amplitude [-] of the variable-speed case (:data:`DEFAULT_SPEED_SWING`;
        0: none), its profile written to ``out/speed-profile.csv``.

    Returns
    -------
    StudyResult
        The report's path, each case and its result file, the timings [s] and the diagnoses.
    """
    check_study(case, levels, duration, speed_swing)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    record = case.simulation.duration if duration is None else duration
    profile = swing_profile(out / "speed-profile.csv", case, record, speed_swing) if speed_swing > 0 else None
    with dask_client(client, workers=workers or min(len(levels), _cores())) as client:
        return _run_study(case, out, levels, duration, progress or (lambda step, done, total: None), diagnose,
                          mesh_damping, client, gears, profile, speed_swing)


def _run_study(case, out, levels, duration, tell, diagnose, mesh_damping, client, gears, profile=None,
               swing=DEFAULT_SPEED_SWING) -> StudyResult:
    timings: dict[str, float] = {}
    if mesh_damping and case.simulation.damping is None:
        case = dataclasses.replace(case, simulation=dataclasses.replace(
            case.simulation, damping=Damping(mesh_ratio=mesh_damping)))
    cases = study_cases(case, levels, duration, profile)
    labels = [_label(c, swing) for c in cases]

    t0 = time.perf_counter()
    tell("stiffness", 0, 1)
    curves = {lab: mesh_curves(c) for lab, c in zip(labels, cases)}
    tvms_rows = mesh_summary(mesh_stiffness(dataclasses.replace(case, faults=())), case.drivetrain)
    timings["mesh stiffness"] = time.perf_counter() - t0
    tell("stiffness", 1, 1)

    t0 = time.perf_counter()
    model = torsional_model(case.drivetrain, case.operating)
    k_mean, k_source = mean_mesh_stiffness(case)
    natural = modes(model, k_mean)
    timings["modal analysis"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    tell("simulate", 0, len(cases))
    report = run_cases(cases, out, task="timeseries", client=client,
                       progress=lambda done, total: tell("simulate", done, total))
    if report.failed:
        first = next(iter(report.errors.items()))
        raise RuntimeError(f"{report.failed} case(s) failed; case {first[0]} ({labels[first[0]]}): {first[1]}")
    results = [store.read(p) for p in report.files]
    timings["simulation"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    tell("spectra", 0, 1)
    catalogues = {bool(c.faults): study_catalogue(c, natural.frequencies_hz) for c in cases}
    signals = study_signals(case)
    spectra = {s: [signal_spectrum(ds, s) for ds in results] for s in signals}
    lines = {s: [labelled_lines(sp, catalogues[bool(c.faults)]) for sp, c in zip(spectra[s], cases)]
             for s in signals}
    timings["spectra and line labelling"] = time.perf_counter() - t0
    tell("spectra", 1, 1)

    diagnoses: list = []
    if diagnose:
        t0 = time.perf_counter()
        tell("diagnose", 0, len(cases))
        diagnoses = _diagnose(cases, report.files, signals[0].channel, out, client,
                              lambda d, n: tell("diagnose", d, n), gears)
        timings["diagnosis"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    tell("report", 0, 1)
    path = write_study_report(case, cases, labels, signals, results, report, curves, tvms_rows, natural, k_mean,
                              k_source, spectra, lines, diagnoses, timings, out)
    timings["figures and report"] = time.perf_counter() - t0
    # the report shows the timings of every step but its own; record that one beside it
    (out / "timings.json").write_text(json.dumps(timings, indent=2))
    tell("report", 1, 1)
    return StudyResult(path, cases, tuple(report.files), timings, tuple(d for d, _ in diagnoses))


def _cores() -> int:
    import os

    return max(1, os.cpu_count() or 1)


def _diagnose(cases, files, channel, out, client, progress, gears=None) -> list[tuple[dict, object]]:
    """Each case's diagnosis of ``channel``: (its JSON dict, the :class:`~geardiag.diagnose.Diagnosis` or None)."""
    results = []
    for i, path in enumerate(files):
        progress(i, len(cases))
        try:
            case = cases[i]
            tachos = [s.shaft for s in case.sensors if isinstance(s, Tachometer)] if "tacho" in case.simulation.keep \
                else []
            # at varying speed the rotor angle comes from a tachometer: the generator's (the most pulses per rotor
            # turn on a gearbox), else the first
            tacho = (f"tacho:{'generator' if 'generator' in tachos else tachos[0]}"
                     if _varying(case) and tachos else None)
            result = diagnose_file(path, channel=channel, cache=out / "diagnosis-grid", client=client, gears=gears,
                                   tacho=tacho)
            results.append((result.as_dict(), result))
        except (SignalError, ParameterError) as exc:  # e.g. a record too short to resolve the fault lines
            results.append(({"verdict": "not diagnosed", "reason": str(exc), "severity_estimate": None,
                             "severity_interval": None, "findings": []}, None))
    progress(len(cases), len(cases))
    return results
