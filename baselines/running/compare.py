"""Compare agents on InlineMooring-v0: one evaluation per agent, one report for all.

    python -m baselines.compare --agents nmpc ppo:examples/models/ppo_none.zip --episodes 30
    python -m baselines.compare --runs runs/eval-nmpc-paper runs/eval-ppo --out runs/compare

Each ``--agents`` spec (any ``--policy`` of ``baselines.running.evaluate``, optionally
``LABEL=SPEC``) is
evaluated with the same seeds, scenarios and start as the NMPC protocol into ``OUT/<label>/``;
``--runs`` reuses finished evaluation folders instead. Writes to ``--out``: ``comparison.json``
and ``comparison.csv`` (one row per agent and scenario), ``report.md``, ``trajectories.png``
(every agent's paths over each scenario) and ``success.png`` (success rate per agent and
scenario). The metrics are defined in :data:`METRICS`; they are computed from the evaluation
folders' episode and trajectory files. Agents run with the protocol's defaults (paper thrusters,
loaded vessel) unless ``--actuators`` / ``--vessel`` say otherwise.
"""

from __future__ import annotations

import csv
import json
import math
import sys
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

import mooring_gym
from baselines.common import cli
from baselines.common.files import provenance, write_csv, write_json, write_text
from baselines.controllers.policies import check_policy_spec
from baselines.running.evaluate import check_finished_run, evaluate, finished_records
from baselines.running.plots import load_trajectory
from baselines.running.protocol import EvalConfig
from mooring_gym.ops import wrap_angle
from mooring_gym.task import CONTROL_DT
from mooring_gym.thrusters import ACTUATOR_PRESETS

__all__ = ["METRICS", "compare", "episode_metrics", "main", "run_rows"]

METRICS: dict[str, str] = {
    "success_rate": "mooring success: share of episodes that held eq. (21) for the whole hold",
    "mean_abs_cte_m": "mean over episodes of the episode's mean |CTE| over the approach [m]",
    "max_abs_cte_m": "mean over episodes of the episode's max |CTE| over the approach [m]",
    "mean_abs_he_deg": "mean over episodes of the episode's mean |HE| over the approach [°]",
    "max_abs_he_deg": "mean over episodes of the episode's max |HE| over the approach [°]",
    "time_to_berth_s": "mean arrival time (start of the hold phase) of the arrived episodes [s]",
    "arrived": "episodes that reached the berth (arrival criterion) at all",
    "peak_speed_mps": (
        "the highest speed over ground in any episode of the scenario [m/s]: a time to berth "
        "is read beside it"
    ),
    "thrust_impulse_MNs": (
        "energy proxy: ∫ (|F_T| + |F_B|) dt over the episode [MN·s], mean over episodes "
        "(fuel at a constant thrust-to-fuel ratio; it ignores that propeller power grows as "
        "thrust^1.5)"
    ),
    "thrust_impulse_to_berth_MNs": (
        "the same impulse up to arrival, mean over the episodes that arrived [MN·s]"
    ),
    "input_change": (
        "input smoothness: mean per step of (|ΔF_T|/F_T,max + |ΔF_B|/F_B,max + |Δα|/π) / 3, "
        "applied inputs (α after the rate limit)"
    ),
    "quay_contacts": "episodes that ended in contact with the quay",
    "decision_ms_median": "median over episodes of the median wall time of one predict call [ms]",
    "decision_ms_p95": "median over episodes of the p95 wall time of one predict call [ms]",
}
"""Columns of the comparison, with their definitions (also printed in the report)."""


def peak_speed(traj: dict[str, np.ndarray]) -> float:
    """The highest speed over ground [m/s] of one trajectory file."""
    return float(np.max(np.hypot(traj["u_mps"], traj["v_mps"])))


def episode_metrics(traj: dict[str, np.ndarray], actuators: str = "paper") -> dict[str, float]:
    """Energy proxy and input smoothness of one trajectory file (see :data:`METRICS`)."""
    lim = ACTUATOR_PRESETS[actuators]
    f_t, f_b = traj["azimuth_force_N"], traj["bow_force_N"]
    alpha = traj["azimuth_angle_rad"]
    impulse = (np.abs(f_t) + np.abs(f_b)) * CONTROL_DT
    approach = traj["phase"] == "approach"
    # The episode starts with zero inputs (the env's reset): the first step's change counts.
    prev_t = np.concatenate([[0.0], f_t[:-1]])
    prev_b = np.concatenate([[0.0], f_b[:-1]])
    prev_a = np.concatenate([[0.0], alpha[:-1]])
    change = (
        np.abs(f_t - prev_t) / lim.max_azimuth_force
        + np.abs(f_b - prev_b) / lim.max_bow_force
        + np.abs(wrap_angle(alpha - prev_a)) / math.pi
    ) / 3.0
    # Rows are the states after each step; the step that arrives is the last approach row + 1.
    n_to_berth = int(np.argmin(approach)) + 1 if not approach.all() else len(approach)
    return {
        "thrust_impulse_MNs": float(impulse.sum() / 1e6),
        "thrust_impulse_to_berth_MNs": float(impulse[:n_to_berth].sum() / 1e6),
        "input_change": float(change.mean()),
        "peak_speed_mps": peak_speed(traj),
    }


def _mean(values: list[Any]) -> float | None:
    finite = [float(v) for v in values if v not in (None, "") and math.isfinite(float(v))]
    return float(np.mean(finite)) if finite else None


def run_rows(label: str, run: Path) -> list[dict[str, Any]]:
    """One row per scenario of an evaluation folder with trajectories (see :data:`METRICS`)."""
    summary = json.loads((run / "summary.json").read_text())
    actuators = summary.get("config", {}).get("actuators", "paper")
    with open(run / "episodes.csv", newline="") as fh:
        episodes = list(csv.DictReader(fh))
    rows = []
    for scenario in summary["scenarios"]:
        eps = [e for e in episodes if e["scenario"] == scenario]
        extra = []
        for e in eps:
            traj = load_trajectory(run / "trajectories" / f"{scenario}_{int(e['episode']):03d}.csv")
            extra.append(episode_metrics(traj, actuators))
        arrived = [e for e in eps if e["arrival_time_s"] not in ("", None)]
        arrived_idx = {id(e) for e in arrived}
        rows.append(
            {
                "agent": label,
                "policy": summary.get("config", {}).get("policy", label),
                "actuators": actuators,
                "vessel": summary.get("config", {}).get("vessel", "loaded"),
                "scenario": scenario,
                "episodes": len(eps),
                "successes": sum(int(e["mooring_success"]) for e in eps),
                "success_rate": sum(int(e["mooring_success"]) for e in eps) / len(eps),
                "mean_abs_cte_m": _mean([e["mean_cte_m"] for e in eps]),
                "max_abs_cte_m": _mean([e["max_cte_m"] for e in eps]),
                "mean_abs_he_deg": _mean([e["mean_he_deg"] for e in eps]),
                "max_abs_he_deg": _mean([e["max_he_deg"] for e in eps]),
                "time_to_berth_s": _mean([e["arrival_time_s"] for e in arrived]),
                "arrived": len(arrived),
                "peak_speed_mps": max(x["peak_speed_mps"] for x in extra),
                "thrust_impulse_MNs": _mean([x["thrust_impulse_MNs"] for x in extra]),
                "thrust_impulse_to_berth_MNs": _mean(
                    [
                        x["thrust_impulse_to_berth_MNs"]
                        for e, x in zip(eps, extra, strict=True)
                        if id(e) in arrived_idx
                    ]
                ),
                "input_change": _mean([x["input_change"] for x in extra]),
                "quay_contacts": sum(e["outcome"] == "quay_contact" for e in eps),
                "decision_ms_median": float(
                    np.median([float(e["decision_median_ms"]) for e in eps])
                ),
                "decision_ms_p95": float(np.median([float(e["decision_p95_ms"]) for e in eps])),
                "outcomes": dict(sorted(Counter(e["outcome"] for e in eps).items())),
            }
        )
    return rows


def _fmt(value: Any, digits: int) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def render_comparison(rows: list[dict[str, Any]], episodes_note: str) -> str:
    """The Markdown report of a comparison."""
    columns = [
        ("success_rate", "MS rate", 2),
        ("mean_abs_cte_m", "mean CTE [m]", 3),
        ("max_abs_cte_m", "max CTE [m]", 2),
        ("mean_abs_he_deg", "mean HE [°]", 2),
        ("max_abs_he_deg", "max HE [°]", 1),
        ("time_to_berth_s", "to berth [s]", 0),
        ("peak_speed_mps", "peak speed [m/s]", 2),
        ("thrust_impulse_to_berth_MNs", "impulse to berth [MN·s]", 1),
        ("input_change", "mean Δu", 4),
        ("quay_contacts", "quay contacts", 0),
        ("decision_ms_median", "decision [ms]", 3),
    ]
    lines = ["# Agent comparison", "", episodes_note, ""]
    for scenario in dict.fromkeys(r["scenario"] for r in rows):
        lines += [
            f"## Scenario `{scenario}`",
            "",
            "| agent | episodes | " + " | ".join(c[1] for c in columns) + " | outcomes |",
            "|---|---|" + "---|" * len(columns) + "---|",
        ]
        for r in (r for r in rows if r["scenario"] == scenario):
            cells = [_fmt(r[k], d) for k, _, d in columns]
            outcomes = ", ".join(f"{k} {v}" for k, v in r["outcomes"].items())
            lines.append(
                f"| {r['agent']} | {r['episodes']} | " + " | ".join(cells) + f" | {outcomes} |"
            )
        lines.append("")
    lines += ["## Definitions", ""]
    lines += [f"- `{k}`: {v}" for k, v in METRICS.items()]
    lines += [
        "",
        "CTE and HE are over the approach phase only (the paper's Table 3), so an agent that "
        "never arrives is averaged over a longer approach. Figures: `trajectories.png`, "
        "`success.png`.",
        "",
    ]
    return "\n".join(lines)


def plot_comparison(runs: dict[str, Path], rows: list[dict[str, Any]], out: Path) -> list[Path]:
    """Trajectory overlays per scenario and a bar chart of success rates."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from baselines.running.plots import draw_quay, map_axes, save_figure
    from mooring_gym.berth import DEFAULT_PORT
    from mooring_gym.path import Route

    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    route = Route(DEFAULT_PORT.waypoints).sample(600)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, axes = plt.subplots(1, len(scenarios), figsize=(5.5 * len(scenarios), 5.5), squeeze=False)
    for ax, scenario in zip(axes[0], scenarios, strict=True):
        ax.plot(route[:, 1], route[:, 0], "k--", lw=1, label="route")
        draw_quay(ax)
        for j, (label, run) in enumerate(runs.items()):
            files = sorted((run / "trajectories").glob(f"{scenario}_*.csv"))
            for k, path in enumerate(files):
                t = load_trajectory(path)
                ax.plot(
                    t["y_m"],
                    t["x_m"],
                    color=colors[j % len(colors)],
                    lw=0.7,
                    alpha=0.6,
                    label=label if k == 0 else None,
                )
        map_axes(ax, f"scenario {scenario}")
        ax.legend(loc="lower right", fontsize=8)
    paths = [save_figure(fig, out / "trajectories.png")]

    agents = list(runs)
    fig, ax = plt.subplots(figsize=(1.8 + 1.4 * len(scenarios) * len(agents) / 2, 4))
    width = 0.8 / len(agents)
    x = np.arange(len(scenarios))
    for j, label in enumerate(agents):
        rates = [
            next(
                (r["success_rate"] for r in rows if r["agent"] == label and r["scenario"] == sc), 0
            )
            for sc in scenarios
        ]
        bars = ax.bar(x + (j - (len(agents) - 1) / 2) * width, rates, width, label=label)
        ax.bar_label(bars, labels=[f"{v:.0%}" for v in rates], fontsize=8)
    ax.set_xticks(x, scenarios)
    ax.set_ylim(0, 1.12)
    ax.set_ylabel("mooring success rate")
    ax.legend(fontsize=8)
    paths.append(save_figure(fig, out / "success.png"))
    return paths


LABEL_CHARACTERS = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-")


def _label(spec: str) -> tuple[str, str]:
    """(label, policy spec) of an ``--agents`` entry; the label names a folder inside ``--out``."""
    if "=" in spec.split(":", 1)[0]:
        label, spec = spec.split("=", 1)
    elif ":" in spec:
        algo, path = spec.split(":", 1)
        label = f"{algo}-{Path(path.partition('@')[0]).stem}"
    else:
        label = spec
    if not label or label in (".", "..") or not set(label) <= LABEL_CHARACTERS:
        raise ValueError(
            f"--agents {spec}: label {label!r} must be letters, digits, '.', '_' or '-' (it names "
            "a folder inside --out)"
        )
    return label, spec


def plan_comparison(
    agents: list[str], runs: list[Path], nmpc_options: dict[str, Any] | None = None
) -> tuple[list[tuple[str, str]], dict[str, Path]]:
    """Check every agent spec and reused run before anything runs; returns (labels, runs)."""
    planned = [_label(spec) for spec in agents]
    for _, policy in planned:
        check_policy_spec(policy, nmpc_options if policy == "nmpc" else None)
    reused: dict[str, Path] = {}
    for run in runs:
        summary = run / "summary.json"
        if not summary.is_file():
            raise ValueError(f"--runs {run}: not an evaluation folder (no summary.json)")
        if not json.loads(summary.read_text()).get("complete", True):
            raise ValueError(
                f"--runs {run}: the evaluation is incomplete (finish it with --resume)"
            )
        check_finished_run(run)  # every record and trajectory sound, as a resumed run keeps
        reused[run.name] = run
    labels = [label for label, _ in planned] + list(reused)
    twice = sorted({label for label in labels if labels.count(label) > 1})
    if twice:
        raise ValueError(f"--agents/--runs: label(s) {twice} given twice; name them LABEL=SPEC")
    if not labels:
        raise ValueError("nothing to compare: give --agents and/or --runs")
    return planned, reused


def compare(
    out: Path,
    agents: list[str] | None = None,
    runs: list[Path] | None = None,
    scenarios: tuple[str, ...] = ("none", "mild", "heavy"),
    episodes: int = 30,
    seed: int = 0,
    workers: int = 1,
    figures: bool = True,
    actuators: str = "paper",
    vessel: str = "loaded",
    resume: bool = False,
) -> list[dict[str, Any]]:
    """Evaluate ``agents`` (and/or reuse ``runs``) and write the comparison to ``out``.

    ``actuators`` and ``vessel`` are the presets the agents are evaluated with (reused runs keep
    their own, and each row reports its run's). ``resume`` keeps the finished episodes of the
    agents' folders in ``out``.
    """
    planned, folders = plan_comparison(list(agents or []), list(runs or []))
    out.mkdir(parents=True, exist_ok=True)
    evaluated: dict[str, Path] = {}
    for label, policy in planned:
        print(f"evaluating {label} ({policy})", file=sys.stderr, flush=True)
        folder = out / label
        config = EvalConfig(
            policy=policy,
            scenarios=scenarios,
            episodes=episodes,
            seed=seed,
            actuators=actuators,
            vessel=vessel,
        )
        evaluate(config, folder, workers=workers, figures=False, resume=resume and folder.is_dir())
        evaluated[label] = folder
    folders = {**folders, **evaluated}  # reused runs first, then the agents in order
    rows = [row for label, run in folders.items() for row in run_rows(label, run)]
    write_json(
        out / "comparison.json",
        {
            "metrics": METRICS,
            "rows": rows,
            "runs": {k: str(v) for k, v in folders.items()},
            "provenance": provenance(),
        },
    )
    columns = [k for k in rows[0] if k != "outcomes"]
    write_csv(out / "comparison.csv", columns, [[row[k] for k in columns] for row in rows])
    seeds = {
        json.loads((r / "summary.json").read_text())["config"]["seed"] for r in folders.values()
    }
    note = (
        f"Agents: {', '.join(f'`{k}`' for k in folders)}; the same scenarios and seeds (episode i "
        f"of a scenario uses seed base + i; base {sorted(seeds)}), the protocol start (first "
        "way-point, at rest), deterministic actions."
    )
    write_text(out / "report.md", render_comparison(rows, note))
    if figures:
        plot_comparison(folders, rows, out)
    return rows


PROG = "python -m baselines.compare"


@cli.command(PROG, resumable=True)
def main(argv: list[str] | None = None) -> list[dict[str, Any]]:
    """Command-line entry point (``mooring-gym-compare``)."""
    prog = PROG
    parser = cli.parser(prog, "mooring-gym-compare", __doc__.splitlines()[0].rstrip("."))
    parser.add_argument("--agents", nargs="*", default=[], help="[LABEL=]SPEC, SPEC as --policy")
    parser.add_argument("--runs", nargs="*", type=Path, default=[], help="finished eval folders")
    parser.add_argument(
        "--scenarios",
        nargs="+",
        default=["none", "mild", "heavy"],
        choices=sorted(mooring_gym.SCENARIOS),
    )
    parser.add_argument("--episodes", type=cli.positive_int, default=30)
    parser.add_argument("--seed", type=cli.non_negative_int, default=0)
    parser.add_argument("--actuators", default="paper", choices=["paper", "realistic"])
    parser.add_argument("--vessel", default="loaded", choices=["loaded", "ballast"])
    parser.add_argument("--workers", type=cli.positive_int, default=1)
    parser.add_argument("--out", type=Path, default=Path("runs/compare"))
    parser.add_argument("--overwrite", action="store_true", help="replace an existing comparison")
    parser.add_argument(
        "--resume", action="store_true", help="keep the agents' finished episodes in --out"
    )
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    args = parser.parse_args(argv)

    def plan() -> str:
        try:
            planned, _ = plan_comparison(args.agents, args.runs)
        except ValueError as exc:
            raise cli.UsageError(str(exc)) from None
        if not args.no_figures:
            cli.require_extra("matplotlib", "the figures", "pass --no-figures")
        cli.check_workers(args.workers)
        mode = cli.prepare_out(args.out, overwrite=args.overwrite, resume=args.resume)
        for label, policy in planned if mode == "resume" else []:
            folder = args.out / label
            config = EvalConfig(
                policy=policy,
                scenarios=tuple(args.scenarios),
                episodes=args.episodes,
                seed=args.seed,
                actuators=args.actuators,
                vessel=args.vessel,
            )
            if folder.is_dir():
                try:
                    finished_records(folder, config)  # the same settings, or refused now
                except ValueError as exc:
                    raise cli.UsageError(f"{label}: {exc}") from None
        return mode

    mode = cli.run(prog, plan)
    with cli.writing(args.out, mode, overwrite=args.overwrite, resume=args.resume):
        rows = compare(
            args.out,
            agents=args.agents,
            runs=args.runs,
            scenarios=tuple(args.scenarios),
            episodes=args.episodes,
            seed=args.seed,
            workers=args.workers,
            figures=not args.no_figures,
            actuators=args.actuators,
            vessel=args.vessel,
            resume=mode == "resume",
        )
    print((args.out / "report.md").read_text())
    print(
        f"wrote {args.out}/report.md, comparison.json, comparison.csv"
        + ("" if args.no_figures else ", trajectories.png, success.png")
    )
    return rows


if __name__ == "__main__":
    main()
