"""Aggregate evaluation episodes into the paper's tables (its Tables 3 and 4) and a report."""

from __future__ import annotations

import math
from collections import Counter
from typing import Any

import numpy as np

__all__ = ["PAPER_TABLE3", "PAPER_TIME_PER_ITERATION_S", "render_report", "summarize"]

PAPER_TABLE3: dict[str, dict[str, float]] = {
    # The paper's Table 3 (approach phase), mean over 30 runs per scenario.
    "none": {
        "max_cte_m": 1.0307,
        "mean_cte_m": 0.1544,
        "max_he_deg": 0.1193,
        "mean_he_deg": 0.0143,
    },
    "mild": {
        "max_cte_m": 1.1549,
        "mean_cte_m": 0.2320,
        "max_he_deg": 0.1281,
        "mean_he_deg": 0.0147,
    },
    "heavy": {
        "max_cte_m": 1.8392,
        "mean_cte_m": 0.4496,
        "max_he_deg": 0.2900,
        "mean_he_deg": 0.0158,
    },
}
PAPER_TABLE4 = {"successes": 30, "failures": 0}
PAPER_TIME_PER_ITERATION_S = 0.69  # MATLAB, Intel i7-1365U

KPIS = ("max_cte_m", "mean_cte_m", "max_he_deg", "mean_he_deg")


def _mean(values: list[float | None]) -> float | None:
    finite = [v for v in values if v is not None and math.isfinite(v)]
    return float(np.mean(finite)) if finite else None


def _time_stats(records: list[dict[str, Any]]) -> dict[str, float]:
    # Per-step decision times are summarised per episode; the scenario figure pools the episodes'
    # medians, p95s and maxima (median of medians, max of maxima, ...).
    med = [r["decision_time_ms"]["median"] for r in records]
    p95 = [r["decision_time_ms"]["p95"] for r in records]
    mx = [r["decision_time_ms"]["max"] for r in records]
    return {"median": float(np.median(med)), "p95": float(np.median(p95)), "max": float(max(mx))}


def summarize(records: list[dict[str, Any]], scenarios: tuple[str, ...]) -> dict[str, Any]:
    """The summary of a run: per scenario the KPIs of §5 averaged over episodes, successes.

    ``mean_cte_m`` etc. are the means over episodes of each episode's KPI (the paper's "mean KPIs
    per scenario"); ``worst_max_cte_m`` and ``worst_max_he_deg`` are the largest over episodes.
    """
    out: dict[str, Any] = {"scenarios": {}}
    for sc in scenarios:
        rs = [r for r in records if r["scenario"] == sc]
        if not rs:
            continue
        successes = sum(bool(r["mooring_success"]) for r in rs)
        entry: dict[str, Any] = {
            "episodes": len(rs),
            "successes": successes,
            "failures": len(rs) - successes,
            "mooring_success_rate": successes / len(rs),
            "outcomes": dict(Counter(r["outcome"] for r in rs)),
        }
        for k in KPIS:
            entry[k] = _mean([r[k] for r in rs])
        entry["worst_max_cte_m"] = max(
            (r["max_cte_m"] for r in rs if r["max_cte_m"] is not None), default=None
        )
        entry["worst_max_he_deg"] = max(
            (r["max_he_deg"] for r in rs if r["max_he_deg"] is not None), default=None
        )
        entry["mean_arrival_time_s"] = _mean([r["arrival_time_s"] for r in rs])
        entry["quay_contacts"] = sum(r["quay_contacts"] for r in rs)
        entry["holding_feasible"] = sum(bool(r["station_keeping"]["feasible"]) for r in rs)
        holdable = [bool(r["hold_bound"]["holdable"]) for r in rs]
        entry["holdable"] = sum(holdable)
        # Moored where the bound found no witness: counterexamples to its local search (or a
        # hold the gusts made easier than their mean).
        entry["moored_beyond_bound"] = sum(
            bool(r["mooring_success"]) and not h for r, h in zip(rs, holdable, strict=True)
        )
        entry["success_of_holdable"] = (
            sum(bool(r["mooring_success"]) for r, h in zip(rs, holdable, strict=True) if h)
            / entry["holdable"]
            if entry["holdable"]
            else None
        )
        entry["solver_failures"] = sum(r.get("solver_failures", 0) for r in rs)
        entry["decision_time_ms"] = _time_stats(rs)
        out["scenarios"][sc] = entry
    out["decision_time_ms"] = _time_stats(records)
    out["paper"] = {
        "table3": PAPER_TABLE3,
        "table4": PAPER_TABLE4,
        "time_per_iteration_s": PAPER_TIME_PER_ITERATION_S,
    }
    return out


def _fmt(value: float | None, digits: int = 4) -> str:
    return "n/a" if value is None else f"{value:.{digits}f}"


def render_report(summary: dict[str, Any]) -> str:
    """The Markdown report: Tables 3 and 4 and the time per control iteration, with the paper's."""
    scs = list(summary["scenarios"])
    lines = ["# Evaluation report", "", *_run_lines(summary)]
    lines += _approach_table(summary, scs) + _hold_table(summary, scs)
    lines += _timing_table(summary, scs)
    return "\n".join(lines)


def _run_lines(summary: dict[str, Any]) -> list[str]:
    """What ran (policy, world, episodes) and the code that ran it."""
    cfg = summary.get("config", {})
    lines = []
    if cfg:
        lines += [
            f"Policy `{cfg.get('policy')}`, actuators `{cfg.get('actuators')}`, vessel "
            f"`{cfg.get('vessel')}`, start `{cfg.get('start')}`, {cfg.get('episodes')} "
            f"episodes per scenario from seed {cfg.get('seed')}"
            + (f", NMPC options {cfg['nmpc']}" if cfg.get("nmpc") else "")
            + ".",
            "",
        ]
    made_by = [
        f"mooring-gym {p.get('version')} (commit {str(p.get('commit'))[:12]}"
        + (", with uncommitted changes" if p.get("modified") else "")
        + ")"
        for p in summary.get("provenance", [])
    ]
    if made_by:
        lines += [f"Made by {' then '.join(made_by)}.", ""]
    return lines


_KPI_NAMES = {
    "max_cte_m": "max CTE [m]",
    "mean_cte_m": "mean CTE [m]",
    "max_he_deg": "max HE [°]",
    "mean_he_deg": "mean HE [°]",
}


def _approach_table(summary: dict[str, Any], scs: list[str]) -> list[str]:
    """Table 3: the approach KPIs beside the paper's, and the worst episode per scenario."""
    lines = [
        "## Table 3: approach phase (ours / paper)",
        "",
        "| KPI | " + " | ".join(scs) + " |",
        "|---|" + "---|" * len(scs),
    ]
    for k in KPIS:
        cells = []
        for sc in scs:
            paper = PAPER_TABLE3.get(sc, {}).get(k)
            cells.append(f"{_fmt(summary['scenarios'][sc][k])} / {_fmt(paper)}")
        lines.append(f"| {_KPI_NAMES[k]} | " + " | ".join(cells) + " |")
    return [
        *lines,
        "",
        "Means over episodes of each episode's KPI; worst episode: "
        + ", ".join(
            f"{sc} max CTE {_fmt(summary['scenarios'][sc]['worst_max_cte_m'], 3)} m"
            f" / max HE {_fmt(summary['scenarios'][sc]['worst_max_he_deg'], 3)}°"
            for sc in scs
        )
        + ".",
        "",
    ]


def _hold_table(summary: dict[str, Any], scs: list[str]) -> list[str]:
    """Table 4: the hold phase's outcomes and the holdable episodes."""
    lines = [
        "## Table 4: hold phase",
        "",
        "| scenario | episodes | successes | failures | MS rate | outcomes | moored / holdable "
        "| static | paper |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for sc in scs:
        e = summary["scenarios"][sc]
        outcomes = ", ".join(f"{k} {v}" for k, v in sorted(e["outcomes"].items()))
        ceiling = f"{e['successes'] - e['moored_beyond_bound']} / {e['holdable']}"
        if e["moored_beyond_bound"]:
            ceiling += f" (+{e['moored_beyond_bound']} beyond)"
        lines.append(
            f"| {sc} | {e['episodes']} | {e['successes']} | {e['failures']} | "
            f"{e['mooring_success_rate']:.0%} | {outcomes} | {ceiling} | "
            f"{e['holding_feasible']} | 30 / 0 |"
        )
    return [
        *lines,
        "",
        "*moored / holdable*: the moored episodes among those the hold bound calls holdable "
        "(a 60 s hold within eq. (21) exists under the episode's mean wind and current, a "
        "witness replayed on the plant; `mooring_gym.feasibility`), so the holdable count is "
        "the ceiling of every controller's successes; *beyond*: moored where the bound found no "
        "witness. *static*: episodes whose wind and current the thrusters can balance at rest "
        "at the berth pose (static force balance, within the actuator limits).",
        "",
    ]


def _timing_table(summary: dict[str, Any], scs: list[str]) -> list[str]:
    """The time per control iteration per scenario and over all, beside the paper's."""
    lines = [
        "## Time per control iteration",
        "",
        "| scenario | median [ms] | p95 [ms] | max [ms] | solver failures | mean arrival [s] |",
        "|---|---|---|---|---|---|",
    ]
    for sc in scs:
        e = summary["scenarios"][sc]
        t = e["decision_time_ms"]
        lines.append(
            f"| {sc} | {t['median']:.2f} | {t['p95']:.2f} | {t['max']:.1f} | "
            f"{e['solver_failures']} | {_fmt(e['mean_arrival_time_s'], 1)} |"
        )
    t = summary["decision_time_ms"]
    return [
        *lines,
        f"| all | {t['median']:.2f} | {t['p95']:.2f} | {t['max']:.1f} | | |",
        "",
        f"The paper: {PAPER_TIME_PER_ITERATION_S * 1e3:.0f} ms mean per control iteration "
        "(MATLAB, Intel i7-1365U 1.8 GHz); the sampling time is 800 ms. Ours: wall time of "
        "one `predict` call, median of the episodes' medians, median of their p95s, and the "
        "largest single call.",
        "",
    ]
