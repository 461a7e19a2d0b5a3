"""Diagnosis from a housing accelerometer over the ring: windowed synchronous averages in the feature reading.

geardiag.features.comb_reading (McFadden's averages of geardiag.analysis.planetary, read as a comb),
the model grid and summary keeping ``acceleration``, and the refusal of a record too short for them.
"""

import dataclasses
import math
import warnings

import numpy as np
import pytest

from geardiag import diagnose as D
from geardiag import pipeline
from geardiag.analysis.comb import read_comb
from geardiag.channels import Quantity, standard_channels
from geardiag.errors import SignalError
from geardiag.features import comb_reading, gear_combs, summarise
from geardiag.io.config import load_case
from geardiag.io.signals import Signal

HOUSING = Quantity("acceleration", "housing")


@pytest.fixture(scope="module")
def case():
    return load_case("kumar-roy-2022")


def test_comb_reading_separates_the_sun_and_each_planet(case):
    """A signal that carries each planet's meshes only while that planet is within 60 deg of the sensor.

    Gate g_i = 1 for |u_i| < 1/6 rev (u_i planet i's distance from the sensor; the three gates
    tile the carrier revolution): x = sum_i g_i s(sun tooth at planet i) + g_1 p(planet angle)
    + noise. The averages weigh planet i's samples with a Hann lobe of width 2/3 rev
    (cos^2(3 pi u / 2)); the part of it inside its own gate is
    f0 = int_{-1/6}^{1/6} / int_{-1/3}^{1/3} = 1/2 + 1/pi, and each neighbour's gate holds
    f1 = (1/2 - 1/pi) / 2 of it. So planet 1's average reads p's order k at f0 A_p; the sun's
    reads s's order k at |f0 + 2 f1 cos(2 pi k / 3)| A_s (a neighbour's sun tooth is 1/3 rev
    on): 0.727 for k = 5, 1 for k = 9. Planet 2 hears planet 1 only in its window's edge: f1 A_p
    if every bin saw the window at every carrier angle; 8 segments of 4 planet revolutions see it
    at a few (measured over planet orders 7, 8 and 10: planet 1's line 1.00-1.015 f0 A_p, planet
    2's 1.06-1.15 f1 A_p; with each sample placed in its bin, 0.92-0.93 and 1.56-1.69). The floor is the
    median amplitude noise alone gives (comb.average_comb), checked on the empty orders.
    """
    fs, rotor = 2000.0, 0.3  # the carrier turns with the rotor
    t = np.arange(int(40.0 * fs)) / fs
    carrier = rotor * t
    psi = np.arange(3) / 3  # kumar-roy-2022: 3 planets equally spaced, planet 1 under the sensor (top) at t = 0
    np.testing.assert_allclose(np.asarray(case.drivetrain.layout()[0].stage.angles) / (2 * np.pi), psi, atol=1e-12)
    u = (carrier[None, :] + psi[:, None] + 0.5) % 1.0 - 0.5
    gate = (np.abs(u) < 1 / 6).astype(float)
    sun_tooth = psi[:, None] - carrier[None, :] * 84 / 22  # [rev] the sun tooth in mesh with planet i
    a5, a9, ap = 0.5, 0.3, 0.4
    sun_part = np.sum(gate * (a5 * np.cos(2 * np.pi * 5 * sun_tooth) + a9 * np.sin(2 * np.pi * 9 * sun_tooth)), axis=0)
    x = gate[0] * ap * np.cos(2 * np.pi * 7 * carrier * 84 / 31 + 0.3)
    x += np.random.default_rng(1).normal(0.0, 0.3, x.size)

    combs = {c.gear: c for c in gear_combs(case.drivetrain)}
    sun = comb_reading(x + sun_part, fs, combs["sun"], rotor, case, HOUSING)
    # the planets' averages without the sun's part: its order 5 is 5 x 31 / 22 = 7.045 orders of the planet, nearer
    # planet 1's order 7 than 40 s resolve (0.031 orders), and leaks into it (measured: the line read 0.99-1.11 of
    # f0 A_p over planet orders 7, 8, 10, 11 with it, placed in bins or read at the bins' centres)
    planet_1 = comb_reading(x, fs, combs["planet_1"], rotor, case, HOUSING)
    planet_2 = comb_reading(x, fs, dataclasses.replace(combs["planet_1"], gear="planet_2", summary_name="planet_2"),
                            rotor, case, HOUSING)
    f0, f1 = 0.5 + 1 / math.pi, (0.5 - 1 / math.pi) / 2
    assert sun.synchronous and planet_1.synchronous
    assert sun.repetition_hz == pytest.approx(rotor * 84 / 22) and sun.amplitude.size == int(800 / (rotor * 84 / 22))
    assert sun.amplitude[4] == pytest.approx((f0 - f1) * a5, rel=0.03)
    assert sun.amplitude[8] == pytest.approx((f0 + 2 * f1) * a9, rel=0.03)
    assert planet_1.amplitude[6] == pytest.approx(f0 * ap, rel=0.03)
    assert planet_2.amplitude[6] < 1.2 * f1 * ap and planet_1.amplitude[6] > 7 * planet_2.amplitude[6]
    assert sun.amplitude[6] < 0.05 * ap  # planet 1's order 7 is no order of the sun
    for reading in (sun, planet_1, planet_2):
        empty = np.arange(100, 600)
        assert 0.8 < np.median(reading.amplitude[empty]) / np.median(reading.floor[empty]) < 1.25
        np.testing.assert_array_equal(reading.leakage(), 0.0)  # every order is its own line


def test_summary_and_grid_keep_the_accelerometers(case, tmp_path):
    """A 0.28 s record at 4 Hz: the sun's averages fit in it, the planet's (one pass of planet 1) do not."""
    fast = dataclasses.replace(
        case, operating=dataclasses.replace(case.operating, rotor_speed=4.0),
        simulation=dataclasses.replace(case.simulation, duration=0.3, discard=0.02, initial="static",
                                       keep=("velocity", "contact_force", "acceleration")))
    (grid_case,) = D.grid_cases(fast, 4.0, (0.0,), gear_combs(case.drivetrain)[:1], record_s=1.0, sensors=True)
    assert grid_case.simulation.keep == ("velocity", "contact_force", "acceleration")
    assert D.grid_cases(fast, 4.0, (0.0,))[0].simulation.keep == ("velocity", "contact_force")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = pipeline.simulate(fast)
    s = summarise(ds, fast)
    channels = list(s.channel.values)
    assert channels == list(standard_channels(case.drivetrain, case.sensors))
    assert channels[-2:] == ["acceleration:housing", "acceleration:hss"]
    assert s.attrs["sensor_sample_rate_hz"] == 25600.0
    x = ds.acceleration.sel(sensor="housing").values
    start = float(ds.sensor_time.values[0])
    combs = {c.gear: c for c in gear_combs(case.drivetrain)}
    where = s.line_comb.values == "sun"
    direct = comb_reading(x, 25600.0, combs["sun"], 4.0, fast, HOUSING, start=start)
    assert direct.synchronous and np.count_nonzero(where) == direct.amplitude.size > 4 * 22
    np.testing.assert_allclose(s.line_amplitude.sel(channel="acceleration:housing").values[where], direct.amplitude)
    # the force channel's sun comb is its spectrum's, padded to the averages' length
    force = s.line_amplitude.sel(channel="contact_force:sun-planet_1").values[where]
    spectral = read_comb(ds.contact_force.sel(mesh="sun-planet_1").values, 10000.0, combs["sun"].repetition_hz(4.0),
                         combs["sun"].count, band_hz=350.0)
    np.testing.assert_allclose(force[:combs["sun"].count], spectral.amplitude)
    assert np.all(np.isnan(force[combs["sun"].count:]))
    # planet 1 passes the sensor once: its averages cannot be formed, and read NaN rather than fail the summary
    planet = s.line_amplitude.sel(channel="acceleration:housing").values[s.line_comb.values == "planet_1"]
    assert np.all(np.isnan(planet))
    # the accelerometer's spectrum is its Hann spectrum (the housing's resonance at 350 Hz shows), not an average
    spec = s.spectrum.sel(channel="acceleration:housing").values
    assert np.all(np.isfinite(spec)) and spec.max() > 0


def test_a_record_too_short_for_the_averages_is_refused_before_the_grid(case, monkeypatch):
    """10 s: long enough for planet_1's spectrum (8.9 s), too short for 3 passes of each of its angles."""
    def no_grid(*args, **kwargs):
        raise AssertionError("the grid was simulated")

    monkeypatch.setattr(D.run, "run_grid", no_grid)
    fs = 25600.0
    record = Signal(np.random.default_rng(0).normal(size=int(10 * fs)), fs, "acceleration:housing", "m/s^2")
    with pytest.raises(SignalError) as info:
        D.diagnose(record, case, "acceleration:housing", rotor_hz=0.3, gears=("planet_1",))
    message = str(info.value)
    assert "\n" not in message and info.value.field == "record" and "planet_1" in message
    need = float(message.split("needs about ")[1].split(" s")[0])
    assert 10 < need < 20
    # the length it asks for is enough: the averages of a record that long are formed
    longer = Signal(np.random.default_rng(0).normal(size=int(math.ceil(need) * fs)), fs, "acceleration:housing")
    combs = {c.gear: c for c in gear_combs(case.drivetrain)}
    assert comb_reading(longer.samples, fs, combs["planet_1"], 0.3, case, HOUSING).synchronous


def test_a_gear_short_of_both_its_averages_and_its_spectrum_is_told_both(case, monkeypatch):
    """2 s of the sun through the housing sensor: too short for its windowed averages (about 2.7 s) and for its
    comb's resolution (6.97 s). Told only the first, a user who gave 2.7 s was then told 6.97 s."""
    class Judged(Exception):
        pass

    def judged(*args, unchecked=(), **kwargs):
        raise Judged(dict(unchecked))

    monkeypatch.setattr(D.run, "run_grid", lambda *a, **k: [])  # no grid: what is judged is all this reads
    monkeypatch.setattr(D.run, "evaluate", judged)
    fs = 10_000.0
    record = Signal(np.random.default_rng(1).normal(size=int(2 * fs)), fs, "acceleration:housing", "m/s^2")
    with pytest.raises(Judged) as info:
        D.diagnose(record, case, "acceleration:housing", rotor_hz=0.3, gears=("sun", "gear4"))
    why = info.value.args[0]["sun"]
    assert "segment averages" in why and "needs about 2.7" in why, why
    assert "its comb needs a record of at least 6.97 s" in why, why


def test_a_ring_accelerometer_without_a_speed_reference_is_not_searched_for_a_swept_speed(case, monkeypatch):
    """Its whole record showing no mesh line is refused, asking for the speed, before any middle-part search."""
    from geardiag.diagnose import run as run_module  # noqa: PLC0415

    def locked(*args, **kwargs):
        raise AssertionError("the middle-part search ran for a ring accelerometer")

    monkeypatch.setattr(run_module, "estimate_rotor_speed_in_parts", locked)  # what a contact force would try
    noise = np.random.default_rng(3).standard_normal(int(70 * 10_000))
    with pytest.raises(SignalError, match="rotor speed.*give the rotor speed"):
        D.diagnose(Signal(noise, 10_000.0, "acceleration:housing", "m/s^2"), case, "acceleration:housing",
                   gears=("sun",))


def test_a_grid_read_at_the_records_tachometer_keeps_that_tachometer():
    """grid_cases(tacho=...): each case records the tachometers the record was read with, replacing one of
    another pulse count on the same shaft and adding the rotor's mark for "+rotor"."""
    from geardiag.params import Tachometer

    case = load_case("kumar-roy-2022")
    own = [s for s in case.sensors if isinstance(s, Tachometer)]
    assert {(s.shaft, s.pulses_per_rev) for s in own} == {("rotor", 1), ("generator", 60)}
    cases = D.grid_cases(case, 0.3, (0.0, 0.2), gear_combs(case.drivetrain)[:1], record_s=1.0, sensors=True,
                         tacho="generator/60+rotor")
    for c in cases:
        assert "tacho" in c.simulation.keep
        assert {(s.shaft, s.pulses_per_rev) for s in c.sensors if isinstance(s, Tachometer)} == {("rotor", 1),
                                                                                                ("generator", 60)}
    other = D.grid_cases(case, 0.3, (0.0,), gear_combs(case.drivetrain)[:1], record_s=1.0, sensors=True,
                         tacho="gear2/12")[0]
    assert {(s.shaft, s.pulses_per_rev) for s in other.sensors if isinstance(s, Tachometer)} == {
        ("rotor", 1), ("generator", 60), ("gear2", 12)}
    thinner = D.grid_cases(case, 0.3, (0.0,), gear_combs(case.drivetrain)[:1], record_s=1.0, sensors=True,
                           tacho="generator/30+rotor")[0]
    assert {(s.shaft, s.pulses_per_rev) for s in thinner.sensors if isinstance(s, Tachometer)} == {
        ("rotor", 1), ("generator", 30)}
    assert "tacho" not in D.grid_cases(case, 0.3, (0.0,), record_s=1.0, sensors=True)[0].simulation.keep
