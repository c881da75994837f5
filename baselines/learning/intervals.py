"""Interval estimates of aggregate scores over training seeds, episodes and scenarios.

The statistics of Agarwal, Schwarzer, Castro, Courville & Bellemare (2021), "Deep reinforcement
learning at the edge of the statistical precipice" (NeurIPS), as their library rliable computes
them: the interquartile mean (IQM) of run scores, percentile intervals from a bootstrap
stratified by task, and the probability of improvement P(X > Y). Here a *task* is a scenario
(none / mild / heavy) and a *run* is one training seed's evaluation; a run's score in a scenario
is the mean over its episodes (the success rate, or the mean of the episodes' mean |CTE|).

The bootstrap is two-level, so that both sources of spread are in the interval ("across seeds ×
episodes"): within each scenario it draws seeds with replacement and, inside each drawn seed, its
episodes with replacement. A controller without training seeds (the NMPC, the PD tracker) is one
run, and its interval is the episodes' alone.

rliable itself is not a dependency: its release 1.2 needs ``arch < 8``, which does not import
beside pandas 3 (which rl-zoo installs), and it would add arch, seaborn and absl for some forty
lines of arithmetic. The tests check these functions against direct computations and normal
theory.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import stats

__all__ = [
    "CONFIDENCE",
    "RESAMPLES",
    "STATISTICS",
    "EpisodeScores",
    "Estimate",
    "improvement_interval",
    "interquartile_mean",
    "interval",
    "mean_score",
    "probability_of_improvement",
    "run_scores",
]

CONFIDENCE = 0.95
"""Coverage of the percentile intervals."""
RESAMPLES = 5000
"""Bootstrap resamples (rliable's examples use 2000-50000); a fixed generator makes them
repeatable."""

EpisodeScores = Mapping[str, Sequence[Sequence[float] | np.ndarray]]
"""Per-episode scores of one agent: scenario -> one sequence per run (seed) of its episodes'
scores (the runs of a scenario may differ in length; each needs one finite score)."""


@dataclass(frozen=True)
class Estimate:
    """A point estimate and its percentile bootstrap interval.

    Attributes:
        value: The statistic of the observed scores.
        low: Lower bound of the ``confidence`` interval.
        high: Upper bound.
        confidence: Its coverage (0.95).
        resamples: Bootstrap resamples behind it.
    """

    value: float
    low: float
    high: float
    confidence: float = CONFIDENCE
    resamples: int = RESAMPLES

    def as_dict(self) -> dict[str, float]:
        """The fields as a JSON-ready mapping."""
        return {
            "value": self.value,
            "low": self.low,
            "high": self.high,
            "confidence": self.confidence,
            "resamples": self.resamples,
        }


def interquartile_mean(scores: np.ndarray) -> np.ndarray:
    """The interquartile mean of each (runs, scenarios) matrix in ``scores`` (..., runs, scenarios).

    The mean of the middle 50 % of its entries, 25 % trimmed from each end, as rliable's
    ``aggregate_iqm`` (``scipy.stats.trim_mean(scores, 0.25, axis=None)`` of one matrix).
    """
    data = np.asarray(scores, dtype=float)
    flat = data.reshape(*data.shape[:-2], -1)
    return np.asarray(stats.trim_mean(flat, 0.25, axis=-1))


def mean_score(scores: np.ndarray) -> np.ndarray:
    """The plain mean of the entries of each matrix in ``scores`` (..., runs, scenarios)."""
    return np.asarray(np.mean(scores, axis=(-2, -1)))


STATISTICS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "iqm": interquartile_mean,
    "mean": mean_score,
}
"""The aggregates, each of a (runs, scenarios) matrix or a stack of them."""


def _runs(scores: EpisodeScores) -> list[list[np.ndarray]]:
    """The scores as arrays, checked: the same scenarios' runs, each with finite episodes."""
    if not scores:
        raise ValueError("scores: at least one scenario is needed")
    table = []
    for scenario, runs in scores.items():
        arrays = [np.asarray(r, dtype=float) for r in runs]
        if not arrays or any(a.ndim != 1 or a.size == 0 for a in arrays):
            raise ValueError(f"scores[{scenario!r}]: every run needs at least one episode score")
        if not all(np.isfinite(a).all() for a in arrays):
            raise ValueError(f"scores[{scenario!r}]: the episode scores must be finite")
        table.append(arrays)
    return table


def run_scores(scores: EpisodeScores) -> np.ndarray:
    """The (runs, scenarios) matrix of run scores: each run's mean over its episodes."""
    return _run_means(_runs(scores))


def _run_means(table: list[list[np.ndarray]]) -> np.ndarray:
    counts = {len(runs) for runs in table}
    if len(counts) != 1:
        raise ValueError("scores: every scenario needs the same number of runs")
    return np.array([[a.mean() for a in runs] for runs in table]).T


def _resamples(table: list[list[np.ndarray]], rng: np.random.Generator, count: int) -> np.ndarray:
    """``count`` two-level stratified resamples: (count, runs, scenarios) of resampled run means.

    Within each scenario: runs drawn with replacement, then each drawn run's episodes.
    """
    columns = []
    for runs in table:
        n = len(runs)
        chosen = rng.integers(0, n, (count, n))
        sizes = {a.size for a in runs}
        if len(sizes) == 1:  # the usual case: every run has the same episodes
            (size,) = sizes
            episodes = np.stack(runs)
            picks = rng.integers(0, size, (count, n, size))
            columns.append(episodes[chosen[:, :, None], picks].mean(axis=2))
        else:
            columns.append(
                np.array(
                    [
                        [runs[i][rng.integers(0, runs[i].size, runs[i].size)].mean() for i in row]
                        for row in chosen
                    ]
                )
            )
    return np.stack(columns, axis=2)


def _percentiles(draws: np.ndarray, confidence: float) -> tuple[float, float]:
    tail = 100.0 * (1.0 - confidence) / 2.0
    low, high = np.percentile(draws, [tail, 100.0 - tail])
    return float(low), float(high)


def interval(
    scores: EpisodeScores,
    statistic: str = "iqm",
    *,
    resamples: int = RESAMPLES,
    confidence: float = CONFIDENCE,
    seed: int = 0,
) -> Estimate:
    """An aggregate of the run-score matrix with its stratified two-level bootstrap interval.

    ``statistic``: "iqm" or "mean" (:data:`STATISTICS`).
    """
    if statistic not in STATISTICS:
        raise ValueError(f"statistic: expected one of {sorted(STATISTICS)}, got {statistic!r}")
    aggregate = STATISTICS[statistic]
    table = _runs(scores)
    value = float(aggregate(_run_means(table)))
    draws = _resamples(table, np.random.default_rng(seed), resamples)
    low, high = _percentiles(aggregate(draws), confidence)
    return Estimate(value, low, high, confidence, resamples)


def probability_of_improvement(x: np.ndarray, y: np.ndarray, higher_is_better: bool = True) -> Any:
    """P(X > Y): the chance that a run of X scores better than a run of Y.

    In a scenario drawn at random, ties counted half: the Mann-Whitney U statistic / (n m),
    averaged over scenarios.

    ``x`` and ``y`` are (runs, scenarios) matrices with the same scenarios, or equal stacks of
    them (..., runs, scenarios), which give one probability per matrix.
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if x.ndim < 2 or x.ndim != y.ndim or x.shape[-1] != y.shape[-1]:
        raise ValueError("probability_of_improvement: x and y need the same scenarios (columns)")
    if not higher_is_better:
        x, y = -x, -y
    a, b = x[..., :, None, :], y[..., None, :, :]
    wins = (a > b) + 0.5 * (a == b)  # (..., runs of x, runs of y, scenarios)
    result = wins.mean(axis=(-3, -2)).mean(axis=-1)
    return float(result) if result.ndim == 0 else result


def improvement_interval(
    x: EpisodeScores,
    y: EpisodeScores,
    higher_is_better: bool = True,
    *,
    resamples: int = RESAMPLES,
    confidence: float = CONFIDENCE,
    seed: int = 0,
) -> Estimate:
    """P(X > Y) of two agents' scores with its bootstrap interval (each resampled by itself)."""
    if list(x) != list(y):
        raise ValueError(f"improvement_interval: scenarios differ: {list(x)} and {list(y)}")
    tx, ty = _runs(x), _runs(y)
    value = probability_of_improvement(_run_means(tx), _run_means(ty), higher_is_better)
    rng = np.random.default_rng(seed)
    dx, dy = _resamples(tx, rng, resamples), _resamples(ty, rng, resamples)
    low, high = _percentiles(probability_of_improvement(dx, dy, higher_is_better), confidence)
    return Estimate(value, low, high, confidence, resamples)
