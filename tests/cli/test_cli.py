"""The command line: JSON shapes, TOML that loads back, clear errors."""

import json
import tomllib

import pytest
from typer.testing import CliRunner

from geardiag.cli import app
from geardiag.io.config import case_from_dict, load_case
from geardiag.params import Fault

runner = CliRunner()


def run(*args, ok=True):
    result = runner.invoke(app, list(args))
    if ok:
        assert result.exit_code == 0, result.output
    return result


def test_frequencies_json():
    out = json.loads(run("frequencies", "--json").stdout)
    assert set(out["mesh_hz"]) == {"stage1", "stage2", "stage3"}
    assert {"sun", "planet", "ring"} <= set(out["fault_hz"])
    assert {"carrier", "planet", "planet_relative", "sun", "gear2", "gear4", "generator"} <= set(out["shaft_hz"])
    assert out["fault_hz"]["sun"] == pytest.approx(3 * 25.2 / 22)
    assert out["assembly"]["assemblable"] is False


def test_frequencies_scale_with_rotor_speed():
    slow = json.loads(run("frequencies", "--json").stdout)
    fast = json.loads(run("frequencies", "--json", "--rotor-hz", "0.6").stdout)
    assert fast["mesh_hz"]["stage3"] == pytest.approx(2 * slow["mesh_hz"]["stage3"])


def test_frequencies_table_mentions_assembly():
    out = run("frequencies", "--config", "kumar-roy-2022-assemblable").stdout
    assert "25.8" in out and "is an integer" in out


@pytest.mark.parametrize("rotor_hz", ["0", "-1", "nan"])
def test_bad_rotor_speed(rotor_hz):
    result = run("frequencies", "--rotor-hz", rotor_hz, ok=False)
    assert result.exit_code == 2
    assert "--rotor-hz" in result.output


def test_modes_json():
    out = json.loads(run("modes", "--json").stdout)
    f = out["natural_frequencies_hz"]
    assert len(f) == 11 and f == sorted(f)
    assert f[0] == pytest.approx(0.603, rel=3e-3)
    assert len(out["mode_shapes"]) == 11 and len(out["mode_shapes"][0]) == 11
    assert out["mean_mesh_stiffness_n_per_m"]["sun-planet_1"] == 4.6971e9


@pytest.mark.parametrize("name", ["kumar-roy-2022", "kumar-roy-2022-assemblable"])
def test_config_show_loads_back(name, tmp_path):
    text = run("config", "show", name).stdout
    assert case_from_dict(tomllib.loads(text)) == load_case(name)
    path = tmp_path / "mine.toml"
    path.write_text(text)
    again = run("config", "show", str(path)).stdout
    assert case_from_dict(tomllib.loads(again)) == load_case(name)
    assert json.loads(run("frequencies", "--json", "--config", str(path)).stdout)["config"] == name


def test_config_list():
    out = run("config", "list").stdout
    assert "kumar-roy-2022" in out and "kumar-roy-2022-assemblable" in out


def test_bad_config_file_gives_one_line_error(tmp_path):
    path = tmp_path / "bad.toml"
    text = run("config", "show").stdout.replace("teeth = 84", "teeth = 85")
    path.write_text(text)
    result = run("modes", "--config", str(path), ok=False)
    assert result.exit_code == 2
    assert "drivetrain.planetary[0].ring.teeth = 85" in result.output
    assert "Traceback" not in result.output


def test_unknown_config_name():
    result = run("frequencies", "--config", "nope", ok=False)
    assert result.exit_code == 2 and "built-in" in result.output


def test_stiffness_json_has_every_mesh_and_the_fields():
    out = json.loads(run("stiffness", "--json").stdout)
    assert len(out["meshes"]) == 8
    for row in out["meshes"].values():
        assert row["min_n_per_m"] <= row["mean_n_per_m"] <= row["max_n_per_m"]
        assert row["contact_ratio"] > 1
    assert out["scale_to_mean"] is True  # the reference config scales to Table 2
    assert out["meshes"]["gear3-gear4"]["mean_n_per_m"] == pytest.approx(6.3851e9, rel=1e-9)


def test_stiffness_crack_lowers_only_the_sun_meshes(tmp_path):
    out = json.loads(run("stiffness", "--json", "--crack", "0.3").stdout)["meshes"]
    for name, row in out.items():
        if name.startswith("sun-planet"):
            assert row["min_n_per_m"] < row["healthy_min_n_per_m"]
        else:
            assert row["mean_n_per_m"] == row["healthy_mean_n_per_m"]


def test_stiffness_csv_and_plot(tmp_path):
    csv, png = tmp_path / "k.csv", tmp_path / "k.png"
    run("stiffness", "--mesh", "ring-planet_2", "--crack", "0.1", "--csv", str(csv), "--plot", str(png))
    lines = csv.read_text().splitlines()
    assert lines[0] == "mesh,reference_gear,angle_deg,stiffness_n_per_m"
    assert all(line.startswith("ring-planet_2,planet,") for line in lines[1:])
    assert len(lines) - 1 == 31 * 360  # one planet revolution, 360 points per mesh cycle
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(("args", "message"), [
    (["--mesh", "sun-planet_9"], "--mesh"),
    (["--crack", "1.5"], "--crack"),
    (["--fillet"], "bore_radius_mm"),
])
def test_stiffness_bad_input(args, message):
    result = run("stiffness", *args, ok=False)
    assert result.exit_code == 2 and message in result.output


def test_simulate_writes_a_result_that_says_how_it_was_made(tmp_path):
    from geardiag.io import store

    out = tmp_path / "r.nc"
    result = run("simulate", "-o", str(out), "--duration", "0.2", "--dt", "2e-6", "--crack", "0.1",
                 "--mesh-damping", "0.02")
    assert "contact force" in result.stdout and "sun-planet_1" in result.stdout
    ds = store.read(out)
    case = store.case_of(ds)
    assert case.faults == (Fault("sun", "crack", 0.1),)
    assert case.simulation.duration == 0.2 and case.simulation.dt == 2e-6
    assert case.simulation.damping.mesh_ratio == 0.02
    assert ds.contact_force.dims == ("time", "mesh") and ds.time.size == 2001


@pytest.mark.parametrize(("args", "message"), [
    (["--dt", "0"], "--dt"),
    (["--method", "euler"], "houbolt"),
    (["--duration", "0.01"], "mesh period"),
    (["--crack", "-0.1"], "--crack"),
    (["--mesh-damping", "1.5"], "--mesh-damping"),
    (["--fault", "planet_9:crack:0.2"], "--fault = 'planet_9:crack:0.2': faults[0].gear = 'planet_9'"),
    (["--fault", "sun:crack"], "must be GEAR:KIND:SEVERITY"),
    (["--fault", "sun:crack:0.3:x"], "must be GEAR:KIND:SEVERITY"),
    (["--fault", "ring:dent:0.2"], "kind = 'dent': must be one of crack, spall, missing"),
    (["--fault", "gear4:missing:0"], "severity = 0.0: must be in (0, 1]"),
])
def test_simulate_bad_input(tmp_path, args, message):
    result = run("simulate", "-o", str(tmp_path / "r.nc"), *args, ok=False)
    assert result.exit_code == 2 and message in result.output
    assert not (tmp_path / "r.nc").exists()


def test_simulate_takes_faults_on_any_gear(tmp_path):
    """--fault adds to the config's faults, keeps --crack's; a later one on the same gear, kind and tooth replaces
    the earlier, on another tooth adds a second fault; the first on a gear replaces the config's of that kind."""
    from geardiag.io import store

    out = tmp_path / "f.nc"
    run("simulate", "-o", str(out), "--duration", "0.1", "--crack", "0.1", "--fault", "planet_2:crack:0.2",
        "--fault", "gear4:missing:1:7", "--fault", "planet_2:crack:0.25", "--fault", "planet_2:crack:0.3:5")
    faults = store.case_of(store.read(out)).faults
    assert faults == (Fault("sun", "crack", 0.1), Fault("gear4", "missing", 1.0, 7), Fault("planet_2", "crack", 0.25),
                      Fault("planet_2", "crack", 0.3, 5))


def test_simulate_needs_a_netcdf_name(tmp_path):
    result = run("simulate", "-o", str(tmp_path / "r.csv"), ok=False)
    assert result.exit_code == 2 and ".nc" in result.output
