"""Baseline mode at a varying speed without a tachometer: the angle tracked over the whole sweep.

Records of the spur rig (spur-rig: motor at 20 Hz, 19/48 pair, 380 Hz mesh clear of its 501 Hz
mode; 6 s after 0.2 s dropped, 10 kHz, its own step and 2 % mesh damping, static start), the
gear1-gear2 force at 20 dB; the motor's speed follows a +/- 5 % sine of 2 s period (40
revolutions) and the input torque T0 (f / f0)^2. The test record's sine is a quarter period
later than the reference's, so the two records run through different speed histories.
Neither has a tachometer: each record's angle is tracked from its own mesh line. (The
baseline tracked before in a band fixed at +/- 2 % around the line, which holds under half
of this sweep; it refused these records.) A crack at this varying speed: docs/operating.md
(the comparison loses sensitivity even with a tachometer).
"""

import dataclasses
import warnings

import numpy as np
import pytest

from geardiag import baseline, pipeline
from geardiag.condition import follow_mesh_line
from geardiag.features import add_noise
from geardiag.io.config import load_case
from geardiag.io.profile import write_profile
from geardiag.io.signals import Signal
from geardiag.operating import OperatingProfile
from geardiag.params import Damping

ROTOR_HZ, FS, RECORD_S, DISCARD, SNR_DB, SWING, PERIOD = 20.0, 10_000.0, 6.0, 0.2, 20.0, 0.05, 2.0
CHANNEL = "contact_force:gear1-gear2"
BASE = load_case("spur-rig")
CASE = BASE
SLIP_RAD = 0.35
"""Largest tracked rotor-angle error [rad RMS] allowed: a slip of one mesh cycle, 2 pi / 19 = 0.33 rad, at
most. Without a slip the error is 0.008-0.009 rad; in 4 to 6 of 8 noise seeds of these records the phase
slips one cycle somewhere (0.12-0.24 rad RMS; docs/operating.md). A band fixed at +/- 2 % gives radians."""


def _profile(phase: float) -> OperatingProfile:
    t = np.arange(0.0, RECORD_S + 1.0, 0.05)
    speed = ROTOR_HZ * (1 + SWING * np.sin(2 * np.pi * t / PERIOD + phase))
    return OperatingProfile(t, speed, BASE.operating.input_torque * (speed / ROTOR_HZ) ** 2, "test sine")


def _simulate(folder, phase: float, crack: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The gear1-gear2 force [N] and the simulation's rotor angle [rev] of one record."""
    path = folder / f"sine-{phase:.3f}.csv"
    write_profile(_profile(phase), path)
    case = BASE.with_fault("gear1", "crack", crack) if crack else BASE
    case = dataclasses.replace(
        case, operating=dataclasses.replace(BASE.operating, rotor_speed=ROTOR_HZ, speed_profile=str(path)),
        simulation=dataclasses.replace(BASE.simulation, output_rate=FS, duration=RECORD_S + DISCARD, discard=DISCARD,
                                       initial="static", damping=Damping(mesh_ratio=0.02), keep=("contact_force",)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = pipeline.simulate(case)
    return ds.contact_force.sel(mesh="gear1-gear2").values, ds.rotor_angle.values


@pytest.fixture(scope="module")
def records(tmp_path_factory):
    folder = tmp_path_factory.mktemp("profiles")
    return {"reference": _simulate(folder, 0.0), "test": _simulate(folder, np.pi / 2)}


def _record(x, seed):
    return Signal(add_noise(x, SNR_DB, np.random.default_rng(seed)), FS, CHANNEL, "N")


def _true_variation() -> float:
    """(highest - lowest) / mean of the profile's speed over the record: 2 x 5 % for whole periods."""
    t = np.linspace(DISCARD, RECORD_S + DISCARD, 100_001)
    speed = np.interp(t, _profile(0.0).time, _profile(0.0).rotor_speed)
    return float((speed.max() - speed.min()) / speed.mean())


def _angle_error_rad(angle, true) -> float:
    """RMS of the tracked rotor angle's error [rad], the constant (unknown to a tracking) removed."""
    error = (angle - true)[np.isfinite(angle)]
    return float(2 * np.pi * np.std(error))


def test_a_healthy_pair_at_varying_speed_is_unchanged_and_its_sweep_is_tracked(records):
    (ref, ref_angle), (new, new_angle) = records["reference"], records["test"]
    reference, test = _record(ref, 1), _record(new, 2)
    result = baseline.compare(test, reference, CASE, CHANNEL)
    assert result.verdict == "unchanged", (result.reasons, [c.as_dict() for c in result.evidence])
    for signal, true in ((reference, ref_angle), (test, new_angle)):
        angle, speed, source = baseline.rotor_angle(signal, CASE)
        assert _angle_error_rad(angle, true) < SLIP_RAD, source
        assert speed.rotor_hz == pytest.approx(ROTOR_HZ, rel=1e-3) and "band" in source
    for variation in result.variations:  # quarter-revolution cells of a tracked angle: its noise adds a little
        assert variation == pytest.approx(_true_variation(), rel=0.1)
    doc = result.as_dict()
    assert doc["domain"]["domain"] == "order" and doc["domain"]["speed_variation"]["test"] == result.variations[1]
    # the sweep's segments are judged against the reference's line over their speeds
    assert result.speed_matched and doc["domain"]["speed_matched"] and "speed-matched" in result.reasons[2]
    assert all(c.matched for c in result.changes)
    for speeds, signal, true in zip(result.segment_speeds, (reference, test), (ref_angle, new_angle)):
        tracked = baseline.rotor_angle(signal, CASE)[0]  # the segments' times, from the angle they were cut by
        ok = np.isfinite(tracked)
        t = np.arange(tracked.size)[ok] / FS
        starts = np.ceil(tracked[ok][0]) + result.segment_revs * np.arange(len(speeds) + 1)
        times = np.interp(starts, tracked[ok], t)
        truth = np.diff(np.interp(times, t, true[ok])) / np.diff(times)  # the true mean speed over those times
        error = np.abs(np.asarray(speeds) / truth - 1)
        assert np.median(error) < 5e-4, error  # 1.5e-4 measured; a slip of one mesh cycle (SLIP_RAD) at most:
        assert error.max() < 1.2 / (19 * result.segment_revs), error  # 3.7e-3 measured in one segment
        assert np.ptp(truth) / np.mean(truth) > 0.03  # 15 revolutions of a 40-revolution sine: well above 1 %


def test_a_tracking_started_at_the_top_of_the_sweep_ends_in_a_band_that_just_holds_it(records):
    """A whole record's spectrum of a sweep peaks where the sine dwells, at its ends: a start there.

    From 4.6 % above the mean the band grows while the tracked speed reaches its taper, to
    +/- 19.7 % (noise seed 3), where it also holds the mesh line's shaft-order sidebands
    (+/- 1 / 19) and the angle slips (0.69 rad RMS); the last passes track again in the band
    the sweep needs.
    """
    x, true = records["test"]
    angle, band = follow_mesh_line(_record(x, 2), CASE.drivetrain, ROTOR_HZ * 1.046)
    assert band < 0.75 * _true_variation() + 0.04, band
    assert _angle_error_rad(angle, true) < SLIP_RAD
