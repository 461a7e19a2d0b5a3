"""One simulation, stage by stage: case -> model -> mesh stiffness -> equations -> response.

:func:`simulate` is the only place that knows the order of the stages; each stage is a
function of its own module. Conventions of the result (docs/simulation.md):

- ``displacement``/``velocity`` are the torsional *vibratory* deflections about the
  nominal rigid rotation (planets relative to the carrier, as the model's coordinates);
  a shaft's angle is ``nominal_speed * t + displacement``, its speed
  ``nominal_speed + velocity``. The mesh stiffness is evaluated at the nominal rotation
  (rotor speed from ``case.operating``), as in the paper.
- Variable speed (``operating.speed_profile`` or ``operating.wind``, :func:`operation`): the
  deviations are about the profile's rigid rotation, the tables read at the integrated
  (rigid-body) mesh angle and the load is the profile's torques plus the rigid body's inertia
  load (:mod:`geardiag.operating.drive`); the dataset gets ``rotor_speed`` [Hz] and
  ``rotor_angle`` [rev, 0 at the run's start] on ``time`` and the ``operation`` attribute;
  a shaft's speed is ``nominal_speed * rotor_speed / rotor_speed_hz + velocity``.
- Contact: with ``case.stiffness.contact_loss`` (the default) a mesh carries no tensile
  force: the teeth separate (:mod:`geardiag.solve.system`, unilateral terms); the dataset's
  ``contact_loss_fraction`` coordinate gives each mesh's fraction of time out of contact.
- Load: constant input torque T on the rotor and the load torque -T / u_gen on the
  generator (u_gen: generator speed per rotor speed from the lever arms), so input and
  output balance in power; positive contact force is tooth compression under positive
  input torque. The paper's text says both "constant torque" and "not subjected to any
  external loadings"; a constant driving torque with a power-balancing load is the
  reading that gives the steady, loaded operation its figures show.
- Damping: ``case.simulation.damping`` (Rayleigh and/or a mesh damping ratio,
  :mod:`geardiag.solve.damping`); the built-in configurations carry a 2 % mesh damping
  ratio. Without it (``damping = None``) the model is the paper's undamped one, and
  :func:`simulate` says so with an :class:`UndampedWarning`.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Callable

import numpy as np
import scipy.signal
import xarray as xr

from geardiag import __version__, measurement, solve
from geardiag.errors import ParameterError
from geardiag.frequencies import characteristic_frequencies
from geardiag.io.config import dumps_case
from geardiag.io.frf import read_frf
from geardiag.io.profile import read_profile
from geardiag.limits import (
    DECIMATION_MARGIN,
    MAX_RESULT_BYTES,
    MAX_STEPS,
    OVERSAMPLE,
    Estimate,
    check_acceleration,
    check_load,
    check_mesh_resolution,
    check_resources,
    estimate,
    top_speed,
    torque_limit,
)
from geardiag.model.torsional import TorsionalModel, rigid_speeds, torsional_model
from geardiag.operating import equivalent_inertia, wind_profile
from geardiag.operating.drive import Drive, drive
from geardiag.params import Accelerometer, Case, Tachometer
from geardiag.published import REFERENCE
from geardiag.stiffness.mesh import MeshStiffness, mesh_stiffness

__all__ = ["equations", "operation", "simulate", "summary", "KEEP", "UndampedWarning", "MotoringWarning", "Estimate",
           "estimate", "check_resources", "check_mesh_resolution", "top_speed", "check_load", "torque_limit",
           "check_acceleration", "MAX_STEPS", "MAX_RESULT_BYTES"]


class UndampedWarning(UserWarning):
    """The case has no damping: the paper's undamped model, which can grow without bound."""


class MotoringWarning(UserWarning):
    """A speed profile accelerates faster than the rotor's torque can: the generator drives the drivetrain."""


UNDAMPED = ("simulation.damping is not set: this is the paper's undamped model. Undamped, the time-varying "
            "mesh stiffness makes the model parametrically unstable at some crack levels: with linear meshes "
            "(stiffness.contact_loss = false) its response can grow without bound (20 s from rest: {growth}; "
            "benchmarks/bench_growth.py), with contact loss the drivetrain rattles instead (from rest its teeth are "
            "apart about three quarters of the time). For a bounded, physical response give [simulation.damping] "
            "mesh_ratio (the built-in configurations use 0.02).")
UNDAMPED_GROWTH = "about 6-fold at crack level 0.1, 2700-fold at 0.2, bounded at 0, 0.05, 0.25 and 0.3"

KEEP = {"displacement": "displacement", "velocity": "velocity", "contact_force": "force",
        "mesh_stiffness": "stiffness"}  # Simulation.keep name -> solver variable

UNITS = {"displacement": "rad", "velocity": "rad/s", "contact_force": "N", "mesh_stiffness": "N/m"}
DESCRIPTION = {
    "displacement": "vibratory angular deflection about the nominal rigid rotation (planets relative to carrier)",
    "velocity": "vibratory angular velocity about the nominal speed (planets relative to carrier)",
    "contact_force": "mesh force along the line of action, k(t) b.theta + c b.theta' (compression > 0) while the "
                     "teeth touch, 0 while they are separated (stiffness.contact_loss)",
    "mesh_stiffness": "time-varying mesh stiffness used, at the nominal rotation",
}


def equations(case: Case, meshes: tuple[MeshStiffness, ...] | None = None
              ) -> tuple[TorsionalModel, solve.LinearSystem]:
    """The torsional model of ``case`` and its equations of motion with the TVMS of ``meshes``.

    Each mesh's table runs at rate f_mesh / cycles [periods/s] with phase fraction
    phase / cycles (docs/HELPERS.md); ``meshes`` defaults to ``mesh_stiffness(case)``.
    """
    model = torsional_model(case.drivetrain, case.operating)
    meshes = mesh_stiffness(case) if meshes is None else meshes
    if tuple(m.name for m in meshes) != model.meshes:
        raise ParameterError("meshes", [m.name for m in meshes], f"must be the model's meshes {model.meshes}")
    f_mesh = characteristic_frequencies(case.drivetrain, case.operating.rotor_speed).mesh_hz
    tables = tuple(solve.PeriodicTable(m.values, f_mesh[m.stage] / m.cycles, m.phase / m.cycles) for m in meshes)
    unilateral = np.full(len(tables), case.stiffness.contact_loss)
    undamped = solve.LinearSystem(model.M, model.K0, model.B, tables, model.load, unilateral=unilateral)
    d = case.simulation.damping
    if d is None:
        return model, undamped
    k_mean = np.array([t.mean for t in tables])
    C = solve.rayleigh(model.M, undamped.mean_stiffness, d.mass_proportional, d.stiffness_proportional)
    c = solve.term_damping(model.M, model.B, k_mean, d.mesh_ratio)
    return model, solve.LinearSystem(model.M, model.K0, model.B, tables, model.load, C=C, term_damping=c,
                                     unilateral=unilateral)


def operation(case: Case, model: TorsionalModel, system: solve.LinearSystem | None = None) -> Drive | None:
    """The case's operation in time as the solver's clock and load (:mod:`geardiag.operating.drive`), or None.

    ``operating.speed_profile`` (the CSV read, its first sample taken as t = 0) or
    ``operating.wind`` (:func:`geardiag.operating.wind_profile` over the run, seeded by
    ``wind.seed``); None at constant speed. ParameterError naming the field for a profile
    shorter than the run, or one over which the rotor does not turn through one mesh period
    of the slowest mesh (the meshes need it to turn). With the case's equations ``system``,
    also for a profile whose speed changes faster than the drivetrain can follow
    (:func:`check_acceleration`).
    """
    op, duration = case.operating, case.simulation.duration
    if op.speed_profile is not None:
        field = "operating.speed_profile"
        profile = read_profile(op.speed_profile, field=field)
    elif op.wind is not None:
        field = "operating.wind"
        profile = wind_profile(op.wind, equivalent_inertia(model), duration, np.random.default_rng(op.wind.seed))
    else:
        return None
    overrun = (DECIMATION_MARGIN + 1) / case.simulation.output_rate
    if system is not None:
        check_acceleration(case, model, system, profile, duration + overrun, field)
    run = drive(profile, model, op.rotor_speed, duration, field=field, overrun=overrun)
    if np.any(run.braking < 0):
        i = int(np.argmin(run.braking))
        warnings.warn(f"{field}: the profile accelerates faster than its input torque can drive the drivetrain (at t = "
                      f"{run.time[i]:.4g} s the generator would have to deliver {-run.braking[i]:.4g} N m, referred to "
                      "the rotor): the meshes are loaded on their back flanks, which the model has no contact for "
                      "(with stiffness.contact_loss the teeth separate); give the profile the input torque its "
                      "acceleration needs, T_in >= J_eq phi''", MotoringWarning, stacklevel=3)
    f_mesh = characteristic_frequencies(case.drivetrain, op.rotor_speed).mesh_hz
    slowest = min(f_mesh, key=f_mesh.get)
    turned = float(run.clock.time(duration))  # nominal-equivalent seconds
    if not turned * f_mesh[slowest] >= 1.0:
        raise ParameterError(field, profile.source or op.speed_profile,
                             f"turns the rotor {turned * op.rotor_speed:.4g} rev in the simulated {duration:g} s, less "
                             f"than one mesh period of {slowest} ({1 / (f_mesh[slowest] / op.rotor_speed):.4g} rev); "
                             "the rotor speed must be > 0 over enough of the run for the meshes to turn")
    return run


def simulate(case: Case, progress: Callable[[float, float], None] | None = None) -> xr.Dataset:
    """Dynamic response of ``case``: contact forces, TVMS, deflections and speeds.

    Parameters
    ----------
    case : Case
        Drivetrain, operating point, crack, stiffness options and ``simulation`` settings.
    progress : callable(simulated_s, total_s), optional
        Called every 2**18 integration steps.

    Returns
    -------
    xarray.Dataset
        Variables of ``case.simulation.keep`` on dims ``time`` [s], ``dof``, ``mesh``;
        coordinate ``nominal_speed`` [rad/s] per DOF; attrs with units, the package
        version and the case as TOML (``case_toml``). With ``case.sensors`` and
        ``acceleration`` / ``tacho`` kept, the sensor channels ``acceleration`` [m/s^2]
        (dims ``sensor_time``, ``sensor``) and ``tacho`` [V] (dims ``sensor_time``,
        ``tacho_shaft``) at the sensors' own sample rate, on their own time coordinate
        ``sensor_time`` [s] (CF: ``standard_name = "time"``, ``axis = "T"``;
        docs/measurement.md).
    """
    check_resources(case)  # before anything is allocated
    sensing = _sensing(case)  # checked before the long computation
    sim = case.simulation
    model, system = equations(case)  # the stiffness tables' sizes are checked first
    check_mesh_resolution(case)
    check_load(case, system)
    if sim.damping is None:
        warnings.warn(UNDAMPED.format(growth=UNDAMPED_GROWTH), UndampedWarning, stacklevel=2)
    run = operation(case, model, system)
    if run is not None and not run.steady:  # variable speed: the tables on the rotor's clock, the profile's load
        system = dataclasses.replace(system, load=run.load0, clock=run.clock)
    elif run is not None and not np.array_equal(run.load0, system.load):  # constant, at another torque
        system = dataclasses.replace(system, load=run.load0)
    f_mesh = characteristic_frequencies(case.drivetrain, case.operating.rotor_speed).mesh_hz
    slowest = min(f_mesh, key=f_mesh.get)
    highest = float(np.max(solve.natural_frequencies(system)))
    solve.check_time_step(sim.dt, sim.duration, highest, bandwidth_hz=max(sim.output_rate, sensing.rate) / 2,
                          shortest_duration=(1 / f_mesh[slowest], f"one mesh period of {slowest}"),
                          field_prefix="simulation.", method=sim.method)
    steps = round(sim.duration / sim.dt)
    every = max(1, round(1 / (sim.output_rate * sim.dt)))
    first = min(steps, math.ceil(sim.discard / sim.dt - 1e-9))
    x0 = solve.static_state(system) if sim.initial == "static" else np.zeros(system.n)
    factor = oversampling(every, sim)
    record, keep = _sensor_record(sensing, case, every // factor)
    # the decimation's filter reaches DECIMATION_MARGIN output samples past each end: integrated there too
    margin = DECIMATION_MARGIN * every if factor > 1 else 0
    report = None if progress is None else (lambda done, total: progress(min(done, steps) * sim.dt, steps * sim.dt))
    before = min(margin, first // every * every)
    raw = solve.integrate(system, sim.dt, steps + margin, method=sim.method, x0=x0, output_every=record,
                          output_start=first - before, keep=keep, progress=report)
    result = _model_samples(raw, (every // factor) // record, [KEEP[k] for k in sim.keep if k in KEEP])
    if factor > 1:
        result = decimate(result, factor)
    result, raw = _steps_within(result, first, steps), _steps_within(raw, first, steps)
    for name in ("contact_force", "velocity"):
        if name in sim.keep:
            solve.check_growth(getattr(result, KEEP[name]), name.replace("_", " "))
            break
    return _with_sensors(_dataset(result, model, case, every, highest, run), sensing, case, model, raw, run)




def _steps_within(result: solve.Solution, first: int, last: int) -> solve.Solution:
    """The samples of ``result`` taken at integration steps ``first`` to ``last``."""
    keep = (result.step >= first) & (result.step <= last)
    if keep.all():
        return result
    cut = {name: None if getattr(result, name) is None else getattr(result, name)[keep]
           for name in ("time", "step", "displacement", "velocity", "force", "stiffness")}
    return dataclasses.replace(result, **cut)


def oversampling(every: int, sim) -> int:
    """Samples recorded per output sample before decimation: ``OVERSAMPLE``, or 1 without ``anti_alias``.

    When the output step is not a multiple of ``OVERSAMPLE`` integration steps the output
    cannot be low-passed this way: it is sampled as before, with a warning (a filter of
    another length would change the output's transition band, so no other factor is used).
    """
    if not sim.anti_alias:
        return 1
    if every % OVERSAMPLE:
        warnings.warn(f"simulation.anti_alias: dt_s = {sim.dt:g} s gives {every} integration steps per output "
                      f"sample, not a multiple of {OVERSAMPLE}; the output is sampled without the anti-alias "
                      f"low-pass (a dt_s that divides 1 / ({OVERSAMPLE} output_rate_hz) restores it)",
                      solve.TimeStepWarning, stacklevel=3)
        return 1
    return OVERSAMPLE


# -- sensors (geardiag.measurement): what to record for them before the solve, their channels after it --
# The sensor chain runs after the solve, on a record of the mesh forces and deflections at least 1.5 times
# the sensors' sample rate, taken on the model channels' own steps, which are therefore unchanged.

@dataclasses.dataclass(frozen=True, slots=True)
class _Sensing:
    """The sensors of a case whose channels ``simulation.keep`` asks for, their measured FRFs by name, their rate [Hz]."""

    sensors: tuple
    frfs: dict
    rate: float


def _sensing(case: Case) -> _Sensing:
    """The kept sensors (``acceleration``: accelerometers, ``tacho``: tachometers), their FRF files read."""
    kinds = {"acceleration": Accelerometer, "tacho": Tachometer}
    wanted = tuple(kinds[k] for k in case.simulation.keep if k in kinds)
    sensors = tuple(s for s in case.sensors if isinstance(s, wanted))
    if not sensors and not any(k in KEEP for k in case.simulation.keep):
        raise ParameterError("simulation.keep", list(case.simulation.keep), "asks only for sensor channels, and the "
                             "case has no sensor of that kind ([[sensors]]); keep a model variable or add a sensor")
    frfs = {s.name: read_frf(s.frf_file, f"sensors[{case.sensors.index(s)}].frf_file")
            for s in sensors if isinstance(s, Accelerometer) and s.frf_file is not None}
    return _Sensing(sensors, frfs, sensors[0].sample_rate if sensors else 0.0)


def _sensor_record(sensing: _Sensing, case: Case, every: int) -> tuple[int, list[str]]:
    """Steps between recorded samples and the solver variables to record: the model channels' ``every`` and
    ``keep``, or, with sensors, a divisor of ``every`` fast enough for them (:func:`measurement.record_every`)
    and the forces and deflections they need."""
    keep = [KEEP[k] for k in case.simulation.keep if k in KEEP]
    if not sensing.sensors:
        return every, keep
    field = f"sensors[{case.sensors.index(sensing.sensors[0])}].sample_rate_hz"
    record = measurement.record_every(every, case.simulation.dt, sensing.rate, field)
    return record, list(dict.fromkeys([*keep, "force", "displacement"]))


def _model_samples(raw: solve.Solution, every: int, keep: list[str]) -> solve.Solution:
    """Every ``every``-th sample of ``raw``, with only the variables in ``keep``."""
    def pick(name):
        values = getattr(raw, name)
        return None if values is None or name not in keep else values[::every]

    if every == 1 and all((getattr(raw, v) is None) == (v not in keep) for v in solve.VARIABLES):
        return raw
    return dataclasses.replace(raw, time=raw.time[::every], step=raw.step[::every], displacement=pick("displacement"),
                               velocity=pick("velocity"), force=pick("force"), stiffness=pick("stiffness"))


def _counted_speeds(case: Case, model: TorsionalModel) -> np.ndarray:
    """Each DOF's rigid-body speed per unit rotor speed as the tooth counts give it, where they give one.

    The sensors see the gearbox as it turns: its shafts' speed ratios are those of the tooth
    counts (:func:`geardiag.frequencies.characteristic_frequencies`), the ratios every mesh
    table of the model runs at. The lever-arm ratios of the model
    (:func:`geardiag.model.torsional.rigid_speeds`, from the base radii) are the same for a
    consistent gear set; where a config's radii and tooth counts disagree (kumar-roy-2022's
    published geometry: sun 4.909 against 4.818 times the rotor, generator 34.65 against
    34.01), a tachometer following the lever-arm ratio would disagree with the mesh lines by
    that much (1.9 %: 0.41 rad RMS of rotor angle over a 40 s run from the generator's pulses).
    Planets keep the model's (relative to the carrier).
    """
    u = np.array(rigid_speeds(model), dtype=float)
    counted = characteristic_frequencies(case.drivetrain, 1.0).shaft_hz
    for j, dof in enumerate(model.dofs):
        if dof in counted and u[j] != 0:
            u[j] = math.copysign(counted[dof], u[j])
    return u


def _with_sensors(ds: xr.Dataset, sensing: _Sensing, case: Case, model: TorsionalModel,
                  raw: solve.Solution, run: Drive | None = None) -> xr.Dataset:
    """``ds`` with the sensor channels on their own time coordinate ``sensor_time`` (docs/measurement.md).

    The shafts' angles are the rigid rotation (nominal speed x t, or u phi(t) of the
    profile's rotor angle on the solver's clock) plus the deflection.
    """
    if not sensing.sensors:
        return ds
    sensors = sensing.sensors
    u = _counted_speeds(case, model)
    nominal = u * 2 * math.pi * case.operating.rotor_speed
    rigid = None if run is None else np.outer(run.rotor_angle(case.operating.rotor_speed, raw.time), u)
    channels = measurement.record_sensors(sensors, case.drivetrain, model, raw.time, raw.force, raw.displacement,
                                          nominal, sensing.frfs, rigid_angle=rigid)
    accelerometers = [s for s in sensors if isinstance(s, Accelerometer)]
    tachometers = [s for s in sensors if isinstance(s, Tachometer)]
    coords = {"sensor_time": ("sensor_time", channels.time,
                              {"units": "s", "standard_name": "time", "axis": "T",
                               "long_name": "time of the sensor samples (the sensors' own sample rate)"})}
    data = {}
    if accelerometers:
        coords |= {"sensor": [s.name for s in accelerometers],
                   "sensor_location": ("sensor", [s.location for s in accelerometers]),
                   "sensor_angle_deg": ("sensor", [math.degrees(s.angle) for s in accelerometers], {"units": "deg"}),
                   "adc_clipped": ("sensor", [channels.clipped[s.name] for s in accelerometers],
                                   {"description": "ADC samples that clipped"})}
        data["acceleration"] = (("sensor_time", "sensor"),
                                np.column_stack([channels.acceleration[s.name] for s in accelerometers]),
                                {"units": "m/s^2", "description": "housing acceleration as recorded: transfer path, "
                                 "housing response, sensor noise, anti-aliasing, ADC (docs/measurement.md)"})
    if tachometers:
        coords |= {"tacho_shaft": [s.shaft for s in tachometers],
                   "pulses_per_rev": ("tacho_shaft", [s.pulses_per_rev for s in tachometers])}
        data["tacho"] = (("sensor_time", "tacho_shaft"), np.column_stack([channels.tacho[s.shaft] for s in tachometers]),
                         {"units": "V", "description": "tachometer pulse train: high while a mark passes "
                          "(duty cycle of each pulse period), sampled at the sensor rate"})
    out = ds.assign_coords(coords).assign(data)
    out.attrs |= {"sensor_sample_rate_hz": channels.sample_rate, "sensor_record_rate_hz": channels.record_rate}
    return out


def decimate(result: solve.Solution, factor: int) -> solve.Solution:
    """Every ``factor``-th sample of ``result``, displacement, velocity and force low-passed first.

    The filter is scipy's polyphase FIR (Kaiser window, linear phase, no delay): it passes
    up to about 0.8 of the new Nyquist frequency and removes what would fold below it. Its
    taps reach 10 output samples past each end, where scipy pads (here with the end values):
    :func:`simulate` integrates :data:`DECIMATION_MARGIN` samples more on each side and drops
    them (padded with zeros, scipy's default, a record's first contact-force sample came out
    37 % below the force; padded with the end values, the last speed sample 2.7 times the
    channel's RMS off: ``tests/unit/test_pipeline.py``). The mesh stiffness is a step-wise
    input, not a response; it is sampled, not filtered.
    """
    def low(x):
        if x is None:
            return None
        n = (x.shape[0] + factor - 1) // factor
        return scipy.signal.resample_poly(x, 1, factor, axis=0, padtype="edge")[:n]

    return dataclasses.replace(
        result, time=result.time[::factor], step=result.step[::factor], displacement=low(result.displacement),
        velocity=low(result.velocity), force=low(result.force),
        stiffness=None if result.stiffness is None else result.stiffness[::factor])


def _dataset(result: solve.Solution, model: TorsionalModel, case: Case, every: int, highest: float,
             run: Drive | None = None) -> xr.Dataset:
    sim = case.simulation
    nominal = rigid_speeds(model) * 2 * math.pi * case.operating.rotor_speed
    data = {}
    for name, key in KEEP.items():
        values = getattr(result, key)
        if values is not None:
            dim = "dof" if key in ("displacement", "velocity") else "mesh"
            data[name] = (("time", dim), values, {"units": UNITS[name], "long_name": name.replace("_", " "),
                                                  "description": DESCRIPTION[name]})
    attrs = {}
    if run is not None:  # the rotor speed the solver ran on: its clock rate times the nominal speed
        speed = case.operating.rotor_speed * np.interp(result.time, run.time, run.clock.rate)
        data["rotor_speed"] = ("time", speed, {"units": "Hz", "description": "rotor (carrier) speed of the operating "
                               "profile, the rigid rotation the deflections are measured from; shaft speed [rad/s] = "
                               "nominal_speed * rotor_speed / rotor_speed_hz + velocity"})
        data["rotor_angle"] = ("time", run.rotor_angle(case.operating.rotor_speed, result.time) / (2 * math.pi),
                               {"units": "1", "long_name": "rotor (carrier) angle of the operating profile [rev]",
                                "description": "the rigid rotation's angle in revolutions, 0 at the start of the run "
                                "(before discard_s); planet 1 sits under angle 0 at angle 0"})
        attrs = {"operation": run.source or str(case.operating.speed_profile),
                 "geardiag_conventions": VARIABLE_CONVENTIONS}
    return xr.Dataset(
        data,
        coords={"time": ("time", result.time, {"units": "s", "standard_name": "time", "axis": "T",
                                               "long_name": "simulated time (the model channels' samples)"}),
                "dof": ("dof", list(model.dofs), {"long_name": "degree of freedom (a rotating body)"}),
                "mesh": ("mesh", list(model.meshes), {"long_name": "gear mesh (driving-driven)"}),
                "nominal_speed": ("dof", nominal, {"units": "rad/s",
                                                   "description": "rigid-body speed at the operating point"}),
                "contact_loss_fraction": ("mesh", result.separated / result.steps,
                                          {"units": "1", "description": "fraction of the integrated time the mesh "
                                           "was out of contact (teeth separated; 0 without stiffness.contact_loss)"})},
        attrs={
            "title": f"geardiag simulation of {case.drivetrain.name}",
            "geardiag_version": __version__,
            "method": sim.method, "dt_s": sim.dt, "steps": int(round(sim.duration / sim.dt)),
            "output_every_steps": every, "output_rate_hz": 1 / (every * sim.dt), "discard_s": sim.discard,
            "initial": sim.initial, "anti_alias": int(sim.anti_alias), "rotor_speed_hz": case.operating.rotor_speed,
            "input_torque_nm": case.operating.input_torque,
            "crack_level": case.severity("sun", "crack"),
            "highest_natural_frequency_hz": highest,
            "Conventions": "CF-1.10",
            "source": f"geardiag {__version__}: lumped torsional drivetrain model, {sim.method} integration",
            "references": REFERENCE,
            "history": f"created by geardiag {__version__} pipeline.simulate (the case in case_toml)",
            "geardiag_conventions": "displacement/velocity: vibratory deflection about the nominal rigid rotation "
                           "(shaft speed = nominal_speed + velocity; planets relative to the carrier); "
                           "load: input torque on the rotor, -T/u_gen on the generator; "
                           "contact_force > 0 is tooth compression",
            "case_toml": dumps_case(case),
        } | attrs,
    )


VARIABLE_CONVENTIONS = ("variable speed (operation): displacement/velocity are deflections about the rigid rotation of "
                        "the operating profile (shaft speed = nominal_speed * rotor_speed / rotor_speed_hz + velocity; "
                        "planets relative to the carrier); the mesh stiffness at the rigid-body mesh angle; load: the "
                        "profile's input torque on the rotor, the generator torque that keeps the drivetrain on the "
                        "profile as a rigid body, and the inertia load -M u phi''; contact_force > 0 is tooth "
                        "compression")


def summary(ds: xr.Dataset) -> dict:
    """Mean and range of each contact force [N] and the speed of each shaft [rad/s].

    Returns ``{"contact_force": {mesh: {"mean", "min", "max", "range"}},
    "speed": {dof: {"nominal", "mean", "min", "max", "range"}}}``; speeds are
    nominal plus vibratory velocity (nominal only when velocity was not kept).
    """
    out: dict = {"contact_force": {}, "speed": {}}
    if "contact_force" in ds:
        for mesh in ds.mesh.values:
            f = ds.contact_force.sel(mesh=mesh).values
            out["contact_force"][str(mesh)] = _stats(f)
    ratio = ds.rotor_speed.values / ds.attrs["rotor_speed_hz"] if "rotor_speed" in ds else 1.0
    for dof in ds.dof.values:
        nominal = float(ds.nominal_speed.sel(dof=dof))
        if "velocity" in ds:
            stats = _stats(nominal * ratio + ds.velocity.sel(dof=dof).values)
        elif "rotor_speed" in ds:
            stats = _stats(nominal * ratio)
        else:
            stats = {"mean": nominal, "min": nominal, "max": nominal, "range": 0.0}
        out["speed"][str(dof)] = {"nominal": nominal, **stats}
    return out


def _stats(x: np.ndarray) -> dict[str, float]:
    return {"mean": float(np.mean(x)), "min": float(np.min(x)), "max": float(np.max(x)),
            "range": float(np.ptp(x))}
