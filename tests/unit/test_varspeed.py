"""Variable-speed simulation through geardiag.pipeline.simulate (speed profiles, wind): short runs of the spur rig.

The spur rig is a free chain (no grounded bearing), so a rigid-body drift would show; it runs at
20 Hz, so 0.3 s carries a ramp. A ramp's rotor angle has a closed form (the smooth step of
geardiag.operating.ramp_profile): the tacho's pulse times must follow it, not the nominal
speed x time.
"""

import dataclasses

import numpy as np
import pytest
import scipy.signal
from typer.testing import CliRunner

from geardiag import pipeline
from geardiag.analysis.order import pulse_times
from geardiag.cli import app
from geardiag.errors import ParameterError
from geardiag.io.config import load_case
from geardiag.io.profile import write_profile
from geardiag.operating import constant_profile, ramp_profile
from geardiag.params import Tachometer, Wind

S0, S1, BEFORE, RAMP = 20.0, 22.0, 0.05, 0.2  # a 10 % ramp of the rig's motor [Hz, s]
PULSES = 60


@pytest.fixture(scope="module")
def rig():
    base = load_case("spur-rig")
    return dataclasses.replace(
        base, sensors=(Tachometer(shaft="rotor", pulses_per_rev=PULSES),),
        simulation=dataclasses.replace(base.simulation, duration=0.3, keep=("contact_force", "displacement", "tacho")))


def with_profile(case, profile, tmp_path, name="p.csv"):
    path = tmp_path / name
    write_profile(profile, path)
    return dataclasses.replace(case, operating=dataclasses.replace(case.operating, speed_profile=str(path)))


def ramp_angle(t):
    """Rotor angle [rev] of the ramp: s0 t, then + (s1 - s0) (R (u^3 - u^4 / 2) + time after it), u = (t - before) / R."""
    u = np.clip((t - BEFORE) / RAMP, 0.0, 1.0)
    after = np.maximum(t - BEFORE - RAMP, 0.0)
    return S0 * t + (S1 - S0) * (RAMP * (u**3 - u**4 / 2) + after)


@pytest.fixture(scope="module")
def ramp(rig, tmp_path_factory):
    torque = rig.operating.input_torque
    profile = ramp_profile(S0, S1, RAMP, start_torque=torque, end_torque=1.2 * torque, before=BEFORE, after=0.1)
    return pipeline.simulate(with_profile(rig, profile, tmp_path_factory.mktemp("ramp")))


def test_the_ramp_closed_form_is_the_profile_angle():
    profile = ramp_profile(S0, S1, RAMP, start_torque=1.0, end_torque=1.0, before=BEFORE, after=0.1)
    t = np.linspace(0, 0.35, 701)
    from geardiag.operating import profile_state
    np.testing.assert_allclose(profile_state(profile, t).angle, ramp_angle(t), rtol=0, atol=1e-12)


def test_tacho_pulses_on_a_ramp_follow_the_integrated_angle(ramp):
    """Rising edges where 60 x (rotor angle + deflection) crosses an integer, timed within half a sample."""
    fs = 25_600.0
    times = ramp.sensor_time.values[0] + pulse_times(ramp.tacho.sel(tacho_shaft="rotor").values, fs)
    grid = np.linspace(0, 0.3, 600_001)
    twist = np.interp(grid, ramp.time.values, ramp.displacement.sel(dof="rotor").values)  # rad, mrad here
    angle = ramp_angle(grid) + twist / (2 * np.pi)  # rev, increasing
    marks = np.round(np.interp(times, grid, angle) * PULSES)  # the mark each edge belongs to
    np.testing.assert_array_equal(np.diff(marks), 1.0)  # one edge per mark, none missed
    expected = np.interp(marks / PULSES, angle, grid)
    assert marks.size > 350
    # an unfiltered square wave has no sample on its edge: pulse_times puts it half-way between the two samples
    # around it, so within half a sample of the true instant
    lag = times - expected
    assert np.max(np.abs(lag)) < 0.5 / fs + 1e-7, (lag.min() * fs, lag.max() * fs)
    nominal = (marks / PULSES) / S0  # where the pulses would be at the nominal speed x time
    assert np.max(np.abs(times - nominal)) > 50 / fs


def test_the_rigid_rotation_does_not_drift_on_a_ramp(ramp, rig):
    """x stays a deflection: the mesh force follows the quasi-static load of the profile, every DOF bounded."""
    assert "rotor_speed" in ramp and ramp.rotor_speed.attrs["units"] == "Hz"
    speed = ramp.rotor_speed.values
    assert speed[0] == pytest.approx(S0, rel=1e-12) and speed[-1] == pytest.approx(S1, rel=1e-12)
    x = ramp.displacement.values
    assert np.max(np.abs(x)) < 1e-2  # rad: deflections, while the rotor turned 6.3 rev
    force = ramp.contact_force.sel(mesh="gear1-gear2").values
    t = ramp.time.values
    model, system = pipeline.equations(rig)
    base_radius = abs(system.B[0, model.index("rotor") + 1])  # gear1's lever arm: the first mesh row
    torque = rig.operating.input_torque
    late = t > BEFORE + RAMP + 0.01  # after the ramp: T_in = 1.2 T, no acceleration
    assert np.mean(force[late]) == pytest.approx(1.2 * torque / base_radius, rel=0.02)
    early = t < BEFORE
    assert np.mean(force[early]) == pytest.approx(torque / base_radius, rel=0.02)
    assert ramp.attrs["operation"].endswith("p.csv")


def test_a_constant_profile_at_the_nominal_point_is_the_constant_speed_run_bit_for_bit(rig, tmp_path):
    case = dataclasses.replace(rig, sensors=(), simulation=dataclasses.replace(rig.simulation, duration=0.06,
                                                                               keep=("contact_force",)))
    nominal = pipeline.simulate(case)
    steady = pipeline.simulate(with_profile(case, constant_profile(S0, case.operating.input_torque, 1.0), tmp_path))
    np.testing.assert_array_equal(steady.contact_force.values, nominal.contact_force.values)
    np.testing.assert_array_equal(steady.rotor_speed.values, S0)


def test_a_constant_profile_off_the_nominal_point_is_the_run_at_that_speed(rig, tmp_path):
    """At 22 Hz on a 20 Hz nominal point the clock runs at 1.1: the tables read at 1.1 t, the same mesh angle."""
    case = dataclasses.replace(rig, sensors=(), simulation=dataclasses.replace(rig.simulation, duration=0.06,
                                                                               keep=("contact_force",)))
    torque = case.operating.input_torque
    at_22 = pipeline.simulate(dataclasses.replace(case, operating=dataclasses.replace(case.operating,
                                                                                      rotor_speed=S1)))
    clocked = pipeline.simulate(with_profile(case, constant_profile(S1, torque, 1.0), tmp_path))
    scale = np.max(np.abs(at_22.contact_force.values))
    assert np.max(np.abs(clocked.contact_force.values - at_22.contact_force.values)) < 1e-9 * scale


def test_a_wind_drives_the_simulation(rig):
    """A small rotor (R = 1 m) in an 8 m/s wind: region 2 puts it near lambda_opt V / R = 10.3 Hz.

    On the rig's 0.03 kg m^2 it settles with a time constant of 0.089 s, so the rigid-body step is
    a tenth of that or less (rigid.STEPS_PER_TIME_CONSTANT)."""
    case = dataclasses.replace(rig, sensors=(), simulation=dataclasses.replace(rig.simulation, duration=0.05,
                                                                               keep=("contact_force",)))
    wind = Wind(rotor_radius=1.0, hub_height=2.0, rated_power=1e5, mean_speed=8.0, spin_up=1.0, seed=3,
                step=0.005)
    ds = pipeline.simulate(dataclasses.replace(case, operating=dataclasses.replace(case.operating, wind=wind)))
    assert ds.attrs["operation"] == "wind 8 m/s, turbulence intensity 0.15, seed 3"
    assert 8.0 < float(ds.rotor_speed.mean()) < 12.0 and np.ptp(ds.rotor_speed.values) > 0
    assert np.all(np.isfinite(ds.contact_force.values))


@pytest.mark.parametrize("profile, match", [
    (constant_profile(S0, 20.0, 0.1), "operating.speed_profile = '.*p.csv': covers 0.1 s, shorter than the simulated"),
    (constant_profile(0.0, 20.0, 1.0), "operating.speed_profile = '.*p.csv': turns the rotor 0 rev .* must be > 0"),
], ids=["short", "at-rest"])
def test_bad_profiles_are_refused_naming_the_field(rig, tmp_path, profile, match):
    with pytest.raises(ParameterError, match=match) as info:
        pipeline.simulate(with_profile(rig, profile, tmp_path))
    assert info.value.field == "operating.speed_profile"


def test_a_profile_faster_than_its_torque_is_announced(rig, tmp_path):
    """20 -> 30 Hz in 20 ms at 20 N m: J_eq phi'' is about 10 times the input torque; the generator would motor."""
    case = dataclasses.replace(rig, sensors=(), simulation=dataclasses.replace(rig.simulation, duration=0.06,
                                                                               keep=("contact_force",)))
    fast = ramp_profile(S0, 30.0, 0.02, start_torque=20.0, end_torque=20.0, before=0.01, after=0.05)
    with pytest.warns(pipeline.MotoringWarning, match=r"operating.speed_profile: the profile accelerates faster"):
        pipeline.simulate(with_profile(case, fast, tmp_path))


def test_a_missing_profile_file_is_refused_naming_the_field(rig, tmp_path):
    case = dataclasses.replace(rig, operating=dataclasses.replace(rig.operating, speed_profile=str(tmp_path / "no.csv")))
    with pytest.raises(ParameterError, match="does not exist") as info:
        pipeline.simulate(case)
    assert info.value.field == "operating.speed_profile"


runner = CliRunner()


@pytest.mark.parametrize("args, match", [
    (["--wind-speed", "-3"], "--wind-speed = -3.0: must be"),
    (["--turbulence", "0.9"], r"--turbulence = 0.9: must be in \[0, 0.5\]"),
    (["--speed-profile", "nowhere.csv"], "--speed-profile = 'nowhere.csv': does not exist"),
    (["--speed-profile", "nowhere.csv", "--wind-speed", "8"], "cannot be given with --wind-speed"),
], ids=["wind-speed", "turbulence", "missing", "both"])
def test_cli_refuses_bad_operation_options_in_one_line(tmp_path, args, match):
    result = runner.invoke(app, ["simulate", "--out", str(tmp_path / "r.nc"), "--config", "spur-rig", *args])
    assert result.exit_code == 2, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and "error:" in lines[0]
    assert __import__("re").search(match, lines[0]), lines[0]


def test_the_planet_pass_window_follows_the_given_carrier_angle():
    """Constant ring forces on the reference's planets: at constant speed the passing planets modulate the housing
    acceleration; with the rigid rotation given as a carrier at rest, nothing moves and it is exactly 0."""
    import math

    from geardiag.measurement import record_sensors
    from geardiag.model.torsional import rigid_speeds, torsional_model
    from geardiag.params import Accelerometer, Resonance

    drivetrain = load_case("kumar-roy-2022").drivetrain
    model = torsional_model(drivetrain)
    t = np.arange(8001) / 40_000.0
    force = np.column_stack([np.full(t.size, 1e3 if m.startswith("ring-planet_1") else 0.0) for m in model.meshes])
    still = np.zeros((t.size, len(model.dofs)))
    nominal = rigid_speeds(model) * 2 * math.pi * 30.0  # a fast carrier, so 0.2 s sees planets pass
    sensor = (Accelerometer(name="a", location="ring", resonances=(Resonance(900.0, 0.05, 1e-3),), noise_density=0.0,
                            adc_bits=32),)
    turning = record_sensors(sensor, drivetrain, model, t, force, still, nominal)
    explicit = record_sensors(sensor, drivetrain, model, t, force, still, nominal, rigid_angle=np.outer(t, nominal))
    resting = record_sensors(sensor, drivetrain, model, t, force, still, nominal, rigid_angle=np.zeros_like(still))
    np.testing.assert_array_equal(explicit.acceleration["a"], turning.acceleration["a"])
    assert np.std(turning.acceleration["a"]) > 1e-4
    assert np.all(resting.acceleration["a"] == 0.0)


def test_the_result_carries_the_profile_rotor_angle(ramp):
    """rotor_angle [rev] is the profile's rigid rotation: the ramp's closed-form angle, 0 at the run's start."""
    t = ramp.time.values
    assert ramp.rotor_angle.attrs["units"] == "1"
    np.testing.assert_allclose(ramp.rotor_angle.values, ramp_angle(t), rtol=0, atol=1e-6 * S1 * t[-1])


@pytest.fixture(scope="module")
def sweeps(rig, tmp_path_factory):
    """The rig at a 10 % ramp of speed (constant torque) and at its mean speed, with the speed and force kept."""
    torque, folder = rig.operating.input_torque, tmp_path_factory.mktemp("sweeps")
    case = dataclasses.replace(rig, simulation=dataclasses.replace(rig.simulation, duration=0.5, discard=0.1,
                                                                   keep=("contact_force", "velocity")))
    swept = with_profile(case, ramp_profile(S0, S1, 0.4, start_torque=torque, end_torque=torque, before=0.05,
                                            after=0.1), folder)
    ds = pipeline.simulate(swept)
    angle = ds.rotor_angle.values
    mean = float((angle[-1] - angle[0]) / (ds.time.values[-1] - ds.time.values[0]))
    steady = dataclasses.replace(case, operating=dataclasses.replace(case.operating, rotor_speed=mean))
    return swept, ds, steady, pipeline.simulate(steady), mean


def test_a_variable_speed_run_is_summarised_at_constant_rotor_angle(sweeps):
    """The sweep's features are read in the order domain at its mean speed: its mesh line is the steady run's.

    In Hz the 10 % sweep spreads the rig's mesh line over 10 % of its frequency, 50 times the
    0.4 s record's resolution; at constant angle it is back on one line, at the level the run at
    the mean speed has.
    """
    from geardiag.features import summarise

    swept, ds, steady, steady_ds, mean = sweeps
    got, want = summarise(ds, swept), summarise(steady_ds, steady)
    assert got.attrs["domain"] == "order" and want.attrs["domain"] == "time"
    assert got.attrs["rotor_speed_hz"] == pytest.approx(mean, rel=1e-12)
    channel = "contact_force:gear1-gear2"
    mesh = float(got.mesh_amplitude.sel(channel=channel).values[0])
    assert mesh == pytest.approx(float(want.mesh_amplitude.sel(channel=channel).values[0]), rel=0.1)
    in_hz = summarise(ds.drop_vars("rotor_angle"), swept)  # the same record read in Hz at the nominal speed
    assert float(in_hz.mesh_amplitude.sel(channel=channel).values[0]) < 0.5 * mesh


def test_a_profile_run_whose_duration_is_no_whole_number_of_steps_runs(rig, tmp_path):
    """round(duration / dt) steps may end up to half a step past the duration the clock was built for (a grid case
    as long as its record, 61.9977... s, was refused: "clock must cover the integrated time")."""
    dt = rig.simulation.dt
    duration = 0.06 + 0.6 * dt  # rounds up: 0.4 of a step past the duration
    assert round(duration / dt) * dt > duration
    case = dataclasses.replace(rig, sensors=(), simulation=dataclasses.replace(rig.simulation, duration=duration,
                                                                               keep=("contact_force",)))
    ds = pipeline.simulate(with_profile(case, constant_profile(S1, case.operating.input_torque, duration), tmp_path))
    assert np.all(np.isfinite(ds.contact_force.values))
    with pytest.raises(ParameterError, match="shorter than the simulated duration"):  # a short profile still is not
        pipeline.simulate(with_profile(case, constant_profile(S1, case.operating.input_torque, 0.05), tmp_path))


@pytest.mark.parametrize("seed", [0, 1])
def test_a_turbulent_wind_does_not_ring_the_reference_drivetrains_lowest_mode(seed):
    """The rotor's torque follows the disc-averaged wind: the 6.09 Hz mode stays quiet in a TI 0.2 wind.

    Driven by the point wind, the same 6 s parted the parallel stages' teeth: their force in
    5-7 Hz had 46 % and 56 % of the mean force as standard deviation (measured); now below 2 %.
    """
    base = load_case("kumar-roy-2022")
    sim = dataclasses.replace(base.simulation, duration=8.0, discard=2.0, initial="static", keep=("contact_force",))
    op = dataclasses.replace(base.operating, wind=Wind(turbulence_intensity=0.2, seed=seed))
    ds = pipeline.simulate(dataclasses.replace(base, sensors=(), simulation=sim, operating=op))
    fs = 1.0 / float(ds.time[1] - ds.time[0])
    band = scipy.signal.butter(4, [5.0, 7.0], fs=fs, btype="band", output="sos")
    for mesh in ("gear1-gear2", "gear3-gear4"):
        force = ds.contact_force.sel(mesh=mesh).values
        assert np.std(scipy.signal.sosfiltfilt(band, force)) < 0.03 * force.mean(), mesh
