"""Figures of an evaluation run (the paper's Figs. 1–4), as PNG files in the run folder.

    python -m baselines.plots runs/eval-nmpc-paper

``fig1_route.png``: the routes followed against the reference, per scenario; ``fig2_time.png``:
velocities and control inputs over time of one episode per scenario; ``fig3_mean_he.png``: mean
|HE| over the approach per scenario (episodes and the paper's value); ``fig4_hold.png``: the hold
phase at the berth with hull outline, hooks, bollards, reach circles, safety margin and quay.
Needs the ``plot`` extra (matplotlib).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from baselines.common.files import write_bytes
from baselines.running.report import PAPER_TABLE3
from mooring_gym.berth import DEFAULT_PORT, MooringCriterion, hook_positions, hull_outline
from mooring_gym.path import Route
from mooring_gym.vessel import VesselParams, resolve_vessel

__all__ = ["draw_quay", "load_trajectory", "map_axes", "plot_run", "save_figure"]


def load_trajectory(path: Path) -> dict[str, np.ndarray]:
    """A trajectory CSV as columns (numbers as float arrays, ``phase`` as strings)."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    out: dict[str, np.ndarray] = {}
    for key in rows[0]:
        values = [r[key] for r in rows]
        if key in ("phase", "solver_status"):
            out[key] = np.array(values)
        else:
            out[key] = np.array([float(v) if v != "" else np.nan for v in values])
    return out


Trajectories = dict[str, list[dict[str, np.ndarray]]]
"""A run's trajectories by scenario, each a mapping of column to array (:func:`load_trajectory`)."""


def _trajectories(run: Path, scenario: str) -> list[dict[str, np.ndarray]]:
    return [load_trajectory(p) for p in sorted((run / "trajectories").glob(f"{scenario}_*.csv"))]


def draw_quay(ax: Any, port: Any = DEFAULT_PORT, crit: MooringCriterion | None = None) -> None:
    """The quay edge, the land behind it, the safety margin, the bollards and their reach."""
    crit = MooringCriterion() if crit is None else crit
    q0, q1 = np.array(port.quay_start), np.array(port.quay_end)
    n = np.array([port.quay.nx, port.quay.ny])
    land = np.array([q0, q1, q1 - 30 * n, q0 - 30 * n])
    ax.fill(land[:, 1], land[:, 0], color="#cdc4aa", zorder=0)
    ax.plot([q0[1], q1[1]], [q0[0], q1[0]], color="k", lw=2, label="quay edge")
    m0, m1 = q0 + crit.safety_distance * n, q1 + crit.safety_distance * n
    ax.plot(
        [m0[1], m1[1]],
        [m0[0], m1[0]],
        "r--",
        lw=1,
        label=f"hooks' safety margin: {crit.safety_distance:g} m off the quay (eq. 21)",
    )
    t = np.linspace(0, 2 * math.pi, 100)
    for i, b in enumerate((port.bollard_bow, port.bollard_stern)):
        ax.plot(b[1], b[0], "ks", ms=5, label="bollards A (bow), B (stern)" if i == 0 else None)
        ax.plot(
            b[1] + crit.reach * np.sin(t),
            b[0] + crit.reach * np.cos(t),
            "g-",
            lw=0.8,
            label=f"reach of the arms: {crit.reach:g} m around a bollard" if i == 0 else None,
        )


def caption(fig: Any, text: str) -> None:
    """A caption under the figure (what is drawn, and how to read it)."""
    fig.text(0.01, 0.005, text, ha="left", va="bottom", fontsize=8, wrap=True)
    fig.subplots_adjust(bottom=0.12)


def map_axes(ax: Any, title: str) -> None:
    """Title, labels, equal aspect and grid of a north-east map (east to the right)."""
    ax.set_title(title)
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)


def save_figure(fig: Any, path: Path) -> Path:
    """Lay out, write as PNG and close a figure; returns the path."""
    import matplotlib.pyplot as plt

    fig.tight_layout(rect=(0, 0.06 if fig.texts else 0, 1, 1))
    buffer = io.BytesIO()
    fig.savefig(buffer, dpi=120, format="png")
    plt.close(fig)
    write_bytes(path, buffer.getvalue())  # atomically: no half-written figure
    return path


def plot_run(run: Path) -> list[Path]:
    """Write the four figures of the run folder ``run``; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    summary = json.loads((run / "summary.json").read_text())
    scenarios = list(summary["scenarios"])
    # The run's own vessel (the evaluation runs the default port and criterion).
    vessel = resolve_vessel(summary.get("config", {}).get("vessel", "loaded"))
    trajs = {sc: _trajectories(run, sc) for sc in scenarios}
    with open(run / "episodes.csv", newline="") as fh:
        episodes = list(csv.DictReader(fh))
    return [
        _route_figure(plt, run, trajs),
        _time_figure(plt, run, trajs),
        _heading_figure(plt, run, summary, episodes),
        _hold_figure(plt, run, trajs, episodes, vessel),
    ]


def _route_figure(plt: Any, run: Path, trajs: Trajectories) -> Path:
    """Fig. 1: the routes followed against the reference, and the CTE along the route.

    The route at full scale hides errors of centimetres, hence the second row.
    """
    scenarios, port = list(trajs), DEFAULT_PORT
    route = Route(port.waypoints).sample(800)
    fig, axes = plt.subplots(
        2,
        len(scenarios),
        figsize=(5 * len(scenarios), 8),
        squeeze=False,
        gridspec_kw={"height_ratios": [5, 2]},
    )
    length = Route(port.waypoints).length
    for ax, sc in zip(axes[1], scenarios, strict=True):
        for i, t in enumerate(trajs[sc]):
            label = f"one line per episode ({len(trajs[sc])})" if i == 0 else None
            ax.plot(length - t["remaining_m"], t["cte_m"], lw=0.7, label=label)
        ax.set_xlabel("distance along the route [m]")
        ax.set_ylabel("CTE [m] (eq. 18)")
        ax.grid(alpha=0.3)
        if trajs[sc]:
            ax.legend(loc="upper right", fontsize=7)
    for ax, sc in zip(axes[0], scenarios, strict=True):
        draw_quay(ax)
        ax.plot(route[:, 1], route[:, 0], "k-", lw=2.5, alpha=0.35, label="reference route")
        wp = np.array(port.waypoints)
        ax.plot(wp[:, 1], wp[:, 0], "ko", ms=3, label="way-points")
        for i, t in enumerate(trajs[sc]):
            label = "vessel CoG, one line per episode" if i == 0 else None
            ax.plot(t["y_m"], t["x_m"], lw=0.8, label=label)
        map_axes(ax, f"{sc}: {len(trajs[sc])} episodes")
    axes[0][0].legend(loc="lower right", fontsize=7)
    caption(
        fig,
        "Top: the CoG paths of every episode over the reference route (eqs. 8-11), the quay, "
        "the bollards with the arms' reach and the hooks' safety margin. Bottom: the cross-track "
        "error along the route; each colour is one episode (seed).",
    )
    return save_figure(fig, run / "fig1_route.png")


def _time_figure(plt: Any, run: Path, trajs: Trajectories) -> Path:
    """Fig. 2: velocities and inputs over time, the first episode of each scenario."""
    scenarios = list(trajs)
    fig, axes = plt.subplots(3, 2, figsize=(12, 8), sharex=True)
    for sc in scenarios:
        if not trajs[sc]:
            continue
        t = trajs[sc][0]
        time = t["time_s"]
        axes[0][0].plot(time, t["u_mps"], label=f"u {sc}")
        axes[1][0].plot(time, t["v_mps"], label=sc)
        axes[2][0].plot(time, np.degrees(t["r_radps"]), label=sc)
        axes[0][1].plot(time, t["azimuth_force_N"] / 1e3, label=sc)
        axes[1][1].plot(time, t["bow_force_N"] / 1e3, label=sc)
        # Unwrapped for display: the thruster turns continuously through ±180°.
        axes[2][1].plot(time, np.degrees(np.unwrap(t["azimuth_angle_rad"])), label=sc)
    first = trajs[scenarios[0]][0] if trajs[scenarios[0]] else None
    if first is not None:
        axes[0][0].plot(first["time_s"], first["u_ref_mps"], "k--", lw=1, label="u_d (eq. 14)")
    for ax, label in zip(
        axes.flat,
        [
            "surge u [m/s]",
            "F_T [kN]",
            "sway v [m/s]",
            "F_B [kN]",
            "yaw rate r [°/s]",
            "azimuth α [°] (unwrapped)",
        ],
        strict=True,
    ):
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    axes[0][1].legend(fontsize=7)
    axes[2][0].set_xlabel("time [s]")
    axes[2][1].set_xlabel("time [s]")
    fig.suptitle("Velocities over ground and control inputs (first episode per scenario)")
    caption(
        fig,
        "F_T < 0 is reverse thrust along the azimuth angle α. α is drawn unwrapped: the thruster "
        "turns continuously, so a value beyond ±180° is the same direction as that angle ∓ 360°.",
    )
    return save_figure(fig, run / "fig2_time.png")


def _heading_figure(
    plt: Any, run: Path, summary: dict[str, Any], episodes: list[dict[str, str]]
) -> Path:
    """Fig. 3: the mean |HE| over the approach per scenario, beside the paper's."""
    scenarios = list(summary["scenarios"])
    fig, ax = plt.subplots(figsize=(6, 4))
    x = np.arange(len(scenarios))
    ours = [summary["scenarios"][sc]["mean_he_deg"] or 0.0 for sc in scenarios]
    paper = [PAPER_TABLE3.get(sc, {}).get("mean_he_deg", np.nan) for sc in scenarios]
    ax.bar(x - 0.2, ours, 0.4, label="ours (mean over episodes)")
    ax.bar(x + 0.2, paper, 0.4, label="paper, Table 3")
    # Each dot is one episode's KPI, as episodes.csv holds it.
    for i, sc in enumerate(scenarios):
        per_episode = [
            float(r["mean_he_deg"])
            for r in episodes
            if r["scenario"] == sc and r["mean_he_deg"] not in ("", "None")
        ]
        ax.plot(np.full(len(per_episode), i - 0.2), per_episode, "k.", ms=4)
    ax.set_xticks(x, scenarios)
    ax.set_ylabel("mean |HE| over the approach [°]")
    ax.plot([], [], "k.", ms=4, label="one episode")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    caption(fig, "Mean |HE| over the approach phase (eq. 19): bars are means over episodes.")
    return save_figure(fig, run / "fig3_mean_he.png")


def _hold_figure(
    plt: Any, run: Path, trajs: Trajectories, episodes: list[dict[str, str]], vessel: VesselParams
) -> Path:
    """Fig. 4: the hold phase at the berth, the first episode of each scenario."""
    scenarios, crit = list(trajs), MooringCriterion()
    fig, axes = plt.subplots(1, len(scenarios), figsize=(5 * len(scenarios), 4), squeeze=False)
    bn, be = DEFAULT_PORT.berth
    first_outcome: dict[str, str] = {}
    for r in episodes:
        first_outcome.setdefault(r["scenario"], r["outcome"])
    for ax, sc in zip(axes[0], scenarios, strict=True):
        draw_quay(ax)
        for t in trajs[sc][:1]:
            hold = np.flatnonzero(t["phase"] == "hold")
            if not len(hold):
                ax.text(
                    be,
                    bn + 12,
                    f"no hold phase (outcome: {first_outcome.get(sc, 'unknown')})",
                    ha="center",
                    fontsize=10,
                )
            for j in hold[:: max(1, len(hold) // 4)] if len(hold) else []:
                hull = np.array(
                    hull_outline(t["x_m"][j], t["y_m"][j], t["psi_rad"][j], vessel.loa, vessel.beam)
                )
                hull = np.vstack([hull, hull[:1]])
                first = j == hold[0]
                ax.plot(hull[:, 1], hull[:, 0], "b-", lw=0.8, label="hull" if first else None)
            hooks = [hook_positions(t["x_m"][j], t["y_m"][j], t["psi_rad"][j], crit) for j in hold]
            if hooks:
                a = np.array([h[0] for h in hooks])
                b = np.array([h[1] for h in hooks])
                ax.plot(a[:, 1], a[:, 0], "m.", ms=3, label="hook A (bow)")
                ax.plot(b[:, 1], b[:, 0], "c.", ms=3, label="hook B (stern)")
        ax.set_xlim(be - 45, be + 45)
        ax.set_ylim(bn - 25, bn + 25)
        map_axes(ax, f"{sc}: hold phase, episode 0")
    axes[0][0].legend(loc="upper right", fontsize=6)
    caption(
        fig,
        "The hold phase of each scenario's first episode: the hull at four instants and the "
        "hooks at every check (eq. 20). Success (eq. 21): each hook within the reach of its "
        "bollard and beyond the safety margin at every check.",
    )
    return save_figure(fig, run / "fig4_hold.png")


def main(argv: list[str] | None = None) -> None:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(
        prog="python -m baselines.plots", description=__doc__.splitlines()[0]
    )
    parser.add_argument("run", type=Path, help="an evaluation run folder")
    args = parser.parse_args(argv)
    for path in plot_run(args.run):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
