"""Windowed synchronous averages of a planetary stage's gears (geardiag.analysis.planetary)."""

import numpy as np
import pytest

from geardiag.analysis.planetary import gear_angles, planet_windows, windowed_averages
from geardiag.errors import SignalError


@pytest.mark.parametrize("n", [3, 4, 5, 7])
def test_the_windows_of_equally_spaced_planets_sum_to_one(n):
    carrier = np.linspace(0.0, 3.0, 30_001)
    w = planet_windows(carrier, np.arange(n) / n, sensor_rev=0.1)
    assert w.shape == (n, carrier.size)
    assert np.max(np.abs(w.sum(axis=0) - 1.0)) < 1e-12
    u = (carrier - 0.1 + 0.5) % 1.0 - 0.5  # planet 1's distance from the sensor [rev]
    assert np.all(w[0][np.abs(u) >= 1.0 / n] == 0.0) and w[0][np.argmin(np.abs(u))] == pytest.approx(1.0, abs=1e-6)


def test_gear_angles_follow_the_kinematics():
    carrier = np.array([0.0, 0.25, 1.0])
    sun = gear_angles(carrier, np.array([0.0, 1 / 3]), "sun", teeth_ring=84, teeth_gear=22)
    np.testing.assert_allclose(sun, [[0.0, -0.25 * 84 / 22, -84 / 22], [1 / 3, 1 / 3 - 0.25 * 84 / 22, 1 / 3 - 84 / 22]])
    planet = gear_angles(carrier, np.array([0.0, 1 / 3]), "planet", teeth_ring=84, teeth_gear=31)
    np.testing.assert_allclose(planet, np.tile(carrier * 84 / 31, (2, 1)))
    with pytest.raises(SignalError, match="role"):
        gear_angles(carrier, np.array([0.0]), "ring", 84, 31)


def test_the_average_returns_the_gear_signal_seen_through_its_window():
    """x = g(planet angle) while planet 1 passes the sensor: each segment's average is g at the bins' centres.

    Measured: 1e-9 in the segments between the first and the last; the zero-phase low-pass
    rings at the record's two ends, which leaves 2e-3 in the first segment and up to 6.2 % in a
    few bins of the last (0.35 % of g's RMS over all eight).
    """
    fs, fc = 2000.0, 0.5
    t = np.arange(int(40 / fc * fs)) / fs  # 40 carrier revolutions
    carrier = fc * t
    planets = np.array([0.0, 1 / 3, 2 / 3])
    angles = gear_angles(carrier, planets, "planet", teeth_ring=84, teeth_gear=31)
    weights = planet_windows(carrier, planets, 0.0)
    weights[1:] = 0.0  # only planet 1 informs on planet 1
    orders = (3, 7)

    def g(beta):
        return np.sin(2 * np.pi * orders[0] * beta) + 0.5 * np.cos(2 * np.pi * orders[1] * beta)

    averages = windowed_averages(g(angles[0]), fs, angles, weights, top_order=20)
    bins = averages.samples_per_rev
    assert bins == 64 and averages.averages.shape[1] == bins and averages.averages.shape[0] >= 3
    expected = g((np.arange(bins) + 0.5) / bins)
    error = averages.averages - expected
    assert np.sqrt(np.mean(error**2)) < 0.005 * np.sqrt(np.mean(expected**2))
    assert np.max(np.abs(error[1:-1])) < 1e-6 and np.max(np.abs(error)) < 0.07
    assert averages.revolutions == pytest.approx(40 * 84 / 31, rel=1e-3)


@pytest.mark.parametrize("fs", [2999.0, 3000.0, 3001.0, 3117.0])
def test_the_sun_average_holds_no_line_of_the_sample_pattern(fs):
    """Fewer samples than bins per revolution: between the mesh harmonics only the fault's line.

    The sun turns 84 / 22 times per carrier revolution, so at 3 kHz and 0.4 rev/s of the carrier
    it has 1,964 samples per revolution against 4,096 bins (top order 1,200). The record is
    planet 1's view: mesh harmonics (orders 22 h of the sun up to 682, amplitudes 1 / h) and a line of
    1e-2 at order 5. Placing each sample in the bin it falls in put lines between the mesh
    harmonics that moved from one sample rate to the next (measured: up to 6e-3); reading
    the bins at their centres leaves below 1e-4 anywhere from order 1 to 1,200.
    """
    fc, top = 0.4, 1200
    carrier = fc * np.arange(int(60 / fc * fs)) / fs
    planets = np.array([0.0, 1 / 3, 2 / 3])
    angles = gear_angles(carrier, planets, "sun", teeth_ring=84, teeth_gear=22)
    weights = planet_windows(carrier, planets, 0.0)
    weights[1:] = 0.0
    x = sum(np.cos(2 * np.pi * 22 * h * angles[0]) / h for h in (1, 2, 3, 5, 11, 17, 31))
    x = x + 0.01 * np.sin(2 * np.pi * 5 * angles[0])
    averages = windowed_averages(x, fs, angles, weights, top_order=top).mean
    spectrum = np.abs(np.fft.rfft(averages)) * 2 / averages.size
    orders = np.arange(1, top + 1)
    assert spectrum[5] == pytest.approx(0.01, rel=0.01)
    assert spectrum[22 * 17] == pytest.approx(1 / 17, rel=0.01)
    assert np.max(spectrum[orders][(orders % 22 != 0) & (orders != 5)]) < 1e-4


def test_a_record_too_short_for_three_segments_is_refused():
    fs, fc = 2000.0, 0.5
    carrier = fc * np.arange(int(0.5 / fc * fs)) / fs  # half a carrier revolution: 1.9 sun revolutions
    planets = np.array([0.0, 1 / 3, 2 / 3])
    angles = gear_angles(carrier, planets, "sun", 84, 22)
    with pytest.raises(SignalError, match="record") as info:
        windowed_averages(np.ones(carrier.size), fs, angles, planet_windows(carrier, planets, 0.0), top_order=20)
    assert "too few for 3 segment averages" in info.value.expected


@pytest.mark.parametrize("carrier_revs", [0.5, 0.6, 0.7, 0.75])
def test_the_length_a_refusal_asks_for_is_enough(carrier_revs):
    """The refusal says how long the record must be; a record of that length (sampled the same way) is averaged.

    Measured from 1 to 1.5 s: asked 1.63 to 1.69 s, each enough. A record of 0.6 or 0.8 s shows too
    little of the windows' pattern and asks for 1.12 or 1.16 s, which is not (then 1.63 s is asked).
    The span from the record's start alone once asked for 1.88 s where a 2 s record was refused."""
    fs, fc = 2000.0, 0.5
    planets = np.array([0.0, 1 / 3, 2 / 3])

    def attempt(seconds):
        carrier = fc * np.arange(int(seconds * fs)) / fs
        angles = gear_angles(carrier, planets, "sun", 84, 22)
        return windowed_averages(np.ones(carrier.size), fs, angles, planet_windows(carrier, planets, 0.0),
                                 top_order=20)

    with pytest.raises(SignalError) as info:
        attempt(carrier_revs / fc)
    needed = float(info.value.expected.split("needs about ")[1].split(" s")[0])
    assert needed > carrier_revs / fc
    assert attempt(needed).averages.shape[0] >= 3
