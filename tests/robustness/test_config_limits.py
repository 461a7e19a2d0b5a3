"""Config values that would run but mean nothing are refused in one line, before the long computation.

A time step that does not resolve the fastest mesh the case reaches, a speed profile that changes
faster than the simulation can follow or names a missing file, a negative sweep seed, an SNR
below double precision, a memory limit that blames the wrong setting, an error line kilobytes long.
Each refusal: exit 2, one stderr line ``error: ...``, no traceback (:func:`.clirun.assert_refused`).
"""

from __future__ import annotations

import dataclasses
import re
import tomllib
from pathlib import Path

import pytest

from geardiag.errors import ParameterError
from geardiag.io.config import builtin_names, load_case, read_case
from geardiag.io.profile import check_speed_profile
from geardiag.limits import MAX_RESULT_BYTES, check_mesh_resolution, check_resources, estimate
from geardiag.params import Wind
from geardiag.sweep import read_sweep

from .clirun import assert_refused, cli, config

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
MAX_LINE = 400
"""Longest error line accepted here [characters]: two terminal lines of text, not a dump."""


def profile(tmp_path, rows, file="p.csv"):
    path = tmp_path / file
    path.write_text("time_s,rotor_speed_hz,input_torque_nm\n" + "".join(f"{r}\n" for r in rows))
    return path


def number_after(text: str, prefix: str) -> float:
    match = re.search(re.escape(prefix) + r"\s*([0-9.eE+-]+)", text)
    assert match, (prefix, text)
    return float(match.group(1))


# -- 1. the time step must resolve the fastest mesh the case reaches -----------------------

@pytest.mark.parametrize("speed", ["1000.0", "1e300"])
def test_a_rotor_speed_the_step_cannot_resolve_is_refused(tmp_path, speed):
    path = config(tmp_path, [("rotor_speed_hz = 0.3", f"rotor_speed_hz = {speed}")])
    line = assert_refused(cli("simulate", "-c", path, "-o", tmp_path / "r.nc", "--duration", "0.05"),
                          "simulation.dt_s", "steps per mesh period", "rotor speed")
    assert not (tmp_path / "r.nc").exists()
    allowed = number_after(line, "dt_s <=")
    assert 0 < allowed < 5e-6, line


def test_a_profile_whose_top_speed_the_step_cannot_resolve_is_refused(tmp_path):
    path = profile(tmp_path, ["0,1e6,2.5e5", "1,1e6,2.5e5"])
    assert_refused(cli("simulate", "--speed-profile", path, "-o", tmp_path / "r.nc", "--duration", "0.05"),
                   "simulation.dt_s", "steps per mesh period", "1e+06 Hz")


def test_a_sweep_over_an_unresolved_speed_is_refused_before_it_runs(tmp_path):
    spec = tmp_path / "sweep.toml"
    spec.write_text('base = "kumar-roy-2022"\ntask = "simulate"\n[axes]\n"operating.rotor_speed_hz" = [0.3, 1000.0]\n'
                    '"simulation.duration_s" = [0.05]\n')
    run = cli("sweep", spec, "-o", tmp_path / "out")
    assert_refused(run, "case 1", "simulation.dt_s", "steps per mesh period")
    assert not (tmp_path / "out" / "sweep.nc").exists()
    assert run.stdout.strip() == ""  # no "2 cases from ... on a local cluster" banner for a sweep that never ran


def test_the_top_of_a_profile_counts_not_its_start(tmp_path):
    """The nominal speed resolves; the profile's speed 100 times higher later in the run does not."""
    case = load_case()
    path = profile(tmp_path, ["0,0.3,2.5e5", "0.5,0.3,2.5e5", "1,30,2.5e5"])
    varying = dataclasses.replace(case, operating=dataclasses.replace(case.operating, speed_profile=str(path)),
                                  simulation=dataclasses.replace(case.simulation, duration=1.0))
    with pytest.raises(ParameterError, match="steps per mesh period") as info:
        check_mesh_resolution(varying)
    assert info.value.field == "simulation.dt_s"


@pytest.mark.parametrize("name", [*builtin_names(), *sorted(p.name for p in EXAMPLES.glob("*.toml")
                                                          if "base" not in tomllib.loads(p.read_text()))])  # not sweeps
def test_the_shipped_configs_resolve_their_meshes(name):
    if name.endswith(".toml"):
        case = read_case(EXAMPLES / name)
    else:
        case = load_case(name)
    check_resources(case)
    check_mesh_resolution(case)


def test_the_default_wind_resolves_its_meshes():
    """`geardiag simulate --wind-speed 8 --turbulence 0.1`: the top speed of region 2 still resolves."""
    case = load_case()
    windy = dataclasses.replace(case, operating=dataclasses.replace(
        case.operating, wind=Wind(mean_speed=8.0, turbulence_intensity=0.1)))
    check_resources(windy)
    check_mesh_resolution(windy)


def test_a_wind_whose_rated_speed_the_step_cannot_resolve_is_refused():
    case = load_case()
    windy = dataclasses.replace(
        case, operating=dataclasses.replace(case.operating, wind=Wind(mean_speed=8.0)),
        simulation=dataclasses.replace(case.simulation, dt=2.5e-4, output_rate=1000.0))
    with pytest.raises(ParameterError, match="operating.wind") as info:
        check_mesh_resolution(windy)
    assert info.value.field == "simulation.dt_s"


@pytest.mark.parametrize("edit, named", [({"step": 1e-5}, "step_s >="), ({"spin_up": 1e12}, "spin_up_s <=")])
def test_a_wind_too_large_to_synthesise_is_refused_with_a_value_that_fits(edit, named):
    """A wind step of 10 us (232 GiB of synthesis) or a spin-up of 1e12 s: refused before any array is built,
    naming the wind's fields and a value of the one that drives the size that fits the limit."""
    from geardiag.operating.rigid import wind_bytes

    case = load_case()
    wind = Wind(mean_speed=8.0, turbulence_intensity=0.1, **edit)
    windy = dataclasses.replace(case, operating=dataclasses.replace(case.operating, wind=wind))
    with pytest.raises(ParameterError, match="GiB") as info:
        check_resources(windy)
    assert info.value.field == "operating.wind.step_s, spin_up_s"
    allowed = number_after(info.value.expected, named)
    fits = dataclasses.replace(wind, **{next(iter(edit)): allowed})
    assert wind_bytes(fits, case.simulation.duration) <= MAX_RESULT_BYTES < wind_bytes(wind, case.simulation.duration)

# -- 2. a profile the simulation cannot follow -----------------------------------------------


def test_a_tenfold_speed_step_in_a_picosecond_is_refused(tmp_path):
    path = profile(tmp_path, ["0,0.3,2.5e5", "1e-12,3.0,2.5e5", "1,3.0,2.5e5"])
    line = assert_refused(cli("simulate", "--speed-profile", path, "-o", tmp_path / "r.nc", "--duration", "0.05"),
                          "operating.speed_profile", "p.csv", "t = 1e-12 s", "teeth would pass through")
    assert not (tmp_path / "r.nc").exists()
    assert "np." not in line


def test_a_small_step_between_the_clock_knots_is_refused(tmp_path):
    """0.1 % of speed in a nanosecond, between two knots of the solver's clock (1 ms apart): the knots do not
    sample the step's acceleration, the rows do."""
    path = profile(tmp_path, ["0,0.3,2.5e5", "0.0005,0.3,2.5e5", "0.000500001,0.3003,2.5e5", "1,0.3003,2.5e5"])
    assert_refused(cli("simulate", "--speed-profile", path, "-o", tmp_path / "r.nc", "--duration", "0.05"),
                   "operating.speed_profile", "t = 0.000500001 s", "spread that change over")


def test_a_profile_the_drivetrain_can_follow_still_runs(tmp_path):
    """A 0.1 % change of speed over 0.1 s (0.003 Hz/s, far below the bound): simulated."""
    path = profile(tmp_path, ["0,0.3,2.5e5", "0.02,0.3,2.5e5", "0.12,0.3003,2.5e5", "1,0.3003,2.5e5"])
    run = cli("simulate", "--speed-profile", path, "-o", tmp_path / "r.nc", "--duration", "0.05")
    assert run.exit_code == 0, run.stderr
    assert (tmp_path / "r.nc").exists()


# -- 3. a missing speed profile is refused when the config is read ---------------------------

def test_a_config_naming_a_missing_profile_is_refused_when_read(tmp_path):
    path = config(tmp_path, [("rotor_speed_hz = 0.3", f"rotor_speed_hz = 0.3\nspeed_profile = "
                                                      f"\"{tmp_path / 'missing.csv'}\"")])
    assert_refused(cli("modes", "-c", path), "operating.speed_profile", "missing.csv", "does not exist")


def test_a_config_naming_a_bad_profile_is_refused_when_read(tmp_path):
    bad = profile(tmp_path, ["0,-0.3,2.5e5", "1,-0.3,2.5e5"], "neg.csv")
    path = config(tmp_path, [("rotor_speed_hz = 0.3", f"rotor_speed_hz = 0.3\nspeed_profile = \"{bad}\"")])
    case = read_case(path)  # the TOML layer reads TOML; the profile is read by the config's users
    with pytest.raises(ParameterError, match="must be >= 0 Hz") as info:
        check_speed_profile(case)
    assert info.value.field.startswith("operating.speed_profile")
    assert_refused(cli("modes", "-c", path), "operating.speed_profile", "neg.csv", "must be >= 0 Hz")


def test_a_sweep_over_a_missing_profile_is_refused_before_it_runs(tmp_path):
    spec = tmp_path / "sweep.toml"
    spec.write_text('base = "kumar-roy-2022"\ntask = "simulate"\n[axes]\n'
                    f'"operating.speed_profile" = ["{tmp_path / "nonexistent.csv"}"]\n'
                    '"simulation.duration_s" = [0.05]\n')
    assert_refused(cli("sweep", spec, "-o", tmp_path / "out"), "operating.speed_profile", "nonexistent.csv")
    assert not (tmp_path / "out" / "sweep.nc").exists()


# -- 4. profile errors name the config key and show plain numbers ----------------------------

def test_a_profile_error_names_the_config_key_and_the_row(tmp_path):
    path = profile(tmp_path, ["0,-0.3,2.5e5", "1,-0.3,2.5e5"], "neg.csv")
    line = assert_refused(cli("simulate", "--speed-profile", path, "-o", tmp_path / "r.nc", "--duration", "0.05"),
                          "operating.speed_profile", "neg.csv", "row 2", "rotor_speed_hz", "-0.3")
    assert "operating.neg.csv" not in line


def test_a_profile_error_shows_plain_numbers(tmp_path):
    path = profile(tmp_path, ["0,0.3,2.5e5", "0.0501234,0.3,2.5e5", "0.0501234,0.3,2.5e5", "1,0.3,2.5e5"])
    line = assert_refused(cli("simulate", "--speed-profile", path, "-o", tmp_path / "r.nc", "--duration", "0.05"),
                          "operating.speed_profile", "row 4", "time_s", "0.0501234")
    assert "np." not in line and "float64" not in line


# -- 5. sweep seed and noise level --------------------------------------------------------------

def sweep_spec(tmp_path, extra):
    path = tmp_path / "sweep.toml"
    path.write_text(f'base = "kumar-roy-2022"\ntask = "simulate"\n{extra}\n[axes]\n"simulation.duration_s" = [0.05]\n')
    return path


def test_a_negative_sweep_seed_is_refused_when_read(tmp_path):
    path = sweep_spec(tmp_path, "seed = -1\nnoise_snr_db = 20")
    with pytest.raises(ParameterError, match="integer >= 0") as info:
        read_sweep(path)
    assert info.value.field == "seed"
    assert_refused(cli("sweep", path, "-o", tmp_path / "out"), "seed", "-1")
    assert not (tmp_path / "out").exists()


def test_an_snr_that_rounds_the_signal_away_is_refused(tmp_path):
    with pytest.raises(ParameterError, match="noise_snr_db") as info:
        read_sweep(sweep_spec(tmp_path, "noise_snr_db = -500"))
    assert "-313" in info.value.expected
    assert read_sweep(sweep_spec(tmp_path, "noise_snr_db = -40")).noise_snr_db == -40


# -- 6. the memory limit names what drives the size -----------------------------------------

def sensor_heavy(tmp_path, output_rate):
    rate = "sample_rate_hz = 25600.0"
    path = config(tmp_path, [(rate, "sample_rate_hz = 4e8")] * 4 + [
        ("dt_s = 5e-06", "dt_s = 1e-09"), ("duration_s = 10.0", "duration_s = 1.0"),
        ("output_rate_hz = 10000.0", f"output_rate_hz = {output_rate}")])
    return read_case(path)


@pytest.mark.parametrize("output_rate", [1000.0, 200.0])
def test_the_memory_limit_names_the_sensor_rate_when_the_sensors_drive_it(tmp_path, output_rate):
    case = sensor_heavy(tmp_path, output_rate)
    with pytest.raises(ParameterError) as info:
        check_resources(case)
    assert info.value.field.endswith("sample_rate_hz"), str(info.value)
    allowed = number_after(info.value.expected, "sample_rate_hz <=")
    sensors = tuple(dataclasses.replace(s, sample_rate=allowed) for s in case.sensors)
    assert estimate(dataclasses.replace(case, sensors=sensors)).bytes <= MAX_RESULT_BYTES, str(info.value)


def test_the_output_rate_allowed_by_the_memory_limit_passes(tmp_path):
    case = load_case()
    case = dataclasses.replace(case, sensors=(), simulation=dataclasses.replace(
        case.simulation, dt=1e-9, output_rate=1e9, duration=0.5, keep=("velocity", "contact_force")))
    with pytest.raises(ParameterError) as info:
        check_resources(case)
    assert info.value.field == "simulation.output_rate_hz"
    allowed = number_after(info.value.expected, "output_rate_hz <=")
    fits = dataclasses.replace(case, simulation=dataclasses.replace(case.simulation, output_rate=allowed))
    assert estimate(fits).bytes <= MAX_RESULT_BYTES


# -- 7. every error is one readable line ------------------------------------------------------

def test_too_many_planetary_stages_is_one_short_line(tmp_path):
    text = config(tmp_path).read_text()
    start = text.index("[[drivetrain.planetary]]")
    end = text.index("[[drivetrain.parallel]]")
    stage = text[start:end]
    path = tmp_path / "four.toml"
    path.write_text(text[:start] + stage * 4 + text[end:])
    line = assert_refused(cli("modes", "-c", path), "drivetrain.planetary", "at most")
    assert len(line) < MAX_LINE and "Gear(" not in line, line


def test_a_tiny_range_step_is_one_short_line(tmp_path):
    path = tmp_path / "sweep.toml"
    path.write_text('base = "kumar-roy-2022"\ntask = "modes"\n[axes]\n"crack.level" = { start = 0, stop = 1, '
                    'step = 1e-300 }\n')
    line = assert_refused(cli("sweep", path, "-o", tmp_path / "out"), "axes.crack.level", "MAX_CASES")
    assert len(line) < MAX_LINE, line
