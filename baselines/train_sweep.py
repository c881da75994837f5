"""Training over several seeds on the episode engine's backends, and the aggregate of the seeds.

``python -m baselines.train --seeds 0 1 2 3 4 --out DIR [--backend local|ray] [--workers N]``
trains one run folder per seed (``DIR/seed_<s>/``, exactly today's single-run folder), each a
job of one CPU, then writes ``DIR/aggregate.json`` and ``DIR/learning_curves.png``: the
evaluation success rate against env steps with its mean over seeds and a 95 % bootstrap
confidence band, and the final success with its bootstrap interval.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from baselines.engine import make_backend
from baselines.files import plain, write_json

__all__ = ["CONFIDENCE", "RESAMPLES", "aggregate", "bootstrap_interval", "train_seeds"]

CONFIDENCE = 0.95
RESAMPLES = 10_000
"""Bootstrap resamples of the seeds (percentile interval, a fixed generator: repeatable)."""


def bootstrap_interval(values: Sequence[float] | np.ndarray, seed: int = 0) -> tuple[float, float]:
    """The percentile bootstrap interval of the mean of ``values`` (resampled with replacement)."""
    data = np.asarray(values, dtype=float)
    rng = np.random.default_rng(seed)
    means = rng.choice(data, size=(RESAMPLES, data.size), replace=True).mean(axis=1)
    tail = (1.0 - CONFIDENCE) / 2.0
    low, high = np.quantile(means, [tail, 1.0 - tail])
    return float(low), float(high)


def _run_plan(plan: Any) -> dict[str, Any]:
    from baselines.train import run_training

    return run_training(plan)


def train_seeds(
    plans: Sequence[Any], backend: str = "local", workers: int = 1, address: str | None = None
) -> list[dict[str, Any]]:
    """Run each :class:`~baselines.train.TrainingPlan` once on the backend; their results."""
    results = list(make_backend(backend, workers, address).run(plans, _run_plan))
    return sorted(results, key=lambda r: r["seed"])


def _curve(run: Path) -> tuple[np.ndarray, np.ndarray]:
    """(env steps, success rate) of a run's evaluations (SB3's ``evaluations.npz``)."""
    data = np.load(run / "eval" / "evaluations.npz")
    return data["timesteps"], data["successes"].mean(axis=1)


def aggregate(runs: Sequence[Path], out: Path, figure: bool = True) -> dict[str, Any]:
    """The seeds' learning curves and final success with bootstrap intervals, as JSON (+ PNG)."""
    curves = [_curve(run) for run in runs]
    steps = curves[0][0]
    if any(not np.array_equal(c[0], steps) for c in curves):
        raise ValueError("the runs were evaluated at different steps; they do not aggregate")
    success = np.stack([c[1] for c in curves])  # (seeds, evaluations)
    bands = [bootstrap_interval(success[:, k]) for k in range(success.shape[1])]
    final = success[:, -1]
    result = {
        "runs": [str(r) for r in runs],
        "seeds": len(runs),
        "confidence": CONFIDENCE,
        "bootstrap_resamples": RESAMPLES,
        "timesteps": steps.tolist(),
        "success_rate": {
            "per_seed": success.tolist(),
            "mean": success.mean(axis=0).tolist(),
            "low": [b[0] for b in bands],
            "high": [b[1] for b in bands],
        },
        "final_success_rate": {
            "per_seed": final.tolist(),
            "mean": float(final.mean()),
            "interval": list(bootstrap_interval(final)),
        },
    }
    write_json(out / "aggregate.json", plain(result))
    if figure:
        _plot(result, out / "learning_curves.png")
    return result


def _plot(result: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from baselines.plots import caption, save_figure

    steps = np.array(result["timesteps"])
    s = result["success_rate"]
    fig, ax = plt.subplots(figsize=(7, 4))
    for k, seed_curve in enumerate(s["per_seed"]):
        ax.plot(steps, seed_curve, color="0.7", lw=1, label="one seed" if k == 0 else None)
    ax.plot(steps, s["mean"], color="C0", lw=2, label=f"mean of {result['seeds']} seeds")
    ax.fill_between(steps, s["low"], s["high"], color="C0", alpha=0.25,
                    label=f"{result['confidence']:.0%} bootstrap interval of the mean")  # fmt: skip
    ax.set_xlabel("env steps")
    ax.set_ylabel("evaluation success rate")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend()
    caption(
        fig,
        "The share of evaluation episodes moored (the protocol start, deterministic actions) "
        "against training steps: each seed in grey, their mean with a percentile bootstrap "
        "interval over seeds.",
    )
    save_figure(fig, path)
