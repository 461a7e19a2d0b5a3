"""The drivetrain as one rigid body: its inertia, its speed in the wind, its torques in time.

Turning rigidly, every DOF moves at u_i times the rotor speed (u from the model's lever-arm
kinematics, :func:`geardiag.model.torsional.rigid_speeds`), so the kinetic energy is
J_eq omega^2 / 2 with J_eq = u^T M u and the generator's torque T_gen acts on the rotor as
u_gen T_gen. The rigid-body equation ([1], [2]) is

.. math:: J_{eq} \\dot\\omega = T_a(V, \\omega) - u_{gen} T_{gen}, \\qquad
          u_{gen} T_{gen} = k \\omega^2 \\;\\text{(region 2, [1])}

with the aerodynamic torque T_a and the region-2 law of :mod:`geardiag.operating.rotor`.
:func:`wind_profile` integrates it with the classical fourth-order Runge-Kutta method
([3]) on the coarse step of :class:`geardiag.params.Wind`, the wind synthesised at half
that step so each stage reads it at its own time.

Linearised about a region-2 equilibrium omega* = lambda* V / R, where dC_p/dlambda = 0,
dT_a/domega = -T_a / omega = -k omega*, so a small disturbance decays as
exp(-t / tau) with

.. math:: \\tau = \\frac{J_{eq}}{3 k \\omega_*}

(:func:`time_constant`; 10.8 s for the reference drivetrain at 0.3 Hz): the rotor speed
follows the wind low-passed at 1 / (2 pi tau), as on a real turbine.

References
----------
[1] Johnson KE, Pao LY, Balas MJ, Fingersh LJ (2006) Control of variable-speed wind
    turbines: standard and adaptive techniques for maximizing energy capture. IEEE
    Control Syst Mag 26(3):70-81 (the one-mass rotor model and the k omega^2 law).
[2] Jonkman J, Butterfield S, Musial W, Scott G (2009) Definition of a 5-MW reference
    wind turbine for offshore system development. NREL/TP-500-38060 (drivetrain inertia
    referred to the low-speed shaft through the gearbox ratio squared).
[3] Hairer E, Norsett SP, Wanner G (1993) Solving Ordinary Differential Equations I,
    2nd edn. Springer, Sec. II.1 (classical Runge-Kutta method of order 4).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from geardiag.errors import ParameterError
from geardiag.model.torsional import TorsionalModel, rigid_speeds
from geardiag.operating.profile import OperatingProfile, profile_state
from geardiag.operating.rotor import aerodynamic_torque, optimum, rated_rotor_speed, region2_gain
from geardiag.operating.wind import kaimal_length, synthesis_bytes, turbulent_wind
from geardiag.params import Wind

STEPS_PER_TIME_CONSTANT = 10
"""Fewest rigid-body steps per time constant tau of the rotor's speed. RK4's amplification of a
decay exp(-h / tau) per step is R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 at z = -h / tau, off
exp(z) by about |z|^5 / 120 (1e-7 at a tenth of tau), and |R(z)| > 1 beyond h = 2.785 tau: a
heavy wind rotor on a light drivetrain settles faster than the step, and the integration
diverges."""

WIND_RECORD = 600.0
"""Shortest wind record synthesised [s]: the ten-minute period of IEC 61400-1's turbulence statistics."""

__all__ = ["STEPS_PER_TIME_CONSTANT", "WIND_RECORD", "wind_bytes", "equivalent_inertia", "generator_ratio",
           "integrate_speed", "time_constant", "WindRun", "region2_law", "rotor_response", "wind_profile",
           "load_torques"]


def equivalent_inertia(model: TorsionalModel) -> float:
    """J_eq = u^T M u [kg m^2]: the drivetrain's inertia referred to the rotor in rigid rotation."""
    u = rigid_speeds(model)
    return float(u @ model.M @ u)


def generator_ratio(model: TorsionalModel) -> float:
    """u_gen: the generator's speed per rotor speed in rigid rotation (signed)."""
    return float(rigid_speeds(model)[model.index("generator")])


def integrate_speed(net_torque: Callable[[float, float], float], inertia: float, omega0: float, step: float,
                    steps: int) -> np.ndarray:
    """omega [rad/s] at t = 0, step, ..., steps x step of J d omega / dt = net_torque(t, omega).

    Classical Runge-Kutta of order 4 ([3]); exact for a torque polynomial in t of degree
    up to 3 that does not depend on omega (a constant torque gives the linear ramp
    omega0 + T t / J to rounding).
    """
    omega = np.empty(steps + 1)
    omega[0] = w = float(omega0)
    h = float(step)
    for i in range(steps):
        t = i * h
        k1 = net_torque(t, w) / inertia
        k2 = net_torque(t + 0.5 * h, w + 0.5 * h * k1) / inertia
        k3 = net_torque(t + 0.5 * h, w + 0.5 * h * k2) / inertia
        k4 = net_torque(t + h, w + h * k3) / inertia
        w = w + h * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0  # [3]
        omega[i + 1] = w
    return omega


def time_constant(inertia: float, gain: float, omega: float) -> float:
    """tau = J_eq / (3 k omega) [s] of a region-2 equilibrium at ``omega`` [rad/s] (module docstring)."""
    return inertia / (3.0 * gain * omega)


@dataclass(frozen=True, slots=True, eq=False)
class WindRun:
    """The rotor's response to a wind: time [s], wind [m/s], speed [rad/s], aerodynamic torque [N m]."""

    time: np.ndarray
    wind_speed: np.ndarray
    rotor_speed: np.ndarray
    aerodynamic_torque: np.ndarray
    gain: float
    tip_speed_ratio: float
    rated_speed: float


def region2_law(wind: Wind) -> tuple[float, float]:
    """(lambda_opt, k [N m s^2]): the optimum tip-speed ratio of ``wind``'s rotor and its region-2 gain ([1])."""
    tsr, cp_max = optimum(wind.power_coefficient, wind.pitch)
    return tsr, region2_gain(wind.rotor_radius, wind.air_density, cp_max, tsr)


def rotor_response(wind_speed, wind: Wind, inertia: float, omega0: float) -> WindRun:
    """Rotor speed driven by ``wind_speed`` [m/s], sampled at half steps ``wind.step / 2``.

    Integrates the rigid-body equation (module docstring) from ``omega0`` [rad/s] with
    the rotor of ``wind`` (radius, density, pitch, C_p curve) and the region-2 gain of
    its C_p maximum; the result is on the whole steps (every second wind sample).
    Raises :class:`ParameterError` when the rotor reaches rated speed (region 2 ends
    there; region-3 pitch control is not modelled) or stops.
    """
    v = np.asarray(wind_speed, dtype=float)
    steps = (v.size - 1) // 2
    h = wind.step
    tsr, k = region2_law(wind)
    half = np.arange(v.size) * 0.5 * h

    def net(t: float, w: float) -> float:
        j = int(round(t / (0.5 * h)))  # RK4 evaluates only at whole and half steps
        ta = aerodynamic_torque(v[j], w, wind.rotor_radius, wind.air_density, wind.pitch, wind.power_coefficient)
        return float(ta) - k * w * w  # [1]: u_gen T_gen = k omega^2

    omega = integrate_speed(net, inertia, omega0, h, steps)
    rated = rated_rotor_speed(wind.rated_power, k)
    if np.any(omega >= rated) or np.any(omega <= 0):
        i = int(np.flatnonzero((omega >= rated) | (omega <= 0))[0])
        raise ParameterError("operating.wind.mean_speed_m_per_s", wind.mean_speed,
                             f"drives the rotor to {omega[i] / (2 * math.pi):.4g} Hz at t = {i * h:.4g} s, outside "
                             f"region 2 (0 to the rated rotor speed {rated / (2 * math.pi):.4g} Hz of "
                             f"{wind.rated_power / 1e3:g} kW); lower the mean speed or the turbulence intensity")
    vs = v[::2][: steps + 1]
    torque = aerodynamic_torque(vs, omega, wind.rotor_radius, wind.air_density, wind.pitch, wind.power_coefficient)
    return WindRun(half[::2][: steps + 1], vs, omega, np.asarray(torque, dtype=float), k, tsr, rated)


def _wind_record(wind: Wind, duration: float) -> tuple[int, float]:
    """The rigid-body steps of a run of ``duration`` [s] after the spin-up, and the wind record synthesised [s]."""
    steps = int(math.ceil((wind.spin_up + duration) / wind.step - 1e-9))
    return steps, max(WIND_RECORD, (2 * steps + 1) * 0.5 * wind.step)


def wind_bytes(wind: Wind, duration: float) -> float:
    """Peak bytes :func:`wind_profile` holds synthesising ``wind`` for a run of ``duration`` [s] (nothing is built)."""
    return synthesis_bytes(_wind_record(wind, duration)[1], 0.5 * wind.step)


def wind_profile(wind: Wind, inertia: float, duration: float, rng: np.random.Generator) -> OperatingProfile:
    """The operating profile a synthetic ``wind`` gives a drivetrain of inertia ``inertia`` [kg m^2].

    The turbulent wind (:func:`geardiag.operating.wind.turbulent_wind`, phases from
    ``rng``) is synthesised over at least :data:`WIND_RECORD` (IEC 61400-1's ten-minute
    period, so the slow turbulence has its own harmonics instead of all falling into the
    lowest one of a short record) and its first ``wind.spin_up + duration`` [s] drive the
    rotor. The rotor starts at the region-2 equilibrium of the mean wind,
    lambda_opt V_mean / R, and the spin-up is discarded, so the profile (time from 0,
    ``duration`` [s]) starts on the wind's own trajectory. Speed in Hz, input torque the
    aerodynamic torque [N m].
    """
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise ParameterError("duration", duration, "must be a finite number of seconds > 0")
    tsr, k = region2_law(wind)
    rated = rated_rotor_speed(wind.rated_power, k)
    if tsr * wind.mean_speed / wind.rotor_radius >= rated:  # before the step, which scales with the speed
        raise ParameterError("operating.wind.mean_speed_m_per_s", wind.mean_speed,
                             f"puts the rotor's region-2 equilibrium above its rated speed "
                             f"{rated / (2 * math.pi):.4g} Hz ({wind.rated_power / 1e3:g} kW); region 2 (modelled; "
                             f"region 3's pitch control is not) needs a mean speed below "
                             f"{math.floor(rated * wind.rotor_radius / tsr * 1000) / 1000:g} m/s")  # rounded down
    tau = time_constant(inertia, k, tsr * wind.mean_speed / wind.rotor_radius)
    if wind.step > tau / STEPS_PER_TIME_CONSTANT:
        raise ParameterError("operating.wind.step_s", wind.step,
                             f"is too coarse for this drivetrain: its rotor speed settles with the time constant "
                             f"J_eq / (3 k omega) = {tau:.3g} s (J_eq {inertia:.4g} kg m^2 under a rotor of radius "
                             f"{wind.rotor_radius:g} m), so the step must be at most "
                             f"{tau / STEPS_PER_TIME_CONSTANT:.3g} s; or give the rotor that drives it")
    steps, record = _wind_record(wind, duration)
    v = turbulent_wind(wind.mean_speed, wind.turbulence_intensity, kaimal_length(wind.hub_height), record,
                       0.5 * wind.step, rng, rotor_radius=wind.rotor_radius)[: 2 * steps + 1]
    run = rotor_response(v, wind, inertia, tsr * wind.mean_speed / wind.rotor_radius)
    first = int(round(wind.spin_up / wind.step))
    time = run.time[first:] - run.time[first]
    return OperatingProfile(time, run.rotor_speed[first:] / (2 * math.pi), run.aerodynamic_torque[first:],
                            source=f"wind {wind.mean_speed:g} m/s, turbulence intensity {wind.turbulence_intensity:g}, "
                                   f"seed {wind.seed}")


def load_torques(profile: OperatingProfile, t, inertia: float, ratio: float) -> tuple[np.ndarray, np.ndarray]:
    """(T_in, T_gen) [N m] at times ``t`` [s]: the rotor's torque and the generator's that balances it.

    .. math:: T_{gen} = \\frac{T_{in} - 2 \\pi J_{eq} \\ddot\\phi}{u_{gen}}

    with phi'' [rev/s^2] the profile's acceleration: the generator torque for which the
    drivetrain follows the profile as a rigid body (module docstring). At constant speed
    it is T_in / u_gen, today's load. The load vector of the torsional model is
    T_in on ``rotor`` and -T_gen on ``generator``.
    """
    state = profile_state(profile, t)
    return state.torque, (state.torque - 2 * math.pi * inertia * state.acceleration) / ratio
