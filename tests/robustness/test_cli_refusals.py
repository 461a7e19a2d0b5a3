"""Refusals a fuzzing pass found missing: each was a traceback, a hang, a banner before the error or silent
nonsense; each must now be the one line (``clirun.assert_refused``) before anything is computed."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from geardiag.operating import rotor
from geardiag.params import Wind

from .clirun import assert_refused, cli, config

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture
def record(tmp_path):
    """2 s of a 25.2 Hz line at 10 kHz, a CSV with a time column."""
    t = np.arange(20_000) / 1e4
    path = tmp_path / "good.csv"
    np.savetxt(path, np.column_stack([t, np.sin(2 * np.pi * 25.2 * t)]), delimiter=",", header="time,a1",
               comments="")
    return path


def test_modes_of_a_kinematics_only_config_is_the_line_not_a_traceback():
    assert_refused(cli("modes", "-c", EXAMPLES / "spectraquest-gfd.toml"), "rotor_inertia_kg_m2", "kinematics only")


@pytest.mark.parametrize("command", [("stiffness",), ("spectrum", "{record}", "--variable", "a1")])
def test_a_figure_needs_a_suffix_matplotlib_writes(tmp_path, record, command):
    args = [a.replace("{record}", str(record)) for a in command]
    assert_refused(cli(*args, "--plot", tmp_path / "x.txt"), "--plot", "must end in one of", ".png", ".svg")
    assert not (tmp_path / "x.txt").exists()


def test_a_file_output_under_a_file_says_so(tmp_path):
    (tmp_path / "afile").write_text("x")
    assert_refused(cli("stiffness", "--csv", tmp_path / "afile" / "x.csv"), "--csv", "is a file, not a folder")


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="needs a folder no one can write in, whatever the user")
def test_a_folder_where_no_file_can_be_made_is_refused_before_simulating():
    # /proc passes os.access for root: only making a file there tells
    assert_refused(cli("simulate", "-o", "/proc/x.nc", "--duration", "0.05"), "--out", "not writable")


@pytest.mark.parametrize(("rotor_hz", "why"), [("1e-5", "below the spectrum's 0.5 Hz spacing"),
                                              ("1e-300", "below the spectrum's"),
                                              ("1e300", "above the record's Nyquist frequency 5000 Hz")])
def test_a_rotor_speed_whose_mesh_comb_the_spectrum_cannot_hold_is_refused_at_once(record, rotor_hz, why):
    """At 1e-5 Hz the line catalogue used to list every mesh harmonic up to the band: minutes and gigabytes."""
    assert_refused(cli("spectrum", record, "--variable", "a1", "--rotor-hz", rotor_hz, trace_memory=True),
                   "--rotor-hz", why)


def test_frequencies_beyond_the_float_range_are_refused():
    assert_refused(cli("frequencies", "--rotor-hz", "1e308"), "rotor_hz", "beyond the float range")


def test_workers_are_bounded_by_the_machine():
    line = assert_refused(cli("study", "-w", "100000"), "--workers", "from 1 to")
    assert f"{os.cpu_count()} cores" in line


def test_turbulence_without_a_mean_wind_speed_is_refused(tmp_path):
    """It used to simulate a 7.7 m/s wind no one asked for, with nothing saying so."""
    assert_refused(cli("simulate", "-o", tmp_path / "x.nc", "--duration", "0.05", "--turbulence", "0.1"),
                   "--turbulence", "needs --wind-speed")


def test_a_wind_rotor_the_rigid_body_step_cannot_follow_is_refused(tmp_path):
    """The spur rig's 0.03 kg m^2 under a wind: the reference's 33 m rotor diverged and the refusal read
    "drives the rotor to -4.054e+69 Hz"; its own 0.94 m rotor settles in 0.115 s, too fast for 0.05 s steps."""
    assert_refused(cli("simulate", "-c", "spur-rig", "-o", tmp_path / "x.nc", "--duration", "0.05",
                       "--wind-speed", "8"), "--wind-speed", "operating.wind.step_s = 0.05", "at most 0.0115 s")


def test_a_wind_on_a_gearbox_without_a_rotor_table_turns_a_rotor_of_its_own_size(tmp_path):
    """two-stage-planetary (5 MW class, 12.1 rpm) at 8 m/s: it used to turn the reference's 33 m rotor at 18 rpm."""
    out = tmp_path / "x.nc"
    result = cli("simulate", "-c", "two-stage-planetary", "-o", out, "--duration", "0.2", "--wind-speed", "8",
                 "--turbulence", "0")
    assert result.exit_code == 0, result.stderr
    assert "scaled to the config's nominal point" in result.stdout and "radius 67.6 m" in result.stdout
    import xarray as xr
    with xr.open_dataset(out) as ds:
        rpm = float(ds["rotor_speed"].mean()) * 60
    wind = Wind.scaled_to(0.201667, 3.946e6, mean_speed=8.0)
    tsr, _ = rotor.optimum(wind.power_coefficient, wind.pitch)
    assert rpm == pytest.approx(tsr * 8.0 / wind.rotor_radius * 30 / np.pi, rel=1e-3)  # region 2: 9.15 rpm


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    """0.05 s of the reference from the CLI: a NetCDF with its tachometers (tacho:rotor, tacho:generator)."""
    out = tmp_path_factory.mktemp("sim") / "tiny.nc"
    assert cli("simulate", "-o", out, "--duration", "0.05").exit_code == 0
    return out


@pytest.mark.parametrize("command", [("diagnose", "--channel"), ("spectrum", "--orders", "--channel")],
                         ids=["diagnose", "spectrum"])
def test_a_tachometer_not_in_the_file_is_named_as_the_tacho_option(simulated, command):
    """It used to read "channel = 'bogus': is not in ...", listing 40 of the file's 44 channels, none a tachometer."""
    run = cli(*command[:-1], simulated, command[-1], "contact_force:sun-planet_1", "--tacho", "bogus")
    assert_refused(run, "--tacho = 'bogus'", "its tachometers: tacho:rotor, tacho:generator")


def test_the_spectrum_takes_its_channel_as_diagnose_names_it(simulated):
    run = cli("spectrum", simulated, "--channel", "contact_force:sun-planet_1", "--json")
    assert run.exit_code == 0 and '"channel": "contact_force:sun-planet_1"' in run.stdout


def test_a_gear_named_twice_is_refused_by_name(tmp_path):
    assert_refused(cli("diagnose", tmp_path / "missing.nc", "--gears", "sun,sun"), "--gears", "sun more than once")


def test_an_empty_crack_level_is_a_typo_not_a_level_to_drop():
    assert_refused(cli("study", "--crack-levels", "0,,0.2"), "--crack-levels")


@pytest.mark.parametrize("config", ["spur-rig", "two-stage-planetary"])
def test_the_study_says_it_needs_one_planetary_stage(tmp_path, config):
    line = assert_refused(cli("study", "-c", config, "-o", tmp_path / "s"), "planetary stages", "exactly one")
    assert "faults[0]" not in line and not (tmp_path / "s" / "cases").exists()


@pytest.mark.parametrize("speed", ["100", "1e6"])
def test_a_simulation_refused_at_its_start_prints_nothing_but_the_line(tmp_path, speed):
    """A mean wind above region 2's is the wind speed's fault, not the step's (1e6 m/s named step_s once)."""
    run = cli("simulate", "-o", tmp_path / "x.nc", "--wind-speed", speed)
    line = assert_refused(run, "--wind-speed", "mean_speed_m_per_s", "above its rated speed",
                          "needs a mean speed below")
    assert run.stdout.strip() == ""  # no "simulating ..." banner for a run that never started
    below = float(line.split("needs a mean speed below ")[1].split()[0])
    assert 5 < below < 15  # the reference drivetrain's 1 MW rotor reaches rated speed at about 10 m/s


def test_the_help_keeps_its_units():
    """Brackets in help texts were read as rich markup tags and vanished ("Simulated time .")."""
    run = cli("simulate", "--help")
    assert run.exit_code == 0
    assert "Simulated time [s]" in run.stdout and "[m/s]" in run.stdout
    crack = cli("stiffness", "--help")  # and a percent sign is one: the help is not %-formatted
    assert crack.exit_code == 0 and "10 % of the depth" in crack.stdout and "%%" not in crack.stdout


def test_a_diagnosis_refused_before_its_grid_prints_no_blank_line_first(record):
    """The grid's progress bar used to start (and, transient, leave an empty line) before the record was read."""
    run = cli("diagnose", record, "--channel", "nope", "--quantity", "contact_force:sun-planet_1")
    assert_refused(run, "nope")
    assert run.stderr.startswith("error:"), repr(run.stderr[:40])


def test_a_simulation_that_overflows_ends_as_one_error_line_not_a_traceback(tmp_path):
    """A sun of 1e300 kg m^2 among gears of a few: the integration overflows within its first steps. It is not
    refused before the run (no bound on an inertia is physical enough to state), but it ends as the line."""
    path = config(tmp_path, [("inertia_kg_m2 = 0.86", "inertia_kg_m2 = 1e300")])  # the sun's, its only 0.86
    run = cli("simulate", "-c", path, "-o", tmp_path / "r.nc", "--duration", "0.05")
    assert run.exit_code == 2 and "Traceback" not in run.stdout + run.stderr
    assert run.stderr.strip().splitlines()[-1].startswith("error: the contact force overflowed"), run.stderr
    assert not (tmp_path / "r.nc").exists()


def test_a_stiffness_out_of_scale_is_named_not_taken_for_a_free_motion(tmp_path):
    """A rotor shaft of 1e30 N m/rad beside gears of 1e7: K_mean's diagonal spans 6.7e23, numerically singular;
    the line said "the load has a component along a free rigid-body motion", which no shaft of it has."""
    path = config(tmp_path, [("stiffness_nm_per_rad = 71900000.0", "stiffness_nm_per_rad = 1e30")])  # the LSS
    line = assert_refused(cli("simulate", "-c", path, "-o", tmp_path / "r.nc", "--duration", "0.05"),
                          "drivetrain", "numerically singular", "out of scale")
    assert "free rigid-body motion" not in line
