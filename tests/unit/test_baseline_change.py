"""The baseline's statistics and thresholds (geardiag.analysis.change) and its comb lines (analysis.gear_combs).

Closed forms: Student's t with 1 and 2 degrees of freedom; the threshold formula; Bonferroni.
False-alarm rates measured on pure Gaussian noise against their binomial bounds.
"""

import math

import numpy as np
import pytest

from geardiag.analysis import change
from geardiag.analysis.gear_combs import comb_amplitudes, comb_level_db, exclusive_lines, relative_levels_db
from geardiag.errors import SignalError


@pytest.mark.parametrize("alpha", [0.2, 0.05, 0.01, 1e-4])
def test_t_quantile_matches_the_closed_forms_for_one_and_two_degrees_of_freedom(alpha):
    # dof 1 (Cauchy): t(1 - a/2) = cot(pi a / 2); dof 2: t(p) = (2p - 1) / sqrt(2 p (1 - p))
    assert change.t_quantile(alpha, 1) == pytest.approx(1 / math.tan(math.pi * alpha / 2), rel=1e-9)
    p = 1 - alpha / 2
    assert change.t_quantile(alpha, 2) == pytest.approx((2 * p - 1) / math.sqrt(2 * p * (1 - p)), rel=1e-9)


def test_t_quantile_tends_to_the_normal_one():
    assert change.t_quantile(0.05, 100_000) == pytest.approx(1.959964, abs=1e-4)


def test_shift_threshold_is_t_times_the_spread_of_the_difference_of_means_plus_the_allowance():
    k, n, s, a = 8, 5, 0.7, 0.3
    expected = change.t_quantile(0.01, k - 1) * s * math.sqrt(1 / k + 1 / n)
    assert change.shift_threshold(s, k, n, 0.01) == pytest.approx(expected, rel=1e-12)
    assert change.shift_threshold(s, k, n, 0.01, allowance=a) == pytest.approx(expected + a, rel=1e-12)


def test_bonferroni_divides_the_budget():
    assert change.per_feature(0.01, 40) == pytest.approx(2.5e-4)
    with pytest.raises(SignalError, match="features"):
        change.per_feature(0.01, 0)


def test_compare_says_what_moved_by_how_much_against_which_threshold():
    ref = [1.0, 1.2, 0.8, 1.1, 0.9]
    c = change.compare(ref, [3.0, 3.2], false_alarm=0.01, name="fm4:sun")
    assert c.reference_mean == pytest.approx(1.0) and c.reference_spread == pytest.approx(np.std(ref, ddof=1))
    assert c.shift == pytest.approx(2.1) and c.changed and c.rose and c.ratio > 1
    assert c.threshold == pytest.approx(change.shift_threshold(c.reference_spread, 5, 2, 0.01))
    quiet = change.compare(ref, [1.05], false_alarm=0.01)
    assert not quiet.changed and not quiet.rose
    with pytest.raises(SignalError, match="at least 2"):
        change.compare([1.0], [1.0])
    with pytest.raises(SignalError, match="all finite"):
        change.compare([1.0, np.nan, 2.0], [1.0])


@pytest.mark.parametrize(("k", "n"), [(3, 3), (8, 8), (8, 3)])
def test_false_alarm_rate_on_pure_noise_is_the_one_asked_for(k, n):
    """20,000 comparisons of Gaussian segment values at alpha = 5 %: within 4.5 binomial sigmas of 5 %."""
    rng = np.random.default_rng(k * 10 + n)
    trials, alpha = 20_000, 0.05
    ref = rng.normal(3.0, 0.4, size=(trials, k))
    new = rng.normal(3.0, 0.4, size=(trials, n))
    m, s = ref.mean(axis=1), ref.std(axis=1, ddof=1)
    thresholds = change.t_quantile(alpha, k - 1) * s * math.sqrt(1 / k + 1 / n)
    rate = np.mean(np.abs(new.mean(axis=1) - m) > thresholds)
    sigma = math.sqrt(alpha * (1 - alpha) / trials)
    assert abs(rate - alpha) < 4.5 * sigma, rate
    # the same through compare(), on the first 500
    fired = sum(change.compare(ref[i], new[i], false_alarm=alpha).changed for i in range(500))
    assert fired == int(np.sum(np.abs(new[:500].mean(axis=1) - m[:500]) > thresholds[:500]))


SEGMENT_SPEEDS = 1 + 0.03 * np.sin(2 * np.pi * (np.arange(8) + 0.5) / 5.3)  # a sine of 5.3 segments' period
TEST_SPEEDS = 1 + 0.03 * np.sin(2 * np.pi * (np.arange(8) + 0.5) / 5.3 + 1.9)  # the same sine, later


def test_a_speed_matched_comparison_keeps_its_false_alarm_rate_where_the_feature_follows_the_speed():
    """10,000 comparisons at alpha = 5 % of a feature 3 + 20 (v - 1) + N(0, 0.4^2): the matched one within 4.5
    binomial sigmas of 5 %; the plain one, which takes the speed's course for noise, is off (measured 2.6 %: the
    spread is inflated, and a test at other speeds then also moves its mean)."""
    rng = np.random.default_rng(11)
    trials, alpha = 10_000, 0.05
    ref = 3 + 20 * (SEGMENT_SPEEDS - 1) + rng.normal(0, 0.4, size=(trials, 8))
    new = 3 + 20 * (TEST_SPEEDS - 1) + rng.normal(0, 0.4, size=(trials, 8))
    matched = np.array([change.compare_matched(r, y, SEGMENT_SPEEDS, TEST_SPEEDS, false_alarm=alpha).changed
                        for r, y in zip(ref, new)])
    sigma = math.sqrt(alpha * (1 - alpha) / trials)
    assert abs(matched.mean() - alpha) < 4.5 * sigma, matched.mean()
    plain = np.array([change.compare(r, y, false_alarm=alpha).changed for r, y in zip(ref, new)])
    assert abs(plain.mean() - alpha) > 4.5 * sigma, plain.mean()


def test_a_speed_matched_comparison_sees_a_shift_the_speed_course_hides():
    """A rise of 1 (2.5 noise sigmas) on the same feature at 1 %: the matched comparison finds it more than twice
    as often (measured 80 % against 30 %)."""
    rng = np.random.default_rng(12)
    ref = 3 + 20 * (SEGMENT_SPEEDS - 1) + rng.normal(0, 0.4, size=(2000, 8))
    new = 4 + 20 * (TEST_SPEEDS - 1) + rng.normal(0, 0.4, size=(2000, 8))
    matched = np.mean([change.compare_matched(r, y, SEGMENT_SPEEDS, TEST_SPEEDS, false_alarm=0.01).changed
                       for r, y in zip(ref, new)])
    plain = np.mean([change.compare(r, y, false_alarm=0.01).changed for r, y in zip(ref, new)])
    assert matched > 0.7 and matched > 2 * plain, (matched, plain)


def test_the_speed_matched_threshold_is_the_prediction_interval_of_the_reference_line():
    v = np.array([0.97, 0.98, 1.0, 1.02, 1.03])
    x = 2 + 5 * (v - 1) + np.array([0.1, -0.1, 0.05, -0.05, 0.0])
    u = np.array([1.01, 1.015])
    c = change.compare_matched(x, [2.2, 2.3], v, u, false_alarm=0.02, allowance=0.1, name="f", unit="dB")
    slope, intercept = np.polyfit(v, x, 1)
    s = math.sqrt(np.sum((x - (intercept + slope * v)) ** 2) / 3)
    svv = np.sum((v - v.mean()) ** 2)
    assert c.slope == pytest.approx(slope) and c.matched and c.reference_spread == pytest.approx(s)
    assert c.reference_mean == pytest.approx(intercept + slope * u.mean())
    expected = change.t_quantile(0.02, 3) * s * math.sqrt(1 / 2 + 1 / 5 + (u.mean() - v.mean()) ** 2 / svv) + 0.1
    assert c.threshold == pytest.approx(expected) and c.as_dict()["speed_slope"] == pytest.approx(slope)
    assert not change.compare(x, [2.2, 2.3]).matched and change.compare(x, [2.2, 2.3]).as_dict()["speed_slope"] is None
    with pytest.raises(SignalError, match="is one speed"):
        change.compare_matched(x, [2.2], np.ones(5), [1.0])


def test_segment_speeds_of_a_ramp_are_its_revolutions_over_their_durations():
    fs, f0, rate = 1000.0, 5.0, 0.5  # 5 Hz rising by 0.5 Hz/s
    t = np.arange(20_000) / fs
    angle = 0.3 + f0 * t + 0.5 * rate * t**2
    speeds = change.segment_speeds(angle, fs, 50, 10, 5)
    starts = 1 + 10 * np.arange(5)  # from the first whole revolution, each to its last sample
    ends = starts + 10 - 1 / 50

    def time(rev):
        return (-f0 + np.sqrt(f0**2 + 2 * rate * (rev - 0.3))) / rate

    np.testing.assert_allclose(speeds, (ends - starts) / (time(ends) - time(starts)), rtol=1e-6)
    with pytest.raises(SignalError, match="reach beyond"):
        change.segment_speeds(angle, fs, 50, 10, 100)


def test_an_allowance_only_lowers_the_false_alarm_rate_and_a_shift_inside_it_is_no_change():
    rng = np.random.default_rng(5)
    ref, new = rng.normal(0, 1, (4000, 8)), rng.normal(0, 1, (4000, 8))
    plain = sum(change.compare(r, t, false_alarm=0.1).changed for r, t in zip(ref[:1000], new[:1000]))
    allowed = sum(change.compare(r, t, false_alarm=0.1, allowance=0.5).changed for r, t in zip(ref[:1000], new[:1000]))
    assert allowed < plain
    shifted = change.compare(np.zeros(8) + [0.01, -0.01] * 4, np.full(4, 0.4), false_alarm=0.01, allowance=0.5)
    assert not shifted.changed and shifted.shift == pytest.approx(0.4)


def test_family_false_alarm_with_bonferroni_stays_below_the_budget():
    """10 independent features at per_feature(10 %, 10): any of them fires in at most 10 % of 5000 comparisons."""
    rng = np.random.default_rng(11)
    trials, features, k = 5000, 10, 8
    alpha = change.per_feature(0.1, features)
    ref = rng.normal(size=(trials, features, k))
    new = rng.normal(size=(trials, features, k))
    t = change.t_quantile(alpha, k - 1) * ref.std(axis=2, ddof=1) * math.sqrt(2 / k)
    any_fired = np.any(np.abs(new.mean(axis=2) - ref.mean(axis=2)) > t, axis=1).mean()
    assert any_fired <= 0.1 + 4 * math.sqrt(0.1 * 0.9 / trials)
    assert any_fired > 0.1 * 0.8  # independent features: Bonferroni is nearly exact (1 - 0.99^10 = 9.6 %)


def test_relative_comb_level_false_alarm_on_pure_noise():
    """Comb lines of Gaussian noise (powers exponential): the relative level's test fires at about alpha."""
    rng = np.random.default_rng(3)
    trials, k, n, lines, alpha = 3000, 8, 8, 40, 0.05
    fired = 0
    for _ in range(trials):
        ref = rng.exponential(size=(k, lines)) * np.linspace(1, 50, lines)  # each line its own healthy power
        new = rng.exponential(size=(n, lines)) * np.linspace(1, 50, lines)
        r, t = relative_levels_db(ref, new)
        fired += change.compare(r, t, false_alarm=alpha).changed
    rate = fired / trials
    assert abs(rate - alpha) < 4.5 * math.sqrt(alpha * (1 - alpha) / trials) + 0.01, rate  # + leave-one-out bias


def test_relative_comb_level_sees_a_few_lines_rise_under_a_strong_one():
    rng = np.random.default_rng(4)
    base = np.r_[1e4, np.ones(39)]  # one strong healthy line that a summed level would be ruled by
    ref = rng.exponential(size=(8, 40)) * base
    new = rng.exponential(size=(8, 40)) * base
    new[:, 1:6] *= 30  # five lines rise 15 dB above their healthy level
    r, t = relative_levels_db(ref, new)
    assert change.compare(r, t, false_alarm=0.01).rose
    summed_ref = [comb_level_db(np.sqrt(p), 1.0) for p in ref]
    summed_new = [comb_level_db(np.sqrt(p), 1.0) for p in new]
    assert not change.compare(summed_ref, summed_new, false_alarm=0.01).changed


def test_exclusive_lines_of_two_interleaved_combs_and_a_mesh():
    """Combs at 1 and 0.4 orders with a 32-order mesh: the even orders are both's, so neither's."""
    own = exclusive_lines({"gear1": 1.0, "gear2": 0.4}, {"gear1": 70.0, "gear2": 70.0}, [0.0, 32.0, 64.0], 0.15)
    assert set(own["gear1"]) == {j for j in range(1, 71) if j % 2}  # 1, 3, 5, ...: 0.2 from the nearest 0.4 k
    k = own["gear2"]
    assert all(round(0.4 * j, 9) % 2 for j in k) and 5 not in k and 80 not in k and 3 in k
    assert 79 in k and 81 in k  # 31.6 and 32.4 are 0.4 from the mesh: kept (>= 0.15)
    tight = exclusive_lines({"gear1": 1.0, "gear2": 0.4}, {"gear1": 70.0, "gear2": 70.0}, [], 0.2)
    assert set(tight["gear1"]) == set(own["gear1"])  # exactly two bins away still counts
    wide = exclusive_lines({"gear1": 1.0, "gear2": 0.4}, {"gear1": 70.0, "gear2": 70.0}, [], 0.25)
    assert wide["gear1"].size == 0
    with pytest.raises(SignalError, match="merge"):
        exclusive_lines({"a": 1.0, "b": 1.0}, {"a": 5.0, "b": 5.0}, [], 0.1)


def test_comb_amplitudes_read_sines_on_their_bins_exactly():
    fs, rep = 1000.0, 3.7
    t = np.arange(int(fs * 5.3)) / fs
    x = 2.0 * np.cos(2 * np.pi * 2 * rep * t) + 0.5 * np.sin(2 * np.pi * 7 * rep * t + 1.0)
    a = comb_amplitudes(x, fs, rep, [1, 2, 7])
    assert a[0] < 1e-5 and a[1] == pytest.approx(2.0, rel=1e-3) and a[2] == pytest.approx(0.5, rel=1e-3)
