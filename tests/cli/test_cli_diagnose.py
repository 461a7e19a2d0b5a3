"""geardiag diagnose and geardiag spectrum: JSON shape, tables, plots, the cache, and a one-line error per bad input.

Signals: simulations with the settings of tests/unit/test_diagnosis_model.py (dt = 1e-5 s,
10 kHz, 2 % mesh damping, 12 s from the static state), so the model grid cached in the
session's temporary folder serves both; noise 20 dB on the forces, 60 dB on the speeds.
"""

import dataclasses
import json
import warnings

import numpy as np
import pytest
from typer.testing import CliRunner

from geardiag import pipeline
from geardiag.analysis.speed import SpeedWarning
from geardiag.cli import app
from geardiag.features import add_noise, summarise
from geardiag.io import store
from geardiag.io.config import dumps_case, load_case
from geardiag.params import Damping, Fault

runner = CliRunner()


# the sun's grid only, five levels (0.4 off it): every gear's grid is the library tests' concern
SUN = ("--gears", "sun", "--levels", "0,0.1,0.25,0.5,0.8")


def run(*args, ok=True):
    result = runner.invoke(app, [str(a) for a in args])
    if ok:
        assert result.exit_code == 0, result.output
    return result


def simulated(level):
    base = load_case("kumar-roy-2022")
    case = dataclasses.replace(
        base, faults=(Fault("sun", "crack", level),) if level else (),
        simulation=dataclasses.replace(base.simulation, dt=1e-5, output_rate=10_000.0, duration=12.0, discard=2.0,
                                       initial="static", damping=Damping(mesh_ratio=0.02),
                                       keep=("velocity", "contact_force")))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # TimeStepWarning of the coarse test step
        return case, pipeline.simulate(case)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("signals")
    out = {}
    for name, level in (("crack", 0.4), ("healthy", 0.0)):
        case, ds = simulated(level)
        noisy = summarise(ds, case, noise_snr_db=20.0, rng=np.random.default_rng(2), time_series=True)
        noisy.attrs["case_toml"] = dumps_case(case)
        # a sensor that sees the sun-planet 1 force through an unknown gain (2.5e-3 m/s^2 per N)
        noisy["sensor"] = ("time", 2.5e-3 * noisy.contact_force.sel(mesh="sun-planet_1").values, {"units": "m/s^2"})
        out[name] = store.write(noisy, folder / f"{name}.nc")
        if level:
            t = ds.time.values
            speed = add_noise(ds.velocity.sel(dof="sun").values, 60.0, np.random.default_rng(3))
            path = folder / "sun-speed.csv"
            np.savetxt(path, np.column_stack([t - t[0], speed]), delimiter=",", header="time [s],sun speed [rad/s]",
                       comments="")
            out["csv"] = path
            config = folder / "test-case.toml"  # the same model settings, so the same cached grid
            config.write_text(dumps_case(dataclasses.replace(case, faults=())))
            out["config"] = config
    return out


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.getbasetemp() / "geardiag-grid"


def test_diagnose_json_finds_the_crack_and_a_second_run_uses_the_cache(files, cache):
    args = ("diagnose", files["crack"], "--channel", "contact_force:sun-planet_1", *SUN, "--cache", cache,
            "--workers", 2, "--json")
    out = json.loads(run(*args).stdout)
    assert {"verdict", "severity_estimate", "severity_interval", "findings"} <= set(out)
    assert out["verdict"] == "cracked sun tooth"
    low, high = out["severity_interval"]
    assert low <= 0.4 <= high and low <= out["severity_estimate"] <= high
    assert out["quantity"] == "contact_force:sun-planet_1" and out["config"].startswith("the case stored in")
    keys = {"label", "frequency_hz", "amplitude", "snr_db", "counts_as_evidence"}
    assert all(keys <= set(f) for f in out["findings"])
    assert sum(f["counts_as_evidence"] for f in out["findings"]) == out["evidence_count"] >= 2
    cached = sorted((cache / "cases").glob("*.nc"))
    stamps = [p.stat().st_mtime_ns for p in cached]
    again = json.loads(run(*args).stdout)
    assert again == out
    assert sorted((cache / "cases").glob("*.nc")) == cached and [p.stat().st_mtime_ns for p in cached] == stamps


def test_diagnose_table_and_plots(files, cache, tmp_path):
    result = run("diagnose", files["healthy"], "--channel", "contact_force:sun-planet_1", *SUN, "--cache", cache,
                 "--plot", tmp_path / "plots")
    assert "verdict: healthy" in result.stdout and "f1m" in result.stdout
    assert (tmp_path / "plots" / "spectrum-bands.png").stat().st_size > 10_000
    assert (tmp_path / "plots" / "reference-curve.png").stat().st_size > 10_000


def test_a_channel_of_unknown_gain_diagnoses_as_the_quantity_it_measures(files, cache):
    out = json.loads(run("diagnose", files["crack"], "--channel", "sensor", "--quantity", "contact_force:sun-planet_1",
                         *SUN, "--cache", cache, "--json").stdout)
    reference = json.loads(run("diagnose", files["crack"], "--channel", "contact_force:sun-planet_1", *SUN,
                               "--cache", cache, "--json").stdout)
    assert out["verdict"] == "cracked sun tooth" and out["quantity_source"] == "given"
    assert out["severity_estimate"] == pytest.approx(reference["severity_estimate"], rel=1e-6)
    assert out["findings"][0]["amplitude"] == pytest.approx(2.5e-3 * reference["findings"][0]["amplitude"], rel=1e-9)


def test_a_csv_needs_its_quantity_and_the_error_lists_the_choices(files, cache):
    result = run("diagnose", files["csv"], "--config", files["config"], "--cache", cache, ok=False)
    assert result.exit_code == 2
    line = result.stderr.strip()
    assert "does not say what it measures" in line and "--quantity" in line and "velocity:DOF" in line
    assert "sun-planet_1" in line and len(line.splitlines()) == 1


def test_diagnose_a_csv_speed_given_its_quantity(files, cache):
    out = json.loads(run("diagnose", files["csv"], "--config", files["config"], "--quantity", "velocity:sun",
                         *SUN, "--cache", cache, "--json").stdout)
    assert out["quantity"] == "velocity:sun" and out["quantity_source"] == "given"
    assert out["config"] == str(files["config"])
    assert out["verdict"] == "cracked sun tooth"
    assert out["severity_interval"][0] <= 0.4 <= out["severity_interval"][1]


def test_spectrum_labels_the_peaks(files, tmp_path):
    out = json.loads(run("spectrum", files["crack"], "--variable", "contact_force:sun-planet_1", "--band", 0, 35,
                         "--json").stdout)
    labels = {p["label"] for p in out["peaks"]}
    assert {"f1m", "2 f_sc", "4 f_sc"} <= labels
    assert all(0 <= p["frequency_hz"] <= 35 for p in out["peaks"])
    assert out["rotor_hz"] == pytest.approx(0.3, rel=1e-4)
    table = run("spectrum", files["crack"], "--variable", "velocity:sun", "--plot", tmp_path / "s.png").stdout
    assert "f2m" in table and (tmp_path / "s.png").stat().st_size > 10_000


def test_spectrum_warns_of_a_speed_the_other_stages_lines_do_not_confirm(tmp_path):
    """One line at 101.1 Hz, none else: read as the second stage's mesh line it gives 0.3618 Hz, where the first
    stage's line should stand at 30.4 Hz and does not. (A housing accelerometer of a 0.3 Hz record read so.)"""
    t = np.arange(100_000) / 1e4
    x = np.cos(2 * np.pi * 101.1 * t) + 0.1 * np.random.default_rng(3).standard_normal(t.size)
    np.savetxt(tmp_path / "one.csv", np.column_stack([t, x]), delimiter=",", header="time_s,a", comments="")
    with pytest.warns(SpeedWarning, match=r"explains one stage's mesh line only.*\(--rotor-hz\)"):
        out = json.loads(run("spectrum", tmp_path / "one.csv", "--variable", "a", "--json").stdout)
    assert out["rotor_hz"] == pytest.approx(101.1 / 279.4545, rel=1e-3)
    assert "not confirmed by the other stages" in out["rotor_hz_source"]


def _csv(path, fs, seconds, nan_at=None):
    t = np.arange(int(fs * seconds)) / fs
    x = np.cos(2 * np.pi * 25.2 * t)
    if nan_at is not None:
        x[nan_at] = np.nan
    np.savetxt(path, np.column_stack([t, x]), delimiter=",", header="time [s],sun speed [rad/s]", comments="")
    return path


@pytest.mark.parametrize(("make", "extra", "message"), [
    (lambda d, f: _csv(d / "nan.csv", 1000.0, 10.0, nan_at=123), (), "sun speed[123] = nan"),
    (lambda d, f: _csv(d / "short.csv", 1000.0, 1.0), ("--quantity", "velocity:sun"), "needs at least 6.97"),
    (lambda d, f: _csv(d / "slow.csv", 150.0, 10.0), ("--quantity", "velocity:sun"), "2 x 100.8 = 201.6 Hz"),
    (lambda d, f: f["crack"], ("--channel", "contact_force:planet_7"), "is not a mesh"),
    (lambda d, f: f["crack"], ("--channel", "nonsense"), "is not in crack.nc"),
    (lambda d, f: f["crack"], ("--channel", "sensor"), None),
    (lambda d, f: f["csv"], ("--quantity", "torque:sun"), "quantity = 'torque:sun': must be contact_force:MESH"),
    (lambda d, f: f["csv"], ("--quantity", "velocity:planet_2"), "no model reference"),
    (lambda d, f: f["csv"], ("--levels", "0,x"), "--levels"),
    (lambda d, f: f["csv"], ("--quantity", "velocity:sun", "--levels", "0.1,0.2,0.3"), "must hold 0"),
    (lambda d, f: f["csv"], ("--rotor-hz", "-1"), "--rotor-hz"),
    (lambda d, f: d / "missing.csv", (), "does not exist"),
    (lambda d, f: f["crack"], ("--channel", "contact_force:sun-planet_1", "--gears", "sun,wheel9"),
     "--gears = 'wheel9': must name gears of kumar-roy-2022"),
    (lambda d, f: f["crack"], ("--gears", ","), "--gears = ','"),
    (lambda d, f: f["crack"], ("--kind", "dent"), "--kind = 'dent': must be one of crack"),
], ids=["nan", "too-short", "sample-rate", "unknown-mesh", "unknown-channel", "not-a-model-quantity",
        "bad-quantity", "quantity-without-reference", "bad-levels", "levels-without-0", "bad-rotor-speed", "no-file",
        "unknown-gear", "no-gear", "unknown-kind"])
def test_diagnose_bad_input_is_one_clear_line(files, cache, tmp_path, make, extra, message):
    result = run("diagnose", make(tmp_path, files), *extra, "--cache", cache, ok=False)
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:"), result.stderr
    if message:
        assert message in lines[0]
    else:
        assert "--quantity" in lines[0]


@pytest.mark.parametrize(("extra", "message"), [
    (("--variable", "velocity:nowhere"), "is not a dof"),
    (("--variable", "velocity:sun", "--band", "30", "20"), "--band"),
    (("--variable", "velocity:sun", "--band", "0", "9000"), "fs/2 = 5000"),
], ids=["unknown-variable", "reversed-band", "band-above-nyquist"])
def test_spectrum_bad_input_is_one_clear_line(files, extra, message):
    result = run("spectrum", files["crack"], *extra, ok=False)
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.stderr
