"""The drivetrain as a rigid body: inertia, Runge-Kutta against closed forms, the wind run, the torques."""

import dataclasses
import math

import numpy as np
import pytest
import scipy.integrate

from geardiag.errors import ParameterError
from geardiag.io.config import load_case
from geardiag.model.torsional import torsional_model
from geardiag.operating import (
    constant_profile,
    equivalent_inertia,
    generator_ratio,
    load_torques,
    profile_state,
    ramp_profile,
    rigid,
    rotor,
)
from geardiag.operating import wind as W
from geardiag.params import Wind

CASE = load_case("kumar-roy-2022")
MODEL = torsional_model(CASE.drivetrain, CASE.operating)
J = equivalent_inertia(MODEL)


def test_equivalent_inertia_is_the_kinetic_energy_of_the_lever_arm_kinematics():
    d = CASE.drivetrain
    p = d.planetary[0]
    r_s, r_p, r_r = 0.110, 0.160, 0.430  # Table 1 lever arms of the reference
    sun = 1 + r_r / r_s  # fixed ring, carrier at 1
    planet = 1 - r_r / r_p  # absolute planet speed
    g2 = -sun * 0.290 / 0.095
    g4 = -g2 * 0.185 / 0.080
    expected = (d.rotor_inertia + p.carrier_inertia + p.n_planets * p.planet_mass * p.carrier_radius**2
                + p.n_planets * p.planet.inertia * planet**2 + p.sun.inertia * sun**2
                + d.parallel[0].wheel.inertia * sun**2 + d.parallel[0].pinion.inertia * g2**2
                + d.parallel[1].wheel.inertia * g2**2 + d.parallel[1].pinion.inertia * g4**2
                + d.generator_inertia * g4**2)
    assert J == pytest.approx(expected, rel=1e-12)
    assert generator_ratio(MODEL) == pytest.approx(g4, rel=1e-12)


def test_constant_torque_gives_the_exact_linear_speed_ramp():
    torque, omega0, step = 5.0e4, 1.8, 0.05
    omega = rigid.integrate_speed(lambda t, w: torque, J, omega0, step, 400)
    t = np.arange(401) * step
    np.testing.assert_allclose(omega, omega0 + torque * t / J, rtol=1e-13)
    ramp = rigid.integrate_speed(lambda t, w: 3.0e3 * t**3, J, omega0, step, 400)  # RK4 is exact to degree 3
    np.testing.assert_allclose(ramp, omega0 + 3.0e3 * t**4 / (4 * J), rtol=1e-12)


def _steady(v, wind):
    tsr, cp = rotor.optimum(wind.power_coefficient, wind.pitch)
    return tsr * v / wind.rotor_radius, rotor.region2_gain(wind.rotor_radius, wind.air_density, cp, tsr)


def test_step_in_wind_approaches_the_new_equilibrium_with_the_linearised_time_constant():
    wind = Wind()
    v1, v2 = 7.7, 7.7 * 1.002
    omega1, k = _steady(v1, wind)
    omega2, _ = _steady(v2, wind)
    tau = rigid.time_constant(J, k, omega2)
    assert tau == pytest.approx(J / (3 * k * omega2))
    steps = int(round(5 * tau / wind.step))
    run = rigid.rotor_response(np.full(2 * steps + 1, v2), wind, J, omega1)
    expected = omega2 + (omega1 - omega2) * np.exp(-run.time / tau)
    deviation = (run.rotor_speed - omega2) / (omega1 - omega2)
    np.testing.assert_allclose(deviation, np.exp(-run.time / tau), atol=1.5e-3)  # nonlinear: 5e-4 measured, O(step)
    assert np.max(np.abs(run.rotor_speed - expected)) / abs(omega1 - omega2) < 1.5e-3
    # a fitted time constant agrees with J / (3 k omega*) to the same order
    fit = -1.0 / np.polyfit(run.time[1:steps // 2], np.log(deviation[1:steps // 2]), 1)[0]
    assert fit == pytest.approx(tau, rel=2e-3)  # 7e-4 measured


def test_rk4_converges_at_fourth_order_on_the_wind_step():
    wind = Wind()
    omega1, _ = _steady(6.0, wind)
    ends = []
    for step in (0.4, 0.2, 0.1):
        w = dataclasses.replace(wind, step=step)
        steps = int(round(20.0 / step))
        ends.append(rigid.rotor_response(np.full(2 * steps + 1, 9.0), w, J, omega1).rotor_speed[-1])
    fine = dataclasses.replace(wind, step=0.0125)
    reference = rigid.rotor_response(np.full(2 * 1600 + 1, 9.0), fine, J, omega1).rotor_speed[-1]
    errors = np.abs(np.array(ends) - reference)
    ratios = errors[:-1] / errors[1:]
    assert np.all(ratios > 14) and np.all(ratios < 18), ratios  # 2^4 = 16


def test_wind_profile_is_seeded_and_discards_the_spin_up():
    wind = Wind(turbulence_intensity=0.15)
    a = rigid.wind_profile(wind, J, 10.0, np.random.default_rng(7))
    b = rigid.wind_profile(wind, J, 10.0, np.random.default_rng(7))
    c = rigid.wind_profile(wind, J, 10.0, np.random.default_rng(8))
    np.testing.assert_array_equal(a.rotor_speed, b.rotor_speed)
    assert not np.array_equal(a.rotor_speed, c.rotor_speed)
    assert a.time[0] == 0.0 and a.duration == pytest.approx(10.0) and np.allclose(np.diff(a.time), wind.step)
    # the rotor starts where 60 s of that wind left it, not at the mean wind's equilibrium
    omega_mean, _ = _steady(wind.mean_speed, wind)
    assert abs(a.rotor_speed[0] * 2 * math.pi - omega_mean) > 1e-3 * omega_mean
    calm = rigid.wind_profile(dataclasses.replace(wind, turbulence_intensity=0.0), J, 10.0, np.random.default_rng(7))
    np.testing.assert_allclose(calm.rotor_speed * 2 * math.pi, omega_mean, rtol=1e-12)


def test_region_two_is_refused_beyond_rated_speed():
    """A mean wind whose equilibrium lies above rated is refused before anything is integrated, with the mean
    speed that stays below it; one below it whose gusts reach rated speed, where they do."""
    with pytest.raises(ParameterError, match=r"operating.wind.mean_speed_m_per_s = 11.0: puts the rotor's region-2 "
                                             r"equilibrium above its rated speed 0.386 Hz \(1000 kW\).* "
                                             r"below 9.94 m/s"):
        rigid.wind_profile(Wind(mean_speed=11.0, turbulence_intensity=0.0), J, 5.0, np.random.default_rng(0))
    rigid.wind_profile(Wind(mean_speed=9.9, turbulence_intensity=0.0), J, 5.0, np.random.default_rng(0))
    with pytest.raises(ParameterError, match=r"operating.wind.mean_speed_m_per_s = 9.5: drives the rotor to .* "
                                             r"outside region 2 \(0 to the rated rotor speed 0.386 Hz of 1000 kW\)"):
        rigid.wind_profile(Wind(mean_speed=9.5, turbulence_intensity=0.1), J, 60.0, np.random.default_rng(0))


def test_a_step_the_rotor_settles_within_is_refused_before_integrating():
    """A 33 m rotor on a drivetrain of 1 kg m^2 settles in microseconds; RK4 at 0.05 s diverged to 1e69 Hz."""
    wind = Wind()
    omega, k = _steady(wind.mean_speed, wind)
    tau = rigid.time_constant(J, k, omega)
    assert wind.step <= tau / rigid.STEPS_PER_TIME_CONSTANT  # the reference: 10.8 s against 0.05 s
    light = J * wind.step * rigid.STEPS_PER_TIME_CONSTANT / tau / 2  # settles in half the steps needed
    with pytest.raises(ParameterError, match=r"operating.wind.step_s = 0.05: is too coarse .* at most 0.025 s"):
        rigid.wind_profile(wind, light, 5.0, np.random.default_rng(0))
    quick = dataclasses.replace(wind, step=0.02)
    profile = rigid.wind_profile(dataclasses.replace(quick, turbulence_intensity=0.0), light, 5.0,
                                 np.random.default_rng(0))
    np.testing.assert_allclose(profile.rotor_speed * 2 * math.pi, omega, rtol=1e-9)


@pytest.mark.parametrize("speed_hz, torque", [(0.201667, 3.946e6), (0.368333, 3.241e5), (25.0, 40.0)])
def test_the_default_rotor_scaled_to_another_nominal_point_keeps_the_reference_proportions(speed_hz, torque):
    """Wind.scaled_to: the two-stage gearbox's 3.9 MN m at 12.1 rpm used to get the 33 m rotor of 250 kN m."""
    ref = Wind()
    assert Wind.scaled_to(0.3, 2.5e5) == ref
    wind = Wind.scaled_to(speed_hz, torque)
    omega_ref, k_ref = _steady(ref.mean_speed, ref)
    omega, k = _steady(wind.mean_speed, wind)
    nominal = 2 * math.pi * speed_hz
    # to the 6 significant digits the sizes keep: the scaled mean wind's steady state sits where the reference's
    # does, relative to the nominal point
    assert omega / nominal == pytest.approx(omega_ref / (2 * math.pi * 0.3), rel=1e-5)
    assert k * nominal**2 / torque == pytest.approx(k_ref * (2 * math.pi * 0.3) ** 2 / 2.5e5, rel=1e-5)
    rated, rated_ref = rotor.rated_rotor_speed(wind.rated_power, k), rotor.rated_rotor_speed(ref.rated_power, k_ref)
    assert rated / nominal == pytest.approx(rated_ref / (2 * math.pi * 0.3), rel=1e-5)
    assert wind.hub_height / wind.rotor_radius == pytest.approx(ref.hub_height / ref.rotor_radius, rel=1e-5)
    assert Wind.scaled_to(speed_hz, torque, mean_speed=6.0, seed=4) == dataclasses.replace(wind, mean_speed=6.0,
                                                                                           seed=4)
    assert Wind.scaled_to(speed_hz, None) == ref


def test_load_torques_balance_the_rigid_body():
    u = generator_ratio(MODEL)
    t = np.linspace(0, 10, 11)
    t_in, t_gen = load_torques(constant_profile(0.3, 2.5e5, 10.0), t, J, u)
    np.testing.assert_array_equal(t_in, 2.5e5)
    np.testing.assert_allclose(t_gen, 2.5e5 / u, rtol=1e-15)  # today's load, exactly
    up = ramp_profile(0.2, 0.3, 5.0, start_torque=1e5, end_torque=2.5e5)
    t = np.linspace(0, 7, 71)
    t_in, t_gen = load_torques(up, t, J, u)
    accel = profile_state(up, t).acceleration * 2 * math.pi  # [rad/s^2]
    np.testing.assert_allclose(t_in - u * t_gen, J * accel, rtol=1e-12, atol=1e-6)


def test_kaimal_variance_is_the_integral_of_the_spectrum_and_the_synthesis_carries_it():
    length, v, sigma = W.kaimal_length(70.0), 7.7, 1.2
    for f in (0.01, 0.3, 5.0):
        integral, _ = scipy.integrate.quad(W.kaimal_spectrum, 0, f, args=(sigma, v, length), limit=200)
        assert W.kaimal_variance(f, sigma, v, length) == pytest.approx(integral, rel=1e-9)
    u = W.turbulent_wind(v, sigma / v, length, 600.0, 0.025, np.random.default_rng(1)) - v
    assert abs(u.mean()) < 1e-12
    assert u.var() == pytest.approx(W.kaimal_variance(20.0, sigma, v, length), rel=1e-10)  # all but above 20 Hz


def _disc_points(rng, radius, n):
    """``n`` points uniform on a disc of ``radius``, as complex numbers."""
    return radius * np.sqrt(rng.uniform(size=n)) * np.exp(2j * math.pi * rng.uniform(size=n))


def test_disc_coherence_is_the_mean_coherence_of_two_random_points_of_the_disc():
    radius, v, length, n = 33.2, 7.7, W.kaimal_length(70.0), 400_000
    rng = np.random.default_rng(0)
    d = np.abs(_disc_points(rng, radius, n) - _disc_points(rng, radius, n))
    assert d.mean() == pytest.approx(128 * radius / (45 * math.pi), rel=5e-3)  # disc line picking's mean distance
    for f in (0.0, 0.01, 0.1, 1.0):
        coh = W.coherence(d, f, v, length)
        assert W.disc_coherence(f, radius, v, length) == pytest.approx(coh.mean(), abs=5 * coh.std() / math.sqrt(n))


def test_disc_coherence_falls_with_frequency_to_its_closed_form_tail():
    radius, v, length = 33.2, 7.7, W.kaimal_length(70.0)
    f = np.geomspace(1e-3, 20.0, 60)
    gamma = W.disc_coherence(f, radius, v, length)
    assert np.all(np.diff(gamma) < 0) and gamma[0] < 1
    kappa = W.COHERENCE_DECAY * np.sqrt((f / v) ** 2 + (0.12 / length) ** 2)
    tail = f >= 5.0  # kappa R >= 260: the density 2 r / R^2 near r = 0 alone decides it
    np.testing.assert_allclose(gamma[tail], 2 / (kappa[tail] * radius) ** 2, rtol=1e-2)
    small = 1e-3  # [m]: exp(-kappa r) = 1 - kappa r to first order, at the mean distance 128 R / (45 pi)
    expected = 1 - kappa[np.searchsorted(f, 0.1)] * 128 * small / (45 * math.pi)
    assert W.disc_coherence(f[np.searchsorted(f, 0.1)], small, v, length) == pytest.approx(expected, rel=1e-7)
    np.testing.assert_array_equal(W.disc_coherence(f, 0.0, v, length), 1.0)


def test_the_rotor_effective_wind_carries_the_disc_averaged_spectrum_with_the_point_winds_phases():
    length, v, sigma, radius, duration, dt = W.kaimal_length(70.0), 7.7, 1.2, 33.2, 600.0, 0.025
    point = W.turbulent_wind(v, sigma / v, length, duration, dt, np.random.default_rng(1)) - v
    disc = W.turbulent_wind(v, sigma / v, length, duration, dt, np.random.default_rng(1), rotor_radius=radius) - v
    n = point.size
    f = np.fft.rfftfreq(n, dt)[1:n // 2]
    gain = np.abs(np.fft.rfft(disc)[1:n // 2]) ** 2 / np.abs(np.fft.rfft(point)[1:n // 2]) ** 2
    np.testing.assert_allclose(gain, W.disc_coherence(f, radius, v, length), rtol=1e-9)  # harmonic by harmonic
    same_phase = np.angle(np.fft.rfft(disc)[1:50] / np.fft.rfft(point)[1:50])
    np.testing.assert_allclose(same_phase, 0.0, atol=1e-9)
    assert disc.var() < 0.9 * point.var()
