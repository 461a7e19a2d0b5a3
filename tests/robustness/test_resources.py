"""Resources are estimated before anything is allocated, and an impossible run is refused in one line.

Each refusal: exit 2, one stderr line ``error: ...`` naming the setting, the estimate and what
is allowed, no traceback, under 5 s of wall time and 200 MB of peak allocation (tracemalloc).
Also the physically meaningless: overlapping planets, an input torque that would push the teeth
through each other.
"""

from __future__ import annotations

import dataclasses

import pytest

from geardiag.io.config import MAX_CONFIG_BYTES, load_case, write_case

from .clirun import REFUSAL_PEAK_BYTES, assert_refused
from .clirun import cli as _cli


@pytest.fixture(scope="module", autouse=True)
def warm_imports():
    """Import what the commands import before any is timed: tracemalloc makes a cold import of the
    simulation stack (numba, scipy, xarray) take several seconds and allocate far more than the command."""
    import geardiag.cli.signals  # noqa: F401
    import geardiag.diagnose  # noqa: F401
    import geardiag.pipeline  # noqa: F401
    import geardiag.study  # noqa: F401


def cli(*args):
    """The CLI with its peak allocation traced (every refusal here must stay under REFUSAL_PEAK_BYTES)."""
    return _cli(*args, trace_memory=True)


def refused(run, *fragments):
    line = assert_refused(run, *fragments)
    assert run.peak_bytes < REFUSAL_PEAK_BYTES, f"peak allocation {run.peak_bytes / 2**20:.0f} MB"
    return line


def config(tmp_path, name="kumar-roy-2022", *, simulation=None, operating=None, edit=None, file="case.toml"):
    case = load_case(name)
    if simulation:
        case = dataclasses.replace(case, simulation=dataclasses.replace(case.simulation, **simulation))
    if operating:
        case = dataclasses.replace(case, operating=dataclasses.replace(case.operating, **operating))
    path = tmp_path / file
    write_case(case, path)
    if edit:
        text = path.read_text()
        for old, new in edit:
            assert old in text
            text = text.replace(old, new, 1)
        path.write_text(text)
    return path


# -- simulate and study: steps and bytes ------------------------------------------------

@pytest.mark.parametrize(("settings", "fragments"), [
    ({"dt": 1e-12}, ("1e+13 integration steps", "MAX_STEPS", "dt_s >= 5e-09 s")),
    ({"dt": 1e-9, "output_rate": 1e9}, ("integration steps", "MAX_STEPS")),
    ({"dt": 1e-9, "output_rate": 1e9, "duration": 0.5}, ("simulation.output_rate_hz", "GiB", "MAX_RESULT_BYTES",
                                                         "output_rate_hz <=")),
    ({"output_rate": 2e5, "dt": 5e-6, "duration": 1000.0}, ("simulation.output_rate_hz", "MAX_RESULT_BYTES")),
], ids=["dt 1e-12", "output rate 1e9", "output rate 1e9 for 0.5 s", "200 kHz for 1000 s"])
def test_simulate_refuses_an_impossible_run(tmp_path, settings, fragments):
    refused(cli("simulate", "-o", tmp_path / "r.nc", "--config", config(tmp_path, simulation=settings)), *fragments)
    assert not (tmp_path / "r.nc").exists()


def test_simulate_refuses_a_huge_duration(tmp_path):
    refused(cli("simulate", "-o", tmp_path / "r.nc", "--duration", "1e6"), "2e+11 integration steps",
            "duration_s <= 1e+04 s")


def test_a_coarser_step_is_offered_only_where_it_still_resolves_the_mesh(tmp_path):
    """1e12 s needs dt_s >= 500 s to fit MAX_STEPS, which resolves no mesh: only the shorter duration is offered."""
    line = refused(cli("simulate", "-o", tmp_path / "r.nc", "--duration", "1e12"), "MAX_STEPS", "duration_s <= 1e+04 s")
    assert "dt_s >=" not in line
    refused(cli("simulate", "-o", tmp_path / "r.nc", "--duration", "2e4"), "MAX_STEPS", "dt_s >= 1e-05 s")


def test_study_refuses_a_huge_duration(tmp_path):
    refused(cli("study", "--duration", "1e6", "-o", tmp_path / "study"), "integration steps", "MAX_STEPS")
    assert not (tmp_path / "study").exists(), "refused before anything was created"


def test_simulate_refuses_before_printing_a_progress_bar(tmp_path):
    run = cli("simulate", "-o", tmp_path / "r.nc", "--duration", "0.01")  # shorter than a mesh period
    refused(run, "simulation.duration_s", "mesh period")


# -- stiffness tables ---------------------------------------------------------------------

BILLION = [("teeth = 22", "teeth = 1000000000"), ("teeth = 84", "teeth = 1000000062"),
           ("base_radius_mm = 110.0\n", ""), ("base_radius_mm = 430.0\n", "")]
"""A sun of a billion teeth and its ring, with the involute base radii (Table 1's fit 22 and 84 teeth)."""


def test_a_billion_teeth_sun_is_refused_by_stiffness(tmp_path):
    path = config(tmp_path, edit=BILLION)
    line = refused(cli("stiffness", "--config", path), "mesh sun-planet_1", "MAX_TABLE_POINTS", "GiB")
    assert "points_per_cycle" not in line, "no point per cycle would make this table fit"


def test_a_billion_teeth_sun_is_refused_by_simulate(tmp_path):
    path = config(tmp_path, edit=BILLION)
    refused(cli("simulate", "-o", tmp_path / "r.nc", "--config", path, "--duration", "0.1"), "MAX_TABLE_POINTS")


def test_a_fault_on_a_billion_teeth_gear_is_refused(tmp_path):
    path = config(tmp_path, "spur-rig", edit=[("teeth = 48", "teeth = 1000000000")])
    refused(cli("stiffness", "--config", path, "--fault", "gear2:crack:0.1"), "mesh gear1-gear2", "MAX_TABLE_POINTS")


# -- sweeps: cases and per-case resources ------------------------------------------------

def sweep_file(tmp_path, axes, extra=""):
    path = tmp_path / "sweep.toml"
    path.write_text(f'base = "kumar-roy-2022"\ntask = "modes"\n{extra}\n[axes]\n{axes}\n')
    return path


@pytest.mark.parametrize(("axes", "fragments"), [
    ('"crack.level" = { start = 0, stop = 0.5, num = 2000000000 }', ("num", "100,000")),
    ('"crack.level" = { start = 0, stop = 0.5, step = 1e-9 }', ("500,000,00", "MAX_CASES")),
    ('"crack.level" = [' + ", ".join(["0.1"] * 1000) + ']\n"operating.input_torque_nm" = ['
     + ", ".join(["2e5"] * 1000) + "]", ("1,000,000 cases (1000 x 1000)", "MAX_CASES")),
], ids=["num 2e9", "step range of 5e8", "product of 1e6"])
def test_sweep_refuses_too_many_cases(tmp_path, axes, fragments):
    refused(cli("sweep", sweep_file(tmp_path, axes), "-o", tmp_path / "out"), *fragments)
    assert not (tmp_path / "out").exists()


def test_sweep_refuses_an_impossible_case_before_running(tmp_path):
    path = sweep_file(tmp_path, '"simulation.dt_s" = [5e-6, 1e-12]').read_text().replace('task = "modes"',
                                                                                        'task = "simulate"')
    (tmp_path / "s.toml").write_text(path)
    refused(cli("sweep", tmp_path / "s.toml", "-o", tmp_path / "out"), "case 1 (simulation.dt_s=1e-12)", "MAX_STEPS")


# -- config and sweep files: regular, small, UTF-8 ------------------------------------------

@pytest.mark.parametrize("command", [["frequencies"], ["modes"], ["simulate", "-o", "{tmp}/r.nc"], ["stiffness"]])
def test_dev_zero_as_config_is_refused(tmp_path, command):
    args = [a.replace("{tmp}", str(tmp_path)) for a in command]
    refused(cli(*args, "--config", "/dev/zero"), "/dev/zero", "not a regular file")


def test_dev_zero_as_sweep_spec_is_refused(tmp_path):
    refused(cli("sweep", "/dev/zero", "-o", tmp_path / "out"), "/dev/zero", "not a regular file")


def test_oversized_config_is_refused(tmp_path):
    path = tmp_path / "big.toml"
    path.write_bytes(b"# padding\n" * (MAX_CONFIG_BYTES // 10 + 1))
    refused(cli("frequencies", "--config", path), "larger than 1,000,000 bytes")


def test_oversized_sweep_is_refused(tmp_path):
    path = tmp_path / "big.toml"
    path.write_bytes(b"# padding\n" * (MAX_CONFIG_BYTES // 10 + 1))
    refused(cli("sweep", path, "-o", tmp_path / "out"), "sweep", "larger than 1,000,000 bytes")


# -- physically meaningless ------------------------------------------------------------

@pytest.mark.parametrize("n", [5, 6, 8, 12])
def test_overlapping_planets_are_refused(tmp_path, n):
    path = config(tmp_path, edit=[("n_planets = 3", f"n_planets = {n}")])
    refused(cli("frequencies", "--config", path), "n_planets", "planets overlap", "at most 4 planets")


def test_absurd_torque_is_refused(tmp_path):
    path = config(tmp_path, operating={"input_torque": 1e300})
    line = refused(cli("simulate", "-o", tmp_path / "r.nc", "--config", path, "--duration", "0.1"),
                   "operating.input_torque_nm = 1e+300", "module", "N m")
    assert "inf" not in line and "nan" not in line
    assert not (tmp_path / "r.nc").exists()


def test_rated_torque_times_ten_still_runs(tmp_path):
    """The torque bound is a bound on meaning, not on strength: ten times the rated torque still simulates."""
    path = config(tmp_path, operating={"input_torque": 2.5e6}, simulation={"keep": ("contact_force",)})
    run = cli("simulate", "-o", tmp_path / "r.nc", "--config", path, "--duration", "0.1")
    assert run.exit_code == 0, run.stderr


def test_diagnose_refuses_a_record_whose_grid_would_exceed_a_simulation_before_simulating(tmp_path, monkeypatch):
    """The steady-state grid is as long as the record: one too long for a simulation is refused, nothing run."""
    import numpy as np

    from geardiag import limits

    monkeypatch.setattr(limits, "MAX_RESULT_BYTES", 2**26)  # 64 MiB: a 20 s grid case at 10 kHz holds more
    fs, seconds = 2000.0, 20.0
    t = np.arange(int(fs * seconds)) / fs
    x = (1e5 + 1e3 * np.cos(2 * np.pi * 25.2 * t) + 300 * np.cos(2 * np.pi * 83.836 * t)
         + 100 * np.cos(2 * np.pi * 326.52 * t) + np.random.default_rng(1).normal(0, 5, t.size))
    np.savetxt(tmp_path / "long.csv", np.column_stack([t, x]), delimiter=",", header="time,force", comments="")
    cache = tmp_path / "cache"
    line = refused(cli("diagnose", tmp_path / "long.csv", "--channel", "force", "--quantity",
                       "contact_force:sun-planet_1", "--rotor-hz", "0.3", "--cache", cache),
                   "record", "20 s", "shorter part")
    assert "GiB" in line
    assert not (cache / "cases").exists() or not any((cache / "cases").iterdir())
