"""geardiag diagnose (model and baseline mode) and spectrum: the case a file stores, and inputs that contradict it.

Each bad input ends in one ``error:`` line naming the option or the file's attribute, the value and
what would be valid, exit 2, before any long computation (:func:`clirun.assert_refused`).

Records: synthetic geardiag NetCDF files (a ``contact_force`` channel over ``time``, the case in
``case_toml``) of the 32/80 spur pair of tests/unit/test_baseline_cli.py, its 32-tooth wheel at
25 Hz: the mesh line and its second harmonic plus white noise; the "faulty" record adds lines on
the 80-tooth gear's comb (0.4 j orders) that are no other gear's. No simulation runs.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from geardiag.errors import ParameterError
from geardiag.io import store
from geardiag.io.config import dumps_case, load_case
from geardiag.params import Fault

from .clirun import assert_refused, cli

FS, HZ, SECONDS = 5000.0, 25.0, 12.0
CHANNEL = "contact_force:gear1-gear2"
RIG = (Path(__file__).resolve().parents[1] / "configs" / "rig-32-80.toml").read_text()


def _write(path, x, fs, case_toml):
    t = np.arange(x.size) / fs
    ds = xr.Dataset({"contact_force": (("time", "mesh"), x[:, None], {"units": "N"})},
                    coords={"time": ("time", t, {"units": "s"}), "mesh": ["gear1-gear2"]})
    if case_toml is not None:
        ds.attrs["case_toml"] = case_toml
    return store.write(ds, path)


def _record(path, seed, case_toml, fault=0.0, seconds=SECONDS, fs=FS):
    rng = np.random.default_rng(seed)
    t = np.arange(int(fs * seconds)) / fs
    x = sum(np.cos(2 * np.pi * h * 32 * HZ * t + h) / h for h in range(1, 3)) + rng.normal(0, 0.3, t.size)
    for j in (3, 7, 9, 11, 13):  # 0.4 j orders of the wheel: the 80-tooth gear's own lines
        x = x + fault * np.cos(2 * np.pi * 0.4 * j * HZ * t + j)
    return _write(path, x, fs, case_toml)


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    d = tmp_path_factory.mktemp("rig")
    (d / "rig.toml").write_text(RIG)
    case = load_case(str(d / "rig.toml"))
    healthy, faulty = dumps_case(case), dumps_case(dataclasses.replace(
        case, operating=dataclasses.replace(case.operating, input_torque=5.0)))  # same machine, another load
    spur = load_case("spur-rig")
    return {"ref": _record(d / "ref.nc", 1, healthy), "faulty": _record(d / "faulty.nc", 3, faulty, fault=0.05),
            "other": _record(d / "other.nc", 2, dumps_case(load_case("kumar-roy-2022"))),
            "plain": _record(d / "plain.nc", 4, None, seconds=2.0),
            "short": _record(d / "short.nc", 5, dumps_case(spur), seconds=0.3, fs=20_000.0),
            "config": d / "rig.toml", "dir": d}


def _json(run):
    assert run.exit_code == 0, (run.stdout, run.stderr)
    return json.loads(run.stdout)


# -- 1. baseline mode reads with the record's stored case ------------------------------------

def test_baseline_reads_with_the_case_the_record_stores(rig):
    out = _json(cli("diagnose", rig["faulty"], "--baseline", rig["ref"], "--channel", CHANNEL, "--json"))
    assert out["config"] == "the case stored in faulty.nc"
    assert out["verdict"] == "changed" and out["fault_gear"] == "gear2"
    gears = {f["name"].split(":")[1] for f in out["features"] if ":" in f["name"]}
    assert gears == {"gear1", "gear2"}, gears  # the rig's gears, not kumar-roy-2022's sun, planet, ..., gear4
    assert out["speed"]["test"]["rotor_hz"] == pytest.approx(HZ, rel=1e-3)  # tracked without --rotor-hz
    given = _json(cli("diagnose", rig["faulty"], "--baseline", rig["ref"], "--channel", CHANNEL, "-c", rig["config"],
                      "--rotor-hz", HZ, "--json"))
    assert given["config"] == str(rig["config"]) and given["fault_gear"] == "gear2"


# -- 2. a baseline from another machine --------------------------------------------------------

@pytest.mark.parametrize("config", [None, "spur-rig"], ids=["stored", "config-given"])
def test_a_baseline_of_another_drivetrain_is_refused(rig, config):
    extra = () if config is None else ("-c", config)
    assert_refused(cli("diagnose", rig["faulty"], "--baseline", rig["other"], "--channel", CHANNEL, *extra),
                   "other.nc", "kumar-roy-2022", "faulty.nc", "'rig'", "same machine")


@pytest.mark.parametrize("command", [("diagnose", "{r}", "--baseline", "{r}", "--channel", CHANNEL),
                                     ("diagnose", "{r}", "--channel", CHANNEL, "--gears", "gear1"),
                                     ("spectrum", "{r}", "--variable", CHANNEL)], ids=["baseline", "model", "spectrum"])
def test_a_config_of_another_machine_than_the_records_is_refused(rig, command):
    """-c spur-rig on the rig's record: other teeth, other combs (once compared without a word); the rig's own
    config, another load or not, is the same machine."""
    args = [a.replace("{r}", str(rig["faulty"])) for a in command]
    assert_refused(cli(*args, "-c", "spur-rig"), "-c CONFIG = 'spur-rig'", "is not the machine of faulty.nc",
                   "'rig'", "leave it out")
    with pytest.raises(ParameterError, match="is not the machine of"):
        store.case_for(rig["faulty"], load_case("spur-rig"))
    assert store.case_for(rig["faulty"], load_case(str(rig["config"])))[1] == "given"

# -- 3. a given rotor speed the record cannot hold --------------------------------------------


@pytest.mark.parametrize(("rotor_hz", "fragment"), [("1e300", "beyond the band read (0.45 fs)"),
                                                   ("1e-300", "at this speed it is too short")],
                         ids=["above-nyquist", "too-few-revolutions"])
def test_baseline_rotor_speed_beyond_the_record_is_refused(rig, rotor_hz, fragment):
    assert_refused(cli("diagnose", rig["faulty"], "--baseline", rig["ref"], "--channel", CHANNEL, "-c", rig["config"],
                       "--rotor-hz", rotor_hz, trace_memory=True), "--rotor-hz", fragment)


# -- 4. --quantity contradicting the channel name -----------------------------------------------

def test_model_mode_quantity_contradicting_the_channel_is_refused(rig):
    line = assert_refused(cli("diagnose", rig["short"], "--channel", CHANNEL, "--quantity", "velocity:gear2"))
    assert "--quantity = 'velocity:gear2'" in line and f"channel {CHANNEL}" in line
    line = assert_refused(cli("diagnose", rig["short"], "--channel", CHANNEL, "--quantity", CHANNEL))
    assert "contradicts" not in line  # the same quantity: the 0.3 s record is refused for its length


def test_baseline_quantity_contradicting_the_channel_is_refused(rig):
    line = assert_refused(cli("diagnose", rig["faulty"], "--baseline", rig["ref"], "--channel", CHANNEL,
                              "--quantity", "velocity:gear1"))
    assert "--quantity = 'velocity:gear1'" in line and f"channel {CHANNEL}" in line


# -- 5. model-mode options in baseline mode ---------------------------------------------------

@pytest.mark.parametrize("extra", [("--levels", "0,0.1,0.2"), ("--kind", "spall"), ("--kind", "crack"),
                                   ("--plot", "PLOTS"), ("--cache", "CACHE"), ("--workers", "2")],
                         ids=["levels", "kind", "kind-default-named", "plot", "cache", "workers"])
def test_model_mode_options_are_refused_in_baseline_mode(rig, extra):
    extra = tuple(str(rig["dir"] / e) if e in ("PLOTS", "CACHE") else e for e in extra)
    assert_refused(cli("diagnose", rig["faulty"], "--baseline", rig["ref"], "--channel", CHANNEL, *extra),
                   extra[0], "model-based")
    assert not (rig["dir"] / "PLOTS").exists() and not (rig["dir"] / "CACHE").exists()


def test_baseline_judges_only_the_gears_named(rig):
    out = _json(cli("diagnose", rig["faulty"], "--baseline", rig["ref"], "--channel", CHANNEL, "--gears", "gear1",
                    "--json"))
    names = [f["name"] for f in out["features"]]
    assert "comb:gear1" in names and "fm0:gear1" in names
    assert not [n for n in names if n.endswith("gear2")], names
    assert out["fault_gear"] != "gear2"


def test_baseline_gears_must_be_the_drivetrains(rig):
    assert_refused(cli("diagnose", rig["faulty"], "--baseline", rig["ref"], "--channel", CHANNEL, "--gears", "sun"),
                   "--gears", "'sun'", "gear1, gear2")


# -- 6. a stored case that is present but invalid ------------------------------------------------

def _corrupt(rig, name, how):
    text = dumps_case(dataclasses.replace(load_case("spur-rig"), faults=(Fault("gear1", "crack", 0.3),)))
    text = {"not-toml": "this is [not toml", "teeth-0": text.replace("teeth = 19", "teeth = 0", 1),
            "severity-1.5": text.replace("severity = 0.3", "severity = 1.5")}[how]
    assert text != dumps_case(load_case("spur-rig"))
    return _record(rig["dir"] / name, 6, text, seconds=1.0)


CORRUPT = ["not-toml", "teeth-0", "severity-1.5"]
PROBLEM = {"not-toml": "not TOML", "teeth-0": "teeth", "severity-1.5": "severity"}


@pytest.mark.parametrize("how", CORRUPT)
def test_spectrum_refuses_a_corrupt_stored_case(rig, how):
    path = _corrupt(rig, f"spectrum-{how}.nc", how)
    assert_refused(cli("spectrum", path, "--variable", CHANNEL), "case_toml", PROBLEM[how], "-c CONFIG")
    out = _json(cli("spectrum", path, "--variable", CHANNEL, "-c", "spur-rig", "--json"))  # the override
    assert out["config"] == "spur-rig"


@pytest.mark.parametrize("how", CORRUPT)
def test_diagnose_refuses_a_corrupt_stored_case(rig, how):
    path = _corrupt(rig, f"diagnose-{how}.nc", how)
    assert_refused(cli("diagnose", path, "--channel", CHANNEL), "case_toml", PROBLEM[how], "-c CONFIG")
    assert_refused(cli("diagnose", path, "--baseline", rig["ref"], "--channel", CHANNEL), "case_toml", PROBLEM[how])


def test_a_missing_stored_case_falls_back_to_the_reference_and_says_so(rig):
    out = _json(cli("spectrum", rig["plain"], "--variable", CHANNEL, "--json"))
    assert out["config"].startswith("kumar-roy-2022") and "plain.nc stores no case" in out["config"]
