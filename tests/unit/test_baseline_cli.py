"""geardiag diagnose SIGNAL --baseline REFERENCE: JSON verdict and gear, a table, a one-line error.

Synthetic rig records (CSV, no time column): a 32/80 spur pair whose 32-tooth wheel turns at
25 Hz, its mesh line and harmonics plus white noise; the "faulty" record adds lines on the
80-tooth gear's comb (multiples of 10 Hz) that are no other gear's.
"""

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from geardiag.cli import app

runner = CliRunner()
FS, HZ = 5000.0, 25.0
CONFIG = (Path(__file__).resolve().parents[1] / "configs" / "rig-32-80.toml").read_text()


def _record(path, seed, fault=0.0):
    rng = np.random.default_rng(seed)
    t = np.arange(int(FS * 12)) / FS
    x = sum(np.cos(2 * np.pi * h * 32 * HZ * t + h) / h for h in range(1, 3)) + rng.normal(0, 0.3, t.size)
    for j in (3, 7, 9, 11, 13):  # 0.4 j orders of the wheel: the 80-tooth gear's own lines
        x = x + fault * np.cos(2 * np.pi * 0.4 * j * HZ * t + j)
    np.savetxt(path, x[:, None], delimiter=",", header="a1", comments="")
    return path


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("baseline")
    (d / "rig.toml").write_text(CONFIG)
    return {"ref": _record(d / "ref.csv", 1), "healthy": _record(d / "healthy.csv", 2),
            "faulty": _record(d / "faulty.csv", 3, fault=0.05), "config": d / "rig.toml"}


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.mark.parametrize(("name", "verdict", "gear"), [("healthy", "unchanged", None), ("faulty", "changed", "gear2")])
def test_json_verdict_and_gear(files, name, verdict, gear):
    result = run("diagnose", files[name], "--baseline", files["ref"], "-c", files["config"], "--fs", FS, "--json")
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert out["mode"] == "baseline" and out["verdict"] == verdict and out["fault_gear"] == gear
    assert out["speed"]["test"]["rotor_hz"] == pytest.approx(HZ, rel=1e-3)  # tracked from the mesh line
    if gear:
        assert any(e["name"] == "comb:gear2" and e["changed"] for e in out["evidence"])


def test_table(files):
    result = run("diagnose", files["faulty"], "--baseline", files["ref"], "-c", files["config"], "--fs", FS,
                 "--rotor-hz", HZ)
    assert result.exit_code == 0, result.output
    assert "verdict: changed; the gear2 comb changed" in result.stdout and "comb:gear2" in result.stdout


def test_a_bad_reference_is_one_line(files, tmp_path):
    result = run("diagnose", files["faulty"], "--baseline", tmp_path / "missing.csv", "-c", files["config"], "--fs", FS)
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "does not exist" in lines[0]
