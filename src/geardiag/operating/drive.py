"""An operating profile as the solver's clock and time-varying load (variable-speed simulation).

The torsional model's coordinates x are deviations from the rigid rotation
theta_rigid = u phi(t), u the rigid-body speeds per unit rotor speed
(:func:`geardiag.model.torsional.rigid_speeds`), phi the rotor angle of the profile
[rad]. Since every mesh and shaft is undeflected by u (K u = 0 for the meshes and shafts),
theta = u phi + x in M theta'' + C x' + K(t) x = f(t) gives

.. math::
    M \\ddot x + C \\dot x + K(t) x = T_{in}(t)\\, e_{rotor} - T_{gen}(t)\\, e_{gen} - M u\\, \\ddot\\phi(t)

the last term the inertial load of the rigid-body acceleration. With the generator torque
of :func:`geardiag.operating.rigid.load_torques` (T_gen = (T_in - J_eq phi'') / u_gen,
J_eq = u^T M u) the load does no work on the rigid-body motion, u . f = 0: the rigid mode
is not driven and x stays a deflection. As at constant speed, damping, bearings and
shafts act on the deviation x only (the model's convention; the rigid rotation does not
load them).

The mesh stiffness is read at the rigid-body mesh angle: table j at
phase_j + rate_j tau(t), with tau = phi / (2 pi Omega_nominal) the nominal-equivalent
time and rate_j the table's rate at the nominal speed (:mod:`geardiag.solve.clock`); the
elastic deflection (micro-radians against a tooth pitch of ~0.1 rad) is neglected in the
mesh angle, as it is at constant speed.

The clock's knots are the profile sampled every ``KNOT_STEP`` (1 ms; the speed is the
profile's PCHIP interpolant, :mod:`geardiag.operating.profile`); between knots the solver
takes the speed and the torques linear, tau their exact integral (the trapezoidal rule on
the knots): against the profile's own angle the error is second order in the knot step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from geardiag.errors import ParameterError
from geardiag.model.torsional import TorsionalModel, rigid_speeds
from geardiag.operating.profile import OperatingProfile, profile_state
from geardiag.operating.rigid import equivalent_inertia, generator_ratio, load_torques
from geardiag.solve.clock import Clock

__all__ = ["KNOT_STEP", "Drive", "drive"]

KNOT_STEP = 1e-3
"""Largest knot spacing of the clock [s]: the profile sampled every millisecond."""


@dataclass(frozen=True, slots=True, eq=False)
class Drive:
    """A profile over one run: the solver's ``clock``, the load at t = 0 (``load0``), the rotor speed at the knots.

    ``time`` [s] the knots from the run's start (the profile's first sample is t = 0),
    ``rotor_speed`` [Hz] there; ``load0`` [N m] is f(0) (the clock's gains are the
    changes from it, so a static start solves K x = f(0)); ``braking`` [N m] is the
    generator's torque referred to the rotor, u_gen T_gen = T_in - J_eq phi'', at the knots:
    negative where the profile accelerates faster than the rotor's torque can (the generator
    motors the drivetrain and the meshes are loaded on their back flanks).
    """

    clock: Clock
    load0: np.ndarray
    time: np.ndarray
    rotor_speed: np.ndarray
    source: str
    braking: np.ndarray

    @property
    def steady(self) -> bool:
        """True when the speed is the nominal one and the load constant throughout: no clock is needed."""
        return bool(np.all(self.clock.rate == 1.0) and not np.any(self.clock.gains))

    def rotor_angle(self, nominal_speed: float, t) -> np.ndarray:
        """phi(t) [rad] as the solver sees it: 2 pi Omega_nominal tau(t)."""
        return 2 * math.pi * nominal_speed * self.clock.time(t)


def drive(profile: OperatingProfile, model: TorsionalModel, nominal_speed: float, duration: float,
          field: str = "operating.speed_profile", knot_step: float = KNOT_STEP, overrun: float = 0.0) -> Drive:
    """The clock and load of ``profile`` for a run of ``duration`` [s] at nominal rotor speed ``nominal_speed`` [Hz].

    Load vectors (module docstring): the rotor's unit torque (gain T_in), the generator's
    (gain -T_gen) and -M u (gain phi'' [rad/s^2]); the speed ratio is the profile's speed over
    ``nominal_speed``. ParameterError naming ``field`` for a profile shorter than ``duration``.
    The clock runs ``overrun`` [s] further (the output filter's margin past the record's end,
    :func:`geardiag.pipeline.simulate`), at the profile's state there or, past its end, at its
    last.
    """
    if profile.duration < duration * (1 - 1e-12):
        raise ParameterError(field, profile.source or "(profile)",
                             f"covers {profile.duration:g} s, shorter than the simulated duration {duration:g} s "
                             "(simulation.duration_s): give a longer profile or a shorter run")
    knots = max(1, math.ceil(duration / knot_step - 1e-9))
    step = duration / knots
    past = math.ceil(overrun / step - 1e-9) if overrun > 0 else 0  # knots past the run, at the same spacing
    t = np.arange(knots + past + 1) * step
    t[knots] = duration
    state = profile_state(profile, profile.time[0] + np.minimum(t, profile.duration))
    u = rigid_speeds(model)
    torque_in, torque_gen = load_torques(profile, state.time, equivalent_inertia(model), generator_ratio(model))
    vectors = np.zeros((3, len(model.dofs)))
    vectors[0, model.index("rotor")] = 1.0
    vectors[1, model.index("generator")] = 1.0
    vectors[2] = -(model.M @ u)
    gains = np.vstack([torque_in, -torque_gen, 2 * math.pi * state.acceleration])
    load0 = gains[:, 0] @ vectors
    clock = Clock(step, state.speed / nominal_speed, gains - gains[:, :1], vectors)
    return Drive(clock, load0, t, np.asarray(state.speed, dtype=float), profile.source,
                 np.asarray(torque_gen, dtype=float) * generator_ratio(model))
