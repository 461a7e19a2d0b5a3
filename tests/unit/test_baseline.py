"""Baseline mode (geardiag.baseline) on simulated records: healthy pairs unchanged, a sun crack changed and named.

Records: the reference drivetrain (kumar-roy-2022) driven at 3 Hz instead of 0.3 Hz, so 48 s
hold 144 carrier revolutions (8 segments of 18) and simulate in about a second (dt = 1e-5 s,
10 kHz, 2 % mesh damping, static start, 0.5 s discarded); the baseline compares a machine
with itself, so the speed only has to be the same in both records. Channel: the sun-planet 1
force with white noise at 20 dB SNR (each record its own seed). Loads within 10 % of each
other: the RMS level moves by up to 0.8 dB and its threshold allows 20 log10(1.1) = 0.83 dB;
every other feature is a ratio. Longer runs, more pairs and their figures:
benchmarks/bench_baseline.py.
"""

import dataclasses
import math
import warnings

import numpy as np
import pytest

import geardiag
from geardiag import baseline, pipeline
from geardiag.analysis.speed import estimate_rotor_speed
from geardiag.errors import SignalError
from geardiag.features import add_noise
from geardiag.frequencies import characteristic_frequencies
from geardiag.io.config import load_case
from geardiag.io.signals import Signal
from geardiag.params import Damping

ROTOR_HZ, FS, RECORD_S, SNR_DB = 3.0, 10_000.0, 48.0, 20.0
CHANNEL = "contact_force:sun-planet_1"
BASE = load_case("kumar-roy-2022")
CASE = dataclasses.replace(BASE, operating=dataclasses.replace(BASE.operating, rotor_speed=ROTOR_HZ))
LOADS = (0.92, 0.96, 1.0, 1.04, 1.08)
PAIRS = [(0.92, 0.92), (0.92, 0.96), (0.92, 1.0), (0.96, 1.0), (0.96, 1.04), (1.0, 1.0), (1.0, 1.04), (1.0, 1.08),
         (1.04, 1.08), (1.08, 1.08)]
"""(reference load, test load) as fractions of the nominal torque: each pair within 10 %."""


def _simulate(load: float, crack: float | None = None):
    case = CASE.with_fault("sun", "crack", crack) if crack else CASE
    case = dataclasses.replace(
        case, operating=dataclasses.replace(CASE.operating, input_torque=BASE.operating.input_torque * load),
        simulation=dataclasses.replace(BASE.simulation, dt=1e-5, output_rate=FS, duration=RECORD_S + 0.5, discard=0.5,
                                       initial="static", damping=Damping(mesh_ratio=0.02), keep=("contact_force",)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # TimeStepWarning of the coarse test step
        return pipeline.simulate(case).contact_force.sel(mesh="sun-planet_1").values


@pytest.fixture(scope="module")
def forces():
    out = {load: _simulate(load) for load in LOADS}
    out["crack"] = _simulate(1.0, 0.1)
    return out


def _record(x, seed):
    return Signal(add_noise(x, SNR_DB, np.random.default_rng(seed)), FS, CHANNEL, "N")


def test_pairs_are_within_ten_percent():
    assert len(PAIRS) == 10 and all(max(a, b) / min(a, b) <= 1.1 for a, b in PAIRS)


@pytest.mark.parametrize(("ref_load", "test_load"), PAIRS, ids=[f"{a:g}-{b:g}" for a, b in PAIRS])
def test_ten_healthy_pairs_are_unchanged(forces, ref_load, test_load):
    seed = int(1000 * ref_load + 10 * test_load)
    result = baseline.compare(_record(forces[test_load], seed + 1), _record(forces[ref_load], seed), CASE, CHANNEL,
                              rotor_hz=ROTOR_HZ, reference_rotor_hz=ROTOR_HZ)
    assert result.verdict == "unchanged", (result.reasons, [c.as_dict() for c in result.evidence])
    assert result.fault_gear is None
    rms = next(c for c in result.changes if c.name == "rms")
    assert rms.shift == pytest.approx(20 * math.log10(test_load / ref_load), abs=0.05)  # the load, seen
    assert rms.allowance == pytest.approx(20 * math.log10(1.1))


@pytest.mark.parametrize("tracked", [False, True], ids=["speed-given", "speed-tracked"])
def test_a_sun_crack_of_0_1_is_changed_and_names_the_sun(forces, tracked):
    hz = None if tracked else ROTOR_HZ
    result = baseline.compare(_record(forces["crack"], 7), _record(forces[1.0], 6), CASE, CHANNEL, rotor_hz=hz,
                              reference_rotor_hz=hz)
    assert result.verdict == "changed" and result.fault_gear == "sun", result.reasons
    sun = next(c for c in result.changes if c.name == "comb:sun")
    assert sun.rose and sun.ratio > 1.2, sun.as_dict()
    others = [c for c in result.changes if c.name.startswith("comb:") and c.name != "comb:sun"]
    assert not any(c.rose for c in others), [c.as_dict() for c in others]
    assert any(line.name.startswith("sun line") for line in result.lines)  # the lines that moved, as evidence
    doc = result.as_dict()
    assert doc["verdict"] == "changed" and doc["fault_gear"] == "sun" and doc["evidence"][0]["changed"]
    if tracked:
        assert result.speeds[1].rotor_hz == pytest.approx(ROTOR_HZ, rel=1e-4) and result.speeds[1].consistent
    # a steady speed is compared with the reference's mean: its segments span no speed to fit a line over
    assert not result.speed_matched and "not speed-matched" in result.reasons[2]
    assert not any(c.matched for c in result.changes) and len(doc["domain"]["segment_speeds_hz"]["reference"]) == 8


def test_the_comparison_as_a_dataset(forces):
    """geardiag.baseline(...) is compare(...); its result's to_xarray holds every feature and line in its unit."""
    result = geardiag.baseline(_record(forces["crack"], 7), _record(forces[1.0], 6), CASE, CHANNEL,
                               rotor_hz=ROTOR_HZ, reference_rotor_hz=ROTOR_HZ)
    ds = result.to_xarray()
    assert ds.attrs["verdict"] == result.verdict == "changed" and ds.attrs["fault_gear"] == "sun"
    assert ds.attrs["reasons"].splitlines() == list(result.reasons) and ds.attrs["Conventions"] == "CF-1.10"
    assert ds.feature.values.tolist() == [c.name for c in result.changes]
    assert ds.line.values.tolist() == [c.name for c in result.lines]
    sun = ds.sel(feature="comb:sun")
    change = next(c for c in result.changes if c.name == "comb:sun")
    assert sun.unit.item() == "dB re reference" and bool(sun.changed) and sun.mean_shift.item() == change.shift
    assert sun.threshold.item() == change.threshold and sun.test_mean.item() == change.test_mean
    assert ds.sel(feature="rms").unit.item() == "dB re 1 N"
    assert int(ds.changed.sum()) == len(result.evidence)
    assert ds.line_unit.values.tolist() == [c.unit for c in result.lines]
    assert all("long_name" in ds[name].attrs for name in ds.variables)
    assert ds.attrs["speed_matched"] == 0 and np.all(np.isnan(ds.speed_slope.values))


def test_false_alarm_rate_on_pure_noise_through_the_whole_comparison():
    """40 pairs of white-noise records on the spur rig's kinematics at a 5 % budget: at most 6 fire.

    Bonferroni makes the budget an upper bound, so the expected count is at most 2;
    P(7 or more | p = 0.05, n = 40) = 0.3 %. (With FM0 and SER compared as raw ratios
    instead of in dB, 26 of 200 pairs fired: benchmarks/bench_baseline.py.)
    """
    case = load_case("spur-rig")
    fs, hz = 2000.0, 20.0
    rng = np.random.default_rng(21)
    fired = 0
    for _ in range(40):
        ref, new = (Signal(rng.normal(size=int(fs * 4.2)), fs, "noise") for _ in range(2))
        result = baseline.compare(new, ref, case, rotor_hz=hz, reference_rotor_hz=hz, false_alarm=0.05)
        fired += result.verdict == "changed"
    assert fired <= 6, fired


def test_the_plan_of_combs_and_gears():
    gears = {g.gear: g for g in baseline.gear_plans(CASE.drivetrain)}
    freq = characteristic_frequencies(CASE.drivetrain, 1.0)
    assert gears["sun"].repetition == pytest.approx(freq.shaft_hz["sun_relative"])  # each planet: f_sc
    assert gears["ring"].repetition == pytest.approx(1.0) and gears["sun"].teeth == 22
    summed = {g.gear: g for g in baseline.gear_plans(CASE.drivetrain, summed=True)}
    assert summed["sun"].repetition == pytest.approx(freq.fault_hz["sun"])  # n f_sc
    assert summed["ring"].repetition == pytest.approx(freq.fault_hz["ring"])  # n f_c
    combs = {c.name: c for c in baseline.comb_plans(tuple(gears.values()), freq.mesh_hz, 400.0, 18)}
    assert "gear2+gear3" in combs  # one shaft, one comb
    sun = combs["sun"]
    assert 22 not in sun.harmonics and 44 not in sun.harmonics  # mesh harmonics belong to no single gear
    assert sun.top == pytest.approx(4 * 84.0)


def test_too_short_a_reference_says_how_long_it_must_be():
    case = load_case("spur-rig")
    x = Signal(np.random.default_rng(0).normal(size=2000), 2000.0, "noise")
    with pytest.raises(SignalError, match="too short: 8 segments need at least"):
        baseline.compare(x, x, case, rotor_hz=20.0, reference_rotor_hz=20.0)


def test_a_valid_speed_estimate_is_consistent_and_a_false_lock_is_not():
    """The speed check: the real turbine record confirms two stages; a 'rig' whose 32x family sits where the
    turbine's f1m is expected does not."""
    x = _simulate(1.0)[: int(8 * FS)]
    ratios = characteristic_frequencies(CASE.drivetrain, 1.0).mesh_hz
    good = estimate_rotor_speed(add_noise(x, SNR_DB, np.random.default_rng(1)), FS, ratios, ROTOR_HZ, top_hz=4900)
    assert good.consistent and len(good.stage_lines) - len(good.missing_stages) >= 2
    t = np.arange(int(8 * FS)) / FS
    shaft = 0.9 * ratios["stage1"] * ROTOR_HZ  # a shaft line 10 % below the expected f1m, its harmonics, its mesh
    rig = sum(np.cos(2 * np.pi * h * shaft * t) / h for h in range(1, 8)) + 3 * np.cos(2 * np.pi * 32 * shaft * t / 16)
    rig += np.random.default_rng(2).normal(0, 0.05, t.size)
    bad = estimate_rotor_speed(rig, FS, ratios, ROTOR_HZ, top_hz=4900)
    assert not bad.consistent and "stage2" in bad.missing_stages
    assert "explains one stage's mesh line only" in bad.inconsistency()
