"""What a simulation may ask for, checked before anything long is built or allocated.

Its cost (:func:`estimate`, :func:`check_resources`: integration steps and bytes held, against
:data:`MAX_STEPS` and :data:`MAX_RESULT_BYTES`), the mesh its time step must resolve
(:func:`check_mesh_resolution`, at the :func:`top_speed` its run reaches), and the load and the
acceleration its teeth can carry (:func:`check_load`, :func:`torque_limit`,
:func:`check_acceleration`). :func:`geardiag.pipeline.simulate` calls them in turn; a sweep and
the command line call the ones that need nothing built before they start.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from geardiag import solve
from geardiag.errors import ParameterError
from geardiag.frequencies import characteristic_frequencies
from geardiag.io.profile import read_profile
from geardiag.model.torsional import TorsionalModel
from geardiag.operating import equivalent_inertia, generator_ratio, region2_law
from geardiag.operating.rigid import WIND_RECORD, wind_bytes
from geardiag.operating.profile import OperatingProfile
from geardiag.operating.rotor import rated_rotor_speed
from geardiag.params import Accelerometer, Case, Tachometer
from geardiag.solve.system import STEPS_PER_PERIOD

__all__ = ["Estimate", "estimate", "check_resources", "check_mesh_resolution", "top_speed", "check_load",
           "torque_limit", "check_acceleration", "MAX_STEPS", "MAX_RESULT_BYTES", "OVERSAMPLE",
           "DECIMATION_MARGIN"]

OVERSAMPLE = 4  # anti-aliasing: record at 4 x the output rate, then decimate
DECIMATION_MARGIN = 10
"""Output samples integrated beyond each end of the record for the decimation (scipy's filter: 10 x the factor taps
each side); dropped after it, so the record's first and last samples are filtered as every other (at the start, as
many as the discarded time holds)."""


# -- what a simulation will cost, known before anything is allocated ----------------------

MAX_STEPS = 2_000_000_000
"""Integration steps one simulation may take (duration_s / dt_s): 1000 times the 2e6 steps of a
built-in 10 s case, hours of computing at the kernels' few million steps per second. A case
above it is refused before it starts; split it, or raise this constant for a deliberate run."""
MAX_RESULT_BYTES = 4 * 2**30
"""Bytes one simulation may hold (4 GiB): the recorded response before decimation (OVERSAMPLE
times output_rate_hz for every kept model channel; with sensors, the record they need) and the
sensor channels, 8 bytes a value. A case above it is refused before it starts."""


@dataclasses.dataclass(frozen=True, slots=True)
class Estimate:
    """What :func:`simulate` will take for a case: integration steps, output samples per channel, bytes held."""

    steps: float
    samples: float
    bytes: float


def estimate(case: Case) -> Estimate:
    """Steps, output samples and bytes of ``case``'s simulation, from its settings alone (nothing is built).

    An upper estimate: the record is taken at OVERSAMPLE x output_rate_hz (with anti-aliasing)
    or at twice the fastest kept sensor's rate if that is faster, over duration_s - discard_s,
    for every kept model channel (displacement and velocity: one column per DOF; contact force
    and mesh stiffness: one per mesh; with sensors also the forces and deflections they need),
    plus the sensor channels at their sample rate.
    """
    sim, record = case.simulation, _record(case)
    return Estimate(steps=sim.duration / sim.dt, samples=record.seconds * sim.output_rate,
                    bytes=record.bytes(sim.output_rate, record.sensor_rate))


@dataclasses.dataclass(frozen=True, slots=True)
class _Record:
    """What a simulation holds, as a function of its output rate and its sensors' (shared) sample rate."""

    seconds: float      # duration_s - discard_s
    columns: int        # model channels recorded (and the time coordinate)
    oversample: int     # record rate per output rate
    sensors: int        # kept sensor channels
    sensor_rate: float  # their sample rate [Hz] (one for all, params.sensors.check_sensors)

    def bytes(self, output_rate: float, sensor_rate: float) -> float:
        rate = output_rate * self.oversample
        if self.sensors:
            rate = max(rate, 2 * sensor_rate)
        sensor_values = self.seconds * self.sensors * sensor_rate * 2  # each channel and its time base
        return 8 * (self.seconds * rate * self.columns + sensor_values)


def _record(case: Case) -> _Record:
    sim = case.simulation
    dofs, meshes = len(case.drivetrain.dof_names()), len(case.drivetrain.mesh_parts())
    width = {"displacement": dofs, "velocity": dofs, "contact_force": meshes, "mesh_stiffness": meshes}
    columns = sum(width[k] for k in sim.keep if k in width) + 1  # + the time coordinate
    kinds = {"acceleration": Accelerometer, "tacho": Tachometer}
    wanted = tuple(kinds[k] for k in sim.keep if k in kinds)
    sensors = [s for s in case.sensors if wanted and isinstance(s, wanted)]
    if sensors:
        columns += dofs + meshes  # the forces and deflections the sensors are computed from
    return _Record(sim.duration - sim.discard, columns, OVERSAMPLE if sim.anti_alias else 1, len(sensors),
                   max((s.sample_rate for s in sensors), default=0.0))


def _below(x: float, digits: int = 3, up: bool = False) -> float:
    """``x`` rounded down (``up``: up) to ``digits`` significant digits: an allowed upper (lower) bound that,
    printed with :.3g, still passes."""
    if not (math.isfinite(x) and x > 0):
        return 0.0
    scale = 10.0 ** (math.floor(math.log10(x)) - digits + 1)
    return math.ceil(x / scale * (1 + 1e-9)) * scale if up else math.floor(x / scale * (1 - 1e-9)) * scale


# -- the mesh the time step must resolve --------------------------------------------------

def top_speed(case: Case) -> tuple[float, str]:
    """The highest rotor speed [Hz] ``case``'s run reaches and what sets it, read before anything is built.

    The nominal ``operating.rotor_speed_hz``, or higher: a speed profile's highest sample over
    the run (its interpolant never overshoots its samples, :mod:`geardiag.operating.profile`;
    the samples up to the first one past the run's end and the output filter's margin), a wind's
    rated rotor speed (the region-2 run is refused when it reaches it,
    :func:`geardiag.operating.rigid.rotor_response`, so the speed stays below).
    """
    op, sim = case.operating, case.simulation
    nominal = (op.rotor_speed, "rotor speed operating.rotor_speed_hz")
    if op.speed_profile is not None:
        profile = read_profile(op.speed_profile, field="operating.speed_profile")
        end = profile.time[0] + sim.duration + (DECIMATION_MARGIN + 1) / sim.output_rate
        last = int(np.searchsorted(profile.time, end))  # the first sample at or past the run's end
        top = float(np.max(profile.rotor_speed[: last + 1]))
        return max(nominal, (top, f"top speed of operating.speed_profile ({Path(op.speed_profile).name})"))
    if op.wind is not None:
        rated = rated_rotor_speed(op.wind.rated_power, region2_law(op.wind)[1]) / (2 * math.pi)
        return max(nominal, (rated, "rated rotor speed of operating.wind (region 2 ends there)"))
    return nominal


def _fastest_mesh(case: Case) -> tuple[float, str, str, dict[str, float]]:
    """The highest rotor speed the run reaches [Hz] and what it is, the fastest stage, and each stage's mesh
    frequency per rotor Hz."""
    speed, what = top_speed(case)
    per_hz = {stage: float(f) for stage, f in characteristic_frequencies(case.drivetrain, 1.0).mesh_hz.items()}
    return speed, what, max(per_hz, key=per_hz.get), per_hz


def _largest_dt(case: Case) -> float:
    """The largest time step that resolves the fastest mesh (:func:`check_mesh_resolution`) [s]."""
    speed, _, stage, per_hz = _fastest_mesh(case)
    return 1 / (STEPS_PER_PERIOD[case.simulation.method] * per_hz[stage] * speed)


def check_mesh_resolution(case: Case) -> None:
    """Refuse a time step with fewer than ``solve.STEPS_PER_PERIOD[method]`` steps per period of the fastest mesh.

    The mesh stiffness varies at the mesh frequency: it is the fundamental of the excitation
    every mesh puts on the model. ``STEPS_PER_PERIOD`` (:func:`geardiag.solve.check_time_step`:
    10 for Fox-Goodwin, 20 for Houbolt and Newmark) is the fewest steps per period with which a
    scheme represents a frequency at all; below it the integration does not see the mesh
    (kumar-roy-2022 at 1000 Hz rotor speed and dt = 5e-6 s: 0.18 steps per mesh period). The
    fastest mesh at the highest speed the run reaches counts (:func:`top_speed`); the built-in
    configurations have 300 to 1050 steps per period of their fastest mesh.
    """
    sim = case.simulation
    speed, what, stage, per_hz = _fastest_mesh(case)
    mesh_hz = per_hz[stage] * speed  # mesh frequencies are proportional to the rotor speed
    least = STEPS_PER_PERIOD[sim.method]
    if sim.dt * mesh_hz * least <= 1.0 + 1e-12:
        return
    raise ParameterError(
        "simulation.dt_s", sim.dt,
        f"gives {1 / (sim.dt * mesh_hz):.3g} integration steps per mesh period of {stage} at the {what} of "
        f"{speed:g} Hz (mesh frequency {mesh_hz:.4g} Hz); {sim.method} needs at least {least} steps per period "
        f"to represent a frequency (geardiag.solve.system.STEPS_PER_PERIOD): allowed dt_s <= "
        f"{_below(1 / (least * mesh_hz)):.3g} s, or a rotor speed <= {_below(1 / (least * sim.dt * per_hz[stage])):.3g}"
        " Hz at this dt_s")


def check_resources(case: Case) -> Estimate:
    """``case``'s :func:`estimate`, or a :class:`ParameterError` when it exceeds MAX_STEPS or MAX_RESULT_BYTES.

    The error names the setting that drives the excess, the estimate, the limit and a value of
    that setting the limit allows.
    """
    sim, est = case.simulation, estimate(case)
    if not est.steps <= MAX_STEPS:
        coarser = sim.duration / MAX_STEPS  # offered only where it still resolves the fastest mesh
        raise ParameterError(
            "simulation.duration_s / dt_s", f"{sim.duration:g} s / {sim.dt:g} s",
            f"needs {est.steps:.3g} integration steps, above the limit of {MAX_STEPS:.0e} (geardiag.limits."
            f"MAX_STEPS); allowed: "
            + (f"dt_s >= {coarser:.3g} s for this duration, or " if coarser <= _largest_dt(case) else "")
            + f"duration_s <= {MAX_STEPS * sim.dt:.3g} s at this dt_s")
    if not est.bytes <= MAX_RESULT_BYTES:
        raise _too_large(case, est)
    wind = case.operating.wind
    held = 0.0 if wind is None else wind_bytes(wind, sim.duration)
    if not held <= MAX_RESULT_BYTES:
        raise _wind_too_large(wind, sim.duration, held)
    return est


def _wind_too_large(wind, duration: float, held: float) -> ParameterError:
    """The error of a wind whose synthesis holds ``held`` bytes (:func:`geardiag.operating.rigid.wind_bytes`), above
    MAX_RESULT_BYTES.

    Its size goes as (the longer of WIND_RECORD and spin_up_s + duration_s) / step_s.
    """
    total = wind.spin_up + duration
    step = _below(wind.step * held / MAX_RESULT_BYTES, up=True)
    allowed = [f"step_s >= {step:.3g} s"] if step <= 1 else []
    if total > WIND_RECORD and total * MAX_RESULT_BYTES / held > duration:
        allowed.append(f"spin_up_s <= {_below(total * MAX_RESULT_BYTES / held - duration):.3g} s")
    return ParameterError(
        "operating.wind.step_s, spin_up_s", f"{wind.step:g} s, {wind.spin_up:g} s",
        f"synthesise a wind that needs about {held / 2**30:.3g} GiB, above the limit of {MAX_RESULT_BYTES / 2**30:g} "
        f"GiB (geardiag.limits.MAX_RESULT_BYTES); allowed: {' or '.join(allowed) or 'a shorter duration_s'}")


def _too_large(case: Case, est: Estimate) -> ParameterError:
    """The error of a case above MAX_RESULT_BYTES, naming what drives its size and a value of it that fits.

    With kept sensors whose channels alone take it over the limit (the record at twice their
    rate and the channels themselves), their sample rate; otherwise the output rate. Either way
    the recorded time, on which the size is linear, and fewer channels are the alternatives.
    """
    sim, record = case.simulation, _record(case)
    budget = MAX_RESULT_BYTES / (8 * record.seconds)  # values per second of record the limit allows
    recorded = record.seconds
    what = (f"records about {est.bytes / 2**30:.3g} GiB over {recorded:g} s ({est.samples:.3g} samples per channel), "
            f"above the limit of {MAX_RESULT_BYTES / 2**30:g} GiB (geardiag.limits.MAX_RESULT_BYTES); allowed: ")
    others = (f", or a recorded time duration_s - discard_s <= {_below(recorded * MAX_RESULT_BYTES / est.bytes):.3g} s,"
              " or fewer channels in simulation.keep")
    if record.sensors and record.bytes(sim.output_rate, 0.0) <= MAX_RESULT_BYTES:
        floor = sim.output_rate * record.oversample  # the record's rate while the sensors' is below half of it
        if floor * record.columns + record.sensors * floor <= budget:  # fits with the sensors at floor / 2:
            rate = budget / (2 * record.columns + 2 * record.sensors)   # the record at twice their rate
        else:
            rate = (budget - floor * record.columns) / (2 * record.sensors)
        sensor = next(i for i, s in enumerate(case.sensors) if s.sample_rate == record.sensor_rate)
        return ParameterError(
            f"sensors[{sensor}].sample_rate_hz", record.sensor_rate,
            f"{what}sample_rate_hz <= {_below(rate):.3g} Hz (shared by the {record.sensors} kept sensor channels, "
            f"whose record is taken at twice it){others}")
    rate = _below((budget - 2 * record.sensors * record.sensor_rate) / (record.oversample * record.columns))
    if rate > 0 and record.bytes(rate, record.sensor_rate) <= MAX_RESULT_BYTES:
        return ParameterError("simulation.output_rate_hz", sim.output_rate,
                              f"{what}output_rate_hz <= {rate:.3g} Hz{others}")
    return ParameterError("simulation.output_rate_hz", sim.output_rate,  # no output rate fits at this sensor rate
                          f"{what}a lower output_rate_hz together with a lower sensors' sample_rate_hz{others}")


def check_load(case: Case, system: solve.LinearSystem) -> None:
    """Refuse a load under which a mesh's static deflection is not below its module (the teeth would pass).

    The static state K_mean x = f (:func:`geardiag.solve.static_state`) gives each mesh's
    deflection along its line of action, b_j . x [m]. A tooth stands one module (its addendum)
    above the pitch circle: a mesh compressed by a module or more would have its teeth pass
    through each other, so the model of contact over the rigid mesh position describes nothing
    there (at the built-in configurations' rated torques the deflections are at most 0.4 % of a
    module; this is a bound on meaning, not a strength check). The response is linear in the
    torque, so the largest torque allowed is T m / max(deflection).
    """
    torque = case.operating.input_torque
    if not torque:
        return
    gears, parts = case.drivetrain.gears(), {p.name: p for p in case.drivetrain.mesh_parts()}
    with np.errstate(over="ignore", invalid="ignore"):  # an absurd torque overflows the residual's norm
        deflection = np.abs(system.B @ solve.static_state(system))
    names = [p.name for p in case.drivetrain.mesh_parts()]
    for name, d in zip(names, deflection):
        module = gears[parts[name].first].module
        if module and not d < module:
            allowed = min(torque * gears[parts[n].first].module / x for n, x in zip(names, deflection) if x > 0)
            raise ParameterError(
                "operating.input_torque_nm", torque,
                f"deflects mesh {name} statically by {d:.3g} m, not less than its module {module * 1e3:g} mm (the "
                f"teeth would pass through each other); the model means something below about {allowed:.3g} N m")


def torque_limit(case: Case, model: TorsionalModel, system: solve.LinearSystem) -> tuple[float, str]:
    """The largest torque [N m, referred to the rotor] the meshes carry with meaning, and the mesh that sets it.

    :func:`check_load`'s bound for any torque: a torque through the drivetrain (the input
    torque on the rotor and the generator's that balances it) deflects each mesh statically in
    proportion, by b_j . x per N m (K_mean x = unit torque pair, :func:`geardiag.solve.static_state`);
    at a module's deflection the teeth would pass through each other. inf when no mesh deflects.
    """
    unit = np.zeros(system.n)
    unit[model.index("rotor")] = 1.0
    unit[model.index("generator")] = -1.0 / generator_ratio(model)
    per_nm = np.abs(system.B @ solve.static_state(dataclasses.replace(system, load=unit)))
    gears, parts = case.drivetrain.gears(), case.drivetrain.mesh_parts()
    limits = {p.name: gears[p.first].module / d for p, d in zip(parts, per_nm) if d > 0 and gears[p.first].module}
    if not limits:
        return math.inf, ""
    mesh = min(limits, key=limits.get)
    return float(limits[mesh]), mesh


def check_acceleration(case: Case, model: TorsionalModel, system: solve.LinearSystem, profile: OperatingProfile,
                       span: float, field: str = "operating.speed_profile") -> None:
    """Refuse a profile whose speed changes faster than the drivetrain can follow with a meaningful load.

    To follow the profile the drivetrain must accelerate as a rigid body, and the generator then
    takes T_in - 2 pi J_eq phi'' (referred to the rotor; phi'' [rev/s^2], J_eq = u^T M u,
    :func:`geardiag.operating.rigid.load_torques`), which the meshes carry. Between two samples
    the interpolated speed (continuously differentiable, :mod:`geardiag.operating.profile`)
    reaches the mean rate (f_i+1 - f_i) / (t_i+1 - t_i) somewhere (the mean value theorem), so
    that torque is needed at least once in each interval. It, and the profile's own input torque,
    must stay below :func:`torque_limit` (the teeth would otherwise pass through each other). The
    bound is on the load, not on the sampling: a step of speed is not followed in less time than
    the drivetrain's inertia allows, however the rows are spaced (kumar-roy-2022: 6.2e7 N m, so
    at most 2.3 Hz/s; a tenfold step in 1e-12 s asks for 7e19 N m). The samples checked are those
    within ``span`` [s] of the first, and the next one.
    """
    limit, mesh = torque_limit(case, model, system)
    t, f, torque = profile.time, profile.rotor_speed, profile.input_torque
    n = min(t.size, int(np.searchsorted(t, t[0] + span)) + 1)
    t, f, torque = t[:n], f[:n], torque[:n]
    inertia = equivalent_inertia(model)
    rate = np.diff(f) / np.diff(t)  # [Hz/s], the mean rate over each interval
    needed = np.abs(0.5 * (torque[1:] + torque[:-1]) - 2 * math.pi * inertia * rate)
    where = f"{field}: {Path(profile.source).name} at " if field.endswith("speed_profile") else f"{field}: at "
    if np.any(np.abs(torque) > limit):
        i = int(np.argmax(np.abs(torque) > limit))
        raise ParameterError(f"{where}t = {t[i] - t[0]:g} s, input_torque_nm", float(torque[i]),
                             f"deflects mesh {mesh} statically by more than its module (the teeth would pass through "
                             f"each other); the model means something below about {limit:.3g} N m")
    if not np.any(needed > limit):
        return
    i = int(np.argmax(needed > limit))
    spread = abs(f[i + 1] - f[i]) * 2 * math.pi * inertia / limit
    raise ParameterError(
        f"{where}t = {t[i + 1] - t[0]:g} s, rotor_speed_hz", float(f[i + 1]),
        f"changes from {f[i]:g} Hz in {t[i + 1] - t[i]:.3g} s ({rate[i]:.3g} Hz/s): following it the generator "
        f"needs {needed[i]:.3g} N m referred to the rotor (T_in - 2 pi J_eq phi'', J_eq = {inertia:.3g} kg m^2), which "
        f"would deflect mesh {mesh} statically by more than its module (the teeth would pass through each other; "
        f"the model means something below about {limit:.3g} N m): spread that change over about {spread:.3g} s or more")
