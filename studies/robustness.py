"""The robustness study's figures from a sweep folder: per cell and scenario, what the report needs.

    python -m studies.robustness runs/robustness --out results/robustness [--merge]
                                   [--no-figures]

Reads each cell of a finished (or partly finished) sweep run with its trajectories (the study's
spec, ``examples/sweeps/robustness.yaml``, or any sweep) and writes ``robustness.json`` and
``robustness.csv``: one row per cell and scenario with the cell's labels, mooring success, mean
and max |CTE| and |HE|, the thrust impulse (``baselines.running.compare``'s definitions), quay
contacts,
solver failures, the median decision time and the hold-phase margins of eq. (21):

* ``reach_margin_m``: the episode's least r_max − max(‖A_k − A_bollard‖, ‖B_k − B_bollard‖) over
  its hold phase, mean over the episodes that reached the hold [m] (< 0: a hook out of reach);
* ``safety_margin_m``: the least min(‖A_k − A_quay‖, ‖B_k − B_quay‖) − s_safety, likewise [m]
  (< 0: a hook inside the safety distance).

``--merge`` keeps the rows already in ``--out`` for cells the folder does not have (a study run
part by part with the sweep's ``--select``). With figures: ``robustness.png``, mooring success
and mean |CTE| per effect (or plant) and controller, one column per thruster set, with a legend
and a caption.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from baselines.common import cli
from baselines.common.files import plain, provenance, write_csv, write_json
from baselines.running.compare import run_rows
from baselines.running.plots import load_trajectory
from mooring_gym import SCENARIOS
from mooring_gym.berth import DEFAULT_PORT, MooringCriterion, mooring_success
from mooring_gym.ops import ARRAY

__all__ = ["COLUMNS", "CONTROLLER_NAMES", "hold_margins", "main", "study_rows"]

CONTROLLER_NAMES = {
    "nmpc default": "NMPC, truth",
    "nmpc estimator=ekf": "NMPC + EKF",
    "nmpc estimator=ekf,prediction_model=plant": "NMPC + EKF, plant model",
    "nmpc preset=realistic": "NMPC, realistic preset",
    "pd default": "PD",
    "ppo default": "PPO (heavy)",
}
"""The study's controllers (``"<policy> <nmpc label>"``) and their names in its table and figure
(another sweep's controllers keep their labels)."""

COLUMNS = (
    "cell",
    "policy",
    "nmpc",
    "actuators",
    "effects",
    "plant",
    "gusts",
    "sensors",
    "scenario",
    "episodes",
    "successes",
    "holdable",
    "success_rate",
    "time_to_berth_s",
    "mean_abs_cte_m",
    "max_abs_cte_m",
    "mean_abs_he_deg",
    "max_abs_he_deg",
    "reach_margin_m",
    "safety_margin_m",
    "held_episodes",
    "thrust_impulse_MNs",
    "quay_contacts",
    "solver_failures",
    "decision_ms_median",
)
"""The columns of ``robustness.csv``."""


def hold_margins(
    trajectory: dict[str, np.ndarray], criterion: MooringCriterion | None = None
) -> tuple[float, float] | None:
    """(reach margin, safety margin) [m] of one trajectory's hold phase, None without one."""
    criterion = MooringCriterion() if criterion is None else criterion
    hold = trajectory["phase"] == "hold"
    if not hold.any():
        return None
    x, y, psi = (trajectory[k][hold] for k in ("x_m", "y_m", "psi_rad"))
    _, (reach_a, reach_b, gap_a, gap_b) = mooring_success(DEFAULT_PORT, criterion, x, y, psi, ARRAY)
    reach = criterion.reach - np.maximum(reach_a, reach_b)
    safety = np.minimum(gap_a, gap_b) - criterion.safety_distance
    return float(reach.min()), float(safety.min())


def study_rows(out: Path) -> list[dict[str, Any]]:
    """One row per cell and scenario of the sweep folder ``out`` (cells without records skipped)."""
    rows = []
    for cell in sorted(p for p in out.iterdir() if (p / "summary.json").exists()):
        summary = json.loads((cell / "summary.json").read_text())
        labels = _labels(out, cell.name)
        for base in run_rows(cell.name, cell):
            scenario = base["scenario"]
            margins = [
                hold_margins(load_trajectory(t))
                for t in sorted((cell / "trajectories").glob(f"{scenario}_*.csv"))
            ]
            held = [m for m in margins if m is not None]
            s = summary["scenarios"][scenario]
            rows.append(
                {
                    "cell": cell.name,
                    **{k: base[k] for k in base if k in COLUMNS},
                    **labels,  # the sweep's labels (a policy's label, not its spec)
                    "reach_margin_m": float(np.mean([m[0] for m in held])) if held else None,
                    "safety_margin_m": float(np.mean([m[1] for m in held])) if held else None,
                    "held_episodes": len(held),
                    "solver_failures": s["solver_failures"],
                    # The hold bound's ceiling (runs made before it have none: "").
                    "holdable": s.get("holdable", ""),
                }
            )
    return [{c: r.get(c, "") for c in COLUMNS} for r in rows]


def _labels(out: Path, cell: str) -> dict[str, str]:
    """The cell's axis labels from the sweep's table (effects, plant, gusts, sensors, NMPC)."""
    table = out / "sweep.json"
    if table.exists():
        for row in json.loads(table.read_text())["rows"]:
            if row["cell"] == cell:
                keys = ("policy", "nmpc", "actuators", "effects", "plant", "gusts", "sensors")
                return {k: str(row.get(k, "")) for k in keys}
    # An unfinished sweep has no table yet: the name's parts and the cell's own settings, the
    # NMPC's labelled as the sweep labels them.
    parts = cell.split("__")
    config = json.loads((out / cell / "run.json").read_text())["config"]
    nmpc = ",".join(f"{k}={v}" for k, v in sorted(config.get("nmpc", {}).items())) or "default"
    world = {k: str(config.get(k, "")) for k in ("plant", "gusts", "sensors")}
    return {"policy": parts[0], "actuators": parts[1], "effects": parts[2], "nmpc": nmpc, **world}


def plot_study(rows: list[dict[str, Any]], path: Path, order: list[str] | None = None) -> Path:
    """Mooring success and mean |CTE| per effect and controller, a column per thruster set.

    ``order``: the effects (or plants) left to right, e.g. as the spec lists them.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from baselines.running.plots import caption, save_figure

    axis = "effects" if any(r["effects"] for r in rows) else "plant"
    found = list(dict.fromkeys(r[axis] for r in rows))
    worlds = [w for w in (order or []) if w in found] + [w for w in found if w not in (order or [])]
    controllers = list(dict.fromkeys(f"{r['policy']} {r['nmpc']}".strip() for r in rows))
    thrusters = list(dict.fromkeys(r["actuators"] for r in rows))
    fig, axes = plt.subplots(
        2, len(thrusters), figsize=(6 * len(thrusters), 7), squeeze=False, sharey="row"
    )
    width = 0.8 / len(controllers)
    for j, act in enumerate(thrusters):
        for k, ctrl in enumerate(controllers):
            ms, cte = [], []
            for world in worlds:
                sel = [
                    r
                    for r in rows
                    if r["actuators"] == act
                    and r[axis] == world
                    and f"{r['policy']} {r['nmpc']}".strip() == ctrl
                ]
                ms.append(np.mean([r["success_rate"] for r in sel]) if sel else np.nan)
                ctes = [r["mean_abs_cte_m"] for r in sel if r["mean_abs_cte_m"] not in (None, "")]
                cte.append(np.mean(ctes) if ctes else np.nan)
            x = np.arange(len(worlds)) + (k - (len(controllers) - 1) / 2) * width
            name = CONTROLLER_NAMES.get(ctrl, ctrl)
            axes[0][j].bar(x, ms, width, label=name)
            axes[1][j].bar(x, cte, width, label=name)
        titles = ("mooring success", "mean |CTE| [m]")
        for i, (ax, ylabel) in enumerate(zip(axes[:, j], titles, strict=True)):
            ax.set_xticks(range(len(worlds)), worlds, rotation=30, ha="right")
            ax.set_ylabel(ylabel)
            ax.set_title(f"{act} thrusters" if i == 0 else "")
            ax.grid(alpha=0.3, axis="y")
        axes[0][j].set_ylim(0.0, 1.05)
        axes[1][j].set_yscale("log")
    # Above the panels: the bars fill the axes.
    axes[0][0].legend(fontsize=7, ncol=3, loc="lower left", bbox_to_anchor=(0.0, 1.1))
    caption(
        fig,
        f"Mooring success (mean over the scenarios) and mean |CTE| over the approach per {axis} "
        "and controller; one column per thruster set (from robustness.json).",
    )
    return save_figure(fig, path)


def main(argv: list[str] | None = None) -> list[dict[str, Any]]:
    """The command line: the report files of a sweep folder; returns the rows."""
    prog = "python -m studies.robustness"
    parser = cli.parser(prog, "python -m studies.robustness", __doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a sweep folder with its cells' trajectories")
    parser.add_argument("--out", type=Path, required=True, help="folder for the report files")
    parser.add_argument(
        "--merge",
        action="store_true",
        help="keep the rows of --out's robustness.json for cells this sweep folder does not have "
        "(a study run part by part, e.g. with the sweep's --select)",
    )
    parser.add_argument("--no-figures", action="store_true")
    args = parser.parse_args(argv)

    def plan() -> None:
        if not (args.run / "sweep_spec.json").exists():
            raise cli.UsageError(f"{args.run} is not a sweep folder (no sweep_spec.json)")
        if not args.no_figures:
            cli.require_extra("matplotlib", "the figure", "pass --no-figures")

    cli.run(prog, plan)
    rows = study_rows(args.run)
    spec = json.loads((args.run / "sweep_spec.json").read_text())["spec"]
    previous = args.out / "robustness.json"
    if args.merge and previous.is_file():
        cells = {r["cell"] for r in rows}
        kept = [
            {c: r.get(c, "") for c in COLUMNS}  # rows from before a column was added
            for r in json.loads(previous.read_text())["rows"]
            if r["cell"] not in cells
        ]
        # The spec's order, then the scenario registry's (none, mild, heavy) for the kept rows'
        # other scenarios.
        ordered = dict.fromkeys([*spec.get("scenarios", []), *SCENARIOS])
        order = {s: i for i, s in enumerate(ordered)}
        rows = sorted(
            kept + rows,
            key=lambda r: (r["cell"], order.get(r["scenario"], len(order)), r["scenario"]),
        )
    write_json(
        args.out / "robustness.json",
        {"columns": list(COLUMNS), "rows": plain(rows), "provenance": provenance()},
    )
    write_csv(args.out / "robustness.csv", list(COLUMNS), [[r[c] for c in COLUMNS] for r in rows])
    if not args.no_figures and rows:
        plot_study(rows, args.out / "robustness.png", list(spec.get("effects", {})))
    print(f"wrote {args.out}/robustness.json, robustness.csv ({len(rows)} rows)", file=sys.stderr)
    return rows


if __name__ == "__main__":
    main()
