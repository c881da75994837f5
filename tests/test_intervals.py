"""Aggregate statistics over seeds × episodes: against hand computations and normal theory."""

import numpy as np
import pytest
from scipy import stats

from baselines.learning.intervals import (
    improvement_interval,
    interquartile_mean,
    interval,
    probability_of_improvement,
    run_scores,
)


def test_interquartile_mean_of_hand_made_tables():
    # 8 values: the middle four (3, 4, 5, 6) remain.
    assert interquartile_mean(np.array([[1.0, 8.0], [2.0, 7.0], [3.0, 6.0], [4.0, 5.0]])) == 4.5
    # 15 values 1..15: 25 % of 15 = 3.75, so three are cut from each end: the mean of 4..12.
    assert interquartile_mean(np.arange(1.0, 16.0).reshape(5, 3)) == 8.0
    # An outlier run does not move it.
    table = np.array([[0.5, 0.5], [0.5, 0.5], [0.4, 0.6], [1e6, -1e6]])
    assert interquartile_mean(table) == 0.5
    # A stack of tables gives one value each.
    stack = np.stack([np.arange(1.0, 9.0).reshape(4, 2), np.full((4, 2), 2.0)])
    np.testing.assert_array_equal(interquartile_mean(stack), [4.5, 2.0])


def test_run_scores_are_the_runs_episode_means():
    scores = {"none": [[1, 0, 1, 1], [0, 0]], "heavy": [[0.5], [0.25, 0.75]]}
    np.testing.assert_allclose(run_scores(scores), [[0.75, 0.5], [0.0, 0.5]])


def test_a_constant_score_has_a_zero_width_interval():
    est = interval({"none": [[0.7] * 5] * 4, "mild": [[0.7] * 5] * 4}, "iqm")
    assert est.value == est.low == est.high == pytest.approx(0.7)


@pytest.mark.parametrize("layout", ["seeds", "episodes"])
def test_the_interval_of_the_mean_matches_normal_theory(layout):
    # 400 normal scores, as 400 runs of one episode or one run of 400 episodes: either level
    # of the bootstrap alone gives the mean's interval, ≈ mean ± 1.96 s/√n.
    values = np.random.default_rng(3).normal(2.0, 1.0, 400)
    runs = [[v] for v in values] if layout == "seeds" else [values]
    est = interval({"none": runs}, "mean", resamples=4000)
    half = 1.96 * values.std(ddof=1) / np.sqrt(values.size)
    assert est.value == pytest.approx(values.mean())
    assert est.low == pytest.approx(values.mean() - half, abs=0.012)
    assert est.high == pytest.approx(values.mean() + half, abs=0.012)


def test_the_two_level_bootstrap_of_two_seeds_by_hand():
    # Seeds with episode successes [0, 0] and [0, 1]. A resample draws two seeds, then two
    # episodes of each: the resampled mean is 0 with probability (1/2 + 1/2 · 1/4)² = 39 %,
    # 1 with (1/2 · 1/4)² = 1.6 %, and ≥ 0.75 with 1.6 % + 2 · (1/4 · 1/4 · 1/2) = 7.8 %; so the
    # 2.5th percentile is 0 and the 97.5th 0.75.
    est = interval({"none": [[0.0, 0.0], [0.0, 1.0]]}, "mean", resamples=20000)
    assert (est.value, est.low, est.high) == (0.25, 0.0, 0.75)


def test_intervals_repeat_at_a_fixed_seed_and_shrink_with_more_seeds():
    rng = np.random.default_rng(0)
    few = {s: [rng.uniform(0, 1, 30) for _ in range(3)] for s in ("none", "mild", "heavy")}
    many = {s: [rng.uniform(0, 1, 30) for _ in range(30)] for s in ("none", "mild", "heavy")}
    assert interval(few) == interval(few)
    assert interval(few, seed=1) != interval(few, seed=2)
    a, b = interval(few), interval(many)
    assert a.low <= a.value <= a.high and b.low <= b.value <= b.high
    assert b.high - b.low < a.high - a.low


def test_probability_of_improvement_by_hand_and_against_mann_whitney():
    assert probability_of_improvement(np.array([[3.0], [1.0]]), np.array([[2.0]])) == 0.5
    assert probability_of_improvement(np.array([[2.0]]), np.array([[2.0]])) == 0.5  # a tie
    # Two scenarios: X beats Y in the first always, never in the second: the average is 1/2.
    x, y = np.array([[1.0, 0.0], [1.0, 0.0]]), np.array([[0.0, 1.0]])
    assert probability_of_improvement(x, y) == 0.5
    rng = np.random.default_rng(1)
    x, y = rng.integers(0, 5, (7, 3)).astype(float), rng.integers(0, 5, (4, 3)).astype(float)
    expected = np.mean([stats.mannwhitneyu(x[:, j], y[:, j]).statistic / (7 * 4) for j in range(3)])
    assert probability_of_improvement(x, y) == pytest.approx(expected)
    # Lower is better: X better than Y is Y higher than X.
    assert probability_of_improvement(x, y, higher_is_better=False) == pytest.approx(
        probability_of_improvement(y, x)
    )


def test_improvement_interval_of_a_dominating_agent_is_certain():
    x = {"none": [[0.9, 1.0], [1.0, 1.0]], "mild": [[0.8, 0.9]] * 2}
    y = {"none": [[0.1, 0.2]] * 3, "mild": [[0.0, 0.3]] * 3}
    est = improvement_interval(x, y)
    assert (est.value, est.low, est.high) == (1.0, 1.0, 1.0)
    assert improvement_interval(y, x).high == 0.0
    mixed = improvement_interval({"none": [[0.0, 1.0]] * 4}, {"none": [[0.5]] * 4})
    assert mixed.low < mixed.value == 0.5 < mixed.high


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: interval({}), "at least one scenario"),
        (lambda: interval({"none": []}), "every run needs"),
        (lambda: interval({"none": [[1.0, np.nan]]}), "finite"),
        (lambda: interval({"none": [[1.0]], "mild": [[1.0], [0.0]]}), "same number of runs"),
        (lambda: interval({"none": [[1.0]]}, "median"), "statistic"),
        (lambda: improvement_interval({"none": [[1.0]]}, {"mild": [[1.0]]}), "scenarios differ"),
        (lambda: probability_of_improvement(np.ones((2, 2)), np.ones((2, 3))), "same scenarios"),
    ],
)
def test_bad_scores_are_refused(call, message):
    with pytest.raises(ValueError, match=message):
        call()
