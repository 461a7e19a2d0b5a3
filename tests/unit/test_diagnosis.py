"""Diagnosis features and verdict logic on synthetic signals whose answers are known in closed form.

A cracked sun tooth is modelled here as a rectangular pulse of duty d repeating at
f_sc: added to a force (the line k f_sc then reads 2 b d |sinc(k d)|) or modulating the mesh
line (f1m +/- k f_sc read A m d |sinc(k d)|, the carrier A (1 - m d)), the Fourier series of
a pulse train. No simulation: these tests run in seconds.
"""

import dataclasses
import math

import numpy as np
import pytest
import xarray as xr

from geardiag import channels, features, frequencies
from geardiag import diagnose as D
from geardiag.analysis import comb, feature, indicators
from geardiag.analysis import speed as speed_module
from geardiag.analysis.speed import estimate_rotor_speed
from geardiag.analysis.verdict import EXCESS, comb_excess_probability, excess_threshold, verdict_of
from geardiag.channels import standard_channels
from geardiag.diagnose import gear as gear_module
from geardiag.errors import SignalError
from geardiag.features import summarise
from geardiag.frequencies import Line, characteristic_frequencies
from geardiag.io import store
from geardiag.io.config import load_case
from geardiag.io.signals import Signal
from geardiag.model.torsional import dof_names, mesh_names
from geardiag.params import Fault

FS = 2000.0
DUTY = 1.6 / 22  # one tooth's contact, 1.6 mesh cycles of the 22 per sun revolution


@pytest.fixture(scope="module")
def case():
    return load_case("kumar-roy-2022")


def pulse(t, f_rep, duty=DUTY):
    return ((t * f_rep) % 1.0 < duty).astype(float)


def pulse_line(k, height, duty=DUTY, period=None):
    """Amplitude of harmonic k of a pulse train of the given height and duty (Fourier series).

    With ``period`` samples per period the sampled pulse is L = ceil(duty period) samples
    long and its discrete Fourier series has |c_k| = 2 h |sin(pi k L / N) / (N sin(pi k / N))|
    (the Dirichlet kernel); without, the continuous 2 h d |sinc(k d)|.
    """
    k = np.asarray(k, dtype=float)
    if period is None:
        return 2 * height * duty * np.abs(np.sinc(k * duty))
    n, length = period, math.ceil(duty * period)
    return 2 * height * np.abs(np.sin(np.pi * k * length / n) / (n * np.sin(np.pi * k / n)))


# -- quantities and fault lines ----------------------------------------------------------

def test_quantities_parse_and_say_what_is_valid(case):
    q = channels.parse_quantity("contact_force:sun-planet_2", case.drivetrain)
    assert (q.variable, q.component, q.planet, q.name) == ("contact_force", "sun-planet_2", 2,
                                                           "contact_force:sun-planet_2")
    assert channels.parse_quantity("speed:sun", case.drivetrain) == channels.Quantity("velocity", "sun")
    assert channels.parse_quantity("velocity:sun", case.drivetrain).planet is None
    for bad in ("contact_force:sun-planet_9", "velocity", "torque:sun", "velocity:rotor:x"):
        with pytest.raises(SignalError) as info:
            channels.parse_quantity(bad, case.drivetrain)
        assert info.value.field == "quantity" and "gear3-gear4" in info.value.expected
        assert "generator" in str(info.value)
    assert channels.quantity_of_channel("mesh_stiffness:sun-planet_1", case.drivetrain) is None
    assert "contact_force:MESH" in channels.quantity_choices(case.drivetrain)  # no default: the choices, listed


def test_fault_lines_of_one_planet_and_of_all_planets(case):
    f_sc = 0.3 * 84 / 22
    one = features.fault_lines(case.drivetrain, 0.3, channels.Quantity("contact_force", "sun-planet_1"))
    harmonics = [ln.harmonic for ln in one]
    assert harmonics == [j for j in range(1, 88) if j % 22]  # every comb line below 4 f1m but the mesh harmonics
    assert all(ln.frequency_hz == pytest.approx(ln.harmonic * f_sc, rel=1e-12) for ln in one)
    by_label = {ln.label: ln.harmonic for ln in one}
    assert by_label["f_sc"] == 1 and by_label["f1m - f_sc"] == 21 and by_label["2 f1m + 3 f_sc"] == 47
    summed = features.fault_lines(case.drivetrain, 0.3, channels.Quantity("velocity", "sun"))
    labels = {ln.label: ln for ln in summed}
    # [1] Eq. (20): f_s^d = n f1m / Z_s and its harmonics; sidebands f1m +/- k f_s^d
    assert labels["f_s^d"].frequency_hz == pytest.approx(3 * 25.2 / 22)
    assert labels["f1m - f_s^d"].harmonic == 19 and labels["f1m + 2 f_s^d"].harmonic == 28
    assert all(ln.harmonic % 3 == 0 or ln.kind == "fault sideband" for ln in summed)
    assert all(ln.harmonic % 22 for ln in summed)


# -- reading the comb ------------------------------------------------------------------

def test_read_comb_reads_a_pulse_train_and_the_noise_floor():
    rng = np.random.default_rng(1)
    f_rep = FS / 1750  # whole samples per period
    t = np.arange(12 * 1750 + 333) / FS
    sigma = 0.05
    x = 100.0 + 40.0 * pulse(t, f_rep) + rng.normal(0, sigma, t.size)
    reading = comb.read_comb(x, FS, f_rep, 60)
    k = np.arange(1, 61)
    expected = pulse_line(k, 40.0, period=1750)
    assert reading.revolutions == 12
    strong = expected > 30 * sigma
    np.testing.assert_allclose(reading.amplitude[strong], expected[strong], rtol=0.01,
                               err_msg="Fourier series of a pulse train")
    # white noise: a Hann bin's amplitude is Rayleigh with E[A^2] = 4 sigma^2 ENBW / N; the median floor is
    # sqrt(ln 2 E[A^2])
    n = 12 * 1750
    median_floor = math.sqrt(math.log(2) * 4 * sigma**2 * 1.5 / n)
    assert np.median(reading.floor) == pytest.approx(median_floor, rel=0.1)
    assert np.all(reading.snr_db[strong] > 20)


def test_read_comb_refuses_records_that_are_too_short():
    with pytest.raises(SignalError, match="at least 3 are needed"):
        comb.read_comb(np.ones(100) + np.arange(100), FS, 1.0, 5)


def test_fault_ratio_of_a_known_modulation_and_its_interval_covers_the_truth():
    """A mesh line modulated by the fault pulse; the truth is the exact DFT of one period of the clean signal."""
    f_rep, f_mesh = FS / 1750, 22 * FS / 1750
    t = np.arange(10 * 1750) / FS
    carrier, depth = 1000.0, 0.08
    x0 = carrier * (1 - depth * pulse(t, f_rep)) * np.cos(2 * np.pi * f_mesh * t)
    k = np.arange(1, 4)
    lines = np.concatenate([22 - k, 22 + k]) - 1
    exact = 2 * np.abs(np.fft.rfft(x0[:1750])) / 1750  # one whole period: harmonic j sits on bin j
    truth = math.sqrt(np.sum(exact[lines + 1] ** 2)) / exact[22]
    # to first order the sidebands are half the pulse's harmonics times the depth ([2]-style AM)
    assert exact[21] == pytest.approx(0.5 * depth * pulse_line(1, carrier, period=1750), rel=0.05)
    exact_reading = comb.read_comb(x0, FS, f_rep, 30, decimate=False)  # the DFT of whole periods: exact
    np.testing.assert_allclose(exact_reading.amplitude, exact[1:31], rtol=1e-9, atol=1e-9 * carrier)
    clean = comb.read_comb(x0, FS, f_rep, 30)  # decimated first (by 10 here): flat to 1e-5
    assert clean.spectrum.sample_rate < FS / 2
    np.testing.assert_allclose(clean.amplitude, exact[1:31], rtol=1e-5, atol=1e-5 * carrier)
    rng = np.random.default_rng(7)
    covered, values = 0, []
    trials = 60
    for _ in range(trials):
        x = x0 + rng.normal(0, 100.0, t.size)  # bin noise ~1.9, the sidebands ~6: about 10 dB above the floor
        r = comb.read_comb(x, FS, f_rep, 30)
        f = feature.fault_ratio(r.amplitude[lines], r.floor[lines], float(r.amplitude[21]), r.floor_points)
        covered += f.low <= truth <= f.high
        values.append(f.value)
    assert np.mean(values) == pytest.approx(truth, rel=0.05)  # the noise power is subtracted: no bias
    assert covered / trials >= 0.85  # nominal 95 %


def test_fault_power_subtracts_the_noise_and_propagates_it():
    power, sd = feature.fault_power([3.0, 4.0], [0.0, 0.0], 100)
    assert (power, sd) == (25.0, 0.0)
    m = math.sqrt(math.log(2))  # floor whose noise power sigma^2 = m^2 / ln 2 is 1
    power, sd = feature.fault_power([2.0], [m], 1e12)
    assert power == pytest.approx(3.0) and sd == pytest.approx(math.sqrt(1 + 2 * 3.0))
    with pytest.raises(SignalError, match="first-stage mesh line|no .* mesh"):
        feature.fault_ratio([1.0], [0.1], 0.0, 10)


@pytest.mark.parametrize("snr_db", [12.0, 20.0])
def test_position_tolerance_keeps_true_lines_in_noise(snr_db):
    """A tone at its bin, in white noise at the given SNR over the median floor, stays within the tolerance."""
    rng = np.random.default_rng(int(snr_db))
    n, k0 = 4000, 400
    t = np.arange(n) / FS
    r = 1 / (10 ** (snr_db / 20) * math.sqrt(math.log(2)))  # RMS bin noise for a unit tone at that SNR
    sigma = r / math.sqrt(6 / n)  # Hann: a bin's noise RMS is sigma sqrt(4 ENBW / N)
    offsets = []
    for _ in range(200):
        x = np.cos(2 * np.pi * k0 * FS / n * t + rng.uniform(0, 2 * np.pi)) + rng.normal(0, sigma, n)
        offsets.append(comb.read_comb(x, FS, k0 * FS / n / 10, 10).peak_offsets()[9])
    assert np.mean(np.array(offsets) <= feature.position_tolerance(snr_db)) >= 0.97
    assert feature.position_tolerance(60.0) == feature.POSITION_FLOOR


def test_a_lines_peak_offset_is_exact_for_a_tone_and_zero_for_a_symmetric_swell():
    """Tones off their bin read their offset; a line that swells and fades over the record reads on its bin.

    The larger neighbour alone reads the swell as 0.2 bin off (beyond the 0.15 floor of the
    position tolerance); a second line 1.5 bins away still pulls the peak beyond it.
    """
    from geardiag.analysis.spectra import interpolate_peak

    n, k0 = 4000, 400
    t = np.arange(n) / FS

    def offsets(x):
        reading = comb.read_comb(x, FS, k0 * FS / n / 10, 10)
        spec = reading.spectrum
        m = k0 - 1 + int(np.argmax(spec.amplitude[k0 - 1:k0 + 2]))
        return reading.peak_offsets()[9], abs(interpolate_peak(spec, m)[0] - reading.frequency[9]) / spec.bin_width

    for delta in (0.1, 0.3, 0.45):
        assert offsets(np.cos(2 * np.pi * (k0 + delta) * FS / n * t + 0.3))[0] == pytest.approx(delta, abs=1e-3)
    swell = (1 + 2 * np.sin(np.pi * t / t[-1]) ** 8) * np.cos(2 * np.pi * k0 * FS / n * t + 0.3)
    three_point, larger_neighbour = offsets(swell)
    assert three_point < 0.01 and larger_neighbour > feature.POSITION_FLOOR
    pair = np.cos(2 * np.pi * k0 * FS / n * t) + 0.5 * np.cos(2 * np.pi * (k0 + 1.5) * FS / n * t + 1.0)
    assert offsets(pair)[0] > feature.POSITION_FLOOR


# -- speed --------------------------------------------------------------------------------

def test_rotor_speed_from_the_mesh_lines(case):
    rotor = 0.2873
    ratios = characteristic_frequencies(case.drivetrain, 1.0).mesh_hz
    t = np.arange(int(12 * FS)) / FS
    rng = np.random.default_rng(3)
    x = rng.normal(0, 0.1, t.size)
    for amplitude, f in ((100, ratios["stage1"] * rotor), (30, 2 * ratios["stage1"] * rotor),
                         (60, ratios["stage2"] * rotor), (10, ratios["stage3"] * rotor), (80, 3.3)):
        x += amplitude * np.cos(2 * np.pi * f * t + 1.0)
    est = estimate_rotor_speed(x, FS, characteristic_frequencies(case.drivetrain, 1.0).mesh_hz, 0.3)
    assert est.rotor_hz == pytest.approx(rotor, rel=1e-5) and est.source == "estimated" and est.lines >= 4
    assert est.mesh_hz == pytest.approx(84 * rotor, rel=1e-5)
    with pytest.raises(SignalError) as info:
        estimate_rotor_speed(rng.normal(size=t.size), FS, characteristic_frequencies(case.drivetrain, 1.0).mesh_hz, 0.3)
    assert "give the rotor speed (rotor_hz)" in str(info.value)  # analysis names the argument, not a CLI flag


def test_the_speed_estimate_states_a_standard_error_that_matches_its_scatter(case):
    """Over 30 noise seeds, the estimates' spread about the truth is within a factor 3 of the median stated error."""
    rotor = 0.2873
    ratios = characteristic_frequencies(case.drivetrain, 1.0).mesh_hz
    t = np.arange(int(12 * FS)) / FS
    clean = sum(a * np.cos(2 * np.pi * h * ratios[st] * rotor * t + 1.0)
                for a, h, st in ((1.0, 1, "stage1"), (0.5, 2, "stage1"), (0.6, 1, "stage2"), (0.4, 1, "stage3")))
    estimates, stated = [], []
    for seed in range(30):
        x = clean + np.random.default_rng(seed).normal(0, 3.0, t.size)
        est = estimate_rotor_speed(x, FS, ratios, 0.3)
        estimates.append(est.rotor_hz)
        stated.append(est.rotor_hz_std)
    scatter = float(np.sqrt(np.mean((np.array(estimates) - rotor) ** 2)))
    assert np.all(np.isfinite(stated)) and np.all(np.array(stated) > 0)
    assert 1 / 3 < scatter / float(np.median(stated)) < 3, (scatter, np.median(stated))
    assert speed_module.weighted_standard_error([1.0], [1.0]) != speed_module.weighted_standard_error([1.0], [1.0])
    assert speed_module.weighted_standard_error([1.0, 3.0], [1.0, 1.0]) == pytest.approx(1.0)  # s / sqrt(2), s = sqrt 2


# -- line selection, curve, verdict ------------------------------------------------------------

def test_select_lines_leaves_out_coincident_leaky_and_uninformative_lines():
    lines = tuple(features.FaultLine(j, j * 1.0, f"{j} f_sc", "fault") for j in (1, 2, 3, 4, 5))
    nonfault = (Line(3.04, "f2n", "natural", (("f2n", 1),)),)
    levels = [0.0, 0.25, 0.5]
    #                   j = 1      2     3     4     5
    ratio = np.array([[0.00, 0.010, 0.00, 0.00, 0.00],
                      [0.10, 0.015, 0.10, 0.10, 0.005],
                      [0.20, 0.020, 0.20, 0.20, 0.010]])
    measured = np.array([1.0, 1.0, 1.0, 1.0, 1.0])
    leakage = np.array([0.0, 0.0, 0.0, 0.5, 0.0])
    sel = feature.select_lines(lines, nonfault, 0.1, levels, ratio, measured, leakage)
    assert sel.used == (1,)
    assert "healthy drivetrain has this line" in sel.reasons[2]
    assert sel.reasons[3].startswith("coincides with f2n")
    assert sel.reasons[4].startswith("leakage")
    assert "too weak" in sel.reasons[5]


def test_select_lines_leaves_out_a_line_that_steps_up_at_one_case_and_stays_flat():
    """(e): what the crack adds must grow at least half as fast as the severity (0.8 / 0.25 = 3.2: 1.6 times).

    Line 3 steps to 0.3 at 0.25 and stays there (as orders 2353-4245 of a housing
    accelerometer's sun averages did on one grid at a +/- 3 % sine); before (e), being the
    strongest, it also left line 2 out as too weak. A line that grows as the crack does stays.
    """
    lines = tuple(features.FaultLine(j, j * 1.0, f"{j} f_sc", "fault") for j in (1, 2, 3, 4))
    levels = [0.0, 0.25, 0.5, 0.8]
    #                   j = 1      2      3     4
    ratio = np.array([[0.00, 0.000, 0.05, 0.00],
                      [0.10, 0.020, 0.30, 0.10],
                      [0.20, 0.045, 0.31, 0.15],
                      [0.35, 0.070, 0.30, 0.17]])  # line 4 grows 1.7 times: slower than the severity, enough
    sel = feature.select_lines(lines, (), 0.1, levels, ratio)
    assert sel.used == (1, 2, 4)
    assert "does not keep growing" in sel.reasons[3] and "1.00 times from 0.25 to 0.8, at least 1.60" in sel.reasons[3]
    flat = ratio.copy()
    flat[:, 2] = [0.0, 0.3, 0.3, 0.3]
    assert feature.select_lines(lines, (), 0.1, levels, flat).used == (1, 2, 4)
    # no deeper case: no bound, and line 3, the strongest, leaves line 2 out as too weak (2 / 29.6 %)
    assert feature.select_lines(lines, (), 0.1, levels[:2], ratio[:2]).used == (1, 3, 4)


def test_a_natural_line_sweeps_a_band_in_the_order_domain_and_a_locked_one_stays(case):
    natural = Line(6.0, "f2n", "natural", (("f2n", 1),), 6.0)
    sideband = Line(16.0, "f1m - f2n", "natural sideband", (("f1m", 1), ("f2n", -1)), -6.0)
    mesh = Line(22.0, "f1m", "mesh", (("f1m", 1),))
    assert natural.swept() == (6.0, 6.0) and mesh.swept((0.8, 1.25)) == (22.0, 22.0)
    assert natural.swept((0.8, 1.25)) == pytest.approx((4.8, 7.5))  # f_n / s for s in [0.8, 1.25]
    assert sideband.swept((0.8, 1.25)) == pytest.approx((22 - 7.5, 22 - 4.8))
    with pytest.raises(ValueError, match="speed_range"):
        natural.swept((1.1, 1.2))
    catalogue = {ln.label: ln for ln in frequencies.line_catalogue(case.drivetrain, 0.3, natural_hz=[6.09],
                                                                   sidebands=1, include_fault=False)}
    assert catalogue["f1n"].unlocked_hz == pytest.approx(6.09) and catalogue["f1m"].unlocked_hz == 0.0
    assert catalogue["f1m - f1n"].unlocked_hz == pytest.approx(-6.09)


def test_select_lines_leaves_out_a_line_on_a_swept_natural_band_only_when_the_speed_varies():
    lines = tuple(features.FaultLine(j, j * 1.0, f"{j} f_sc", "fault") for j in (1, 2, 3, 4, 5))
    nonfault = (Line(3.5, "f2n", "natural", (("f2n", 1),), 3.5),)
    ratio = np.array([[0.0] * 5, [0.1] * 5, [0.2] * 5])
    steady = feature.select_lines(lines, nonfault, 0.1, [0.0, 0.25, 0.5], ratio)
    assert steady.used == (1, 2, 3, 4, 5)
    swept = feature.select_lines(lines, nonfault, 0.1, [0.0, 0.25, 0.5], ratio, speed_range=(0.85, 1.2))
    assert swept.used == (1, 2, 5)  # 3.5 / 1.2 = 2.92 .. 3.5 / 0.85 = 4.12 covers j = 3 and 4
    assert "swept over 2.917-4.118 Hz" in swept.reasons[3] and 4 in swept.reasons


def test_a_synchronous_average_at_a_varying_speed_sets_aside_the_natural_bands_up_to_its_last_order(case):
    sun = next(c for c in features.gear_combs(case.drivetrain) if c.gear == "sun")
    f_rep = sun.repetition_hz(0.269)
    orders = 4000  # far beyond the spectrum comb's sun.count (88): up to 4.1 kHz
    averages = np.random.default_rng(3).standard_normal((4, 2 * orders + 10))
    reading = comb.average_comb(averages, f_rep, orders)
    natural = features.natural_frequencies(case)
    expected = np.unique(natural[natural <= orders * f_rep].round(6))  # a repeated (planet) mode is one line
    assert expected.size >= 8 and expected.max() > 1700  # f7n = 1743 Hz and above, not only the low modes
    swept = gear_module.other_lines(case, reading, 0.269, (0.93, 1.08))
    assert {ln.kind for ln in swept} == {"natural"}
    assert sorted(ln.frequency_hz for ln in swept) == pytest.approx(sorted(expected))
    assert gear_module.other_lines(case, reading, 0.269) == ()  # at constant speed the average holds no other line
    spectrum = comb.read_comb(np.random.default_rng(4).standard_normal(int(60 * FS)), FS, f_rep, sun.count)
    kinds = {ln.kind for ln in gear_module.other_lines(case, spectrum, 0.269, (0.93, 1.08))}
    assert {"mesh", "natural", "natural sideband"} <= kinds  # a spectrum holds every line of the drivetrain
    lines = features.fault_lines(case.drivetrain, 0.269, channels.Quantity("acceleration", "housing"), sun, orders)
    ratio = np.tile(np.array([[0.0], [0.1], [0.2]]), (1, orders))
    sel = feature.select_lines(lines, swept, 0.6 * f_rep, [0.0, 0.25, 0.5], ratio, speed_range=(0.93, 1.08))
    f7 = float(expected[np.argmin(np.abs(expected - 1743))])
    on_f7 = round(f7 / f_rep)
    assert on_f7 not in sel.used and "f7n" in sel.reasons[on_f7] and "swept" in sel.reasons[on_f7]
    beside = round(f7 / 0.93 / f_rep) + 3  # just beyond the band f7n sweeps at the slowest speed
    assert beside in sel.used or "f7n" not in sel.reasons.get(beside, "")


def test_select_lines_drops_lines_on_raised_floors_by_the_floor_not_the_amplitude():
    lines = tuple(features.FaultLine(j, j * 1.0, f"{j} f_sc", "fault") for j in range(1, 7))
    ratio = np.array([[0.0] * 6, [0.01] * 6, [0.02] * 6])
    floor = np.array([1.0, 1.0, 1.0, 1.0, 30.0, 1.0])  # line 5 sits on a smeared mode
    args = (lines, (), 0.1, [0.0, 0.25, 0.5], ratio)
    sel = feature.select_lines(*args, floor=floor, mesh_amplitude=1000.0)
    assert sel.used == (1, 2, 3, 4, 6) and sel.reasons[5].startswith("noise: its floor (30)")
    louder = feature.select_lines(*args, measured=np.array([10, 10, 10, 10, 500, 10.0]), floor=floor,
                                  mesh_amplitude=1000.0)
    assert louder.used == sel.used  # a loud line on a raised floor is not kept for its loudness
    # a clean record keeps every line the model finds informative, however clear a few of them are
    clean = np.array([1e-3, 1e-3, 1e-3, 1.0, 3.0, 1e-3])
    assert feature.select_lines(*args, floor=clean, mesh_amplitude=1000.0).used == tuple(range(1, 7))


def test_many_weak_lines_are_read_together_and_a_raised_floor_still_left_out():
    """Each line under its own noise, fifty together over it: kept (a housing accelerometer's averages)."""
    n = 51
    lines = tuple(features.FaultLine(j, j * 1.0, f"{j} f_sc", "fault") for j in range(1, n + 1))
    ratio = np.array([[0.0] * n, [0.001] * n, [0.002] * n])  # s_j = (0.001 x 1000)^2 = 1 at the reference level
    floor = np.full(n, 2.0)  # sigma_j^2 = 5.8: each line's power spreads by 6.7, above the 1 the fault adds
    floor[10] = 60.0  # ... and one on a smeared mode
    sel = feature.select_lines(lines, (), 0.1, [0.0, 0.25, 0.5], ratio, floor=floor, mesh_amplitude=1000.0)
    assert sel.used == tuple(j for j in range(1, n + 1) if j != 11)
    assert sel.reasons[11].startswith("noise: its floor (60)") and "lower the kept lines'" in sel.reasons[11]
    sigma2 = floor[0] ** 2 / np.log(2)
    assert np.sqrt(sigma2**2 + 2 * sigma2) > 1.0  # every line is weak on its own: the old per-line rule kept none
    # the kept fifty: their summed power over its spread, 50 / sqrt(50 x 44.8) = 1.06, beats any one line's 0.15


def test_reference_curve_is_monotone_and_inverts():
    curve = feature.reference_curve([0.5, 0.0, 0.25, 0.8, 0.1], [0.5, 0.01, 0.22, 0.79, 0.09])
    assert list(curve.levels) == [0.0, 0.1, 0.25, 0.5, 0.8]
    assert curve.level(0.005) == 0.0 and math.isnan(curve.level(0.9))
    assert curve.level(0.5) == pytest.approx(0.5)
    bumpy = feature.reference_curve([0, 0.1, 0.2, 0.3], [0.0, 0.2, 0.1, 0.3])
    np.testing.assert_allclose(bumpy.monotone, [0.0, 0.15, 0.15, 0.3])  # pool adjacent violators
    linear = feature.reference_curve([0, 0.2, 0.4, 0.8], [0.0, 0.2, 0.4, 0.8])
    assert linear.level(0.3) == pytest.approx(0.3) and linear.interpolation_error(0.3) == pytest.approx(0, abs=1e-12)
    flat = feature.reference_curve([0, 0.5, 1.0], [0.1, 0.1, 0.12])
    assert not flat.sensitive


@pytest.mark.parametrize(("evidence", "interval", "mesh", "sensitive", "expected", "why"), [
    (5, (0.12, 0.2), True, True, "cracked sun tooth", "fault lines"),
    (2, (0.3, math.nan), True, True, "cracked sun tooth", "fault lines"),
    (0, (0.0, 0.05), True, True, "healthy", "at most"),
    (0, (0.0, 0.4), True, True, "inconclusive", "up to 0.40"),
    (0, (0.0, math.nan), True, True, "inconclusive", "most severe fault"),
    (1, (0.1, 0.2), True, True, "inconclusive", "single fault line"),
    (3, (0.0, 0.2), True, True, "inconclusive", "consistent with no fault"),
    (0, (0.1, 0.2), True, True, "inconclusive", "raised"),
    (5, (0.12, 0.2), False, True, "inconclusive", "mesh line"),
    (5, (0.12, 0.2), True, False, "inconclusive", "barely changes"),
], ids=["cracked", "cracked-beyond-grid", "healthy", "noisy", "very-noisy", "one-line", "lines-no-feature",
        "feature-no-lines", "no-mesh-line", "insensitive"])
def test_verdict_rules(evidence, interval, mesh, sensitive, expected, why):
    got, reason = verdict_of(evidence, interval, mesh_found=mesh, sensitive=sensitive, fault="cracked sun tooth")
    assert got == expected and why in reason


@pytest.mark.parametrize(("evidence", "interval", "chance", "margin", "expected", "why"), [
    (1, (0.1, 0.2), 1e-5, 1.0, "cracked sun tooth", "lines together"),
    (1, (0.1, 0.2), 0.01, 1.0, "inconclusive", "single fault line"),
    (1, (0.0, 0.2), 1e-5, 1.0, "inconclusive", "single fault line"),
    (0, (0.1, 0.2), 1e-5, 1.0, "inconclusive", "raised"),
    (0, (0.1, 0.2), 1e-5, 1e-4, "cracked sun tooth", "raised by 6 dB"),
    (0, (0.1, 0.2), 1e-5, 0.01, "inconclusive", "raised by 6 dB (chance 0.01"),
    (0, (0.0, 0.2), 1e-5, 1e-5, "inconclusive", "up to 0.20"),
], ids=["one-line-comb-beyond-healthy", "one-line-comb-within-noise", "one-line-no-feature",
        "comb-only-beyond-healthy", "comb-only-beyond-the-raised-healthy", "comb-only-within-the-raised-healthy",
        "comb-only-no-feature"])
def test_the_comb_together_names_a_fault_with_one_line_or_beyond_the_raised_healthy_model(evidence, interval, chance,
                                                                                           margin, expected, why):
    got, reason = verdict_of(evidence, interval, mesh_found=True, sensitive=True, fault="cracked sun tooth",
                             comb_probability=chance, false_alarm_probability=1e-3, comb_margin_probability=margin)
    assert got == expected and why in reason


def test_the_raised_healthy_model_never_makes_the_comb_more_surprising():
    """The margin test passes no record the healthy model's comb test would not (analysis.verdict docstring)."""
    rng = np.random.default_rng(5)
    for _ in range(40):
        n = int(rng.integers(1, 30))
        floor = rng.uniform(0.5, 2.0, n)
        healthy = rng.uniform(0.0, 3.0, n) * (rng.random(n) < 0.6)
        amplitude = np.abs(healthy * rng.uniform(0.5, 4.0, n) + floor * rng.standard_normal(n))
        exact = comb_excess_probability(amplitude, floor, healthy, 300.0)
        raised = comb_excess_probability(amplitude, floor, EXCESS * healthy, 300.0)
        assert raised >= exact - 1e-12
    lines = np.full(10, 3.0)  # no healthy line: raising it changes nothing
    assert comb_excess_probability(lines, np.ones(10), np.zeros(10), 300.0) == comb_excess_probability(
        lines, np.ones(10), EXCESS * np.zeros(10), 300.0)


def _comb_in_noise(rng, draws: int, lines: int, level, points: int = 100):
    """Comb amplitudes ``level`` [sigma] plus complex noise of unit mean power, and median floors of ``points`` bins."""
    noise = (rng.standard_normal((draws, lines, points + 1)) + 1j * rng.standard_normal((draws, lines, points + 1)))
    noise /= math.sqrt(2)
    return np.abs(level + noise[:, :, 0]), np.median(np.abs(noise[:, :, 1:]), axis=2)


@pytest.mark.parametrize("healthy", [0.0, 2.0])
def test_the_comb_test_holds_its_false_alarm_rate_on_the_healthy_model(healthy):
    """Healthy model lines in noise, floors estimated as medians: the chance is at most what it says, and not far below.

    (Independent bins, so ``floor_points`` is M x ENBW for the M bins of each median.)
    """
    rng = np.random.default_rng(11)
    draws, lines, points = 2500, 6, 100
    amplitude, floor = _comb_in_noise(rng, draws, lines, healthy, points)
    enbw = feature.window_properties("hann").enbw
    chance = np.array([comb_excess_probability(a, m, np.full(lines, healthy), points * enbw)
                       for a, m in zip(amplitude, floor)])
    for alpha in (0.05, 0.01):
        rate, sd = np.mean(chance <= alpha), math.sqrt(alpha / draws)
        assert rate <= alpha + 3 * sd
        assert rate >= alpha / 3  # the floors' error is taken as common to all lines: conservative, not uselessly


def test_the_comb_test_finds_a_small_rise_on_every_line_that_the_line_count_misses():
    """Six lines each raised from 1 to 2.4 sigma: two of them seldom pass the per-line test (24 % of draws).

    Their sum does (89 %), at a tenth of the per-line budget.
    """
    rng = np.random.default_rng(12)
    draws, lines, points, alpha = 1000, 6, 100, 1e-3
    amplitude, floor = _comb_in_noise(rng, draws, lines, 2.4, points)
    enbw = feature.window_properties("hann").enbw
    chance = np.array([comb_excess_probability(a, m, np.ones(lines), points * enbw) for a, m in zip(amplitude, floor)])
    limits = np.array([[max(excess_threshold(1.0, f, 0.01 / lines), EXCESS) for f in row] for row in floor])
    two_lines = np.mean(np.sum(amplitude > limits, axis=1) >= 2)
    assert np.mean(chance <= alpha) > 0.75 > 0.4 > two_lines
    assert comb_excess_probability([], [], [], 100) == 1.0


@pytest.mark.parametrize("healthy_over_floor", [0.0, 1.0, 1.4, 3.0])
def test_a_healthy_line_in_noise_passes_the_evidence_threshold_at_the_promised_rate(healthy_over_floor):
    """A bin holding the healthy model's line plus complex Gaussian noise: Rice, closed form against samples.

    The old rule (above the detection threshold and twice the healthy line) passes such a
    line far more often than the per-line probability once the line is near the floor.
    """
    rng = np.random.default_rng(5)
    p, n, sigma = 0.01, 400_000, 1.0
    floor = sigma * math.sqrt(math.log(2))  # the median of a Rayleigh amplitude of mean power sigma^2
    a = healthy_over_floor * floor
    amplitude = np.abs(a + sigma / math.sqrt(2) * (rng.standard_normal(n) + 1j * rng.standard_normal(n)))
    assert np.median(np.abs(sigma / math.sqrt(2) * (rng.standard_normal(n) + 1j * rng.standard_normal(n)))) \
        == pytest.approx(floor, rel=0.01)
    limit = excess_threshold(a, floor, p)
    rate = np.mean(amplitude > max(limit, EXCESS * a))
    assert rate <= p + 4 * math.sqrt(p / n)
    if healthy_over_floor == 0:
        assert limit == pytest.approx(floor * math.sqrt(math.log2(1 / p)), rel=1e-9)
        assert rate == pytest.approx(p, abs=4 * math.sqrt(p / n))
    old = np.mean(amplitude > max(floor * math.sqrt(math.log2(1 / p)), EXCESS * a))
    if 1.0 <= healthy_over_floor <= 1.4:
        assert old > 3 * p
    assert excess_threshold(a, 0.0, p) == math.inf


class _GridCases(Exception):
    pass


@pytest.mark.parametrize("seconds", [10.0, 30.0])
def test_the_steady_state_grid_is_as_long_as_a_longer_record(case, seconds, monkeypatch):
    """Comb lines are compared with the model's at the record's resolution; a short record keeps the default."""
    from geardiag.diagnose import run as run_module

    def capture(cases, **_):
        raise _GridCases(cases)

    monkeypatch.setattr(run_module, "run_grid", capture)
    synthetic = synthetic_response(case, 0.0, np.random.default_rng(3), seconds=seconds)
    signal = Signal(synthetic.contact_force.sel(mesh="sun-planet_1").values, FS, "contact_force:sun-planet_1")
    with pytest.raises(_GridCases) as got:
        D.diagnose(signal, case, "contact_force:sun-planet_1", rotor_hz=0.3, gears=["sun"])
    sim = got.value.args[0][0].simulation
    default = D.steady_record(features.gear_combs(case.drivetrain)[:1], 0.3)
    assert default == pytest.approx(10 / 1.1454545, rel=1e-6)  # 10 turns of the sun relative to the carrier
    recorded = sim.duration - sim.discard
    assert recorded == pytest.approx(max(default, signal.duration), rel=1e-9)
    assert (recorded > default) == (seconds > default)


# -- the whole evaluation on a synthetic drivetrain response ---------------------------------

def synthetic_response(case, level, rng, seconds=9.0, noise=0.5):
    """Every channel: mesh lines plus a crack pulse whose height grows as level (1 + level)."""
    freq = characteristic_frequencies(case.drivetrain, 0.3)
    f1m, f2m, f3m = (freq.mesh_hz[s] for s in ("stage1", "stage2", "stage3"))
    f_sc = f1m / 22
    t = np.arange(int(seconds * FS)) / FS
    base = (1e3 * np.cos(2 * np.pi * f1m * t) + 300 * np.cos(2 * np.pi * 2 * f1m * t)
            + 200 * np.cos(2 * np.pi * f2m * t) + 100 * np.cos(2 * np.pi * f3m * t))
    meshes, dofs = mesh_names(case.drivetrain), dof_names(case.drivetrain)
    fault = 400 * level * (1 + level) * pulse(t, f_sc)
    force = np.stack([1e5 + base + fault + rng.normal(0, noise, t.size) for _ in meshes], axis=1)
    velocity = np.stack([1e-4 * (base + fault) + rng.normal(0, 1e-4 * noise, t.size) for _ in dofs], axis=1)
    return xr.Dataset({"contact_force": (("time", "mesh"), force), "velocity": (("time", "dof"), velocity)},
                      coords={"time": t, "mesh": list(meshes), "dof": list(dofs)})


@pytest.fixture(scope="module")
def synthetic_grid(case):
    rng = np.random.default_rng(11)
    grid = []
    for level in D.DEFAULT_LEVELS:
        c = dataclasses.replace(case, faults=(Fault("sun", "crack", level),) if level else ())
        grid.append(summarise(synthetic_response(case, level, rng, noise=1e-3), c))
    return grid


def test_summary_of_the_synthetic_grid_reads_the_pulse(synthetic_grid, case):
    g = synthetic_grid[6]  # level 0.5
    assert g.attrs["crack_level"] == 0.5
    assert set(g.channel.values) == set(standard_channels(case.drivetrain))
    amp = g.line_amplitude.sel(channel="contact_force:sun-planet_1").values
    assert amp[0] == pytest.approx(pulse_line(1, 400 * 0.5 * 1.5), rel=0.02)
    assert g.mesh_amplitude.sel(channel="contact_force:sun-planet_1", stage="stage2").item() == pytest.approx(200,
                                                                                                             rel=0.01)


@pytest.mark.parametrize("level", [0.0, 0.2, 0.42], ids=["healthy", "0.2", "0.42"])
@pytest.mark.parametrize("quantity", ["contact_force:sun-planet_1", "velocity:sun"])
def test_evaluate_recovers_an_off_grid_level(case, synthetic_grid, level, quantity):
    rng = np.random.default_rng(int(level * 100) + len(quantity))
    ds = synthetic_response(case, level, rng, seconds=10.0, noise=3.0)
    var, comp = quantity.split(":")
    x = ds[var].sel({"mesh" if var == "contact_force" else "dof": comp}).values
    signal = Signal(x, FS, quantity)
    speed = estimate_rotor_speed(x, FS, characteristic_frequencies(case.drivetrain, 1.0).mesh_hz, 0.3)
    result = D.evaluate(signal, case, channels.parse_quantity(quantity, case.drivetrain), speed, synthetic_grid)
    low, high = result.severity_interval
    assert low <= level <= high, (result.reasons, result.severity_estimate)
    assert result.verdict == ("healthy" if level == 0 else "cracked sun tooth"), result.reasons
    assert result.severity_estimate == pytest.approx(level, abs=0.02)
    if level:
        assert result.evidence_count >= 2
        assert all({"label", "frequency_hz", "amplitude", "snr_db", "counts_as_evidence"} <= set(f.as_dict())
                   for f in result.findings)
    out = result.as_dict()
    assert out["verdict"] == result.verdict and len(out["severity_interval"]) == 2


def test_healthy_is_not_said_at_a_speed_no_other_stage_confirms(case, synthetic_grid):
    """The same healthy record judged at the same speed, once confirmed by every stage's mesh line and once
    with the speed estimate's second stage missing: a comb read where an unconfirmed speed puts it proves no
    health (two-stage-planetary's housing record of a 0.3 sun2 crack, read at 0.157 Hz for 0.202, said
    "healthy, at most 0.000")."""
    ds = synthetic_response(case, 0.0, np.random.default_rng(7), seconds=10.0, noise=3.0)
    x = ds["contact_force"].sel(mesh="sun-planet_1").values
    quantity = channels.parse_quantity("contact_force:sun-planet_1", case.drivetrain)
    speed = estimate_rotor_speed(x, FS, characteristic_frequencies(case.drivetrain, 1.0).mesh_hz, 0.3)
    assert speed.consistent
    confirmed = D.evaluate(Signal(x, FS, quantity.name), case, quantity, speed, synthetic_grid)
    assert confirmed.verdict == "healthy", confirmed.reasons
    lines = tuple((stage, f, snr if stage == "stage1" else -3.0) for stage, f, snr in speed.stage_lines)
    unconfirmed = dataclasses.replace(speed, stage_lines=lines)
    assert not unconfirmed.consistent
    doubted = D.evaluate(Signal(x, FS, quantity.name), case, quantity, unconfirmed, synthetic_grid)
    assert doubted.verdict == "inconclusive" and doubted.reasons[0].startswith("healthy only at an unconfirmed speed")


def test_a_fault_beyond_the_grids_deepest_level_is_named_with_that_level_as_its_lower_end(case, synthetic_grid):
    """A crack of 0.9 against the grid's levels up to 0.5: the feature's whole interval lies beyond the grid.

    The severity is at least the grid's deepest level and the fault is named; before, the
    lower end read 0 and a deep crack was "consistent with no fault" (exit 0). Against levels
    up to 0.1 the feature is 15 times the deepest's, more than BEYOND_GRID: inconclusive.
    """
    grid = synthetic_grid[:7]  # levels 0 ... 0.5
    assert grid[-1].attrs["crack_level"] == 0.5
    ds = synthetic_response(case, 0.9, np.random.default_rng(90), seconds=10.0, noise=3.0)
    x = ds["contact_force"].sel(mesh="sun-planet_1").values
    speed = estimate_rotor_speed(x, FS, characteristic_frequencies(case.drivetrain, 1.0).mesh_hz, 0.3)
    result = D.evaluate(Signal(x, FS, "contact_force:sun-planet_1"), case,
                        channels.parse_quantity("contact_force:sun-planet_1", case.drivetrain), speed, grid)
    low, high = result.severity_interval
    assert math.isnan(result.severity_estimate) and math.isnan(high)
    assert low == pytest.approx(0.5, abs=0.02)
    assert result.verdict == "cracked sun tooth", result.reasons
    sun = next(g for g in result.gears if g.gear == "sun")
    assert sun.feature.low / sun.curve.monotone[-1] == pytest.approx(1.9 * 0.9 / (1.5 * 0.5), rel=0.05)
    shallow = D.evaluate(Signal(x, FS, "contact_force:sun-planet_1"), case,  # levels 0 ... 0.1: 15.5 times its deepest
                         channels.parse_quantity("contact_force:sun-planet_1", case.drivetrain), speed, grid[:3])
    assert shallow.verdict == "inconclusive" and "give deeper levels" in shallow.reasons[0], shallow.reasons


def test_a_line_near_a_natural_frequency_comes_within_its_margin_over_the_speeds():
    natural = [2.03, 58.89]
    assert feature.near_resonance(58.15, natural)  # two-stage-planetary's f2m in an 8 m/s wind: 1.3 % below
    assert not feature.near_resonance(88.0, natural)  # its f2m at 0.202 Hz
    assert not feature.near_resonance(50.0, natural)  # 53.5 .. 55 within the margin of 10 %: clear
    assert feature.near_resonance(50.0, natural, (1.0, 1.1))  # swept to 55 Hz, 60.5 with the margin
    assert not feature.near_resonance(50.0, natural, (1.0, 1.1), margin=0.05)
    assert feature.near_resonance(65.0, natural)  # from above: 58.5 Hz is within 10 %


def test_the_reference_line_passes_over_a_stage_near_a_natural_frequency(case, synthetic_grid):
    q = channels.parse_quantity("contact_force:sun-planet_1", case.drivetrain)
    comb_ = features.gear_combs(case.drivetrain)[0]
    stages = ("stage1", "stage2", "stage3")
    plain = D.model_reference(synthetic_grid, q, comb_, stages)
    assert plain.stage == "stage1" and plain.passed_over == ()  # 1000 against 200 and 100
    assert plain.mesh[0] == pytest.approx(1e3, rel=0.01)
    moved = D.model_reference(synthetic_grid, q, comb_, stages, avoid=("stage1",))
    assert moved.stage == "stage2" and moved.passed_over == ("stage1",)
    assert moved.mesh[0] == pytest.approx(200, rel=0.01)
    every = D.model_reference(synthetic_grid, q, comb_, stages, avoid=stages)  # none clear: the strongest
    assert every.stage == "stage1" and every.passed_over == ()
    # a line too near the record's floor is not taken instead; the strongest stays where all others are
    assert D.model_reference(synthetic_grid, q, comb_, stages, avoid=("stage1",), weak=("stage2",)).stage == "stage3"
    assert D.model_reference(synthetic_grid, q, comb_, stages, avoid=("stage1",), weak=("stage2", "stage3")).stage \
        == "stage1"
    assert D.model_reference(synthetic_grid, q, comb_, stages, avoid=("stage2",), weak=("stage1",)).stage == "stage1"


def test_a_spectrum_feature_is_read_against_a_mesh_line_off_resonance(case, synthetic_grid, monkeypatch):
    """A varying record with a mode put next to f1m (25.2 Hz at 0.3 Hz): the feature refers to f2m, says so, and still
    reads the level. At a constant speed the strongest line stays the reference."""
    quantity = "contact_force:sun-planet_1"
    ds = synthetic_response(case, 0.3, np.random.default_rng(5), seconds=10.0, noise=3.0)
    signal = Signal(ds.contact_force.sel(mesh="sun-planet_1").values, FS, quantity, "N")
    speed = estimate_rotor_speed(signal.samples, FS, characteristic_frequencies(case.drivetrain, 1.0).mesh_hz, 0.3)
    q = channels.parse_quantity(quantity, case.drivetrain)
    swing = (0.99, 1.01)
    assert gear_module.resonant_stages(case, 0.3, swing) == ()
    monkeypatch.setattr(gear_module, "natural_frequencies", lambda _case: np.array([0.6, 26.0, 201.1]))
    assert gear_module.resonant_stages(case, 0.3, swing) == ("stage1",)
    assert gear_module.resonant_stages(case, 0.3) == ()  # constant speed
    result = D.evaluate(signal, case, q, speed, synthetic_grid, speed_range=swing)
    assert result.gear.reference_line == "f2m", result.reasons
    assert "(not f1m: near a natural frequency)" in result.gear.reason
    assert result.verdict == "cracked sun tooth" and result.severity_estimate == pytest.approx(0.3, abs=0.02)
    assert D.evaluate(signal, case, q, speed, synthetic_grid).gear.reference_line == "f1m"


def test_a_diagnosis_as_a_dataset(case, synthetic_grid, tmp_path):
    quantity = "contact_force:sun-planet_1"
    ds = synthetic_response(case, 0.3, np.random.default_rng(5), seconds=10.0, noise=3.0)
    signal = Signal(ds.contact_force.sel(mesh="sun-planet_1").values, FS, quantity, "N")
    speed = estimate_rotor_speed(signal.samples, FS, characteristic_frequencies(case.drivetrain, 1.0).mesh_hz, 0.3)
    result = D.evaluate(signal, case, channels.parse_quantity(quantity, case.drivetrain), speed, synthetic_grid)
    assert result.verdict == "cracked sun tooth", result.reasons
    out = result.to_xarray()
    assert out.attrs["verdict"] == "cracked sun tooth" and out.attrs["fault_gear"] == "sun"
    assert out.attrs["judged_gear"] == "sun" and out.attrs["quantity"] == quantity
    assert out.attrs["reasons"].splitlines() == list(result.reasons)
    assert out.attrs["rotor_speed_hz"] == speed.rotor_hz and out.attrs["Conventions"] == "CF-1.10"
    sun = out.sel(gear="sun")
    assert sun.verdict.item() == "fault" and sun.kind.item() == "crack"
    assert sun.severity_estimate.item() == result.severity_estimate
    assert (sun.severity_low.item(), sun.severity_high.item()) == result.severity_interval
    assert sun.severity_low <= 0.3 <= sun.severity_high
    assert sun.feature.item() == result.feature.value and sun.evidence_count.item() == result.evidence_count
    np.testing.assert_array_equal(out.level.values, D.DEFAULT_LEVELS)
    np.testing.assert_array_equal(sun.reference_feature.values, result.curve.values)
    np.testing.assert_array_equal(sun.reference_feature_monotone.values, result.curve.monotone)
    assert out.sizes["line"] == len(result.findings) and set(out.line_gear.values) == {"sun"}
    assert out.line_label.values.tolist() == [f.label for f in result.findings]
    np.testing.assert_array_equal(out.line_frequency.values, [f.frequency_hz for f in result.findings])
    assert int(out.line_counts_as_evidence.sum()) == result.evidence_count
    np.testing.assert_array_equal(out.spectrum.values, result.reading.spectrum.amplitude)
    np.testing.assert_array_equal(out.model_spectrum.values, result.model_spectrum.amplitude)
    assert out.metric.values.tolist() == list(features.METRICS)
    assert out.signal_indicator.sel(metric="kurtosis").item() == result.metrics["kurtosis"]
    units = {"severity_estimate": "1", "feature": "1", "detection_threshold": "dB", "line_frequency": "Hz",
             "line_amplitude": "N", "line_snr": "dB", "spectrum": "N", "frequency": "Hz", "model_frequency": "Hz"}
    assert {name: out[name].attrs.get("units") for name in units} == units
    assert all("long_name" in out[name].attrs for name in out.variables)
    back = store.read(store.write(out, tmp_path / "diagnosis.nc"))
    assert back.attrs["verdict"] == "cracked sun tooth" and back.sel(gear="sun").observable.item()
    xr.testing.assert_allclose(back.reference_feature, out.reference_feature)


def test_lines_beside_the_comb_do_not_count(case, synthetic_grid, monkeypatch):
    """Two strong lines half a bin off 7 f_sc and 10 f_sc: above the floor and the healthy model, but not the crack's."""
    ds = synthetic_response(case, 0.0, np.random.default_rng(9), seconds=10.0, noise=3.0)
    x = ds.contact_force.sel(mesh="sun-planet_1").values
    t = ds.time.values
    f_sc = 0.3 * 84 / 22
    bin_width = f_sc / math.floor(10.0 * f_sc)  # the analysed record is the whole periods of f_sc
    for j, off in ((7, -0.45), (10, 0.5)):
        x = x + 200.0 * np.cos(2 * np.pi * (j * f_sc + off * bin_width) * t)
    signal = Signal(x, FS, "contact_force:sun-planet_1")
    quantity = channels.parse_quantity(signal.name, case.drivetrain)
    speed = estimate_rotor_speed(x, FS, characteristic_frequencies(case.drivetrain, 1.0).mesh_hz, 0.3)
    result = D.evaluate(signal, case, quantity, speed, synthetic_grid)
    near = {f.label: f for f in result.findings if f.label in ("7 f_sc", "10 f_sc")}
    assert set(near) == {"7 f_sc", "10 f_sc"} and all(f.snr_db > result.threshold_db for f in near.values())
    assert all(not f.counts_as_evidence and f.note.endswith("another line") for f in near.values())
    assert result.verdict != "cracked sun tooth"
    monkeypatch.setattr(gear_module, "position_tolerance", lambda snr_db: 10.0)  # without the position rule both would count
    naive = D.evaluate(signal, case, quantity, speed, synthetic_grid)
    assert naive.evidence_count >= 2


def test_gear_metrics_of_known_signals():
    f_rep = FS / 1750
    t = np.arange(10 * 1750) / FS
    sine = np.cos(2 * np.pi * 22 * f_rep * t)
    m = indicators.gear_metrics(sine + 5.0, FS, f_rep, 22)
    assert m["crest_factor"] == pytest.approx(math.sqrt(2), rel=1e-3)  # of the fluctuating part
    assert m["kurtosis"] == pytest.approx(1.5, rel=1e-3)
    assert m["rms"] == pytest.approx(1 / math.sqrt(2), rel=1e-3)
    assert m["fm0"] == pytest.approx(2.0, rel=1e-2)  # peak-to-peak 2 over the mesh amplitude 1
    spiky = sine + 0.5 * pulse(t, f_rep, duty=0.004)
    assert indicators.gear_metrics(spiky, FS, f_rep, 22)["fm4"] > 10  # one local fault per revolution: a peaky difference


def _pattern_record(rng, power, floor: float = 1.0):
    """Comb amplitudes whose lines carry ``power`` [unit^2] in complex noise under a median ``floor``."""
    sigma = floor / math.sqrt(math.log(2))
    noise = sigma / math.sqrt(2) * (rng.standard_normal(power.size) + 1j * rng.standard_normal(power.size))
    return np.abs(np.sqrt(power) + noise), np.full(power.size, floor)


def _patterns(lines: int = 40):
    """Three planets' model powers on one comb: the same total, shared out differently between odd and even lines."""
    j = np.arange(1, lines + 1)
    base = 200.0 * np.exp(-j / 15)
    odd = (j % 2 == 1)
    return {"planet_1": base * np.where(odd, 1.4, 0.6), "planet_2": base, "planet_3": base * np.where(odd, 0.6, 1.4)}


def test_vuong_prefers_the_model_that_made_the_lines_and_rarely_one_that_fits_as_well():
    from geardiag.analysis.verdict import line_loglikelihood, vuong_statistic
    rng = np.random.default_rng(21)
    models = _patterns()
    limit = 2.326  # 1 % one-sided
    wins, false = 0, 0
    draws = 400
    for _ in range(draws):
        a, m = _pattern_record(rng, models["planet_2"])
        fit = {k: line_loglikelihood(a, m, p) for k, p in models.items()}
        wins += vuong_statistic(fit["planet_2"], fit["planet_1"]) > limit
        # planet_1 and planet_3 are equally wrong: neither should beat the other beyond chance
        false += vuong_statistic(fit["planet_1"], fit["planet_3"]) > limit
    assert wins / draws > 0.9
    assert false / draws <= 0.01 + 3 * math.sqrt(0.01 / draws)
    assert math.isnan(vuong_statistic(fit["planet_2"], fit["planet_2"]))


def _planet_result(gear: str, power, amplitude, floor, lines):
    reading = type("Reading", (), {"amplitude": amplitude, "floor": floor})()
    return D.GearResult(gear, "crack", "fault", "", 0.2, (0.18, 0.22), None, None, (), 5, lines.size, 10.0, 1.0,
                        "f1m", reading, used_lines=tuple(int(j) for j in lines), line_power=power)


def test_separate_planets_names_the_planet_whose_model_fits_the_pattern():
    rng = np.random.default_rng(22)
    models = _patterns()
    a, m = _pattern_record(rng, models["planet_2"])
    lines = np.arange(1, a.size + 1)
    group = [_planet_result(g, p, a, m, lines) for g, p in models.items()]
    named, kept, ruled = gear_module.separate_planets(group)
    assert named.gear == "planet_2" and not kept and sorted(r.gear for r, _ in ruled) == ["planet_1", "planet_3"]
    # a planet whose model has the same pattern at another level (an interpolated estimate's error) cannot be
    # ruled out; one beyond the grid has no pattern
    twin = _planet_result("planet_1", models["planet_2"] * 1.5, a, m, lines)
    beyond = _planet_result("planet_3", None, a, m, lines)
    named, kept, ruled = gear_module.separate_planets([group[1], twin, beyond])
    assert {named.gear, *(r.gear for r in kept)} == {"planet_1", "planet_2", "planet_3"} and not ruled
