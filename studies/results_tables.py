"""The tables of the README and docs/, generated from the result files under ``results/``.

    python -m studies.results_tables           # rewrite the tables in README.md and docs/
    python -m studies.results_tables --check   # exit 1 if any table differs from its files

A table stands between ``<!-- table: NAME -->`` and ``<!-- /table -->``; NAME is a key of
:data:`TABLES`. A number quoted in the prose is a link to its file, with the JSON path of the
value as the link's title: ``[528k](results/bench_vector.json "native.3.env_steps_per_s")`` (or a
training record of a shipped model under ``examples/models/``);
:func:`quoted_numbers` finds them and the tests check each against its file. So every number of
the docs comes from a file a user can reload, and a rerun that moves one shows up as a failing
test until the docs are regenerated.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from baselines.common.files import write_text
from baselines.running.report import PAPER_TABLE3

__all__ = ["TABLES", "lookup", "quoted_numbers", "render", "value_matches"]

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"(<!-- table: ([\w.-]+) -->\n)(.*?)(<!-- /table -->)", re.S)
QUOTED = re.compile(
    r"\[([^\]]+)\]\(((?:\.\./)*(?:results|examples/models)/[^ )]+\.json) \"([^\"]+)\"\)"
)


def _load(name: str) -> Any:
    return json.loads((ROOT / "results" / name).read_text())


def _f(value: float | None, digits: int) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def _span(values: list[float | None], digits: int) -> str:
    """min–max of a row's values (one number when they agree at the shown digits)."""
    known = [v for v in values if v is not None]
    if not known:
        return "–"
    low, high = _f(min(known), digits), _f(max(known), digits)
    return low if low == high else f"{low}–{high}"


def paper_protocol() -> str:
    """The paper's Tables 3 and 4, ours beside the paper's, and the realistic thrusters."""
    paper, realistic = _load("nmpc-paper/summary.json"), _load("nmpc-realistic/summary.json")
    scs = list(paper["scenarios"])
    rows = ["| KPI (approach) | " + " | ".join(scs) + " |", "|---|" + "---|" * len(scs)]
    names = (
        ("max_cte_m", "max CTE [m]", 3),
        ("mean_cte_m", "mean CTE [m]", 4),
        ("max_he_deg", "max HE [°]", 3),
        ("mean_he_deg", "mean HE [°]", 3),
    )
    for key, label, digits in names:
        cells = [
            f"{_f(paper['scenarios'][sc][key], digits)} / {_f(PAPER_TABLE3[sc][key], digits)}"
            for sc in scs
        ]
        rows.append(f"| {label} | " + " | ".join(cells) + " |")
    cells = [f"{paper['scenarios'][sc]['successes']} / 30" for sc in scs]
    rows.append("| mooring success (hold) | " + " | ".join(cells) + " |")
    cells = []
    for sc in scs:
        entry = realistic["scenarios"][sc]
        other = {k: v for k, v in entry["outcomes"].items() if k != "moored"}
        detail = ", ".join(f"{v} {k.replace('_', ' ')}" for k, v in sorted(other.items()))
        cells.append(f"{entry['successes']}" + (f" ({detail})" if detail else ""))
    rows.append("| **realistic thrusters**: success | " + " | ".join(cells) + " |")
    cells = [str(realistic["scenarios"][sc]["holding_feasible"]) for sc in scs]
    rows.append("| realistic: holdable at all (static force balance) | " + " | ".join(cells) + " |")
    t = paper["decision_time_ms"]
    episodes = sum(paper["scenarios"][sc]["episodes"] for sc in scs)
    rows += [
        "",
        f"Time per control iteration (pooled over the {episodes} episodes): "
        f"{_f(t['median'], 1)} ms median, {_f(t['p95'], 1)} ms p95, largest single call "
        f"{_f(t['max'], 0)} ms; the paper reports 690 ms mean (MATLAB). Wall time of the run: "
        f"{_f(paper['wall_time_s'], 0)} s.",
    ]
    return "\n".join(rows) + "\n"


def horizon() -> str:
    """The horizon study: KPIs and solve time against N_p."""
    rows = [
        "| N_p | mean CTE [m] | max CTE [m] | mean HE [°] | max HE [°] | solve median / p95 [ms] |",
        "|---|---|---|---|---|---|",
    ]
    for n in (10, 20, 30, 40):
        e = _load(f"horizon/summary_N{n}.json")["scenarios"]["heavy"]
        t = e["decision_time_ms"]
        rows.append(
            f"| {n} | {_f(e['mean_cte_m'], 4)} | {_f(e['max_cte_m'], 3)} | "
            f"{_f(e['mean_he_deg'], 3)} | {_f(e['max_he_deg'], 2)} | "
            f"{_f(t['median'], 1)} / {_f(t['p95'], 1)} |"
        )
    return "\n".join(rows) + "\n"


def comparison() -> str:
    """The agents against the NMPC: one row per agent, ranges over the scenarios."""
    data = _load("compare/comparison.json")["rows"]
    agents = list(dict.fromkeys(r["agent"] for r in data))
    rows = [
        "| agent | MS none / mild / heavy | mean CTE [m] | max CTE [m] | mean HE [°] | "
        "to berth [s] | peak speed [m/s] | impulse to berth [MN·s] | mean Δu | decision [ms] |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for agent in agents:
        rs = [r for r in data if r["agent"] == agent]
        ms = " / ".join(f"{r['successes']}" for r in rs)
        arrived = [r for r in rs if r["arrived"]]
        rows.append(
            f"| {agent} | {ms} | {_span([r['mean_abs_cte_m'] for r in rs], 3)} | "
            f"{_span([r['max_abs_cte_m'] for r in rs], 2)} | "
            f"{_span([r['mean_abs_he_deg'] for r in rs], 2)} | "
            f"{_span([r['time_to_berth_s'] for r in arrived], 0) if arrived else 'never arrived'}"
            f" | {max(r['peak_speed_mps'] for r in rs):.1f} | "
            f"{_span([r['thrust_impulse_to_berth_MNs'] for r in arrived], 1)} | "
            f"{_span([r['input_change'] for r in rs], 3)} | "
            f"{_span([r['decision_ms_median'] for r in rs], 2)} |"
        )
    return "\n".join(rows) + "\n"


def bench_nmpc() -> str:
    """Solve time per solver configuration."""
    data = _load("bench_nmpc.json")
    rows = [
        "| configuration | median / p95 / max [ms] | iterations median (max) | build [s] |",
        "|---|---|---|---|",
    ]
    for r in data["results"]:
        t, it = r["solve_ms"], r["iterations"]
        rows.append(
            f"| {r['config']} | {_f(t['median'], 1)} / {_f(t['p95'], 1)} / {_f(t['max'], 0)} | "
            f"{it['median']:g} ({it['max']}) | {_f(r['build_s'], 1)} |"
        )
    cart = data.get("cartpole_steps_per_s")
    if cart is not None:
        rows += ["", f"CartPole-v1 in the same process: {cart / 1e3:.0f}k steps/s."]
    return "\n".join(rows) + "\n"


def bench_vector() -> str:
    """Vector throughput per batch size, with the paired ratio to CartPole."""
    data = _load("bench_vector.json")
    rows = [
        "| | env-steps/s (median) | best run | × CartPole (paired, median) |",
        "|---|---|---|---|",
    ]

    def row(label: str, r: dict[str, Any]) -> str:
        best = r.get("best_env_steps_per_s")
        ratio = r.get("over_cartpole")
        return (
            f"| {label} | {r['env_steps_per_s'] / 1e3:.1f}k | "
            f"{'' if best is None else f'{best / 1e3:.1f}k'} | "
            f"{'' if ratio is None else f'{ratio:.2f}'} |"
        )

    rows += [row(f"native N = {r['num_envs']}", r) for r in data["native"]]
    rows.append(row("native N = 1024, zero thrust", data["native_1024_zero_thrust"]))
    if "native_1024_lean_info" in data:
        rows.append(row('native N = 1024, `info="lean"`', data["native_1024_lean_info"]))
    if "native_1024_realistic_plant" in data:
        rows.append(
            row('native N = 1024, `plant="realistic"`', data["native_1024_realistic_plant"])
        )
    for key in ("sync_16", "sync_1024", "async_16", "sb3_adapter_256"):
        name, n = key.rsplit("_", 1)
        rows.append(row(f"`{name.replace('_', ' ')}` N = {n}", data[key]))
    text = "\n".join(rows) + "\n"
    if data.get("realistic_over_paper_at_1024") is not None:
        target = data["targets"]["realistic_over_paper_at_1024"]
        text += (
            f"\nRealistic plant over paper plant at N = 1024: "
            f"{data['realistic_over_paper_at_1024']:.2f} (target ≥ {target}).\n"
        )
    return text


def bench_env() -> str:
    """Single-env throughput against CartPole in the same process."""
    d = _load("bench_env.json")
    c = d["cartpole_steps_per_s"]
    rows = [
        f"| | steps/s (median of {d['repeats']}) | min | max | × CartPole (median) |",
        "|---|---|---|---|---|",
    ]
    for label, key, ratio in (
        ("full `info`", "inline_mooring_steps_per_s", "ratio_to_cartpole"),
        ('`info="lean"`', "inline_mooring_lean_info_steps_per_s", "lean_info_ratio_to_cartpole"),
        (
            '`plant="realistic"`, full `info`',
            "realistic_plant_steps_per_s",
            "realistic_plant_ratio_to_cartpole",
        ),
    ):
        if key not in d:
            continue
        s = d[key]
        rows.append(
            f"| InlineMooring-v0 ({d['scenario']}, random actions), {label} | "
            f"{s['median'] / 1e3:.1f}k | {s['min'] / 1e3:.1f}k | {s['max'] / 1e3:.1f}k | "
            f"{d[ratio]:.3f} |"
        )
    rows.append(
        f"| CartPole-v1, same process | {c['median'] / 1e3:.0f}k | {c['min'] / 1e3:.0f}k | "
        f"{c['max'] / 1e3:.0f}k | 1 |"
    )
    text = "\n".join(rows) + f"\n\nTarget: {d['target_ratio_to_cartpole']} × CartPole.\n"
    if "realistic_plant_over_paper_plant" in d:
        text += (
            f"Realistic plant over paper plant (median of the paired repeats): "
            f"{d['realistic_plant_over_paper_plant']:.2f} (target ≥ "
            f"{d['target_realistic_over_paper']}).\n"
        )
    return text


def sweep_actuators() -> str:
    """The example sweep: successes, tracking and decision time per cell and scenario."""
    data = _load("sweep-actuators/sweep.json")
    rows = [
        "| policy | thrusters | scenario | moored | mean CTE [m] | max CTE [m] | decision [ms] |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in data["rows"]:
        rows.append(
            f"| {r['policy']} | {r['actuators']} | {r['scenario']} | "
            f"{r['successes']} / {r['episodes']} | {r['mean_cte_m']:.3f} | {r['max_cte_m']:.2f} | "
            f"{r['decision_median_ms']:.2f} |"
        )
    return "\n".join(rows) + "\n"


def _protocol(folder: str, axes: tuple[tuple[str, str], ...], model: bool) -> str:
    """The paper protocol per cell of the sweep in ``folder``: one row per cell.

    ``axes``: (column title, the sweep's label key) of the columns that name a cell; ``model``
    adds the NMPC's prediction model.
    """
    # The cells and their axis labels as the sweep wrote them (one row per cell and scenario).
    cells = {r["cell"]: r for r in _load(f"{folder}/sweep.json")["rows"]}
    titles = [title for title, _ in axes] + (["NMPC predicts with"] if model else [])
    rows = [
        "| " + " | ".join(titles) + " | moored none / mild / heavy | "
        "mean CTE [m] none / mild / heavy | worst max CTE [m] | other outcomes | "
        "decision [ms] |",
        "|" + "---|" * (len(titles) + 5),
    ]
    for cell, labels in cells.items():
        summary = _load(f"{folder}/{cell}/summary.json")
        names = [str(labels[key]) for _, key in axes]
        if model:
            names.append(summary["config"]["nmpc"].get("prediction_model", "paper"))
        results = list(summary["scenarios"].values())
        moored = " / ".join(str(s["successes"]) for s in results)
        cte = " / ".join(_f(s["mean_cte_m"], 3) for s in results)
        worst = max(
            (s["worst_max_cte_m"] for s in results if s["worst_max_cte_m"] is not None),
            default=None,
        )
        others: dict[str, int] = {}
        for s in results:
            for outcome, count in s["outcomes"].items():
                if outcome != "moored":
                    others[outcome] = others.get(outcome, 0) + count
        other = ", ".join(f"{k} {v}" for k, v in sorted(others.items())) or "–"
        decision = max(s["decision_time_ms"]["median"] for s in results)
        rows.append(
            f"| {' | '.join(names)} | {moored} | {cte} | {_f(worst, 2)} | {other} | "
            f"{decision:.1f} |"
        )
    return "\n".join(rows) + "\n"


def plant_protocol() -> str:
    """The paper protocol per plant effect, thrusters and NMPC model (results/sweep-plant)."""
    return _protocol("sweep-plant", (("thrusters", "actuators"), ("plant", "plant")), True)


def gusts_sensors_protocol() -> str:
    """The paper protocol with gusts and sensors, per thrusters (results/sweep-gusts-sensors)."""
    axes = (("thrusters", "actuators"), ("gusts", "gusts"), ("sensors", "sensors"))
    return _protocol("sweep-gusts-sensors", axes, False)


def all_effects_protocol() -> str:
    """The paper protocol on every effect together, per thrusters and sensors."""
    axes = (
        ("thrusters", "actuators"),
        ("plant", "plant"),
        ("gusts", "gusts"),
        ("sensors", "sensors"),
    )
    return _protocol("sweep-all-effects", axes, False)


def randomisation_protocol() -> str:
    """The paper protocol with the vessel drawn per episode, per plant and NMPC model."""
    return _protocol("sweep-randomisation", (("plant", "plant"),), True)


def robustness_targets() -> str:
    """The estimator issue's target cells: the NMPC with the EKF per effect bundle."""
    return _protocol(
        "robustness-targets", (("effects", "effects"), ("NMPC settings", "nmpc")), False
    )


def manoeuvres() -> str:
    """The standard manoeuvres per vessel and depth against IMO's criteria (results/manoeuvres)."""
    realistic = _load("manoeuvres/manoeuvres.json")["vessels"]
    paper = _load("manoeuvres-paper-plant/manoeuvres.json")["vessels"]
    columns = []  # (title, speed-power curve, trials)
    for name, vessel in realistic.items():
        for where, trials in vessel["trials"].items():
            depth = "deep" if where == "deep" else f"h = {trials['water_depth_m']:g} m"
            columns.append((f"{name}, {depth}", vessel["speed_power"][where], trials))
    for name, vessel in paper.items():
        columns.append((f"paper plant, {name}", vessel["speed_power"]["deep"],
                        vessel["trials"]["deep"]))  # fmt: skip

    def row(title: str, criterion: str, cell: Callable[[dict, dict], str]) -> str:
        return f"| {title} | {criterion} | " + " | ".join(cell(c, t) for _, c, t in columns) + " |"

    def limited(value: float, limit: float, digits: int) -> str:
        return f"{value:.{digits}f}" + ("" if value <= limit else " ✗")

    def froude(curve: dict, trials: dict) -> str:
        return _f(curve["depth_froude_number"], 2)

    lines = [
        "| trial | IMO MSC.137(76) | " + " | ".join(t for t, _, _ in columns) + " |",
        "|---|---|" + "---|" * len(columns),
        row("top speed at full throttle [m/s]", "–",
            lambda c, t: f"{c['top_speed_m_s']:.2f} ({c['top_speed_km_h']:.1f} km/h)"),
        row("brake power there [kW]", "–", lambda c, t: _f(c["points"][-1]["brake_power_kW"], 0)),
        row("depth Froude number u/√(g h) there", "–", froude),
        row("test speed [m/s]", "90 % of the speed at 85 % power",
            lambda c, t: f"{t['test_speed_m_s']:.2f}"),
        row("turning: advance [L]", "≤ 4.5",
            lambda c, t: limited(t["turning_circle"]["advance_L"], 4.5, 2)),
        row("turning: tactical diameter [L]", "≤ 5",
            lambda c, t: limited(t["turning_circle"]["tactical_diameter_L"], 5.0, 2)),
        row("turning: speed lost in the turn", "–",
            lambda c, t: f"{100 * t['turning_circle']['speed_loss']:.0f} %"),
        row("initial turning: track to 10° [L]", "≤ 2.5",
            lambda c, t: limited(t["initial_turning"]["track_L"], 2.5, 2)),
        row("10°/10° zig-zag: 1st overshoot [°]", "≤ 5 + L/(2V)",
            lambda c, t: limited(t["zigzag_10"]["first_overshoot_deg"],
                                 t["imo_criteria"]["zigzag_10_first_deg"], 1)),
        row("10°/10° zig-zag: 2nd overshoot [°]", "≤ 17.5 + 0.75 L/V",
            lambda c, t: limited(t["zigzag_10"]["second_overshoot_deg"],
                                 t["imo_criteria"]["zigzag_10_second_deg"], 1)),
        row("20°/20° zig-zag: 1st overshoot [°]", "≤ 25",
            lambda c, t: limited(t["zigzag_20"]["first_overshoot_deg"], 25.0, 1)),
        row("crash stop, full astern: track reach [L]", "≤ 15",
            lambda c, t: limited(t["crash_stop"]["reverse"]["track_reach_L"], 15.0, 2)),
        row("crash stop, full astern: time [s]", "–",
            lambda c, t: f"{t['crash_stop']['reverse']['time_to_stop_s']:.0f}"),
        row("crash stop, azimuth turned 180°: track reach [L]", "≤ 15",
            lambda c, t: limited(t["crash_stop"]["azimuth"]["track_reach_L"], 15.0, 2)),
        row("ES-TRIN stop from 13 km/h: track [m]", "–",
            lambda c, t: f"{t['es_trin_stop']['track_reach_m']:.0f}"
            + (f" (from {t['es_trin_stop']['approach_speed_m_s']:.2f} m/s)"
               if t["es_trin_stop"]["approach_speed_m_s"] < 13.0 / 3.6 - 1e-9 else "")),
        row("drift in a 20 m/s beam wind, no thrust: speed after 15 min [m/s]", "–",
            lambda c, t: f"{t['drift'][1]['drift_speed_m_s']:.2f}"),
        row("… and heading turned by the wind [°]", "–",
            lambda c, t: f"{t['drift'][1]['heading_change_deg']:.0f}"),
        row("strongest beam current held at rest [m/s]", "–",
            lambda c, t: f"{t['holding']['beam_current_m_s']:.2f}"),
        row("strongest beam wind held at rest [m/s]", "–",
            lambda c, t: f"{t['holding']['beam_wind_m_s']:.1f}"),
    ]  # fmt: skip
    return "\n".join(lines) + "\n"


def sensitivity() -> str:
    """Which assumptions matter: each [A] number's effect, ranked (results/sensitivity)."""
    data = _load("sensitivity/sensitivity.json")

    def value(v: Any) -> str:
        return "–" if v is None else (f"{v:g}" if isinstance(v, float) else str(v))

    lines = [
        "| assumption | low / baseline / high | moored low / baseline / high | "
        "mean \\|CTE\\| [m] low / baseline / high | Δ moored | Δ mean \\|CTE\\| [m] |",
        "|---|---|---|---|---|---|",
    ]
    for r in data["rows"]:
        moored = " / ".join("–" if r[k] is None else str(r[k]) for k in
                            ("moored_low", "moored_baseline", "moored_high"))  # fmt: skip
        cte = " / ".join(_f(r[k], 3) for k in
                         ("mean_cte_low_m", "mean_cte_baseline_m", "mean_cte_high_m"))  # fmt: skip
        lines.append(
            f"| {r['assumption']} | {value(r['low'])} / {value(r['baseline_value'])} / "
            f"{value(r['high'])} | {moored} (of {r['episodes']}) | {cte} | "
            f"{r['success_effect']} | {r['cte_effect_m']:.3f} |"
        )
    return "\n".join(lines) + "\n"


def robustness_study(actuators: str) -> Callable[[], str]:
    """The robustness study for one thruster set: per effect, each controller's moorings."""

    def table() -> str:
        from studies.robustness import CONTROLLER_NAMES  # the study's names (heavy imports)

        data = _load("robustness/robustness.json")["rows"]
        rows = [r for r in data if r["actuators"] == actuators]
        spec = _load("robustness/sweep_spec.json")["spec"]
        order = list(spec["effects"])  # the spec's order, of the effects and of the scenarios
        scenarios = list(spec["scenarios"])
        found_effects = {r["effects"] for r in rows}
        effects = [e for e in order if e in found_effects]
        found = {f"{r['policy']} {r['nmpc']}" for r in rows}
        controllers = [c for c in CONTROLLER_NAMES if c in found]
        bound = any(r.get("holdable", "") != "" for r in rows)
        names = [CONTROLLER_NAMES[c] for c in controllers] + (["holdable (bound)"] if bound else [])
        lines = ["| effects | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
        for effect in effects:
            cells = []
            for controller in controllers:
                sel = [
                    r
                    for r in rows
                    if r["effects"] == effect and f"{r['policy']} {r['nmpc']}" == controller
                ]
                if not sel:
                    cells.append("–")
                    continue
                sel.sort(key=lambda r: scenarios.index(r["scenario"]))
                moored = "/".join(str(r["successes"]) for r in sel)
                cte = [r["mean_abs_cte_m"] for r in sel if r["mean_abs_cte_m"] not in (None, "")]
                mean = sum(cte) / len(cte) if cte else None
                cells.append(f"{moored} · {_f(mean, 3)} m")
            if bound:
                # The bound is the episode's (its disturbance and world), not the controller's:
                # any cell of this effect that has it gives the same ceiling.
                counts = {
                    r["scenario"]: r["holdable"]
                    for r in rows
                    if r["effects"] == effect and r.get("holdable", "") != ""
                }
                held = [str(counts[sc]) for sc in scenarios if sc in counts]
                cells.append("/".join(held) if len(held) == len(scenarios) else "–")
            lines.append(f"| {effect} | " + " | ".join(cells) + " |")
        return "\n".join(lines) + "\n"

    table.__doc__ = f"The robustness study with the {actuators} thrusters."
    return table


def _ablation(name: str) -> Callable[[], str]:
    def table() -> str:
        data = _load(name)
        throughput = all("steps_per_s" in v for v in data["variants"].values())
        ending = all("protocol_episode" in r for r in data["runs"])
        rows = [
            "| variant | training success (seed " + ", ".join(map(str, data["seeds"])) + ") | "
            "protocol success |"
            + (" env steps/s |" if throughput else "")
            + (
                " final model from w_0: outcome, distance short of the berth, peak speed |"
                if ending
                else ""
            ),
            "|---|---|---|" + ("---|" if throughput else "") + ("---|" if ending else ""),
        ]
        for variant, v in data["variants"].items():
            runs = [r for r in data["runs"] if r["variant"] == variant] if ending else []
            end = " / ".join(
                f"{e['outcome'].replace('_', ' ')}, {e['remaining_distance_m']:.0f} m, "
                f"{e['peak_speed_mps']:.1f} m/s"
                for e in (r["protocol_episode"] for r in runs)
            )
            train = " / ".join(
                "–" if x is None else f"{x:.0%}" for x in v["train_success_rate_last_100"]
            )
            best = " / ".join(f"{x:.0%}" for x in v["best_eval_success_rate"])
            speed = " / ".join(f"{x:.0f}" for x in v["steps_per_s"]) if throughput else ""
            rows.append(
                f"| {variant} | {train} | {best} |"
                + (f" {speed} |" if throughput else "")
                + (f" {end} |" if ending else "")
            )
        return "\n".join(rows) + "\n"

    table.__doc__ = f"The learning-aid ablation of {name}."
    return table


def _benchmark(folder: str) -> Callable[[], str]:
    def table() -> str:
        from baselines.learning.benchmark import (
            benchmark_table,  # the report's own table (heavy imports)
        )

        return benchmark_table(_load(f"{folder}/benchmark.json")) + "\n"

    table.__doc__ = f"The learning benchmark of results/{folder}, with its 95 % intervals."
    return table


def distilled_seeds() -> str:
    """The fourth distillation's recipe over its seeds: protocol, validation and labelling cost."""
    from baselines.learning.distill import read_run  # heavy imports, for this table only

    base = ROOT / "results" / "distilled-fourth"
    folders = [base, *sorted(base.glob("seed_*"), key=lambda f: int(f.name.split("_")[1]))]
    rows = [
        "| seed | protocol none / mild / heavy | heavy mean \\|CTE\\| [m] | mild / heavy, seeds "
        "100–129 | heavy, 130–189 | heavy validation, of 90 | states labelled | labelling + "
        "fitting [s] |",
        "|---|---|---|---|---|---|---|---|",
    ]

    def scores(name: str) -> tuple[list[int], float, str, int, int]:
        """Protocol successes, its heavy mean |CTE|, the validation cells, heavy of 90."""
        protocol = _load(f"{name}/evaluation/summary.json")["scenarios"]
        validation = _load(f"{name}/validation/summary.json")["scenarios"]
        heavy = _load(f"{name}/validation-heavy-130/summary.json")["scenarios"]["heavy"]
        moored = [protocol[sc]["successes"] for sc in ("none", "mild", "heavy")]
        held = validation["heavy"]["successes"] + heavy["successes"]
        cells = f"{validation['mild']['successes']} / {validation['heavy']['successes']}"
        return moored, protocol["heavy"]["mean_cte_m"], cells, heavy["successes"], held

    totals, ctes = [0, 0, 0, 0], []
    for folder in folders:
        run = read_run(folder)  # its seed, labelled states and wall time, as the benchmark's
        if run is None:
            raise ValueError(f"{folder}: not a distillation run")
        moored, cte, cells, heavy, held = scores(folder.relative_to(ROOT / "results").as_posix())
        totals = [t + m for t, m in zip(totals, [*moored, held], strict=True)]
        ctes.append(cte)
        rows.append(
            f"| {run.seed}{' (shipped)' if folder == base else ''} | "
            + " / ".join(map(str, moored))
            + f" | {_f(cte, 3)} | {cells} | {heavy} | {held} | "
            f"{run.labelled_states} | {run.wall_time_s:.0f} |"
        )
    n = len(folders)
    rows.append(
        f"| all {n}, of {30 * n} per scenario | "
        + " / ".join(map(str, totals[:3]))
        + f" | {_f(sum(ctes) / n, 3)} (mean) | | | {totals[3]} of {90 * n} | | |"
    )
    if (base / "ensemble.npz").is_file():  # the seeds' learners as one policy
        with np.load(base / "ensemble.npz", allow_pickle=False) as data:
            members = len(data["sources"])
        moored, cte, cells, heavy, held = scores("distilled-fourth/ensemble")
        rows.append(
            f"| ensemble of {members} | " + " / ".join(map(str, moored)) + f" | {_f(cte, 3)} | "
            f"{cells} | {heavy} | {held} | | |"
        )
    return "\n".join(rows) + "\n"


TABLES: dict[str, Callable[[], str]] = {
    "paper-protocol": paper_protocol,
    "horizon": horizon,
    "comparison": comparison,
    "bench-nmpc": bench_nmpc,
    "bench-vector": bench_vector,
    "bench-env": bench_env,
    "sweep-actuators": sweep_actuators,
    "plant-protocol": plant_protocol,
    "gusts-sensors-protocol": gusts_sensors_protocol,
    "all-effects-protocol": all_effects_protocol,
    "randomisation-protocol": randomisation_protocol,
    "robustness-targets": robustness_targets,
    "manoeuvres": manoeuvres,
    "sensitivity": sensitivity,
    "robustness-paper": robustness_study("paper"),
    "robustness-realistic": robustness_study("realistic"),
    "ablation-1.5M": _ablation("ablation_1.5M.json"),
    "ablation-3M": _ablation("ablation_3M.json"),
    "ablation-sac-250k": _ablation("ablation-sac-250k/ablation.json"),
    "ablation-sac-1M": _ablation("ablation-sac-1M/ablation.json"),
    "benchmark-paper-8M": _benchmark("benchmark-paper-8M"),
    "benchmark-realistic-8M": _benchmark("benchmark-realistic-8M"),
    "distilled-seeds": distilled_seeds,
}
"""Generated tables by block name."""


def render(text: str) -> str:
    """``text`` with every table block regenerated from its files."""

    def fill(match: re.Match[str]) -> str:
        name = match.group(2)
        if name not in TABLES:
            raise ValueError(f"unknown table {name!r}; known: {sorted(TABLES)}")
        return match.group(1) + TABLES[name]() + match.group(4)

    return BLOCK.sub(fill, text)


def lookup(data: Any, path: str) -> Any:
    """The value at a dotted JSON path (list indices as numbers, ``[key]`` for keys with dots)."""
    for part in re.findall(r"\[([^\]]+)\]|([^.\[\]]+)", path):
        key = part[0] or part[1]
        data = data[int(key)] if isinstance(data, list) else data[key]
    return data


def quoted_numbers(text: str) -> list[tuple[str, str, str]]:
    """(shown text, results file, JSON path) of every number quoted as a link to its file."""
    return [(m.group(1), m.group(2), m.group(3)) for m in QUOTED.finditer(text)]


_SHOWN = re.compile(r"^[^\d−-]*([−-]?\d[\d,]*(?:\.\d+)?)\s*(k|M|%|×)?")


def value_matches(shown: str, value: Any) -> bool:
    """Whether ``shown`` (e.g. "528k", "3.1", "100 %") is ``value`` rounded as it is shown."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        return False
    match = _SHOWN.match(shown.replace("\u202f", " "))
    if not match:
        return False
    number, suffix = match.group(1).replace("−", "-").replace(",", ""), match.group(2)
    scale = {"k": 1e3, "M": 1e6, "%": 0.01}.get(suffix or "", 1.0)
    decimals = len(number.split(".")[1]) if "." in number else 0
    return round(value / scale, decimals) == float(number)


def documents() -> list[Path]:
    """The README and the docs/ pages."""
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def main(argv: list[str] | None = None) -> int:
    """Rewrite (or ``--check``) the generated tables of the README and docs/."""
    parser = argparse.ArgumentParser(prog="python -m studies.results_tables")
    parser.add_argument("--check", action="store_true", help="only report stale tables")
    args = parser.parse_args(argv)
    stale = []
    for path in documents():
        text = path.read_text()
        new = render(text)
        if new != text:
            stale.append(path)
            if not args.check:
                write_text(path, new)
    for path in stale:
        print(f"{'stale' if args.check else 'rewrote'}: {path.relative_to(ROOT)}")
    return 1 if args.check and stale else 0


if __name__ == "__main__":
    sys.exit(main())
