"""One simulation case: its tooth faults, how the stiffness is computed, how to solve, its sensors.

:class:`Case` holds the :class:`~geardiag.params.drivetrain.Drivetrain` and everything else
one run needs; its faults are checked against the drivetrain (the gear must exist, the
tooth must be one of its teeth), and so are its sensors
(:func:`~geardiag.params.sensors.check_sensors`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Literal

from geardiag.errors import ParameterError
from geardiag.geometry.tooth import DEFAULT_ROOT_CLAMP, ROOT_CLAMPS
from geardiag.params.drivetrain import Drivetrain
from geardiag.params.fields import DEG, _check, _finite, _key, _non_negative, _positive, _summary
from geardiag.params.operating import OperatingPoint
from geardiag.params.sensors import Sensor, check_sensors

__all__ = ["Crack", "Fault", "StiffnessOptions", "Damping", "Simulation", "Case", "FAULT_KINDS",
           "METHODS", "INITIAL_CONDITIONS", "OUTPUT_VARIABLES"]

METHODS = ("houbolt", "newmark", "fox-goodwin")
INITIAL_CONDITIONS = ("rest", "static")
OUTPUT_VARIABLES = ("displacement", "velocity", "contact_force", "mesh_stiffness", "acceleration", "tacho")
FAULT_KINDS = ("crack", "spall", "missing")

CRACK_LEVEL_RULE = ("must be in [0, 1]: the crack depth as a fraction of the depth that reaches the tooth centre line "
                    "(0.1 = 10 %); a deeper crack would pass the centre line, which this model does not describe")


@dataclass(frozen=True, slots=True)
class Crack:
    """A straight root crack in one tooth, as the tooth-level stiffness takes it.

    A case describes its faults with :class:`Fault` (``Fault(gear, "crack", level)``);
    this class is what :func:`geardiag.stiffness.mesh.mesh_table` takes today.

    ``level`` is the crack depth as a fraction of the largest depth this model admits,
    the depth at which the crack tip reaches the tooth's centre line (0 = healthy, 1 = to
    the centre line); the paper's 10 % and 30 % are 0.1 and 0.3. ``angle`` is the angle
    between the crack and the tooth centre line, ``tooth`` the index of the cracked sun
    tooth (tooth 0 meets planet 1 first). The geometry is built in
    :mod:`geardiag.geometry.crack`, which documents and cites the definition.
    """

    level: float = field(metadata=_key("level"))
    angle: float = field(default=70 * DEG, metadata=_key("angle", "angle_deg", DEG, "deg"))
    tooth: int = field(default=0, metadata=_key("tooth"))

    def __post_init__(self):
        _check(
            self,
            "level",
            _finite(self.level) and 0.0 <= self.level <= 1.0,
            CRACK_LEVEL_RULE,
        )
        _check(self, "angle", _finite(self.angle) and 0 < self.angle < 90 * DEG, "must be between 0 and 90 degrees")
        _check(self, "tooth", isinstance(self.tooth, int) and self.tooth >= 0, "must be an integer >= 0")


@dataclass(frozen=True, slots=True)
class Fault:
    """A local fault on one tooth of one gear.

    ``gear`` names a gear of the drivetrain (``sun``, ``planet_2``, ``ring``, ``gear3``;
    ``sun1``, ``planet2_1``, ... with several planetary stages), ``tooth`` the faulty
    tooth's index on it: tooth 0 of the sun meets planet 1 first, tooth 0 of planet i
    meets sun tooth 0, tooth 0 of the ring meets planet 1 first, tooth 0 of a wheel meets
    tooth 0 of its pinion (:mod:`geardiag.stiffness.phasing`). ``severity`` by ``kind``:

    - ``"crack"``: a straight root crack, the crack level q / q_max in [0, 1] (the depth as
      a fraction of the depth at which the tip reaches the tooth centre line; 0.1 = the
      paper's 10 %); ``angle`` between the crack and the tooth centre line
      (:mod:`geardiag.geometry.crack`).
    - ``"spall"``: a spall or pit on the loaded flank, the fraction of the face width lost
      over the spall in (0, 1]; ``length`` its extent along the path of contact and
      ``position`` where its centre lies on it, both as fractions of the path of contact
      (0 = start of contact, 1 = end); either omitted takes the spall model's default
      (:func:`geardiag.geometry.faults.tooth_fault`: 0.3 and 0.5).
    - ``"missing"``: a broken tooth, the fraction of the face width broken off in (0, 1]
      (1 = the whole tooth is gone and carries no load).
    """

    gear: str = field(metadata=_key("gear"))
    kind: Literal["crack", "spall", "missing"] = field(metadata=_key("kind"))
    severity: float = field(metadata=_key("severity"))
    tooth: int = field(default=0, metadata=_key("tooth"))
    angle: float = field(default=70 * DEG, metadata=_key("angle", "angle_deg", DEG, "deg"))
    length: float | None = field(default=None, metadata=_key("length"))
    position: float | None = field(default=None, metadata=_key("position"))

    def __post_init__(self):
        _check(self, "gear", isinstance(self.gear, str) and self.gear.strip() != "",
               "must name a gear of the drivetrain, e.g. 'sun', 'planet_1', 'ring', 'gear3'")
        _check(self, "kind", self.kind in FAULT_KINDS, f"must be one of {', '.join(FAULT_KINDS)}")
        ok = _finite(self.severity)
        if self.kind == "crack":
            _check(self, "severity", ok and 0.0 <= self.severity <= 1.0, CRACK_LEVEL_RULE)
        else:
            lost = "over the spall" if self.kind == "spall" else "broken off (1 = the whole tooth is gone)"
            _check(self, "severity", ok and 0.0 < self.severity <= 1.0,
                   f"must be in (0, 1]: the fraction of the face width {lost}")
        _check(self, "tooth", isinstance(self.tooth, int) and not isinstance(self.tooth, bool) and self.tooth >= 0,
               "must be an integer >= 0")
        _check(self, "angle", _finite(self.angle) and 0 < self.angle < 90 * DEG, "must be between 0 and 90 degrees")
        for name in ("length", "position"):
            if getattr(self, name) is not None and self.kind != "spall":
                _check(self, name, False, f"applies to a spall only; omit it for a {self.kind}")
        _check(self, "length", self.length is None or (_finite(self.length) and 0 < self.length <= 1),
               "must be omitted or in (0, 1]: a fraction of the path of contact")
        _check(self, "position", self.position is None or (_finite(self.position) and 0 <= self.position <= 1),
               "must be omitted or in [0, 1] (0 = start of contact, 1 = end)")

    @property
    def label(self) -> str:
        """``"sun crack 30 % (tooth 0)"``: the fault in words."""
        return f"{self.gear} {self.kind} {self.severity:.0%} (tooth {self.tooth})"


@dataclass(frozen=True, slots=True)
class StiffnessOptions:
    """How the time-varying mesh stiffness is computed.

    ``scale_to_mean``: multiply each mesh's computed TVMS so its mean equals the mean
    stiffness the drivetrain gives for that mesh (Table 2 of the paper); meshes with no
    given mean are left as computed. ``fillet_foundation`` adds the Sainsot et al. (2004)
    foundation compliance, which the paper leaves out. ``root_clamp`` says where each
    tooth's beam is clamped: ``"centre_line"`` (default: at the root circle on the tooth's
    centre line) or ``"flank_root"`` (at the chord through the points where the flanks meet
    the root circle, the Liang et al. 2014 / Chen & Shao 2011 school); both conventions and
    their sources are in :mod:`geardiag.geometry.tooth`. ``contact_loss`` (default on): a
    mesh whose deflection would give a negative (tensile) force carries none, the teeth
    separate (:mod:`geardiag.solve.system`); off, the mesh is a linear spring in tension
    too, as in the paper.
    """

    fillet_foundation: bool = field(default=False, metadata=_key("fillet_foundation"))
    scale_to_mean: bool = field(default=False, metadata=_key("scale_to_mean"))
    points_per_cycle: int = field(default=360, metadata=_key("points_per_cycle"))
    root_clamp: Literal["centre_line", "flank_root"] = field(default=DEFAULT_ROOT_CLAMP, metadata=_key("root_clamp"))
    contact_loss: bool = field(default=True, metadata=_key("contact_loss"))

    def __post_init__(self):
        _check(self, "fillet_foundation", isinstance(self.fillet_foundation, bool), "must be true or false")
        _check(self, "contact_loss", isinstance(self.contact_loss, bool), "must be true or false")
        _check(self, "scale_to_mean", isinstance(self.scale_to_mean, bool), "must be true or false")
        _check(
            self,
            "points_per_cycle",
            isinstance(self.points_per_cycle, int) and 32 <= self.points_per_cycle <= 100_000,
            "must be an integer from 32 to 100000",
        )
        _check(self, "root_clamp", self.root_clamp in ROOT_CLAMPS,
               f"must be one of {', '.join(map(repr, ROOT_CLAMPS))} (where the tooth beam is clamped)")


@dataclass(frozen=True, slots=True)
class Damping:
    """Optional viscous damping; the paper has none.

    C = alpha M + beta K_mean + sum_j c_j b_j b_j^T, with the mesh damping
    c_j = 2 zeta sqrt(k_j m_j), k_j the mean stiffness of mesh j and m_j its equivalent
    mass along the line of action (Kahraman & Singh 1991 style).
    """

    mass_proportional: float = field(default=0.0, metadata=_key("mass_proportional", "mass_proportional_per_s"))
    stiffness_proportional: float = field(
        default=0.0, metadata=_key("stiffness_proportional", "stiffness_proportional_s")
    )
    mesh_ratio: float = field(default=0.0, metadata=_key("mesh_ratio"))

    def __post_init__(self):
        _non_negative(self, "mass_proportional", "stiffness_proportional", "mesh_ratio")
        _check(self, "mesh_ratio", self.mesh_ratio < 1.0, "must be below 1 (a damping ratio)")


@dataclass(frozen=True, slots=True)
class Simulation:
    """Time integration settings.

    ``anti_alias``: low-pass the recorded response before it is sampled at
    ``output_rate``, as a data acquisition system does (the state is recorded at four
    times the output rate and decimated by a linear-phase FIR filter); false samples the
    state directly, so content above output_rate / 2 (the kHz mesh modes, high mesh
    harmonics) folds into the analysed band.
    """

    duration: float = field(default=10.0, metadata=_key("duration", "duration_s", unit="s"))
    # docs/simulation.md, per-mesh accuracy: every mesh of the output within 0.5 % of a converged reference
    dt: float = field(default=5e-6, metadata=_key("dt", "dt_s", unit="s"))
    method: Literal["houbolt", "newmark", "fox-goodwin"] = field(default="fox-goodwin", metadata=_key("method"))
    output_rate: float = field(default=10_000.0, metadata=_key("output_rate", "output_rate_hz", unit="Hz"))
    discard: float = field(default=0.0, metadata=_key("discard", "discard_s", unit="s"))
    initial: Literal["rest", "static"] = field(default="rest", metadata=_key("initial"))
    keep: tuple[str, ...] = field(
        default=("velocity", "contact_force", "mesh_stiffness", "acceleration", "tacho"), metadata=_key("keep")
    )
    damping: Damping | None = field(default=None, metadata=_key("damping"))
    anti_alias: bool = field(default=True, metadata=_key("anti_alias"))

    def __post_init__(self):
        _check(self, "anti_alias", isinstance(self.anti_alias, bool), "must be true or false")
        _positive(self, "duration", "dt", "output_rate")
        _non_negative(self, "discard")
        _check(self, "method", self.method in METHODS, f"must be one of {', '.join(METHODS)}")
        _check(self, "initial", self.initial in INITIAL_CONDITIONS, f"must be one of {', '.join(INITIAL_CONDITIONS)}")
        _check(self, "dt", self.dt < self.duration, f"must be shorter than the duration ({self.duration} s)")
        _check(self, "discard", self.discard < self.duration, f"must be shorter than the duration ({self.duration} s)")
        _check(
            self,
            "output_rate",
            self.output_rate * self.dt <= 1.0 + 1e-9,
            f"cannot exceed the integration rate 1/dt = {1 / self.dt:g} Hz",
        )
        bad = [v for v in self.keep if v not in OUTPUT_VARIABLES]
        _check(self, "keep", not bad and len(self.keep) > 0,
               f"each entry must be one of {', '.join(OUTPUT_VARIABLES)} (got {bad or 'nothing'})")


@dataclass(frozen=True, slots=True)
class Case:
    """Everything one simulation needs: the drivetrain, where it runs, its faults, how to solve.

    ``faults`` (none: healthy) are checked against the drivetrain: each names one of its
    gears and one of that gear's teeth, and one tooth carries at most one fault.
    ``sensors`` (accelerometers and tachometers, :mod:`geardiag.params.sensors`) are
    checked against its names too; their channels are recorded when
    ``simulation.keep`` has ``acceleration`` / ``tacho``.
    """

    drivetrain: Drivetrain = field(metadata=_key("drivetrain"))
    operating: OperatingPoint = field(metadata=_key("operating"))
    faults: tuple[Fault, ...] = field(default=(), metadata=_key("faults"))
    stiffness: StiffnessOptions = field(default_factory=StiffnessOptions, metadata=_key("stiffness"))
    simulation: Simulation = field(default_factory=Simulation, metadata=_key("simulation"))
    sensors: tuple[Sensor, ...] = field(default=(), metadata=_key("sensors"))

    def __post_init__(self):
        if not (isinstance(self.faults, tuple) and all(isinstance(f, Fault) for f in self.faults)):
            raise ParameterError("faults", _summary(self.faults),
                                 "must be a list of fault tables (gear, kind, severity, ...)")
        gears = self.drivetrain.gears()
        seen: dict[tuple[str, int], int] = {}
        for i, fault in enumerate(self.faults):
            if fault.gear not in gears:
                raise ParameterError(f"faults[{i}].gear", fault.gear,
                                     f"must be a gear of {self.drivetrain.name}: one of {', '.join(gears)}")
            teeth = gears[fault.gear].teeth
            if fault.tooth >= teeth:
                raise ParameterError(f"faults[{i}].tooth", fault.tooth,
                                     f"must be a tooth index from 0 to {teeth - 1} ({fault.gear} has {teeth} teeth)")
            where = (fault.gear, fault.tooth)
            if where in seen:
                raise ParameterError(f"faults[{i}]", fault.label,
                                     f"tooth {fault.tooth} of {fault.gear} already has a fault "
                                     f"(faults[{seen[where]}]); "
                                     "give at most one fault per tooth")
            seen[where] = i
        check_sensors(self.sensors, self.drivetrain)

    def fault(self, gear: str, kind: str) -> Fault | None:
        """The first fault of ``kind`` on ``gear``, or None."""
        return next((f for f in self.faults if f.gear == gear and f.kind == kind), None)

    def severity(self, gear: str, kind: str) -> float:
        """Severity of the first fault of ``kind`` on ``gear``; 0.0 when there is none (healthy)."""
        fault = self.fault(gear, kind)
        return 0.0 if fault is None else fault.severity

    def with_fault(self, gear: str, kind: str, severity: float | None) -> Case:
        """This case with its ``kind`` fault on ``gear`` at ``severity`` (None: without it).

        An existing fault of that kind on that gear keeps its tooth and shape; otherwise one is
        added on tooth 0 with the defaults. ``case.with_fault("sun", "crack", 0.3)`` is the
        paper's 30 % sun crack.
        """
        old = self.fault(gear, kind)
        if severity is None:
            return replace(self, faults=tuple(f for f in self.faults if f is not old))
        if old is None:
            return replace(self, faults=(*self.faults, Fault(gear, kind, severity)))
        new = replace(old, severity=severity)
        return replace(self, faults=tuple(new if f is old else f for f in self.faults))
