"""Materials and involute spur gears (SI inside; config keys and units in each field's metadata)."""

from __future__ import annotations

from dataclasses import dataclass, field

from geardiag.geometry import involute
from geardiag.params.fields import DEG, MM, _check, _finite, _key, _optional_positive, _positive

__all__ = ["Material", "Gear"]


@dataclass(frozen=True, slots=True)
class Material:
    """Linear elastic gear material."""

    youngs_modulus: float = field(default=206e9, metadata=_key("youngs_modulus", "youngs_modulus_pa", unit="Pa"))
    poisson_ratio: float = field(default=0.3, metadata=_key("poisson_ratio"))

    def __post_init__(self):
        _positive(self, "youngs_modulus")
        _check(
            self,
            "poisson_ratio",
            _finite(self.poisson_ratio) and 0.0 <= self.poisson_ratio < 0.5,
            "must be in [0, 0.5) for a stable isotropic material",
        )


@dataclass(frozen=True, slots=True)
class Gear:
    """One standard involute spur gear (no profile shift).

    ``base_radius`` is the lever arm of the mesh force in the equations of motion. It
    defaults to the involute base radius ``m z cos(alpha) / 2``; the paper's Table 1
    prints radii that differ from that, so the reference configuration sets them here.
    The tooth geometry used for mesh stiffness always follows ``teeth``, ``module`` and
    ``pressure_angle``. ``bore_radius`` (optional) is the hub bore r_int that the
    fillet-foundation compliance of Sainsot et al. (2004) needs (h_fi = r_f / r_int).

    Only ``teeth`` is needed for the kinematics (frequencies, the baseline comparison);
    ``module``, ``face_width`` and ``inertia`` are None when not given, which only the
    model-based mode refuses (:meth:`geardiag.params.Drivetrain.missing_for_model`). The
    tooth geometry (root radius, bore) is checked where the module is given.
    """

    teeth: int = field(metadata=_key("teeth"))
    module: float | None = field(default=None, metadata=_key("module", "module_mm", MM, "mm"))
    face_width: float | None = field(default=None, metadata=_key("face_width", "face_width_mm", MM, "mm"))
    pressure_angle: float = field(default=20 * DEG, metadata=_key("pressure_angle", "pressure_angle_deg", DEG, "deg"))
    addendum_coefficient: float = field(default=1.0, metadata=_key("addendum_coefficient"))
    dedendum_coefficient: float = field(default=1.25, metadata=_key("dedendum_coefficient"))
    inertia: float | None = field(default=None, metadata=_key("inertia", "inertia_kg_m2", unit="kg m^2"))
    base_radius: float | None = field(default=None, metadata=_key("base_radius", "base_radius_mm", MM, "mm"))
    internal: bool = field(default=False, metadata=_key("internal"))
    material: Material = field(default_factory=Material, metadata=_key("material"))
    bore_radius: float | None = field(default=None, metadata=_key("bore_radius", "bore_radius_mm", MM, "mm"))

    def __post_init__(self):
        _check(
            self,
            "teeth",
            isinstance(self.teeth, int) and not isinstance(self.teeth, bool) and self.teeth >= 2,
            "must be an integer >= 2",
        )
        _optional_positive(self, "module", "face_width")
        _check(
            self,
            "pressure_angle",
            _finite(self.pressure_angle) and 10 * DEG <= self.pressure_angle <= 35 * DEG,
            "must be between 10 and 35 degrees",
        )
        _check(
            self,
            "addendum_coefficient",
            _finite(self.addendum_coefficient) and 0 < self.addendum_coefficient <= 2,
            "must be in (0, 2]",
        )
        _check(
            self,
            "dedendum_coefficient",
            _finite(self.dedendum_coefficient) and self.addendum_coefficient < self.dedendum_coefficient <= 2.5,
            f"must be greater than addendum_coefficient ({self.addendum_coefficient}) and at most 2.5",
        )
        _check(self, "inertia", self.inertia is None or (_finite(self.inertia) and self.inertia >= 0),
               "must be omitted or a finite number >= 0")
        _optional_positive(self, "base_radius")
        _check(self, "internal", isinstance(self.internal, bool), "must be true or false")
        _optional_positive(self, "bore_radius")
        if self.module is None:
            _check(self, "bore_radius", self.bore_radius is None,
                   "needs the module (module_mm): the bore is checked against the root radius")
            return
        root = involute.root_radius(self.teeth, self.module, self.dedendum_coefficient, self.internal)
        _check(
            self,
            "dedendum_coefficient",
            root > 0,
            f"gives a root radius of {root / MM:.2f} mm; a gear with {self.teeth} teeth needs a smaller value",
        )
        if self.base_radius is not None:  # the lever arm of this gear's teeth, not another machine's
            involute_base = involute.base_radius(self.teeth, self.module, self.pressure_angle)
            _check(self, "base_radius", 0.5 <= self.base_radius / involute_base <= 2.0,
                   f"must be within a factor 2 of the teeth's involute base radius m z cos(alpha) / 2 = "
                   f"{involute_base / MM:.4g} mm (the paper's Table 1 radii differ from it by up to 10 %); omit it "
                   "to take that value")
        if self.bore_radius is not None:
            _check(self, "bore_radius", not self.internal,
                   "is the hub bore of an external gear (used by the fillet-foundation term); omit it for a ring")
            _check(self, "bore_radius", self.bore_radius < root,
                   f"must be smaller than the root radius ({root / MM:.2f} mm)")


