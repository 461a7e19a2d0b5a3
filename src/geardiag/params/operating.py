"""Where the drivetrain runs: the nominal operating point and, optionally, how it varies in time.

:class:`OperatingPoint` (nominal rotor speed and input torque, with an optional speed
profile or synthetic :class:`Wind`), and the rotor's :class:`PowerCoefficient`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from geardiag.params.fields import DEG, _check, _finite, _key, _non_negative, _positive

__all__ = ["PowerCoefficient", "Wind", "OperatingPoint", "TORQUE_LAWS", "REFERENCE_ROTOR_HZ", "REFERENCE_TORQUE_NM",
           "SCALED_FIELDS"]

REFERENCE_ROTOR_HZ = 0.3
"""Rotor speed [Hz] of the nominal point the :class:`Wind` defaults are scaled to (kumar-roy-2022)."""
REFERENCE_TORQUE_NM = 250e3
"""Input torque [N m] of that nominal point."""
SCALED_FIELDS = ("mean_speed", "hub_height", "rotor_radius", "rated_power")
"""The :class:`Wind` fields :meth:`Wind.scaled_to` sizes to a drivetrain's nominal point."""

TORQUE_LAWS = ("speed-squared", "constant")
"""How the input torque follows the speed where a record's speed varies and its torque is not
measured (:attr:`OperatingPoint.torque_law`)."""


@dataclass(frozen=True, slots=True)
class PowerCoefficient:
    """Rotor power coefficient C_p(lambda, beta) in the analytic form of Heier (1998).

    .. math::
        C_p = c_1 \\left(\\frac{c_2}{\\lambda_i} - c_3 \\beta - c_4\\right) e^{-c_5/\\lambda_i} + c_6 \\lambda,
        \\qquad \\frac{1}{\\lambda_i} = \\frac{1}{\\lambda + c_7 \\beta} - \\frac{c_8}{\\beta^3 + 1}

    with the tip-speed ratio lambda and the blade pitch beta in degrees, as the formula is
    written. The defaults are the coefficients the MathWorks *Wind Turbine* block documents
    for this form, citing Heier (1998): c1..c6 = 0.5176, 116, 0.4, 5, 21, 0.0068,
    c7 = 0.08, c8 = 0.035. With them C_p peaks at 0.4800 for lambda = 8.100 at beta = 0
    (computed, :func:`geardiag.operating.rotor.optimum`).

    References
    ----------
    Heier S (1998) Grid Integration of Wind Energy Conversion Systems. Wiley.
    MathWorks, Simscape Electrical: Wind Turbine block (Specialized Power Systems), the
    C_p(lambda, beta) equation and its coefficients.
    """

    c1: float = field(default=0.5176, metadata=_key("c1"))
    c2: float = field(default=116.0, metadata=_key("c2"))
    c3: float = field(default=0.4, metadata=_key("c3"))
    c4: float = field(default=5.0, metadata=_key("c4"))
    c5: float = field(default=21.0, metadata=_key("c5"))
    c6: float = field(default=0.0068, metadata=_key("c6"))
    c7: float = field(default=0.08, metadata=_key("c7"))
    c8: float = field(default=0.035, metadata=_key("c8"))

    def __post_init__(self):
        for name in ("c1", "c2", "c5"):
            _positive(self, name)
        for name in ("c3", "c4", "c6", "c7", "c8"):
            _non_negative(self, name)


@dataclass(frozen=True, slots=True)
class Wind:
    """A synthetic turbulent wind and the rotor it drives below rated (region 2).

    The hub-height longitudinal wind is the mean ``mean_speed`` plus turbulence of
    standard deviation ``turbulence_intensity * mean_speed`` with the Kaimal spectrum of
    IEC 61400-1 Ed. 3 (length scale from ``hub_height``), synthesised from ``seed``
    (:mod:`geardiag.operating.wind`). The rotor of radius ``rotor_radius`` feels it averaged
    over its disc (the IEC coherence: the rotor-effective wind, whose fluctuation above about
    V / (12 R) is a small part of the point's) and turns it into torque through
    ``power_coefficient`` at fixed ``pitch``; the generator torque follows
    the region-2 law T = k omega^2, and the drivetrain's rigid-body equation, integrated
    with the step ``step`` after a ``spin_up`` that is discarded, gives the rotor speed
    (:mod:`geardiag.operating.rigid`). ``rated_power`` bounds region 2: the rated rotor
    speed is (P_rated / k)^(1/3); a run that reaches it is refused (no region-3 pitch
    control is modelled).

    Defaults, scaled to the reference drivetrain (rotor inertia 4.18e6 kg m^2, 0.3 Hz,
    250 kN m): the rotor radius 33.2 m is the one whose region-2 steady state at
    0.3 Hz delivers 250 kN m, R = (T lambda_opt^3 / (rho pi C_p,max omega^2 / 2))^(1/5)
    with the default C_p curve (C_p,max = 0.4800 at lambda_opt = 8.100) and rho =
    1.225 kg/m^3 (ISO standard atmosphere at sea level); the mean wind 7.7 m/s gives
    omega = lambda_opt V / R = 0.299 Hz there. Rated power 1 MW puts rated rotor speed at
    0.386 Hz (region 2 ends at 9.9 m/s), 29 % above 0.3 Hz; a 66 m, 1 MW rotor turning at
    18 rpm (tip speed 63 m/s) is an ordinary machine of that class. Hub height 70 m (about
    two rotor radii), at or above 60 m, where IEC 61400-1 fixes Lambda_1 = 42 m. Turbulence
    intensity 0.15: inside 0.1-0.2 of issue 14, below the IEC class C normal turbulence at
    7.7 m/s (0.12 (0.75 V + 5.6) / V = 0.177). Step 0.05 s: 200 steps per rotor time
    constant J / (3 k omega) = 10.8 s of the reference; spin-up 60 s, 5.5 time constants.
    """

    mean_speed: float = field(default=7.7, metadata=_key("mean_speed", "mean_speed_m_per_s", unit="m/s"))
    turbulence_intensity: float = field(default=0.15, metadata=_key("turbulence_intensity"))
    hub_height: float = field(default=70.0, metadata=_key("hub_height", "hub_height_m", unit="m"))
    rotor_radius: float = field(default=33.2, metadata=_key("rotor_radius", "rotor_radius_m", unit="m"))
    air_density: float = field(default=1.225, metadata=_key("air_density", "air_density_kg_m3", unit="kg/m^3"))
    rated_power: float = field(default=1.0e6, metadata=_key("rated_power", "rated_power_kw", 1e3, "kW"))
    pitch: float = field(default=0.0, metadata=_key("pitch", "pitch_deg", DEG, "deg"))
    power_coefficient: PowerCoefficient = field(default_factory=PowerCoefficient,
                                                metadata=_key("power_coefficient"))
    seed: int = field(default=0, metadata=_key("seed"))
    step: float = field(default=0.05, metadata=_key("step", "step_s", unit="s"))
    spin_up: float = field(default=60.0, metadata=_key("spin_up", "spin_up_s", unit="s"))

    @classmethod
    def scaled_to(cls, rotor_speed: float, input_torque: float | None, **fields) -> Wind:
        """The default rotor scaled to a drivetrain's nominal point (``rotor_speed`` [Hz], ``input_torque`` [N m]).

        The defaults describe a rotor for the reference's nominal point (class docstring).
        Another drivetrain gets the rotor of the same proportions for its own point: the
        same C_p curve and air density, the nominal point the region-2 steady state, so the
        gain k = T / omega^2 fixes the radius through k ~ R^5 (R = R_ref (k / k_ref)^(1/5));
        the hub height scales with R, rated rotor speed with the nominal speed (rated
        power P_ref T omega / (T_ref omega_ref), since k omega^3 = T omega), and the mean
        wind with omega R (the wind whose steady state is the nominal speed, up to the
        default's rounding), each to 6 significant digits (a radius to the millimetre; a
        stored case reads back the same). The reference's own point gives the defaults.
        ``fields`` override any of them; an unknown torque (None) leaves the defaults.
        """
        if input_torque is None:
            return cls(**fields)
        base = cls()
        speed = rotor_speed / REFERENCE_ROTOR_HZ
        size = (input_torque / REFERENCE_TORQUE_NM / speed**2) ** 0.2  # R / R_ref from k ~ R^5
        sizes = (base.mean_speed * speed * size, base.hub_height * size, base.rotor_radius * size,
                 base.rated_power * input_torque * speed / REFERENCE_TORQUE_NM)  # in SCALED_FIELDS' order
        return cls(**{**{k: float(f"{v:.6g}") for k, v in zip(SCALED_FIELDS, sizes)}, **fields})

    def __post_init__(self):
        _positive(self, "mean_speed", unit=" m/s")
        ti = self.turbulence_intensity
        _check(self, "turbulence_intensity", _finite(ti) and 0 <= ti <= 0.5,
               "must be in [0, 0.5] (the standard deviation of the wind over its mean)")
        _positive(self, "hub_height", "rotor_radius", "air_density", "rated_power")
        _check(self, "hub_height", self.hub_height > self.rotor_radius,
               f"must exceed the rotor radius ({self.rotor_radius} m) so the blades clear the ground")
        _check(self, "pitch", _finite(self.pitch) and -10 * DEG <= self.pitch <= 45 * DEG,
               "must be between -10 and 45 degrees")
        _check(self, "seed", isinstance(self.seed, int) and not isinstance(self.seed, bool) and self.seed >= 0,
               "must be an integer >= 0")
        _check(self, "step", _finite(self.step) and 0 < self.step <= 1.0,
               "must be in (0, 1] s: the rigid-body step; the wind is synthesised up to 1 / step Hz")
        _non_negative(self, "spin_up")


@dataclass(frozen=True, slots=True)
class OperatingPoint:
    """Where the drivetrain runs: the nominal point and, optionally, how it varies in time.

    ``rotor_speed`` (= carrier speed) and ``input_torque`` (what the rotor delivers) are
    the nominal operating point: the characteristic frequencies, the diagnosis's model
    grid and a constant-speed simulation use them. Operation that varies in time is
    either ``speed_profile``, a CSV file of ``time_s``, ``rotor_speed_hz``,
    ``input_torque_nm`` (:func:`geardiag.io.profile.read_profile`; a relative path is
    taken as the reader is given it), or ``wind``, a synthetic wind driving the rotor
    (:class:`Wind`); at most one of them. ``input_torque`` None: not known (a baseline
    comparison needs only the speed; the torsional model refuses it).

    ``torque_law`` is how the input torque follows the speed of a machine whose record shows
    only its speed: the model grid that follows a varying-speed record gives its cases that
    torque (:func:`geardiag.diagnose.grid.record_profile`). ``"speed-squared"`` (the default),
    T0 (f / f_mean)^2 about ``input_torque`` T0 at the record's mean speed f_mean: a generator
    below rated, a fan or a pump; ``"constant"``, T0 throughout: a rig's brake or a load held at
    constant torque. A case with an ``[operating.wind]`` table has a rotor whose torque follows
    from its wind and the region-2 generator, so only the default is accepted with one.
    """

    rotor_speed: float = field(metadata=_key("rotor_speed", "rotor_speed_hz", unit="Hz"))
    input_torque: float | None = field(default=None, metadata=_key("input_torque", "input_torque_nm", unit="N m"))
    speed_profile: str | None = field(default=None, metadata=_key("speed_profile"))
    wind: Wind | None = field(default=None, metadata=_key("wind"))
    torque_law: str = field(default="speed-squared", metadata=_key("torque_law"))

    def __post_init__(self):
        _positive(self, "rotor_speed")
        _check(self, "input_torque", self.input_torque is None or (_finite(self.input_torque) and self.input_torque >= 0),
               "must be >= 0 N m, or omitted (not known: kinematics only, no model)")
        _check(self, "speed_profile",
               self.speed_profile is None or (isinstance(self.speed_profile, str) and self.speed_profile.strip() != ""),
               "must be omitted or the path of a CSV file (time_s, rotor_speed_hz, input_torque_nm)")
        _check(self, "speed_profile", self.wind is None or self.speed_profile is None,
               "cannot be given together with an [operating.wind] table: the operation follows one of them")
        _check(self, "torque_law", self.torque_law in TORQUE_LAWS,
               f"must be one of {', '.join(map(repr, TORQUE_LAWS))} (how the input torque follows the speed)")
        _check(self, "torque_law", self.wind is None or self.torque_law == TORQUE_LAWS[0],
               f"must be omitted or {TORQUE_LAWS[0]!r} with an [operating.wind] table: the rotor's torque follows "
               "its wind and the region-2 generator")
