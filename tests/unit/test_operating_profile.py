"""Operating profiles: interpolation, integrated angle, ramps, the CSV reader and its errors."""

import numpy as np
import pytest
import scipy.integrate

from geardiag.errors import ParameterError
from geardiag.io.profile import read_profile, write_profile
from geardiag.operating import OperatingProfile, constant_profile, profile_state, ramp_profile


def test_constant_profile_angle_is_exactly_speed_times_time():
    p = constant_profile(0.3, 2.5e5, 10.0)
    t = np.linspace(0, 10, 101)
    s = profile_state(p, t)
    np.testing.assert_allclose(s.angle, 0.3 * t, rtol=0, atol=1e-14)
    np.testing.assert_array_equal(s.speed, 0.3)
    np.testing.assert_array_equal(s.acceleration, 0.0)
    np.testing.assert_array_equal(s.torque, 2.5e5)
    assert p.mean_speed == pytest.approx(0.3, rel=1e-14) and p.duration == 10.0


def test_linear_speed_samples_integrate_to_the_exact_quadratic_angle():
    t = np.linspace(0, 20, 41)
    p = OperatingProfile(t, 0.27 + 0.003 * t, np.full(t.size, 1e5))
    dense = np.linspace(0, 20, 777)
    s = profile_state(p, dense)
    np.testing.assert_allclose(s.angle, 0.27 * dense + 0.0015 * dense**2, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(s.acceleration, 0.003, rtol=1e-10)
    np.testing.assert_allclose(p.angle, 0.27 * t + 0.0015 * t**2, rtol=1e-13, atol=1e-13)


def test_angle_is_the_integral_of_the_interpolated_speed():
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.5, 1.5, 30))
    speed = 0.3 + 0.03 * rng.standard_normal(30)
    p = OperatingProfile(t, speed, np.zeros(30))
    dense = np.linspace(t[0], t[-1], 20001)
    s = profile_state(p, dense)
    quadrature = scipy.integrate.cumulative_trapezoid(s.speed, dense, initial=0.0)
    np.testing.assert_allclose(s.angle, quadrature, atol=1e-7)
    # speed never leaves the range of its samples (shape-preserving), acceleration is continuous
    assert s.speed.min() >= speed.min() - 1e-12 and s.speed.max() <= speed.max() + 1e-12
    inner = t[1:-1]
    left, right = profile_state(p, inner - 1e-9), profile_state(p, inner + 1e-9)
    assert np.max(np.abs(right.acceleration - left.acceleration)) < 1e-6 * np.abs(s.acceleration).max()


def test_start_up_and_stop_ramps_are_smooth_steps_that_never_turn_backwards():
    up = ramp_profile(0.0, 0.3, 10.0, start_torque=0.0, end_torque=2.5e5, before=2.0, after=3.0)
    t = np.linspace(0, 15, 3001)
    s = profile_state(up, t)
    u = np.clip((t - 2.0) / 10.0, 0, 1)
    np.testing.assert_allclose(s.speed, 0.3 * (3 * u**2 - 2 * u**3), atol=1e-12)
    assert s.speed.min() >= 0.0 and s.acceleration[0] == 0.0 and s.acceleration[-1] == 0.0
    assert s.acceleration.max() == pytest.approx(1.5 * 0.3 / 10.0, rel=1e-3)
    assert up.angle[-1] == pytest.approx(0.3 * 10.0 / 2 + 0.3 * 3.0, rel=1e-12)  # half the ramp, all the hold
    stop = ramp_profile(0.3, 0.0, 8.0, start_torque=2.5e5, end_torque=-2e4, before=0.5, after=1.0)
    s = profile_state(stop, np.linspace(0, 9.5, 951))
    assert s.speed.min() >= 0.0 and s.speed[-1] == 0.0 and np.all(np.diff(s.angle) >= 0)
    assert s.acceleration[0] == 0.0 and s.acceleration[-1] == 0.0
    assert stop.angle[-1] == pytest.approx(0.3 * 0.5 + 0.3 * 8.0 / 2, rel=1e-12)
    with pytest.raises(ParameterError, match="before = 0.0: must be a finite number of seconds > 0"):
        ramp_profile(0.3, 0.0, 8.0, start_torque=1.0, end_torque=0.0, before=0.0)


@pytest.mark.parametrize("time, speed, torque, match", [
    ([0, 1, 1], [0.3, 0.3, 0.3], [1, 1, 1], r"profile.time_s\[2\] = 1.0: must be greater than the previous sample's"),
    ([0, 1, 2], [0.3, -0.1, 0.3], [1, 1, 1], r"profile.rotor_speed_hz\[1\] = -0.1: must be >= 0 Hz"),
    ([0, 1, 2], [0.3, np.nan, 0.3], [1, 1, 1], r"profile.rotor_speed_hz\[1\] = nan: must be finite"),
    ([0, 1, 2], [0.3, 0.3], [1, 1, 1], r"profile.rotor_speed_hz = 2: must have one value per time \(3\)"),
    ([0], [0.3], [1], r"profile.time_s = 1: needs at least 2 samples"),
], ids=["time-not-increasing", "negative-speed", "nan", "length", "one-sample"])
def test_bad_profiles_are_refused(time, speed, torque, match):
    with pytest.raises(ParameterError, match=match):
        OperatingProfile(np.array(time, float), np.array(speed, float), np.array(torque, float))


def test_state_outside_the_profile_is_refused():
    with pytest.raises(ParameterError, match=r"t = 10.5: must lie within the profile's time span 0 to 10 s"):
        profile_state(constant_profile(0.3, 1.0, 10.0), [1.0, 10.5])


# -- CSV ------------------------------------------------------------------------------

def _csv(tmp_path, text, name="p.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_csv_round_trip_and_extra_columns(tmp_path):
    t = np.linspace(0, 30, 31)
    p = OperatingProfile(t, 0.3 + 0.01 * np.sin(t / 5), 2.5e5 + 1e3 * np.cos(t / 3))
    write_profile(p, tmp_path / "w.csv")
    back = read_profile(tmp_path / "w.csv")
    for name in ("time", "rotor_speed", "input_torque", "angle"):
        np.testing.assert_array_equal(getattr(back, name), getattr(p, name))
    scada = _csv(tmp_path, "# SCADA export\nwind_m_s,input_torque_nm,time_s,rotor_speed_hz\n"
                           "7.1,2.4e5,0,0.29\n7.3,2.5e5,1,0.30\n# gap\n7.2,2.45e5,2.0,0.31\n")
    q = read_profile(scada)
    np.testing.assert_array_equal(q.time, [0, 1, 2])
    np.testing.assert_array_equal(q.rotor_speed, [0.29, 0.30, 0.31])
    np.testing.assert_array_equal(q.input_torque, [2.4e5, 2.5e5, 2.45e5])
    assert q.source == str(scada)


@pytest.mark.parametrize("text, match", [
    ("time_s,rotor_speed_hz\n0,0.3\n1,0.3\n",
     r"p.csv row 1 = 'time_s,rotor_speed_hz': has no column 'input_torque_nm'"),
    ("time_s,rotor_speed_hz,input_torque_nm\n0,0.3,1\n2,0.3,1\n2,0.3,1\n",
     r"p.csv row 4, time_s = 2.0: must be greater than the previous sample's 2.0 s: time must increase"),
    ("time_s,rotor_speed_hz,input_torque_nm\n0,0.3,1\n1,-0.2,1\n2,0.3,1\n",
     r"p.csv row 3, rotor_speed_hz = -0.2: must be >= 0 Hz"),
    ("time_s,rotor_speed_hz,input_torque_nm\n0,0.3,1\n1,nan,1\n2,0.3,1\n",
     r"p.csv row 3, rotor_speed_hz = 'nan': must be a finite number"),
    ("time_s,rotor_speed_hz,input_torque_nm\n0,0.3,1\n1,0.3,\n",
     r"p.csv row 3, input_torque_nm = '\(empty\)': must be a finite number"),
    ("time_s,rotor_speed_hz,input_torque_nm\n0,0.3,1\n# one row only\n",
     r"speed_profile = '.*p.csv': has 1 row\(s\) of values; a profile needs at least 2"),
    ("time_s,rotor_speed_hz,input_torque_nm,Rotor_Speed_Hz\n0,0.3,1,0.2\n1,0.3,1,0.2\n",
     r"p.csv row 1 = .*: names the column 'rotor_speed_hz' 2 times; name it once"),
], ids=["missing-column", "time-not-increasing", "negative-speed", "nan", "empty-cell", "one-row", "column-twice"])
def test_csv_errors_are_one_line_and_name_row_and_column(tmp_path, text, match):
    with pytest.raises(ParameterError, match=match) as info:
        read_profile(_csv(tmp_path, text))
    assert "\n" not in str(info.value)


def test_a_spreadsheets_byte_order_mark_and_header_case_are_read(tmp_path):
    """Excel's "CSV UTF-8" starts with a byte-order mark; SCADA exports spell headers in their own case."""
    path = tmp_path / "bom.csv"
    path.write_bytes("\ufeffTime_s,ROTOR_SPEED_HZ, Input_Torque_Nm\n0,0.3,2.5e5\n1,0.31,2.4e5\n".encode("utf-8"))
    q = read_profile(path)
    np.testing.assert_array_equal(q.time, [0, 1])
    np.testing.assert_array_equal(q.rotor_speed, [0.3, 0.31])
    np.testing.assert_array_equal(q.input_torque, [2.5e5, 2.4e5])


def test_csv_too_large_is_refused_before_reading(tmp_path):
    path = _csv(tmp_path, "time_s,rotor_speed_hz,input_torque_nm\n" + "0,0.3,1\n" * 100)
    with pytest.raises(ParameterError, match=r"is 838 bytes, larger than the 512 bytes a profile may have"):
        read_profile(path, max_bytes=512)
    with pytest.raises(ParameterError, match="does not exist or is not a file"):
        read_profile(tmp_path / "missing.csv")
