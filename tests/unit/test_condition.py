"""The conditioning stage: a record and its speed reference -> the record in the rotor-angle domain.

Synthetic records: lines locked to the rotor at the drivetrain's mesh orders, at a speed
that varies as a sine or a ramp, with the tachometer's pulse train made from the same
angle, so every angle, speed and line is known exactly.
"""

import math
import warnings

import numpy as np
import pytest
from typer.testing import CliRunner

from geardiag.analysis.order import angle_error
from geardiag.analysis.spectra import amplitude_spectrum
from geardiag.analysis.speed import SpeedWarning
from geardiag.cli import app
from geardiag.condition import (
    Tacho,
    angle_speed,
    angle_speed_range,
    condition,
    read_tacho,
    speed_samples,
    tacho_rotor_angle,
    to_angle_domain,
)
from geardiag.diagnose.run import conditioned_record
from geardiag.errors import SignalError
from geardiag.features import gear_combs
from geardiag.frequencies import characteristic_frequencies
from geardiag.io.config import load_case
from geardiag.io.signals import Signal
from geardiag.measurement.tacho import pulse_train

CASE = load_case("kumar-roy-2022")
FS = 4000.0
ROTOR = 0.3  # [Hz]
MESH = characteristic_frequencies(CASE.drivetrain, 1.0).mesh_hz  # mesh orders of the rotor
SHAFT = characteristic_frequencies(CASE.drivetrain, 1.0).shaft_hz


def rotor_rev(t, kind, amplitude, period=20.0):
    """Rotor angle [rev] for a speed ROTOR (1 + amplitude s(t)): s a sine of ``period`` or a ramp -1..1."""
    if kind == "sine":
        return ROTOR * (t + amplitude * period / (2 * np.pi) * (1 - np.cos(2 * np.pi * t / period)))
    duration = t[-1]
    return ROTOR * (t + amplitude * (t ** 2 / duration - t))


def record(duration=40.0, kind="sine", amplitude=0.1, noise=0.0, seed=0):
    """Every stage's first mesh line (orders of the rotor), its angle, and a 60-pulse generator tachometer."""
    t = np.arange(int(duration * FS)) / FS
    rev = rotor_rev(t, kind, amplitude)
    x = sum(np.cos(2 * np.pi * order * rev) / (k + 1) for k, order in enumerate(MESH.values()))
    x = x + noise * np.random.default_rng(seed).standard_normal(t.size)
    tacho = Tacho(Signal(pulse_train(2 * np.pi * rev * SHAFT["generator"], 60), FS, "tacho:generator", "V"),
                  "generator", 60)
    return Signal(x, FS, "contact_force:sun-planet_1", "N"), rev, tacho


@pytest.mark.parametrize("kind", ["sine", "ramp"])
def test_tacho_angle_error_is_below_a_milliradian_at_10_percent_speed_variation(kind):
    signal, rev, tacho = record(kind=kind, amplitude=0.1)
    angle = tacho_rotor_angle(signal, tacho, CASE.drivetrain)
    _, variation = angle_speed(rev, FS)
    assert variation == pytest.approx(0.2, rel=0.03)  # +/- 10 % (quarter-revolution cells: a ramp reads 2 % short)
    assert angle_error(angle, rev) < 1e-3  # [rad RMS], rotor angle, inside the first and last pulse
    assert np.isnan(angle[0]) and np.isfinite(angle[signal.samples.size // 2])


@pytest.mark.parametrize("shaft", ["rotor", "carrier", "sun", "planet_2", "generator"])
def test_a_tacho_on_any_shaft_gives_the_rotor_angle(shaft):
    ratio = 1.0 if shaft == "rotor" else SHAFT["planet" if shaft.startswith("planet") else shaft]
    signal, rev, _ = record(duration=60.0, kind="ramp", amplitude=0.03)
    train = pulse_train(2 * np.pi * rev * abs(ratio), 4)
    angle = tacho_rotor_angle(signal, Tacho(Signal(train, FS, f"tacho:{shaft}", "V"), shaft, 4), CASE.drivetrain)
    assert angle_error(angle, rev) < 1e-3


def test_a_tacho_with_its_own_rate_and_start_gives_the_same_angle():
    signal, rev, tacho = record(kind="ramp", amplitude=0.05)
    slow = Signal(tacho.signal.samples[::2], FS / 2, tacho.signal.name, "V", start=0.0)
    late = Signal(signal.samples[4000:], FS, signal.name, "N", start=1.0)  # the record starts 1 s after the tacho
    angle = tacho_rotor_angle(late, Tacho(slow, "generator", 60), CASE.drivetrain)
    assert angle_error(angle, rev[4000:]) < 2e-3


def test_order_domain_puts_every_locked_line_back_on_one_frequency():
    signal, rev, tacho = record(kind="sine", amplitude=0.05)
    out = to_angle_domain(signal, tacho_rotor_angle(signal, tacho, CASE.drivetrain), angle_speed(rev, FS)[0])
    spec, raw = amplitude_spectrum(out.samples, out.sample_rate), amplitude_spectrum(signal.samples, FS)
    mean = angle_speed(rev, FS)[0]
    for k, order in enumerate(MESH.values()):
        f = order * mean
        near = np.abs(spec.frequency - f) < 0.05 * f
        # one line, read by a Hann window within its scalloping loss (at most 1.42 dB)
        assert 0.84 / (k + 1) <= spec.amplitude[near].max() <= 1.01 / (k + 1)
        smeared = np.abs(raw.frequency - f) < 0.05 * f
        assert raw.amplitude[smeared].max() < 0.5 / (k + 1)  # in Hz the same line is spread over +/- 5 %
    assert out.sample_rate >= FS  # no frequency of the record lost at its slowest speed
    known = tacho_rotor_angle(signal, tacho, CASE.drivetrain)
    span = np.nanmax(known) - np.nanmin(known)  # the whole known angle is kept, not only whole revolutions
    assert out.duration * mean == pytest.approx(span, abs=2 / (out.sample_rate / mean))


def test_condition_keeps_a_constant_speed_record_in_time_and_resamples_a_varying_one():
    resolution, top = gear_combs(CASE.drivetrain)[0].needed_record(ROTOR)
    steady, _, tacho = record(kind="sine", amplitude=0.0)
    kept = condition(steady, CASE.drivetrain, resolution_hz=resolution, top_hz=top, tacho=tacho)
    assert kept.domain == "time" and kept.signal is steady and kept.rotor_hz == pytest.approx(ROTOR, rel=1e-5)
    assert kept.variation < kept.threshold
    varying, rev, tacho = record(kind="ramp", amplitude=0.03)
    out = condition(varying, CASE.drivetrain, resolution_hz=resolution, top_hz=top, tacho=tacho)
    assert out.domain == "order" and out.variation == pytest.approx(angle_speed(rev, FS)[1], rel=0.02)
    assert "order domain" in out.note and "tacho:generator" in out.note
    given = condition(varying, CASE.drivetrain, resolution_hz=resolution, top_hz=top, rotor_hz=0.3)
    assert given.domain == "time" and given.signal is varying


@pytest.mark.parametrize(("kind", "amplitude"), [("sine", 0.03), ("ramp", 0.03), ("sine", 0.0)])
def test_without_a_tacho_the_mesh_line_phase_gives_the_angle(kind, amplitude):
    signal, rev, _ = record(duration=60.0, kind=kind, amplitude=amplitude, noise=1.0)
    conditioned, speed = conditioned_record(signal, CASE, gear_combs(CASE.drivetrain)[:1])
    mean, variation = angle_speed(rev, FS)
    assert speed.rotor_hz == pytest.approx(mean, rel=2e-4)
    assert conditioned.domain == ("order" if amplitude else "time")
    if amplitude:
        assert conditioned.variation == pytest.approx(variation, rel=0.1)


def test_bad_tachometers_are_refused_with_the_field():
    signal, _, tacho = record(duration=5.0)
    with pytest.raises(SignalError) as info:
        tacho_rotor_angle(signal, Tacho(tacho.signal, "intermediate", 60), CASE.drivetrain)
    assert info.value.field == "tacho_shaft" and "generator" in info.value.expected
    with pytest.raises(SignalError) as info:
        Tacho(tacho.signal, "generator", 0)
    assert info.value.field == "tacho_ppr"
    far = Signal(tacho.signal.samples, FS, "tacho:generator", "V", start=100.0)
    with pytest.raises(SignalError, match="do not overlap"):
        tacho_rotor_angle(signal, Tacho(far, "generator", 60), CASE.drivetrain)
    with pytest.raises(SignalError, match="not both"):
        conditioned_record(signal, CASE, gear_combs(CASE.drivetrain)[:1], rotor_hz=0.3, tacho=tacho)


@pytest.mark.parametrize("given", [30, 120, 61])
def test_a_tachometer_whose_pulses_per_revolution_are_wrong_is_warned_of(given):
    """60 pulses per revolution read as 30, 120 or 61: the tachometer's speed is 2, 1/2 or 60/61 of the true one,
    and the mesh lines of every stage, at the true speed, say so; read right, nothing is said."""
    signal, rev, tacho = record(duration=40.0, kind="sine", amplitude=0.05)
    combs = gear_combs(CASE.drivetrain)[:1]
    with warnings.catch_warnings():
        warnings.simplefilter("error", SpeedWarning)
        conditioned_record(signal, CASE, combs, tacho=tacho)
    with pytest.warns(SpeedWarning, match=r"mesh lines of every stage put it at 0\.3\d* Hz.*tacho_ppr") as caught:
        conditioned_record(signal, CASE, combs, tacho=Tacho(tacho.signal, "generator", given))
    assert f"{given} pulse(s)/rev" in str(caught[0].message)
    assert f"({60 / given:.3g} times)" in str(caught[0].message)


def test_a_right_tachometer_beside_lines_of_another_consistent_speed_is_not_doubted():
    """Every stage's line also at 1.2 times its order, three times as strong (as a housing accelerometer of
    two-stage-planetary shows 0.248 Hz consistent for its tachometer's 0.2017 Hz): the lines where the
    tachometer puts them stand, so nothing is said."""
    signal, rev, tacho = record(duration=40.0, kind="sine", amplitude=0.05)
    other = sum(3 * np.cos(2 * np.pi * 1.2 * order * rev) for order in MESH.values())
    confusing = Signal(signal.samples + other, FS, signal.name, signal.unit)
    with warnings.catch_warnings():
        warnings.simplefilter("error", SpeedWarning)
        conditioned_record(confusing, CASE, gear_combs(CASE.drivetrain)[:1], tacho=tacho)


def test_a_given_rotor_speed_the_mesh_lines_contradict_is_warned_of():
    """A constant 0.3 Hz record given as 0.31 Hz (3 %): the lines say 0.3; given as 0.3, nothing is said."""
    signal, _, _ = record(duration=40.0, kind="sine", amplitude=0.0)
    combs = gear_combs(CASE.drivetrain)[:1]
    with warnings.catch_warnings():
        warnings.simplefilter("error", SpeedWarning)
        conditioned_record(signal, CASE, combs, rotor_hz=0.3)
    with pytest.warns(SpeedWarning, match=r"rotor speed 0\.31 Hz from the given constant rotor speed, but the mesh "
                                          r"lines of every stage put it at 0\.3 Hz .*\(rotor_hz\)"):
        conditioned_record(signal, CASE, combs, rotor_hz=0.31)


def test_read_tacho_takes_shaft_and_pulses_from_a_csv_only_when_given(tmp_path):
    signal, _, tacho = record(duration=2.0)
    path = tmp_path / "rec.csv"
    t = np.arange(signal.samples.size) / FS
    np.savetxt(path, np.column_stack([t, signal.samples, tacho.signal.samples]), delimiter=",",
               header="time,accel,tacho", comments="")
    with pytest.raises(SignalError) as info:
        read_tacho(path, "tacho")
    assert info.value.field == "tacho_shaft"
    got = read_tacho(path, "tacho", shaft="generator", pulses_per_rev=60)
    assert got.shaft == "generator" and got.pulses_per_rev == 60 and got.signal.sample_rate == pytest.approx(FS)


@pytest.mark.parametrize(("args", "where"), [
    (["--tacho-ppr", "0", "--tacho", "tacho"], "--tacho-ppr = 0"),
    (["--tacho-shaft", "generator"], "--tacho-shaft"),
    (["--tacho", "tacho:generator", "--rotor-hz", "0.3"], "not both"),
])
def test_cli_tacho_options_are_checked_first(tmp_path, args, where):
    path = tmp_path / "x.csv"
    path.write_text("time_s,a\n0,1\n0.001,2\n")
    result = CliRunner().invoke(app, ["diagnose", str(path), "--quantity", "contact_force:sun-planet_1", *args])
    assert result.exit_code == 2 and where in result.output and "Traceback" not in result.output
    assert len(result.output.strip().splitlines()) == 1, result.output


def test_angle_speed_of_a_known_angle():
    t = np.arange(0, 100, 1 / FS)  # 30 revolutions: 120 quarter-revolution cells, the end cells 1/120 of the span in
    mean, variation = angle_speed(rotor_rev(t, "ramp", 0.05), FS)
    assert mean == pytest.approx(ROTOR, rel=1e-6) and variation == pytest.approx(0.1 * (1 - 1 / 120), rel=2e-3)
    assert math.isclose(angle_speed(ROTOR * t, FS)[1], 0.0, abs_tol=1e-9)


def test_the_speed_history_of_a_known_angle():
    """Quarter-revolution cells of a ramp: each cell's mean speed at its middle, the ends extrapolated, time from 0."""
    t = np.arange(0, 100, 1 / FS)
    times, speed = speed_samples(rotor_rev(t, "ramp", 0.05), FS)
    assert times[0] == 0.0 and times[-1] == pytest.approx(t[-1], abs=1e-9) and np.all(np.diff(times) > 0)
    true = ROTOR * (1 + 0.05 * (2 * times / t[-1] - 1))  # the ramp's speed, linear in time: a cell's mean at its middle
    np.testing.assert_allclose(speed, true, rtol=1e-5)  # the ends too: the record's speed where it starts and ends
    assert abs(speed[0] - speed[1]) > 10 * 1e-5 * speed[0]  # the first cell's mean, repeated, would be off


def test_the_order_domain_record_states_its_speed_range():
    signal, rev, tacho = record(kind="ramp", amplitude=0.05)
    out = condition(signal, CASE.drivetrain, resolution_hz=0.01, top_hz=100.0, tacho=tacho)
    mean, low, high = angle_speed_range(rev, FS)
    assert out.domain == "order" and out.speed_range == pytest.approx((low / mean, high / mean), rel=1e-3)
    assert out.speed_range[0] == pytest.approx(0.95, abs=0.005) and out.speed_range[1] == pytest.approx(1.05, abs=0.005)
    assert out.as_dict()["speed_range"] == list(out.speed_range)
    times, speed = out.history  # what the model grid follows
    assert times[-1] == pytest.approx(signal.duration, abs=2 / ROTOR / 60)  # within a tacho pulse of each end
    assert speed.min() / mean == pytest.approx(out.speed_range[0], abs=0.003)
    steady = condition(signal, CASE.drivetrain, resolution_hz=0.01, top_hz=100.0, rotor_hz=ROTOR)
    assert steady.speed_range == (1.0, 1.0) and steady.history is None


def test_an_order_domain_grid_follows_the_records_speed(tmp_path):
    """The record's speed history becomes the grid's speed profile: after the grid's discard, at the region-2 torque."""
    from geardiag.diagnose.grid import GRID_DISCARD_S, grid_cases, record_operation
    from geardiag.io.profile import read_profile
    from geardiag.operating import profile_state

    signal, _, tacho = record(kind="ramp", amplitude=0.05)
    out = condition(signal, CASE.drivetrain, resolution_hz=0.01, top_hz=100.0, tacho=tacho)
    op, record_s = record_operation(CASE, out.history, out.rotor_hz, tmp_path)
    times, speed = out.history
    assert record_s == times[-1] and op.wind is None
    profile = read_profile(op.speed_profile)
    recorded = profile.time >= GRID_DISCARD_S
    assert profile.time[0] == 0.0 and np.all(np.diff(profile.time) > 0)
    np.testing.assert_allclose(profile.time[recorded], GRID_DISCARD_S + times, rtol=1e-12)
    np.testing.assert_allclose(profile.rotor_speed[recorded], speed, rtol=1e-12)
    lead = profile.time[~recorded]  # before the record: the record's first seconds reflected through its start
    np.testing.assert_allclose(profile.rotor_speed[~recorded], 2 * speed[0] - np.interp(GRID_DISCARD_S - lead, times,
                                                                                          speed), rtol=1e-12)
    around = profile_state(profile, GRID_DISCARD_S + np.array([-1e-6, 1e-6])).acceleration
    start = (speed[1] - speed[0]) / (times[1] - times[0])  # the history's own acceleration where it starts
    assert start > 0 and around == pytest.approx([start, start], rel=1e-9)  # a constant lead-in would give 0 before
    region2 = CASE.operating.input_torque * (profile.rotor_speed / out.rotor_hz) ** 2
    np.testing.assert_allclose(profile.input_torque, region2, rtol=1e-12)
    again, _ = record_operation(CASE, out.history, out.rotor_hz, tmp_path)
    other, _ = record_operation(CASE, (times, 1.01 * speed), out.rotor_hz, tmp_path)
    assert again.speed_profile == op.speed_profile != other.speed_profile  # by content: one record, one cached grid
    assert len(list((tmp_path / "profiles").iterdir())) == 2
    cases = grid_cases(CASE, out.rotor_hz, (0.0, 0.2), gear_combs(CASE.drivetrain)[:1], record_s=record_s,
                       operating=op)
    assert [c.operating.speed_profile for c in cases] == [op.speed_profile] * 2
    sim = cases[0].simulation
    assert (sim.initial, sim.discard, sim.duration) == ("static", GRID_DISCARD_S, GRID_DISCARD_S + record_s)


def test_a_lead_in_reflects_the_records_start_and_never_stops_the_rotor():
    from geardiag.diagnose.grid import lead_in

    t = np.linspace(0.0, 4.0, 41)
    t2, f2 = lead_in(t, 1.0 + 0.1 * t, 2.0)
    assert t2[0] == 0.0 and np.all(np.diff(t2) > 0) and np.allclose(t2[-t.size:], 2.0 + t)
    np.testing.assert_allclose(f2, 1.0 + 0.1 * (t2 - 2.0), rtol=1e-12)  # a ramp's reflection is the ramp itself
    _, fast = lead_in(t, 1.0 + t ** 2, 2.0)  # 5 times its first speed by 2 s: the reflection would reach -3
    assert fast.min() == 0.5
    short, held = lead_in(t[:6], 1.0 + 0.1 * t[:6], 2.0)  # 0.5 s of history: held at its last speed beyond
    assert short[0] == 0.0 and held[0] == pytest.approx(0.95)


def test_a_turbines_grid_gives_the_rotor_the_torque_that_keeps_it_on_the_records_speed():
    """With its rotor described ([operating.wind]), the region-2 generator k omega^2 and the rigid balance J omega'.

    On a simulated wind that is the aerodynamic torque: read at the profile's own 0.05 s knots,
    36 N m RMS off a mean of 2.6e5 N m (measured); the law without a rotor, T0 (f / f_mean)^2,
    is 3.0e4 N m off.
    """
    import dataclasses

    from geardiag.diagnose.grid import record_profile
    from geardiag.model.torsional import torsional_model
    from geardiag.operating import equivalent_inertia, wind_profile
    from geardiag.params import Wind

    turbine = dataclasses.replace(CASE, operating=dataclasses.replace(
        CASE.operating, wind=Wind(turbulence_intensity=0.2, seed=3)))
    inertia = equivalent_inertia(torsional_model(turbine.drivetrain, turbine.operating))
    wind = wind_profile(turbine.operating.wind, inertia, 30.0, np.random.default_rng(3))
    mean = float(wind.rotor_speed.mean())
    balanced = record_profile(turbine, (wind.time, wind.rotor_speed), mean, 0.0)
    error = balanced.input_torque - wind.input_torque
    assert np.sqrt(np.mean(error ** 2)) < 1e-3 * wind.input_torque.mean()
    law = record_profile(CASE, (wind.time, wind.rotor_speed), mean, 0.0).input_torque
    np.testing.assert_allclose(law, CASE.operating.input_torque * (wind.rotor_speed / mean) ** 2, rtol=1e-12)
    assert np.sqrt(np.mean((law - wind.input_torque) ** 2)) > 0.05 * wind.input_torque.mean()


def test_a_grid_without_a_rotor_loads_the_records_speed_by_the_cases_torque_law():
    """``[operating] torque_law``: T0 (f / f_mean)^2 by default, T0 throughout when the case says "constant"."""
    import dataclasses

    from geardiag.diagnose.grid import record_profile, record_torque

    t = np.linspace(0.0, 20.0, 81)
    f = 0.3 * (1 + 0.03 * np.sin(2 * np.pi * t / 20.0))
    square = record_profile(CASE, (t, f), 0.3, 2.0)
    held = dataclasses.replace(CASE, operating=dataclasses.replace(CASE.operating, torque_law="constant"))
    constant = record_profile(held, (t, f), 0.3, 2.0)
    np.testing.assert_array_equal(square.rotor_speed, constant.rotor_speed)
    np.testing.assert_allclose(square.input_torque, 2.5e5 * (square.rotor_speed / 0.3) ** 2, rtol=1e-12)
    assert square.input_torque.max() / square.input_torque.min() > 1.12  # (1.03 / 0.97)^2 on the record's part
    np.testing.assert_array_equal(constant.input_torque, 2.5e5)
    assert "constant input torque" in constant.source and "constant" in record_torque(held.operating)
    assert "speed-squared input torque" in square.source


def test_a_grid_at_a_constant_speed_is_the_same_whatever_the_torque_law():
    """A torque law says how the torque follows a varying speed; at the mean speed it says nothing.

    So a record whose case holds a constant torque is read against the constant-speed grid's
    own cases and cache (the study's varying-speed case used to simulate a second, identical grid).
    """
    import dataclasses

    from geardiag.diagnose.grid import grid_cases
    from geardiag.sweep import case_key

    held = dataclasses.replace(CASE, operating=dataclasses.replace(CASE.operating, torque_law="constant"))
    combs = gear_combs(CASE.drivetrain)[:1]
    default, constant = (grid_cases(c, 0.3, (0.0, 0.2), combs) for c in (CASE, held))
    assert {c.operating.torque_law for c in constant} == {"speed-squared"}
    assert [case_key(c, "simulate", {}) for c in constant] == [case_key(c, "simulate", {}) for c in default]
    assert case_key(held, "simulate", {}) != case_key(CASE, "simulate", {})  # the record's own case keeps its law


def test_a_steady_records_grid_runs_at_its_speed_to_five_digits():
    """Three digits put two-stage-planetary's 0.201667 Hz grid at 0.202 Hz, 0.17 % off: that read noise-free sun2
    cracks of 0.25 and 0.35 as 0.238 and 0.334; at 0.20167 Hz they read 0.24994 and 0.34992 (grid_speed).
    A varying record's mean speed keeps 3 digits, so a drift about the nominal speed shares the steady grid."""
    from geardiag.diagnose.grid import grid_cases, grid_speed

    combs = gear_combs(CASE.drivetrain)[:1]
    assert {c.operating.rotor_speed for c in grid_cases(CASE, 0.201667, (0.0, 0.2), combs)} == {0.20167}
    assert grid_speed(0.201667) == 0.20167 and grid_speed(0.3000004) == 0.3
    assert grid_speed(0.201667, varying=True) == 0.202 and grid_speed(0.29987, varying=True) == 0.3
    for hz in np.geomspace(0.01, 100, 57):
        assert abs(grid_speed(hz) / hz - 1) <= 5e-5


@pytest.mark.parametrize(("quantity", "follows"), [("acceleration:housing", True),
                                                   ("contact_force:sun-planet_1", False)])
def test_only_an_accelerometer_grid_follows_a_varying_records_speed(tmp_path, monkeypatch, quantity, follows):
    """An accelerometer hears the housing's resonances, fixed in Hz: its grid sweeps them as the record did.

    A model channel is read against the constant mean-speed grid (measured better there,
    docs/operating.md). The grid's cases are caught before anything is simulated.
    """
    from geardiag.diagnose import run as R

    signal, rev, tacho = record(duration=62.0, kind="ramp", amplitude=0.03)
    if follows:  # its windowed averages need the carrier's origin: the rotor's once-per-revolution mark
        tacho = Tacho(tacho.signal, "generator", 60, phase=Signal(pulse_train(2 * np.pi * rev, 1), FS, "tacho:rotor"))
    seen = {}

    def caught(cases, **options):
        seen["cases"], seen["tacho"] = cases, options.get("tacho")
        raise SignalError("grid", "caught", "nothing simulated")

    monkeypatch.setattr(R, "run_grid", caught)
    with pytest.raises(SignalError, match="caught"):
        R.diagnose(Signal(signal.samples, FS, quantity), CASE, quantity, tacho=tacho, gears=("sun",),
                   cache=tmp_path / "grid")
    cases = seen["cases"]
    assert len(cases) == 1 + len(R.DEFAULT_LEVELS) - 1
    profiles = {c.operating.speed_profile for c in cases}
    if follows:
        (path,) = profiles
        assert path.startswith(str(tmp_path / "grid" / "profiles"))
        assert cases[0].simulation.duration == pytest.approx(2.0 + signal.duration, abs=2 / ROTOR / 60 + 1e-9)
        assert seen["tacho"] == "generator/60+rotor" and "tacho" in cases[0].simulation.keep  # read as the record
    else:
        assert profiles == {None} and {c.operating.rotor_speed for c in cases} == {0.3}
        assert seen["tacho"] is None


def test_the_tracking_band_holds_a_gust_far_above_the_mean_speed():
    """A wind's speed: mostly low, one gust 17 % above the mean near the end, 6 s wide.

    The band is centred on the middle of the tracked range and widened while the tracked speed
    reaches its taper, so the gust's top stays inside it: the angle follows the true one to
    2e-3 rev RMS and the mean speed to 1e-3. (A band about the mean, widened by the tracked
    range only, stalled at +/- 8 %: 0.033 rev RMS, the mean 0.65 % low.)
    """
    from geardiag.condition import follow_mesh_line

    t = np.arange(int(60.0 * FS)) / FS
    gust = np.exp(-(((t - 53.0) / 3.0) ** 2))  # [-]: the speed 0.26 Hz, rising to 0.31 Hz at 53 s
    speed = 0.26 + 0.05 * gust
    rev = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) / FS)])
    x = sum(np.cos(2 * np.pi * order * rev) / (k + 1) for k, order in enumerate(MESH.values()))
    x = x + 1.0 * np.random.default_rng(3).standard_normal(t.size)
    signal = Signal(x, FS, "contact_force:sun-planet_1", "N")
    mean = rev[-1] / t[-1]
    assert speed.max() / mean > 1.15
    angle, band = follow_mesh_line(signal, CASE.drivetrain, 0.98 * mean)
    error = (angle - angle[0]) - rev
    assert np.sqrt(np.mean((error - error.mean()) ** 2)) < 2e-3
    assert angle_speed(angle, FS)[0] == pytest.approx(mean, rel=1e-3)


def _sweep(noise, seed, amplitude=0.2, duration=62.0, fs=2000.0):
    """Every stage's first mesh line (amplitudes 1, 1/2, 1/3) on a +/- 20 % sine sweep of 20 s period, and its angle."""
    t = np.arange(int(duration * fs)) / fs
    rev = rotor_rev(t, "sine", amplitude)
    x = sum(np.cos(2 * np.pi * order * rev) / (k + 1) for k, order in enumerate(MESH.values()))
    x = x + noise * np.random.default_rng(seed).standard_normal(t.size)
    return Signal(x, fs, "contact_force:sun-planet_1", "N"), rev


def _mean_speed(signal, rev):
    return rev[-1] / ((signal.samples.size - 1) / signal.sample_rate)


def test_a_fast_sweep_is_tracked_from_its_edge_and_its_sharpened_lines_confirm_it():
    """+/- 20 % in 20 s: the whole record's spectrum peaks at one end of the sweep, unconfirmed by the other stages.

    Tracked from there, the band grown from +/- 2 % stalls (0.31-0.36 Hz of 0.24-0.36 Hz);
    from the widest band it settles on the sweep, and that angle makes the mesh line coherent.
    The record resampled to it shows every stage's line sharp at the tracked mean: kept.
    """
    signal, rev = _sweep(noise=1.0, seed=1)
    conditioned, speed = conditioned_record(signal, CASE, gear_combs(CASE.drivetrain))
    assert conditioned.domain == "order"
    assert speed.rotor_hz == pytest.approx(_mean_speed(signal, rev), rel=1e-3)
    from geardiag.condition import follow_mesh_line

    angle, band = follow_mesh_line(signal, CASE.drivetrain, 0.36)  # the sweep's top
    assert angle_error(angle, rev) < 0.02 and band == pytest.approx(0.3)  # rad RMS; the grown band: 4 rad


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5, 6])
def test_a_tracked_speed_is_right_or_refused_never_silently_wrong(seed):
    """The same sweep under twice the noise: the speed is within 0.5 % of the true mean, or refused in one line.

    Every tacho-less angle in the order domain is checked on the record resampled to it: the
    other stages' lines must confirm it (the tracked line alone would confirm any angle).
    Without the check and the widest-band start, seed 1 came out 3.4 % low and seed 6 16 % low.
    """
    signal, rev = _sweep(noise=2.0, seed=seed)
    try:
        _, speed = conditioned_record(signal, CASE, gear_combs(CASE.drivetrain))
    except SignalError as e:
        assert e.field == "rotor speed" and "\n" not in str(e)
        return
    assert speed.rotor_hz == pytest.approx(_mean_speed(signal, rev), rel=5e-3)


def test_a_fine_tachometer_takes_its_origin_from_the_rotors_once_per_revolution_mark():
    """The generator's 60 pulses/rev give the angle's course, its pulse 0 no origin: offset by a generator mark
    count that no one knows, the carrier is placed wrong. With the rotor's mark the angle is the rotor's own."""
    signal, rev, tacho = record(duration=30.0, kind="sine", amplitude=0.05)
    start = 2.37  # the record starts somewhere in the run: the rotor is not at a whole revolution
    t0 = int(start * FS)
    rev, signal = rev[t0:], Signal(signal.samples[t0:], FS, signal.name, signal.unit)
    gen = Tacho(Signal(tacho.signal.samples[t0:], FS, "tacho:generator", "V"), "generator", 60)
    alone = tacho_rotor_angle(signal, gen, CASE.drivetrain)
    ok = np.isfinite(alone)
    assert abs(np.mean(alone[ok] - rev[ok]) - round(np.mean(alone[ok] - rev[ok]))) > 0.01  # origin lost
    mark = Signal(pulse_train(2 * np.pi * rev, 1), FS, "tacho:rotor", "V")
    fine = Tacho(gen.signal, "generator", 60, phase=mark)
    angle = tacho_rotor_angle(signal, fine, CASE.drivetrain)
    offset = np.mean(angle[ok] - rev[ok])
    assert abs(offset - round(offset)) < 1e-5  # [rev]: the rotor's own origin, to the spline's error
    assert angle_error(angle, rev) < 2e-4  # [rad]: edges timed to a sample, 2 pi 0.3 / (FS sqrt 12) = 1.4e-4 RMS
    assert fine.knows_origin and not gen.knows_origin and Tacho(mark, "rotor", 1).knows_origin
    assert fine.spec == "generator/60+rotor" and "once-per-revolution tacho:rotor" in fine.label
    late = Signal(mark.samples, FS, "tacho:rotor", "V", start=1e4)
    with pytest.raises(SignalError, match="the rotor's mark must pass during the record"):
        tacho_rotor_angle(signal, Tacho(gen.signal, "generator", 60, phase=late), CASE.drivetrain)


def test_a_ring_accelerometer_at_a_varying_speed_needs_the_angles_origin(tmp_path):
    """Its windowed averages place each planet under the sensor by the carrier's angle: a tachometer on the
    generator alone does not give it, and the diagnosis says so before any grid is simulated; so it does for a
    speed that varies beyond RING_MAX_VARIATION, where a turbulent wind's crack read low."""
    from geardiag.diagnose import diagnose

    signal, rev, tacho = record(duration=30.0, kind="sine", amplitude=0.05)
    housing = Signal(signal.samples, FS, "acceleration:housing", "m/s^2")
    with pytest.raises(SignalError, match="gives no origin of the rotor angle") as err:
        diagnose(housing, CASE, "acceleration:housing", tacho=tacho, gears=("sun",), cache=tmp_path)
    assert err.value.field == "tacho"
    marked = Tacho(tacho.signal, "generator", 60, phase=Signal(pulse_train(2 * np.pi * rev, 1), FS, "tacho:rotor"))
    with pytest.raises(SignalError, match="beyond the 8 %") as err:  # +/- 5 %: about 10 % over the record
        diagnose(housing, CASE, "acceleration:housing", tacho=marked, gears=("sun",), cache=tmp_path)
    assert err.value.field == "record" and err.value.value.startswith("speed varying 9.8")  # 30 s of a 20 s sine
    assert not any(tmp_path.iterdir())  # nothing simulated
    result = CliRunner().invoke(app, ["diagnose", str(tmp_path / "x.nc"), "--phase-tacho", "tacho:rotor"])
    assert result.exit_code == 2 and "--phase-tacho = tacho:rotor: is the origin of --tacho's angle" in result.output


def test_a_simulation_is_read_at_its_own_tachometers_angle_when_the_record_was():
    """channels_in_angle_domain(tacho=...): the grid reads its cases as the record was read. A signal locked to
    the generator's deflected angle is a clean order when read by the generator's tachometer, smeared when read
    at the profile's rigid rotation."""
    import xarray as xr

    from geardiag.condition import channels_in_angle_domain

    fs, duration, order = 4000.0, 20.0, 40.0
    t = np.arange(int(duration * fs)) / fs
    rigid = rotor_rev(t, "sine", 0.05)
    actual = rigid + 6e-3 * np.sin(2 * np.pi * 1.3 * t)  # [rev]: a slow torsional deflection, index 1.5 rad at order 40
    x = np.cos(2 * np.pi * order * actual)
    tachos = np.stack([pulse_train(2 * np.pi * actual, 1), pulse_train(2 * np.pi * actual * SHAFT["generator"], 60)],
                      axis=1)
    ds = xr.Dataset({"rotor_angle": ("time", rigid), "acceleration": (("sensor_time", "sensor"), x[:, None]),
                     "tacho": (("sensor_time", "tacho_shaft"), tachos)},
                    coords={"time": ("time", t, {"units": "s"}),
                            "sensor_time": ("sensor_time", t, {"units": "s", "axis": "T"}),
                            "sensor": ["housing"], "tacho_shaft": ["rotor", "generator"],
                            "pulses_per_rev": ("tacho_shaft", [1, 60])})
    peaks = {}
    for tacho in (None, "generator/60+rotor"):
        out, rates, _, rotor = channels_in_angle_domain(ds, {"acceleration": x[:, None]}, {"acceleration": fs}, tacho,
                                                        CASE.drivetrain)
        spec = amplitude_spectrum(out["acceleration"][:, 0], rates["acceleration"])
        near = np.abs(spec.frequency - order * rotor) < 0.5
        peaks[tacho] = float(spec.amplitude[near].max())
    assert peaks["generator/60+rotor"] > 0.95  # the order, whole
    assert peaks[None] < 0.6  # smeared by the deflection the rigid rotation does not carry
