"""Order tracking, order spectra and synchronous averages on signals with known answers."""

import math

import numpy as np
import pytest
import scipy.special

from geardiag.analysis import order as O
from geardiag.analysis import spectra as S
from geardiag.errors import SignalError


def test_order_spectrum_locks_a_shaft_order_through_a_speed_ramp():
    fs = 2000.0
    t, speed, theta = _chirp(fs)
    x = 0.8 * np.cos(2 * np.pi * 3.5 * theta)
    spec = O.order_spectrum(x, fs, speed_hz=speed)
    k = int(np.argmax(spec.amplitude))
    order, amp = S.interpolate_peak(spec, k)
    assert spec.axis == "order"
    assert order == pytest.approx(3.5, abs=1e-3) and amp == pytest.approx(0.8, rel=2e-3)
    assert S.amplitude_spectrum(x, fs).amplitude.max() < 0.3  # the time spectrum smears the same line
    rev = (-5.0 + np.sqrt(25.0 + 2 * 1.5 * np.arange(0, 70))) / 1.5  # theta(t) = k
    spec_tacho = O.order_spectrum(x, fs, tacho_times=rev[rev < t[-1]])
    order_t, amp_t = S.interpolate_peak(spec_tacho, int(np.argmax(spec_tacho.amplitude)))
    assert order_t == pytest.approx(3.5, abs=2e-3) and amp_t == pytest.approx(0.8, rel=1e-2)


def test_order_spectrum_at_constant_speed_is_the_time_spectrum_in_orders():
    fs, shaft = 1000.0, 4.0
    t = np.arange(20_000) / fs
    x = np.cos(2 * np.pi * 22 * shaft * t) + 0.3 * np.cos(2 * np.pi * 3 * shaft * t)
    spec = O.order_spectrum(x, fs, shaft_hz=shaft, window="rectangular")
    assert spec.sample_rate == 250 and spec.bin_width == pytest.approx(1 / 80)
    for order, amp in ((22, 1.0), (3, 0.3)):
        k = int(np.argmin(np.abs(spec.frequency - order)))
        assert spec.amplitude[k] == pytest.approx(amp, rel=1e-9)


def test_shaft_angle_needs_exactly_one_reference_and_a_forward_shaft():
    with pytest.raises(SignalError, match="exactly one of shaft_hz"):
        O.shaft_angle(10, 100.0)
    with pytest.raises(SignalError, match="exactly one of shaft_hz"):
        O.shaft_angle(10, 100.0, shaft_hz=1.0, speed_hz=np.ones(10))
    with pytest.raises(SignalError, match=r"speed_hz\[3\] = -1.0: the shaft must turn forwards"):
        O.shaft_angle(5, 100.0, speed_hz=[1, 1, 1, -1, 1])
    with pytest.raises(SignalError, match="must match the signal's 10 samples"):
        O.shaft_angle(10, 100.0, speed_hz=np.ones(5))


def test_too_few_samples_per_revolution_would_alias():
    x = np.random.default_rng(0).normal(size=4000)
    with pytest.raises(SignalError, match="samples_per_rev = 64: must be at least fs / slowest speed = 100"):
        O.order_spectrum(x, 1000.0, shaft_hz=10.0, samples_per_rev=64)


def test_synchronous_average_reduces_noise_by_sqrt_revolutions():
    rng = np.random.default_rng(11)
    fs, shaft, sigma = 2000.0, 10.0, 1.0  # 200 samples per revolution
    revs = 400
    t = np.arange(revs * 200) / fs
    periodic = np.cos(2 * np.pi * 22 * shaft * t) + 0.4 * np.sin(2 * np.pi * 3 * shaft * t)
    x = periodic + sigma * rng.normal(size=t.size)
    residual_std = {}
    for n in (25, 100, 400):
        tsa = O.synchronous_average(x, fs, shaft_hz=shaft, revolutions=n)
        assert tsa.samples_per_rev == 200 and tsa.revolutions == n
        residual_std[n] = np.std(tsa.samples - periodic[:200])
        assert residual_std[n] == pytest.approx(sigma / math.sqrt(n), rel=0.15)
    assert residual_std[25] / residual_std[400] == pytest.approx(4.0, rel=0.15)


def test_synchronous_average_from_tacho_matches_the_nominal_one():
    fs, shaft = 2000.0, 7.3
    t = np.arange(40_000) / fs
    x = np.cos(2 * np.pi * 22 * shaft * t + 0.4)
    pulses = np.arange(1, 140) / shaft
    pulses = pulses[pulses < t[-1]]
    nominal = O.synchronous_average(x, fs, shaft_hz=shaft, samples_per_rev=512)
    tacho = O.synchronous_average(x, fs, tacho_times=pulses, samples_per_rev=512)
    np.testing.assert_allclose(tacho.samples, nominal.samples, atol=5e-4)


def test_synchronous_average_needs_a_whole_revolution():
    with pytest.raises(SignalError, match="covers no whole revolution|less than one whole revolution"):
        O.synchronous_average(np.ones(500), 1000.0, shaft_hz=0.5)
    with pytest.raises(SignalError, match="revolutions = 50: must be an integer from 1 to the 11"):
        O.synchronous_average(np.ones(1100), 100.0, shaft_hz=1.0, revolutions=50)


def test_residual_difference_and_regular_signals_remove_exactly_their_orders():
    n = 512
    theta = np.arange(n) / n
    mesh = np.cos(2 * np.pi * 22 * theta) + 0.5 * np.cos(2 * np.pi * 44 * theta)
    shaft = 0.3 * np.cos(2 * np.pi * theta)
    first_sidebands = 0.2 * np.cos(2 * np.pi * 21 * theta) + 0.1 * np.sin(2 * np.pi * 45 * theta)
    other = 0.05 * np.cos(2 * np.pi * 3 * theta) + 0.02 * np.cos(2 * np.pi * 19 * theta)
    tsa = 7.0 + mesh + shaft + first_sidebands + other
    np.testing.assert_allclose(O.residual_signal(tsa, 22), first_sidebands + other, atol=1e-12)
    np.testing.assert_allclose(O.difference_signal(tsa, 22), other, atol=1e-12)
    np.testing.assert_allclose(O.regular_signal(tsa, 22), 7.0 + mesh + shaft + first_sidebands, atol=1e-12)
    np.testing.assert_allclose(O.difference_signal(tsa, 22, sidebands=3), 0.05 * np.cos(2 * np.pi * 3 * theta),
                               atol=1e-12)
    np.testing.assert_allclose(O.residual_signal(tsa, 22, harmonics=1),
                               0.5 * np.cos(2 * np.pi * 44 * theta) + first_sidebands + other, atol=1e-12)
    with pytest.raises(SignalError, match="mesh_order = 300: lies above the average's highest order 256"):
        O.residual_signal(tsa, 300)


def _chirp(fs=2000.0, duration=8.0, f0=5.0, rate=1.5):
    t = np.arange(int(fs * duration)) / fs
    speed = f0 + rate * t  # [rev/s]
    theta = f0 * t + 0.5 * rate * t**2  # [rev]
    return t, speed, theta


# -- where the angle comes from: tachometer, the signal itself; when to use it -------------

FS_TACHO = 25_600.0


def _sine_speed_angle(t, f0, period, amplitude=0.1):
    """theta [rev] of a shaft at f0 (1 + amplitude sin(2 pi t / period)) [Hz]: +-10 % by default."""
    return f0 * t - f0 * amplitude * period / (2 * np.pi) * (np.cos(2 * np.pi * t / period) - 1)


def _pulse_train(theta, per_rev, f0, edges, rise_samples=3.0):
    """A square wave of ``per_rev`` pulses per revolution, rising where per_rev theta is an integer.

    ``ideal``: two levels only, as an unfiltered comparator sampled directly; ``smooth``: an
    erf edge about ``rise_samples`` samples long, as after a data acquisition's anti-alias filter.
    """
    s = np.sin(2 * np.pi * per_rev * theta)
    if edges == "ideal":
        return (s > 0).astype(float)
    width = 2 * np.pi * per_rev * f0 * rise_samples / FS_TACHO
    return 0.5 * (1 + scipy.special.erf(s / width))


def test_pulse_times_find_each_rising_edge_to_a_fraction_of_a_sample():
    fs, f0 = 10_000.0, 7.3
    t = np.arange(20_000) / fs
    theta = 0.37 + f0 * t
    true = (np.arange(1, 147) - 0.37) / f0  # per_rev theta integer, 1 pulse per rev
    x = 2.0 + 3.0 * _pulse_train(theta, 1, f0, "smooth", rise_samples=4.0)
    found = O.pulse_times(x, fs)
    np.testing.assert_allclose(found, true[true < t[-1]], atol=0.02 / fs)  # measured 0.013 sample
    slow = _pulse_train(theta, 1, f0, "smooth", rise_samples=100.0)  # a slow edge with noise chatters
    noisy = slow + 0.03 * np.random.default_rng(4).standard_normal(t.size)
    assert O.pulse_times(noisy, fs).size == found.size  # the Schmitt trigger counts each edge once (34 without)
    assert O.pulse_times(noisy, fs, hysteresis=0.0).size > found.size  # without it the noise makes extra edges
    with pytest.raises(SignalError, match="is constant: it holds no pulses"):
        O.pulse_times(np.ones(100), fs)
    with pytest.raises(SignalError, match="threshold = 9.0: must lie between the pulse train's low and high levels"):
        O.pulse_times(x, fs, threshold=9.0)


TACHO_ROWS = [pytest.param(shaft, f0, duration, period, per_rev, edges, id=f"{shaft}-{per_rev}ppr-{edges}-P{period:g}s")
              for shaft, f0, duration, periods in (("rotor", 0.3, 70.0, (10.0, 60.0)),
                                                   ("generator", 10.4, 6.0, (10.0,)))
              for period in periods for per_rev in (1, 60) for edges in ("ideal", "smooth")]


@pytest.mark.parametrize(("shaft", "f0", "duration", "period", "per_rev", "edges"), TACHO_ROWS)
def test_tacho_angle_error_with_ten_percent_speed_variation(shaft, f0, duration, period, per_rev, edges):
    n = int(duration * FS_TACHO)
    t = np.arange(n) / FS_TACHO
    theta = _sine_speed_angle(t, f0, period)
    x = _pulse_train(theta, per_rev, f0, edges) + 0.01 * np.random.default_rng(5).standard_normal(n)
    angle = O.shaft_angle(n, FS_TACHO, tacho_times=O.pulse_times(x, FS_TACHO), pulses_per_rev=per_rev)
    error = O.angle_error(angle, theta)
    if shaft == "rotor" and per_rev == 1 and period == 10.0:
        # 3 pulses per cycle of the speed: the spline between pulses cannot follow it
        assert error > 1e-2
        return
    assert error < 1e-3
    if edges == "ideal":  # edges known to a sample only: RMS 2 pi f / (fs sqrt 12)
        quantisation = 2 * np.pi * np.sqrt(np.mean((f0 * (1 + 0.1 * np.sin(2 * np.pi * t / period))) ** 2)) \
            / (FS_TACHO * np.sqrt(12))
        if per_rev == 60 or shaft == "generator":
            assert error == pytest.approx(quantisation, rel=0.2)


def _mesh_signal(t, theta, teeth, snr_db, rng):
    clean = sum(a * np.cos(2 * np.pi * h * teeth * theta + ph) for h, a, ph in ((1, 1.0, 0.3), (2, 0.5, 1.1),
                                                                                 (3, 0.25, 2.0)))
    sidebands = 0.3 * np.cos(2 * np.pi * (teeth + 3) * theta + 0.7) + 0.2 * np.cos(2 * np.pi * (teeth - 6) * theta)
    noise = np.sqrt(0.5 / 10 ** (snr_db / 10)) * rng.standard_normal(t.size)  # SNR of the first harmonic, 0-fs/2
    return clean + sidebands + noise


@pytest.mark.parametrize(("snr_db", "limit"), [pytest.param(10, 1e-4, id="10dB"), pytest.param(0, 3e-4, id="0dB"),
                                               pytest.param(-10, 1e-3, id="-10dB")])
def test_tacho_less_angle_from_a_mesh_harmonic(snr_db, limit):
    fs, f0, teeth = 2560.0, 0.3, 84  # the ring-planet mesh of the reference: 84 orders of the carrier
    t = np.arange(int(60 * fs)) / fs
    theta = _sine_speed_angle(t, f0, 20.0)
    x = _mesh_signal(t, theta, teeth, snr_db, np.random.default_rng(1))
    band = (teeth * f0 * 0.9 * 0.95, teeth * f0 * 1.1 * 1.05)  # the harmonic's range +-10 %, 5 % margin
    smoothed = O.angle_error(O.demodulated_angle(x, fs, teeth, band), theta)
    raw = O.angle_error(O.demodulated_angle(x, fs, teeth, band, bandwidth_orders=None), theta)
    assert smoothed < limit  # measured 4.5e-5, 1.0e-4, 3.1e-4 rad
    assert raw > 1e-3 > smoothed  # the in-band sidebands modulate the raw phase by ~3e-3 rad
    with pytest.raises(SignalError, match="needs 0 < lo < hi < fs/2"):
        O.demodulated_angle(x, fs, teeth, (30.0, 2000.0))


def test_angle_error_removes_the_offset_and_skips_unknown_samples():
    truth = np.linspace(0, 10, 1001)
    estimate = truth + 0.25 + 1e-4 * np.sin(np.linspace(0, 40, 1001))
    estimate[:10] = np.nan
    expected = 2 * np.pi * np.std(1e-4 * np.sin(np.linspace(0, 40, 1001))[10:])
    assert O.angle_error(estimate, truth) == pytest.approx(expected, rel=1e-9)


def test_order_spectrum_and_average_take_the_angle_directly():
    fs = 2000.0
    t, speed, theta = _chirp(fs)
    x = 0.8 * np.cos(2 * np.pi * 3.5 * theta) + 0.3 * np.cos(2 * np.pi * 2 * theta)
    by_angle = O.order_spectrum(x, fs, angle=theta)
    by_speed = O.order_spectrum(x, fs, speed_hz=speed)
    k = int(np.argmax(by_angle.amplitude))
    assert S.interpolate_peak(by_angle, k) == pytest.approx(S.interpolate_peak(by_speed, k), rel=1e-6)
    tsa = O.synchronous_average(x, fs, angle=theta, samples_per_rev=512)
    np.testing.assert_allclose(tsa.samples, 0.3 * np.cos(2 * np.pi * 2 * tsa.angle), atol=0.08)  # 3.5 averages out
    with pytest.raises(SignalError, match="exactly one of shaft_hz"):
        O.order_spectrum(x, fs, angle=theta, speed_hz=speed)
    with pytest.raises(SignalError, match="angle = 'not increasing'"):
        O.order_spectrum(x, fs, angle=theta[::-1])


def test_order_domain_threshold_and_what_a_swept_line_loses():
    z_s, f1m = 22, 25.2
    f_sc = f1m / z_s
    resolution, top = f_sc / 4, 4 * f1m  # the reference diagnosis (needed_record)
    threshold = O.order_domain_threshold(resolution, top)
    assert threshold == pytest.approx(1 / (16 * z_s), rel=1e-12)  # 0.284 %
    duration = S.record_length(resolution)
    fs, f0 = 1000.0, 0.3
    t = np.arange(int(duration * fs)) / fs
    loss = {}
    for factor in (1, 3, 10):
        delta = factor * threshold
        speed = f0 * (1 - delta / 2) + f0 * delta * t / duration  # a ramp over the record
        theta = f0 * (1 - delta / 2) * t + 0.5 * f0 * delta * t**2 / duration
        assert O.speed_variation(speed) == pytest.approx(delta, rel=2e-3)
        x = np.cos(2 * np.pi * (top / f0) * theta)
        zoom = S.amplitude_spectrum(x, fs, band=(0.95 * top, 1.05 * top), points=4001)
        loss[factor] = -20 * np.log10(zoom.amplitude.max())
        orders = O.order_spectrum(x, fs, angle=theta)
        _, amp = S.interpolate_peak(orders, int(np.argmax(orders.amplitude)))
        assert -20 * np.log10(amp) < 0.1  # in orders the line keeps its amplitude
    assert loss[1] < 0.5 and loss[3] > 1.5 and loss[10] > 6.0  # measured 0.25, 2.0, 7.0 dB


def test_an_angle_that_all_but_stalls_is_refused_before_the_resampled_record_is_allocated():
    """A zero-phase low-pass of a tachometer angle left one step of 1.6e-13 rev at its end (found in a probe):
    fs / slowest speed then asked for 1e14 samples per revolution, about 1000 TiB. Now one clear error."""
    fs = 1000.0
    theta = np.arange(4000) * 0.001  # 1 rev/s
    theta[-1] = theta[-2] + 1.6e-13
    x = np.sin(2 * np.pi * 5 * theta)
    per_rev = math.ceil(fs / (np.min(np.diff(theta)) * fs))
    with pytest.raises(SignalError, match="more than 16 times as many") as err:
        O.angular_resample(x, theta, per_rev)
    assert err.value.field == "angle"
    # a run-up from a tenth of the mean speed still resamples: 10x the samples, under the limit
    t = np.arange(20000) / fs
    speed = 0.1 + 1.8 * t / t[-1]  # 0.1 -> 1.9 rev/s, mean 1
    ramp = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) / fs)])
    per_rev = math.ceil(fs / (np.min(np.diff(ramp)) * fs))
    y = O.angular_resample(np.sin(2 * np.pi * 3 * ramp), ramp, per_rev)
    assert 9 * t.size < y.size < O.MAX_RESAMPLE_GROWTH * t.size
