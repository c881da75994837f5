"""Training over several seeds on the episode engine's backends, and the aggregate of the seeds.

``python -m baselines.train --seeds 0 1 2 3 4 --out DIR [--backend local|ray] [--workers N]``
trains one run folder per seed (``DIR/seed_<s>/``, exactly today's single-run folder), each a
job of one CPU, then writes ``DIR/aggregate.json`` and ``DIR/learning_curves.png``: the
evaluation success rate and mean |CTE| against env steps, mean over seeds with a 95 % bootstrap
interval over seeds × evaluation episodes (:mod:`baselines.learning.intervals`), and the final
success
with its interval.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from baselines.common.files import plain, provenance, write_json
from baselines.learning.intervals import CONFIDENCE, RESAMPLES, interval
from baselines.running.engine import make_backend

__all__ = ["aggregate", "learning_curves", "train_seeds"]

CURVES = {"success_rate": "successes", "mean_cte_m": "mean_cte_m"}
"""The learning curves and the arrays of ``evaluations.npz`` they come from (SB3's
``successes``; ``mean_cte_m`` from ``TrackingEvalCallback``)."""


def train_seeds(
    plans: Sequence[Any],
    run: Callable[[Any], dict[str, Any]],
    backend: str = "local",
    workers: int = 1,
    address: str | None = None,
) -> list[dict[str, Any]]:
    """``run`` of each plan on the backend, one job a seed; their results by seed.

    ``run`` is :func:`baselines.learning.train.run_training` for its plans (a module-level function,
    so
    that the process pool and Ray pickle it by name).
    """
    results = list(make_backend(backend, workers, address).run(plans, run))
    return sorted(results, key=lambda r: r["seed"])


def _evaluations(run: Path) -> dict[str, np.ndarray]:
    with np.load(run / "eval" / "evaluations.npz") as data:
        return {k: data[k] for k in data.files}


def learning_curves(runs: Sequence[Path]) -> dict[str, Any]:
    """The seeds' evaluation success rate and mean |CTE| against env steps, with intervals.

    Each point is the mean over seeds × evaluation episodes with its two-level bootstrap interval
    (``None`` where a seed has no finite value); a curve is missing if a run did not record it.
    ValueError if the runs were evaluated at different steps.
    """
    data = [_evaluations(run) for run in runs]
    steps = data[0]["timesteps"]
    if any(not np.array_equal(d["timesteps"], steps) for d in data):
        raise ValueError("the runs were evaluated at different steps; they do not aggregate")
    result: dict[str, Any] = {"timesteps": steps.tolist()}
    for name, key in CURVES.items():
        if any(key not in d for d in data):
            continue
        points = []
        for k in range(steps.size):
            values = [np.asarray(d[key][k], dtype=float) for d in data]
            values = [v[np.isfinite(v)] for v in values]
            finite = all(v.size for v in values)
            points.append(interval({"evaluation": values}, "mean").as_dict() if finite else None)
        result[name] = points
    return result


def aggregate(runs: Sequence[Path], out: Path, figure: bool = True) -> dict[str, Any]:
    """The seeds' learning curves and final success with intervals, as JSON (+ PNG)."""
    curves = learning_curves(runs)
    final = [np.asarray(_evaluations(run)["successes"][-1], dtype=float) for run in runs]
    result = {
        "runs": [str(r) for r in runs],
        "seeds": len(runs),
        "confidence": CONFIDENCE,
        "bootstrap_resamples": RESAMPLES,
        **curves,
        "final_success_rate": {
            "per_seed": [float(f.mean()) for f in final],
            **interval({"evaluation": final}, "mean").as_dict(),
        },
    }
    write_json(out / "aggregate.json", plain({**result, "provenance": provenance()}))
    if figure:
        _plot(result, out / "learning_curves.png")
    return result


def _plot(result: dict[str, Any], path: Path) -> None:
    from baselines.learning.benchmark_figures import plot_learning_curves

    plot_learning_curves({"agent": (result, result["seeds"])}, path)
