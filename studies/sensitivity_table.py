"""Which assumptions matter: the sensitivity sweep's cells ranked by their effect, as JSON and CSV.

    python -m studies.sensitivity_table runs/sensitivity --out results/sensitivity

Reads the sweep folder of ``examples/sweeps/sensitivity.yaml`` (cells labelled ``baseline``,
``<number>-low``, ``<number>-high`` and ``<choice>-off``) and writes ``sensitivity.json`` and
``sensitivity.csv``: per assumed number, the moorings (every scenario of the spec pooled) and
the mean |CTE| at its low and high value beside the baseline's, and the effect by which the
rows are ranked: the larger change in moorings, then in mean |CTE|. With matplotlib,
``sensitivity.png``: the change of mean |CTE| from the baseline at each end, one bar per number.
Also copies each cell's ``summary.json`` and ``episodes.csv`` and the sweep's tables.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import shutil
import sys
from pathlib import Path
from typing import Any

from baselines.common.files import plain, provenance, write_csv, write_json
from mooring_gym.gusts import STANDARD_GUSTS
from mooring_gym.plant import REALISTIC_PLANT
from mooring_gym.sensors import SENSOR_PRESETS

COLUMNS = (
    "assumption",
    "low",
    "baseline_value",
    "high",
    "moored_low",
    "moored_baseline",
    "moored_high",
    "episodes",
    "mean_cte_low_m",
    "mean_cte_baseline_m",
    "mean_cte_high_m",
    "success_effect",
    "cte_effect_m",
)


def _cells(run: Path) -> dict[str, dict[str, Any]]:
    """Per effects label: moorings, episodes and the episodes' mean |CTE| (all scenarios)."""
    out: dict[str, dict[str, Any]] = {}
    for cell in sorted(p for p in run.iterdir() if (p / "episodes.csv").exists()):
        config = json.loads((cell / "run.json").read_text())
        label = cell.name.split("__")[2]
        with open(cell / "episodes.csv", newline="") as fh:
            rows = list(csv.DictReader(fh))
        ctes = [float(r["mean_cte_m"]) for r in rows if r["mean_cte_m"] not in ("", None)]
        out[label] = {
            "moored": sum(r["outcome"] == "moored" for r in rows),
            "episodes": len(rows),
            "mean_cte_m": sum(ctes) / len(ctes) if ctes else None,
            "config": config,
        }
    return out


def _value(spec_entry: Any, number: str) -> Any:
    """The value a spec entry gives the number ``number`` (its field of plant/gusts/sensors)."""
    for part in ("plant", "gusts", "sensors"):
        value = spec_entry.get(part)
        if isinstance(value, dict):
            if number in value:
                return value[number]
            if number in value.get("hull_form", {}):
                return value["hull_form"][number]
    return None


def rows(run: Path, spec: dict[str, Any]) -> list[dict[str, Any]]:
    """One row per assumption of the spec, ranked by effect (largest first)."""
    cells = _cells(run)
    base = cells.get("baseline")
    if base is None:
        raise SystemExit(f"{run}: no baseline cell")
    effects = spec["effects"]
    names = dict.fromkeys(label.rsplit("-", 1)[0] for label in effects if label != "baseline")
    table = []
    for name in names:
        low = cells.get(f"{name}-low") or cells.get(f"{name}-off")
        high = cells.get(f"{name}-high")
        if low is None and high is None:
            continue  # not run yet
        ends = [c for c in (low, high) if c is not None]
        field = FIELDS.get(name)
        table.append(
            {
                "assumption": name,
                "low": _value(effects.get(f"{name}-low", {}), field) if field else "off",
                "baseline_value": _baseline(field),
                "high": _value(effects.get(f"{name}-high", {}), field) if field else None,
                "moored_low": None if low is None else low["moored"],
                "moored_baseline": base["moored"],
                "moored_high": None if high is None else high["moored"],
                "episodes": base["episodes"],
                "mean_cte_low_m": None if low is None else low["mean_cte_m"],
                "mean_cte_baseline_m": base["mean_cte_m"],
                "mean_cte_high_m": None if high is None else high["mean_cte_m"],
                "success_effect": max(abs(c["moored"] - base["moored"]) for c in ends),
                "cte_effect_m": max(abs(c["mean_cte_m"] - base["mean_cte_m"]) for c in ends),
            }
        )
    table.sort(key=lambda r: (-r["success_effect"], -r["cte_effect_m"]))
    return table


FIELDS = {
    "thrust_lag": "thrust_time_constant",
    "dead_time": "dead_time_steps",
    "bow_half_speed": "bow_half_speed",
    "water_depth": "water_depth",
    "midship_coefficient": "midship_coefficient",
    "waterplane_coefficient": "waterplane_coefficient",
    "lcb": "lcb",
    "current_speed_ratio": "current_speed_ratio",
    "current_direction_sigma": "current_direction_sigma",
    "current_time_constant": "current_time_constant",
    "speed_sigma": "speed_sigma",
    "yaw_rate_sigma": "yaw_rate_sigma",
}
"""The spec's labels and the fields they vary (a model choice switched off has none)."""


def _baseline(field: str | None) -> Any:
    """The field's value in the baseline world (the presets)."""
    if field is None:
        return "on"
    for obj in (REALISTIC_PLANT, REALISTIC_PLANT.hull_form, STANDARD_GUSTS, SENSOR_PRESETS["rtk"]):
        if field in {f.name for f in dataclasses.fields(obj)}:
            return getattr(obj, field)
    return None


def plot(table: list[dict[str, Any]], path: Path) -> None:
    """The change of mean |CTE| at each end of each number, ranked, with a legend and caption."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from baselines.running.plots import caption, save_figure

    names = [r["assumption"] for r in table][::-1]
    base = table[0]["mean_cte_baseline_m"]
    fig, ax = plt.subplots(figsize=(7, 0.35 * len(names) + 1.8))
    for key, color, label in (("mean_cte_low_m", "C0", "low / off"), ("mean_cte_high_m", "C3",
                                                                         "high")):  # fmt: skip
        values = [r[key] for r in table][::-1]
        ax.barh(
            [i + (0.2 if key.endswith("high_m") else -0.2) for i in range(len(names))],
            [0.0 if v is None else v - base for v in values],
            height=0.4,
            color=color,
            label=label,
        )
    ax.set_yticks(range(len(names)), names, fontsize=8)
    ax.axvline(0.0, color="k", lw=0.5)
    ax.set_xlabel(f"mean |CTE| − baseline's {base:.3f} m [m]")
    ax.grid(alpha=0.3, axis="x")
    ax.legend(fontsize=8)
    caption(
        fig,
        "Sensitivity of the NMPC (EKF, plant model) on every effect together: each assumed number "
        "at its low and high plausible value, one at a time; ranked by the change in moorings, "
        "then in mean |CTE| (top: largest).",
    )
    save_figure(fig, path)


def main(argv: list[str] | None = None) -> list[dict[str, Any]]:
    """The command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "run", type=Path, help="the sweep folder of examples/sweeps/sensitivity.yaml"
    )
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--no-figures", action="store_true")
    args = parser.parse_args(argv)
    spec_file = args.run / "sweep_spec.json"
    if not spec_file.exists():
        print(f"{args.run} is not a sweep folder (no sweep_spec.json)", file=sys.stderr)
        raise SystemExit(2)
    spec = json.loads(spec_file.read_text())["spec"]
    table = rows(args.run, spec)
    args.out.mkdir(parents=True, exist_ok=True)
    write_json(
        args.out / "sensitivity.json",
        plain(
            {
                "command": "python -m studies.sensitivity_table " + " ".join(argv or sys.argv[1:]),
                "provenance": provenance(),
                "columns": list(COLUMNS),
                "rows": table,
            }
        ),
    )
    write_csv(args.out / "sensitivity.csv", list(COLUMNS), [[r[c] for c in COLUMNS] for r in table])
    for cell in sorted(p for p in args.run.iterdir() if (p / "summary.json").exists()):
        (args.out / cell.name).mkdir(exist_ok=True)
        for name in ("run.json", "summary.json", "episodes.csv", "report.md"):
            if (cell / name).exists():
                shutil.copyfile(cell / name, args.out / cell.name / name)
    for name in ("sweep.json", "sweep.csv", "sweep.md", "sweep_spec.json"):
        if (args.run / name).exists():
            shutil.copyfile(args.run / name, args.out / name)
    if not args.no_figures and table:
        plot(table, args.out / "sensitivity.png")
    print(
        f"wrote {args.out}/sensitivity.json, sensitivity.csv ({len(table)} rows)", file=sys.stderr
    )
    return table


if __name__ == "__main__":
    main()
