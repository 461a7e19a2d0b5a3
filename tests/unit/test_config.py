"""Config files: round trip, and a clear error for every kind of bad input."""

import copy
import tomllib

import pytest

from geardiag.errors import ParameterError
from geardiag.io.config import builtin_names, builtin_text, case_from_dict, dumps_case, load_case, read_case, write_case
from geardiag.params import Fault, Wind


def reference_dict():
    return tomllib.loads(builtin_text("kumar-roy-2022"))


@pytest.mark.parametrize("name", builtin_names())
def test_round_trip_show_then_load(name, tmp_path):
    case = load_case(name)
    path = tmp_path / "case.toml"
    path.write_text(builtin_text(name))
    assert read_case(path) == case
    write_case(case, path)
    assert read_case(path) == case
    assert case_from_dict(tomllib.loads(dumps_case(case))) == case


def test_per_gear_material_survives_round_trip(tmp_path):
    data = reference_dict()
    data["drivetrain"]["planetary"][0]["sun"]["material"] = {"youngs_modulus_pa": 2.1e11, "poisson_ratio": 0.29}
    case = case_from_dict(data)
    assert case.drivetrain.planetary[0].sun.material.youngs_modulus == 2.1e11
    assert case.drivetrain.planetary[0].planet.material.youngs_modulus == 206e9
    assert case_from_dict(tomllib.loads(dumps_case(case))) == case


def test_units_are_converted_once():
    case = load_case("kumar-roy-2022")
    sun = case.drivetrain.planetary[0].sun
    assert sun.module == pytest.approx(0.010)
    assert sun.face_width == pytest.approx(0.110)
    assert sun.pressure_angle == pytest.approx(0.3490658503988659)
    assert case.drivetrain.planetary[0].ring.base_radius == pytest.approx(0.430)


def _set(data, path, value):
    node = data
    keys = path.split(".")
    for key in keys[:-1]:
        node = node[int(key)] if key.isdigit() else node[key]
    if value is _DELETE:
        del node[keys[-1]]
    else:
        node[keys[-1]] = value


class _Deleted:
    """The key is removed (a repr that is the same in every process: pytest-xdist compares test ids)."""

    def __repr__(self):
        return "<deleted>"


_DELETE = _Deleted()

BAD = [
    ("drivetrain.planetary.0.sun.teeth", 1, "drivetrain.planetary[0].sun.teeth", "integer >= 2"),
    ("drivetrain.planetary.0.sun.teeth", 21.5, "drivetrain.planetary[0].sun.teeth", "integer"),
    ("drivetrain.planetary.0.ring.teeth", 85, "drivetrain.planetary[0].ring.teeth", "Z_r = Z_s + 2 Z_p"),
    ("drivetrain.planetary.0.sun.inertia_kg_m2", -0.86, "drivetrain.planetary[0].sun.inertia_kg_m2", ">= 0"),
    ("drivetrain.rotor_inertia_kg_m2", -1.0, "drivetrain.rotor_inertia_kg_m2", "> 0"),
    ("drivetrain.planetary.0.sun.modul_mm", 10.0, "drivetrain.planetary[0].sun.modul_mm", "unknown key"),
    # the module may be omitted (kinematics only), but not for one gear of a stage alone
    ("drivetrain.planetary.0.sun.module_mm", _DELETE, "drivetrain.planetary[0].planet.module_mm", "share one module"),
    ("drivetrain.planetary.0.sun.pressure_angle_deg", 45.0, "drivetrain.planetary[0].sun.pressure_angle_deg",
     "between 10 and 35"),
    ("drivetrain.planetary.0.ring.internal", False, "drivetrain.planetary[0].ring.internal", "internal gear"),
    ("drivetrain.planetary.0.n_planets", 0, "drivetrain.planetary[0].n_planets", "1 to 12"),
    ("drivetrain.planetary.0.planet_angles_deg", [0.0, 120.0], "drivetrain.planetary[0].planet_angles_deg",
     "one angle per planet"),
    ("drivetrain.shafts.3.stiffness_nm_per_rad", 0.0, "drivetrain.shafts[3].stiffness_nm_per_rad", "> 0"),
    ("operating.rotor_speed_hz", -0.3, "operating.rotor_speed_hz", "> 0"),
    ("operating.rotor_speed_hz", "fast", "operating.rotor_speed_hz", "number"),
    ("operating.torque_law", "cubic", "operating.torque_law", "'speed-squared', 'constant'"),
    ("operating.torque_law", 2, "operating.torque_law", "string"),
    ("simulation.method", "euler", "simulation.method", "houbolt"),
    ("simulation.dt_s", 0.0, "simulation.dt_s", "> 0"),
    ("simulation.keep", ["pressure"], "simulation.keep", "contact_force"),
    ("stiffness.points_per_cycle", 4, "stiffness.points_per_cycle", "32"),
    ("material.poisson_ratio", 0.7, "material.poisson_ratio", "[0, 0.5)"),
]


@pytest.mark.parametrize(("path", "value", "field", "expected"), BAD, ids=[f"{b[0]}={b[1]!r}" for b in BAD])
def test_bad_input_names_field_value_and_remedy(path, value, field, expected):
    data = copy.deepcopy(reference_dict())
    _set(data, path, value)
    with pytest.raises(ParameterError) as info:
        case_from_dict(data)
    err = info.value
    assert err.field == field
    assert expected in err.expected
    assert field in str(err)


def test_a_torque_law_is_refused_beside_a_rotor_that_sets_its_own_torque():
    data = copy.deepcopy(reference_dict())
    data["operating"].update(torque_law="constant", wind={"turbulence_intensity": 0.1})
    with pytest.raises(ParameterError, match=r"operating.torque_law = 'constant': must be omitted or "
                                             r"'speed-squared' with an \[operating.wind\] table"):
        case_from_dict(data)
    data["operating"]["torque_law"] = "speed-squared"  # the default, written out (a case shown and read again)
    assert case_from_dict(data).operating.wind.turbulence_intensity == 0.1


def test_a_wind_table_without_its_rotor_gets_the_rotor_of_its_own_drivetrain():
    """The 5 MW class gearbox's table used to turn the 250 kN m reference's 33.2 m rotor; --wind-speed scales the
    same."""
    data = tomllib.loads(builtin_text("two-stage-planetary"))
    data["operating"]["wind"] = {"mean_speed_m_per_s": 8.0}
    wind = case_from_dict(data).operating.wind
    assert wind == Wind.scaled_to(0.201667, 3.946e6, mean_speed=8.0)
    assert wind.rotor_radius == pytest.approx(67.57, abs=0.01)
    data["operating"]["wind"].update(rotor_radius_m=63.0, rated_power_kw=5000.0)  # [N2]'s, as a user would state them
    stated = case_from_dict(data)
    assert (stated.operating.wind.rotor_radius, stated.operating.wind.rated_power) == (63.0, 5.0e6)
    assert stated.operating.wind.hub_height == wind.hub_height  # still scaled: not given
    assert case_from_dict(tomllib.loads(dumps_case(stated))) == stated  # a stored case reads back as written


def test_contact_ratio_below_one_is_rejected():
    data = reference_dict()
    stage = data["drivetrain"]["parallel"][0]
    stage["wheel"]["addendum_coefficient"] = stage["pinion"]["addendum_coefficient"] = 0.4
    with pytest.raises(ParameterError) as info:
        case_from_dict(data)
    assert info.value.field == "drivetrain.parallel[0].pinion.teeth"
    assert "contact ratio 0.727 < 1" in str(info.value)


def test_interference_is_rejected():
    data = reference_dict()
    data["drivetrain"]["parallel"][1]["pinion"]["teeth"] = 8  # 74/8 at 20 deg: the wheel tip cuts the pinion
    del data["drivetrain"]["parallel"][1]["pinion"]["base_radius_mm"]  # 20 teeth's 80 mm: not an 8-tooth pinion's
    with pytest.raises(ParameterError, match="interference"):
        case_from_dict(data)


def test_a_base_radius_another_gear_would_have_is_rejected():
    """The lever arm of the mesh force must be this gear's: within a factor 2 of m z cos(alpha) / 2 (1e9 mm once
    reached the solver as a singular K_mean, "a free rigid-body motion")."""
    data = reference_dict()
    data["drivetrain"]["planetary"][0]["sun"]["base_radius_mm"] = 1e9
    with pytest.raises(ParameterError,
                       match=r"sun.base_radius_mm = 1000000000.0: must be within a factor 2 .* = 103.4 mm"):
        case_from_dict(data)


def test_crack_deeper_than_centre_line_is_rejected():
    data = reference_dict()
    data["crack"] = {"level": 1.3}
    with pytest.raises(ParameterError, match="crack.level") as info:
        case_from_dict(data)
    assert "centre line" in info.value.expected


def test_old_crack_table_is_read_as_a_sun_crack():
    data = reference_dict()
    data["crack"] = {"level": 0.3, "angle_deg": 45.0, "tooth": 4}
    case = case_from_dict(data)
    assert case.faults == (Fault("sun", "crack", 0.3, tooth=4, angle=0.7853981633974483),)
    written = tomllib.loads(dumps_case(case))  # the current form: a faults list, no [crack]
    assert "crack" not in written and written["faults"][0]["gear"] == "sun"
    assert case_from_dict(tomllib.loads(dumps_case(case))) == case


def test_unknown_file_or_name():
    with pytest.raises(ParameterError, match="neither a built-in"):
        load_case("no-such-gearbox")


def test_invalid_toml_names_the_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[drivetrain\nname = 1\n")
    with pytest.raises(ParameterError, match="not valid TOML"):
        read_case(path)
