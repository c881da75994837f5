"""The learning benchmark's figures: aggregate intervals per agent, and learning curves."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

from baselines.running.plots import caption, save_figure

__all__ = ["plot_intervals", "plot_learning_curves"]

PANELS = (
    ("success_iqm", "success rate, IQM"),
    ("success_mean", "success rate, mean"),
    ("cte_iqm", "mean |CTE| [m], IQM"),
    ("cte_mean", "mean |CTE| [m], mean"),
)


def _log_axis(ax: Any) -> None:
    """A log x axis labelled in plain numbers: decades, or 1-2-5 steps within one decade.

    Matplotlib's own labels put "2×10⁰ 3×10⁰ …" on the minor ticks, which run into each other.
    """
    ax.set_xscale("log")
    low, high = ax.get_xlim()
    subs = (1.0,) if high / low > 30.0 else (1.0, 2.0, 5.0)
    ax.xaxis.set_major_locator(LogLocator(subs=subs))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())


def plot_intervals(result: dict[str, Any], path: Path) -> Path:
    """One panel per aggregate: each agent's point estimate and its interval."""
    rows = result["rows"]
    fig, axes = plt.subplots(1, len(PANELS), figsize=(3.2 * len(PANELS), 0.5 * len(rows) + 2))
    labels = [r["agent"] for r in rows]
    for ax, (key, title) in zip(axes, PANELS, strict=True):
        for i, row in enumerate(rows):
            est = row["estimates"][key]
            if est is None:
                continue
            color = "C1" if row["kind"] == "controller" else "C0"
            ax.plot([est["low"], est["high"]], [i, i], color=color, lw=6, alpha=0.5)
            ax.plot([est["value"]], [i], "|", color="k", ms=14)
        ax.set_yticks(range(len(rows)), labels if ax is axes[0] else [""] * len(rows))
        ax.set_title(title)
        ax.grid(axis="x", alpha=0.3)
        if key.startswith("cte"):
            _log_axis(ax)
    handles = [
        plt.Line2D([], [], color="C0", lw=6, alpha=0.5, label="trained agent (seeds × episodes)"),
        plt.Line2D([], [], color="C1", lw=6, alpha=0.5, label="controller (episodes)"),
        plt.Line2D([], [], color="k", marker="|", ls="", ms=14, label="point estimate"),
    ]
    axes[-1].legend(handles=handles, loc="best", fontsize=7)
    caption(
        fig,
        f"Success rate and mean |CTE| of each agent over {', '.join(result['scenarios'])} "
        f"({result['episodes']} episodes per scenario and run): interquartile mean and mean of "
        f"the (run, scenario) scores, with {result['confidence']:.0%} stratified bootstrap "
        "intervals over seeds and episodes.",
    )
    return save_figure(fig, path)


def plot_learning_curves(curves: Mapping[str, tuple[dict[str, Any], int]], path: Path) -> Path:
    """Success and mean |CTE| of the training-time evaluations against env steps.

    ``curves``: label -> (``baselines.learning.train_sweep.learning_curves`` of its seeds, their
    number).
    """
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 6.5), sharex=True)
    confidence = None
    for k, (label, (curve, seeds)) in enumerate(curves.items()):
        color = f"C{k}"
        for ax, key in ((top, "success_rate"), (bottom, "mean_cte_m")):
            points = curve.get(key)
            if not points:
                continue
            xs = [s for s, p in zip(curve["timesteps"], points, strict=True) if p]
            kept = [p for p in points if p]
            if not kept:
                continue
            confidence = kept[0]["confidence"]
            name = f"{label} (mean of {seeds} seeds)"
            ax.plot(xs, [p["value"] for p in kept], color=color, lw=2, marker=".", label=name)
            ax.fill_between(
                xs, [p["low"] for p in kept], [p["high"] for p in kept], color=color, alpha=0.2
            )
    top.set_ylabel("evaluation success rate")
    top.set_ylim(-0.02, 1.02)
    bottom.set_ylabel("evaluation mean |CTE| [m]")
    bottom.set_yscale("log")
    bottom.set_xlabel("env steps")
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    top.legend()
    band = f"{confidence:.0%} " if confidence else ""
    caption(
        fig,
        "The training-time evaluations (the protocol start, deterministic actions, the training "
        f"scenario): mean over seeds with its {band}bootstrap interval (shaded) over seeds × "
        "evaluation episodes.",
    )
    return save_figure(fig, path)
