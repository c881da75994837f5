"""The learning benchmark: trained agents over their seeds beside the controllers, with intervals.

    python -m baselines.benchmark SPEC.yaml --out DIR [--backend local|ray] [--workers N]
                                  [--address HOST:PORT] [--resume | --overwrite] [--no-figures]

SPEC (YAML or JSON)::

    agents:                   # label: a folder of `python -m baselines.train --seeds ...`
      ppo: runs/ppo-none      #   (its seed_<s>/ runs; every seed is evaluated), or a list of
      distilled: [runs/d1, runs/d2]  # runs: seeds of train or distill runs
    controllers:              # label: a --policy spec without training seeds, evaluated once,
      nmpc: nmpc              #   or {policy: nmpc, nmpc: {NMPCConfig overrides}}
      nmpc_ekf: {policy: nmpc, nmpc: {estimator: ekf, prediction_model: plant}}
    baseline: nmpc            # the agent or controller the others are compared with
    world: {actuators: paper, plant: paper, gusts: none, sensors: ideal, randomisation: none}
    scenarios: [none, mild, heavy]
    episodes: 30
    seed: 0
    model: final              # or best: each seed's model.zip, or its best/best_model.zip
                              # (a distillation run: its policy.npz, the last learner, always)

Every seed's model and every controller runs the same episodes (the protocol's seeds and start)
as one sweep on the episode engine (``DIR/evaluations/``, one cell per seed or controller, with
``--resume`` and Ray as in ``baselines.running.sweep``). ``DIR`` then gets:

- ``benchmark.json`` / ``benchmark.csv`` / ``report.md``: per agent, the interquartile mean and
  the mean of the success rate and of the mean |CTE| with stratified bootstrap 95 % intervals
  over seeds × episodes (:mod:`baselines.learning.intervals`), the probability of improvement on the
  baseline, time to berth with the peak speed over ground, and training steps and wall time per
  seed (from each seed's ``training.json``; for a distillation run the states it labelled and its
  labelling and fitting time, from its ``iterations.json``);
- ``intervals.png``: those intervals per agent; ``learning_curves.png``: success and mean |CTE|
  of the training-time evaluations against env steps, mean over seeds with its interval.

The final model of a run is the default: the best one is chosen on the few training-time
evaluation episodes and its score is biased up by that choice.
"""

from __future__ import annotations

import csv
import json
import math
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from baselines.common import cli
from baselines.common.files import plain, provenance, write_csv, write_json, write_text
from baselines.controllers.policies import SB3_ALGORITHMS
from baselines.learning.distill import read_finished_run, read_run
from baselines.learning.intervals import (
    CONFIDENCE,
    RESAMPLES,
    EpisodeScores,
    improvement_interval,
    interval,
)
from baselines.learning.train_sweep import learning_curves
from baselines.running.compare import peak_speed
from baselines.running.engine import BACKENDS
from baselines.running.evaluate import WORLD_FLAG_DEFAULTS
from baselines.running.plots import load_trajectory
from baselines.running.sweep import SweepSpec, check_run, load_spec, nmpc_label, read_spec, sweep

__all__ = ["Agent", "BenchmarkSpec", "aggregate", "load_benchmark", "main"]

KEYS = ("agents", "controllers", "baseline", "world", "scenarios", "episodes", "seed", "model")
CONTROLLER_KEYS = ("policy", "nmpc")
"""The keys of a controller given as a mapping."""
WORLD_KEYS = ("actuators", "plant", "gusts", "sensors", "randomisation")
MODELS = {"final": Path("model.zip"), "best": Path("best") / "best_model.zip"}
EVALUATIONS = "evaluations"
"""The sweep's folder inside ``DIR``."""

COLUMNS = (
    "agent",
    "kind",
    "runs",
    "episodes",
    "success_iqm",
    "success_iqm_low",
    "success_iqm_high",
    "success_mean",
    "success_mean_low",
    "success_mean_high",
    "cte_iqm_m",
    "cte_iqm_low_m",
    "cte_iqm_high_m",
    "cte_mean_m",
    "cte_mean_low_m",
    "cte_mean_high_m",
    "p_success_better_than_baseline",
    "p_success_low",
    "p_success_high",
    "p_cte_better_than_baseline",
    "p_cte_low",
    "p_cte_high",
    "time_to_berth_s",
    "peak_speed_mps",
    "train_steps",
    "train_steps_per_s",
    "train_wall_time_s",
)
"""Columns of ``benchmark.csv``: one row per agent or controller."""


@dataclass(frozen=True)
class Agent:
    """One row of the benchmark: a trained agent's seeds, or a controller (one run).

    Attributes:
        label: Its name in the tables.
        kind: ``"agent"`` (trained, one run per seed) or ``"controller"``.
        cells: The sweep cells of its runs, by seed (a controller: one, seed None).
        folders: The seeds' training folders (a controller: none).
    """

    label: str
    kind: str
    cells: dict[int | None, str]
    folders: dict[int, Path]


@dataclass(frozen=True)
class BenchmarkSpec:
    """A validated benchmark spec: its rows, the baseline and the sweep that evaluates them."""

    agents: tuple[Agent, ...]
    baseline: str
    sweep: SweepSpec
    source: dict[str, Any]


def _training_run(label: str, run: Path, model: Path) -> tuple[int | None, str]:
    """The seed (None if its config has none) and policy spec of one run of an agent.

    A run is a seed of ``baselines.learning.train`` (SB3: its ``model``) or a
    ``baselines.learning.distill`` run
    with all its iterations finished (its ``policy.npz``, the last learner, whatever ``model``).
    """
    try:
        distilled = read_finished_run(run)
    except ValueError as exc:
        raise cli.UsageError(f"spec: agent {label!r}: {exc}") from None
    if distilled is not None:
        return distilled.seed, f"distilled:{run / 'policy.npz'}"
    try:
        config = json.loads((run / "config.json").read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise cli.UsageError(f"spec: agent {label!r}: {run}/config.json: {exc}") from None
    algo = config.get("algo") if isinstance(config, dict) else None
    if algo not in SB3_ALGORITHMS:
        raise cli.UsageError(
            f"spec: agent {label!r}: {run} is neither a seed of python -m baselines.train (SB3) "
            "nor a python -m baselines.distill run"
        )
    if not (run / model).is_file():
        raise cli.UsageError(f"spec: agent {label!r}: {run / model} does not exist")
    seed = config.get("seed")
    return (seed if isinstance(seed, int) else None), f"{algo}:{run / model}"


def _seed_folders(label: str, folder: Any, model: Path) -> dict[int, tuple[Path, str]]:
    """Each seed's run and policy spec: a folder's ``seed_<s>/`` runs, or a list of runs."""
    if isinstance(folder, list):
        found: dict[int, tuple[Path, str]] = {}
        for item in folder:
            if not isinstance(item, str) or not Path(item).is_dir():
                raise cli.UsageError(f"spec: agent {label!r}: {item!r} is not a folder")
            seed, policy = _training_run(label, Path(item), model)
            if seed is None:
                raise cli.UsageError(f"spec: agent {label!r}: {item}/config.json names no seed")
            if seed in found:
                raise cli.UsageError(
                    f"spec: agent {label!r}: {found[seed][0]} and {item} are both seed {seed}"
                )
            found[seed] = (Path(item), policy)
        if not found:
            raise cli.UsageError(f"spec: agent {label!r}: the list of runs is empty")
        return found
    if not isinstance(folder, str):
        raise cli.UsageError(
            f"spec: agent {label!r} must name a folder or a list of runs, got {folder!r}"
        )
    path = Path(folder)
    if not path.is_dir():
        raise cli.UsageError(f"spec: agent {label!r}: {path} is not a folder")
    found = {}
    for run in sorted(path.glob("seed_*")):
        suffix = run.name.removeprefix("seed_")
        if suffix.isdigit() and run.is_dir():
            found[int(suffix)] = (run, _training_run(label, run, model)[1])
    if not found:
        raise cli.UsageError(
            f"spec: agent {label!r}: {path} has no seed_<s>/ runs (python -m baselines.train "
            "--seeds ... --out FOLDER writes them)"
        )
    return found


def load_benchmark(data: Any) -> BenchmarkSpec:
    """The rows and the sweep of a spec mapping; UsageError naming what is wrong."""
    cli.check_keys("spec", data, KEYS)
    agents_in, controllers_in = data.get("agents", {}), data.get("controllers", {})
    for key, value in (("agents", agents_in), ("controllers", controllers_in)):
        if not isinstance(value, Mapping):
            raise cli.UsageError(f"spec: {key} must be a mapping label: value, got {value!r}")
    if not agents_in and not controllers_in:
        raise cli.UsageError("spec: name at least one of agents and controllers")
    labels = [str(k) for k in (*agents_in, *controllers_in)]
    if len(set(labels)) != len(labels):
        raise cli.UsageError(f"spec: agents and controllers share a label: {labels}")
    model_name = data.get("model", "final")
    if model_name not in MODELS:
        raise cli.UsageError(f"spec: model must be one of {sorted(MODELS)}, got {model_name!r}")
    world = data.get("world", {})
    if not isinstance(world, Mapping) or set(world) - set(WORLD_KEYS):
        raise cli.UsageError(f"spec: world must be a mapping of {list(WORLD_KEYS)}, got {world!r}")
    baseline = data.get("baseline", labels[0])
    if baseline not in labels:
        raise cli.UsageError(f"spec: baseline {baseline!r} is not one of {labels}")

    policies: dict[str, str] = {}
    rows: list[Agent] = []
    for label, folder in agents_in.items():
        seeds = _seed_folders(str(label), folder, MODELS[model_name])
        cells: dict[int | None, str] = {}
        for seed, (_, policy) in seeds.items():
            policies[f"{label}.seed_{seed}"] = policy
            cells[seed] = f"{label}.seed_{seed}"
        rows.append(Agent(str(label), "agent", cells, {s: f for s, (f, _) in seeds.items()}))
        _check_worlds(str(label), rows[-1].folders, world)
    settings: dict[str, dict[str, Any]] = {}  # each NMPC label's NMPCConfig overrides
    wanted = {label: "default" for label in policies}  # each policy label's NMPC label
    for label, value in controllers_in.items():
        policy, options = _controller(str(label), value)
        policies[str(label)] = policy
        wanted[str(label)] = nmpc_label(options)
        settings[nmpc_label(options)] = options
        rows.append(Agent(str(label), "controller", {None: str(label)}, {}))
    actuators = world.get("actuators", "paper")
    effect = {k: v for k, v in world.items() if k != "actuators"}
    sweep_data = {
        "policies": policies,
        "actuators": [actuators],
        "effects": {"world": effect},
        "nmpc": list(settings.values()) or [{}],
        "scenarios": data.get("scenarios", ["none", "mild", "heavy"]),
        "episodes": data.get("episodes", 30),
        "seed": data.get("seed", 0),
    }
    spec = load_spec(sweep_data)
    # The sweep crosses every NMPC controller with every NMPC setting; keep each one's own.
    by_label = {
        cell.labels["policy"]: cell
        for cell in spec.cells
        if cell.labels["nmpc"] == wanted[cell.labels["policy"]]
    }
    spec = SweepSpec(tuple(by_label.values()), spec.source)
    rows = [
        Agent(a.label, a.kind, {s: by_label[c].name for s, c in a.cells.items()}, a.folders)
        for a in rows
    ]
    return BenchmarkSpec(tuple(rows), baseline, spec, dict(data))


WORLD_DEFAULTS = {k: WORLD_FLAG_DEFAULTS[k] for k in ("actuators", "plant", "gusts", "sensors")}
"""The world where a spec or a training run names none: the evaluation's defaults, which are the
env's (randomisation left aside: it lives in the plant)."""


def trained_world(folder: Path) -> dict[str, str] | None:
    """The world a training run's env had: its hyperparameters' ``env_kwargs`` under its flags.

    From ``training.json`` (or ``config.json``) of ``baselines.train``, the named (string)
    options of :data:`WORLD_DEFAULTS` and the env's defaults for the rest; from a
    distillation's ``config.json``, the world it labelled in. None for a folder with neither.
    """
    for name in ("training.json", "config.json"):
        try:
            record = json.loads((folder / name).read_text())
        except (OSError, json.JSONDecodeError):
            continue
        if not isinstance(record, Mapping) or not ({"hyperparams", "world"} & set(record)):
            continue
        env_kwargs = (record.get("hyperparams") or {}).get("env_kwargs") or {}
        world = dict(WORLD_DEFAULTS)
        for given in (env_kwargs, record.get("world") or {}):
            world.update({k: v for k, v in given.items() if k in world and isinstance(v, str)})
        return world
    return None


def _check_worlds(label: str, folders: Mapping[int, Path], world: Mapping[str, Any]) -> None:
    """A line for each agent whose seeds trained in another world than the benchmark's."""
    wanted = {k: world.get(k, v) for k, v in WORLD_DEFAULTS.items()}
    for seed, folder in sorted(folders.items()):
        trained = trained_world(folder)
        if trained is not None and trained != wanted:
            other = {k: v for k, v in trained.items() if v != wanted[k]}
            cli.warn(
                f"agent {label!r} seed {seed} trained with {other}, evaluated with "
                f"{ {k: wanted[k] for k in other} }: a transfer, not its own world"
            )
            return


def _controller(label: str, value: Any) -> tuple[str, dict[str, Any]]:
    """A controller's policy spec and NMPCConfig overrides (a spec, or {policy, nmpc})."""
    if isinstance(value, str):
        return value, {}
    cli.check_keys(f"spec: controller {label!r}", value, CONTROLLER_KEYS)
    policy, options = value.get("policy"), value.get("nmpc", {})
    if not isinstance(policy, str):
        raise cli.UsageError(f"spec: controller {label!r}: policy must be a --policy spec")
    if not isinstance(options, Mapping):
        raise cli.UsageError(f"spec: controller {label!r}: nmpc must be a mapping of overrides")
    if options and policy != "nmpc":
        raise cli.UsageError(f"spec: controller {label!r}: nmpc settings need policy nmpc")
    return policy, dict(options)


def _episodes(cell: Path) -> list[dict[str, str]]:
    with open(cell / "episodes.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def _number(text: str | None) -> float | None:
    if text in (None, ""):
        return None
    value = float(text)
    return value if math.isfinite(value) else None


def _peak_speed(cell: Path, episodes: list[dict[str, str]]) -> float | None:
    """The highest speed over ground [m/s] of any of the cell's episodes (its trajectories)."""
    peak = None
    for e in episodes:
        path = cell / "trajectories" / f"{e['scenario']}_{int(e['episode']):03d}.csv"
        if not path.is_file():
            return None
        speed = peak_speed(load_trajectory(path))
        peak = speed if peak is None else max(peak, speed)
    return peak


def _scores(
    runs: list[list[dict[str, str]]], scenarios: tuple[str, ...], column: str
) -> EpisodeScores | None:
    """Per scenario, one list per run of its episodes' ``column`` (None: some run has none)."""
    table: dict[str, list[list[float]]] = {}
    for scenario in scenarios:
        table[scenario] = []
        for episodes in runs:
            values = [_number(e[column]) for e in episodes if e["scenario"] == scenario]
            finite = [v for v in values if v is not None]
            if not finite:
                return None
            table[scenario].append(finite)
    return table


def _training(folder: Path) -> dict[str, Any]:
    """A run's env steps, steps/s and wall time [s].

    From its ``training.json`` (SB3); for a distillation, the states it labelled and its
    labelling and fitting time.
    """
    try:
        return dict(json.loads((folder / "training.json").read_text()))
    except (OSError, json.JSONDecodeError):
        pass
    try:
        run = read_run(folder)
    except ValueError:
        run = None
    if run is None:
        return {}
    return {
        "timesteps": run.labelled_states,
        "steps_per_s": run.labelled_states / run.wall_time_s if run.wall_time_s > 0 else None,
        "wall_time_s": run.wall_time_s,
    }


def _curves(folders: dict[int, Path]) -> dict[str, Any] | None:
    """The seeds' learning curves, or None if some seed has none or they do not align."""
    runs = [folders[s] for s in sorted(folders)]
    if not all((run / "eval" / "evaluations.npz").is_file() for run in runs):
        return None
    try:
        return learning_curves(runs)
    except ValueError:
        return None


def _row(agent: Agent, base: Agent | None, evaluations: Path, scenarios: tuple[str, ...]) -> Any:
    runs = [_episodes(evaluations / cell) for cell in agent.cells.values()]
    success = _scores(runs, scenarios, "mooring_success")
    cte = _scores(runs, scenarios, "mean_cte_m")
    row: dict[str, Any] = {
        "agent": agent.label,
        "kind": agent.kind,
        "runs": len(runs),
        "episodes": sum(len(r) for r in runs),
    }
    estimates: dict[str, Any] = {}
    for name, scores in (("success", success), ("cte", cte)):
        for statistic in ("iqm", "mean"):
            key = f"{name}_{statistic}"
            estimates[key] = interval(scores, statistic).as_dict() if scores else None
    improvement: dict[str, Any] = {}
    if base is not None and base is not agent:
        base_runs = [_episodes(evaluations / cell) for cell in base.cells.values()]
        for name, scores, column, higher in (
            ("success", success, "mooring_success", True),
            ("cte", cte, "mean_cte_m", False),
        ):
            other = _scores(base_runs, scenarios, column)
            improvement[name] = (
                improvement_interval(scores, other, higher).as_dict() if scores and other else None
            )
    arrivals = [_number(e["arrival_time_s"]) for r in runs for e in r]
    arrived = [a for a in arrivals if a is not None]
    cells = [evaluations / cell for cell in agent.cells.values()]
    peaks = [_peak_speed(cell, r) for cell, r in zip(cells, runs, strict=True)]
    training = {seed: _training(folder) for seed, folder in agent.folders.items()}
    row |= {
        "estimates": estimates,
        "improvement_on_baseline": improvement,
        "time_to_berth_s": float(np.mean(arrived)) if arrived else None,
        "arrived": len(arrived),
        "peak_speed_mps": (
            max(p for p in peaks if p is not None) if all(p is not None for p in peaks) else None
        ),
        "training": {
            str(seed): {k: t.get(k) for k in ("timesteps", "steps_per_s", "wall_time_s")}
            | {"world": trained_world(agent.folders[seed])}
            for seed, t in training.items()
        },
        "learning_curves": _curves(agent.folders) if agent.folders else None,
    }
    return row


def _flat(row: dict[str, Any]) -> list[Any]:
    est, imp, train = row["estimates"], row["improvement_on_baseline"], row["training"]

    def triple(e: dict[str, Any] | None) -> list[Any]:
        return [e["value"], e["low"], e["high"]] if e else [None, None, None]

    steps = [t["timesteps"] for t in train.values() if t.get("timesteps")]
    rates = [t["steps_per_s"] for t in train.values() if t.get("steps_per_s")]
    walls = [t["wall_time_s"] for t in train.values() if t.get("wall_time_s")]
    return [
        row["agent"],
        row["kind"],
        row["runs"],
        row["episodes"],
        *triple(est["success_iqm"]),
        *triple(est["success_mean"]),
        *triple(est["cte_iqm"]),
        *triple(est["cte_mean"]),
        *triple(imp.get("success")),
        *triple(imp.get("cte")),
        row["time_to_berth_s"],
        row["peak_speed_mps"],
        float(np.median(steps)) if steps else None,
        float(np.median(rates)) if rates else None,
        float(np.median(walls)) if walls else None,
    ]


def _fmt(value: Any, digits: int) -> str:
    return "n/a" if value is None else f"{value:.{digits}f}"


def _interval_text(e: dict[str, Any] | None, digits: int) -> str:
    if not e:
        return "n/a"
    return f"{e['value']:.{digits}f} [{e['low']:.{digits}f}, {e['high']:.{digits}f}]"


def benchmark_table(result: dict[str, Any]) -> str:
    """The agents' rows of a ``benchmark.json`` as a Markdown table, intervals in brackets."""
    lines = [
        "| agent | runs | success IQM | success mean | mean \\|CTE\\| IQM [m] | "
        "mean \\|CTE\\| mean [m] | P(success better) | P(CTE better) | time to berth [s] | "
        "peak speed [m/s] |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in result["rows"]:
        est, imp = row["estimates"], row["improvement_on_baseline"]
        lines.append(
            f"| {row['agent']} | {row['runs']} | {_interval_text(est['success_iqm'], 2)} | "
            f"{_interval_text(est['success_mean'], 2)} | {_interval_text(est['cte_iqm'], 3)} | "
            f"{_interval_text(est['cte_mean'], 3)} | "
            f"{_interval_text(imp.get('success'), 2) if imp else 'baseline'} | "
            f"{_interval_text(imp.get('cte'), 2) if imp else 'baseline'} | "
            f"{_fmt(row['time_to_berth_s'], 1)} | {_fmt(row['peak_speed_mps'], 2)} |"
        )
    return "\n".join(lines)


def _markdown(result: dict[str, Any]) -> str:
    baseline = result["baseline"]
    lines = [
        "# Learning benchmark",
        "",
        f"{result['episodes']} episodes per scenario ({', '.join(result['scenarios'])}) and run; "
        f"world: {json.dumps(result['world'])}. Intervals: {CONFIDENCE:.0%} stratified "
        f"bootstrap over seeds × episodes ({RESAMPLES} resamples). IQM: interquartile mean of "
        "the (seed, scenario) scores. P(better): the probability that a run of the agent scores "
        f"better than a run of the baseline, {baseline}, in a random scenario.",
        "",
        benchmark_table(result),
    ]
    trained = [r for r in result["rows"] if r["training"]]
    if trained:
        lines += ["", "## Training", "", "| agent | seed | env steps | steps/s | wall time [s] |"]
        lines.append("|---|---|---|---|---|")
        for row in trained:
            for seed, t in row["training"].items():
                lines.append(
                    f"| {row['agent']} | {seed} | {_fmt(t['timesteps'], 0)} | "
                    f"{_fmt(t['steps_per_s'], 0)} | {_fmt(t['wall_time_s'], 0)} |"
                )
    lines += [
        "",
        "Time to berth is the mean arrival time of the episodes that arrived; the peak speed is "
        "the highest speed over ground in any of the agent's episodes.",
    ]
    return "\n".join(lines) + "\n"


def aggregate(spec: BenchmarkSpec, out: Path, figures: bool = True) -> dict[str, Any]:
    """The benchmark's files from the finished evaluations in ``out/evaluations``."""
    evaluations = out / EVALUATIONS
    config = spec.sweep.cells[0].config
    scenarios = tuple(config.scenarios)
    base = next(a for a in spec.agents if a.label == spec.baseline)
    rows = [_row(agent, base, evaluations, scenarios) for agent in spec.agents]
    world = {k: v for k, v in spec.source.get("world", {}).items()}
    result = {
        "format": "mooring-gym benchmark v1",
        "spec": spec.source,
        "baseline": spec.baseline,
        "scenarios": list(scenarios),
        "episodes": config.episodes,
        "world": world,
        "confidence": CONFIDENCE,
        "bootstrap_resamples": RESAMPLES,
        "rows": rows,
        "provenance": provenance(),
    }
    write_json(out / "benchmark.json", plain(result))
    write_csv(out / "benchmark.csv", list(COLUMNS), [_flat(r) for r in rows])
    write_text(out / "report.md", _markdown(result))
    if figures:
        from baselines.learning.benchmark_figures import plot_intervals, plot_learning_curves

        plot_intervals(result, out / "intervals.png")
        curves = {r["agent"]: (r["learning_curves"], r["runs"]) for r in rows}
        curves = {k: v for k, v in curves.items() if v[0]}
        if curves:
            plot_learning_curves(curves, out / "learning_curves.png")
    return result


PROG = "python -m baselines.benchmark"


@cli.command(PROG, resumable=True)
def main(argv: list[str] | None = None) -> dict[str, Any]:
    """The command line (see the module docstring); returns ``benchmark.json``'s contents."""
    prog = PROG
    parser = cli.parser(prog, "mooring-gym-benchmark", "Compare trained agents over their seeds")
    parser.add_argument("spec", type=Path, help="the benchmark spec (YAML or JSON)")
    parser.add_argument("--out", type=Path, required=True, help="the benchmark's folder")
    parser.add_argument("--backend", choices=BACKENDS, default=None, help="local or ray")
    parser.add_argument("--workers", type=cli.positive_int, default=1, help="local workers")
    parser.add_argument("--address", default=None, help="a running Ray cluster's address")
    parser.add_argument("--overwrite", action="store_true", help="replace --out's contents")
    parser.add_argument("--resume", action="store_true", help="run only the missing episodes")
    parser.add_argument("--no-figures", action="store_true", help="skip the figures")
    args = parser.parse_args(argv)

    def plan() -> tuple[BenchmarkSpec, str, str]:
        spec = load_benchmark(read_spec(args.spec))
        backend, mode = check_run(
            spec.sweep,
            args.out,
            args.out / EVALUATIONS,
            backend=args.backend,
            address=args.address,
            workers=args.workers,
            figures=not args.no_figures,
            overwrite=args.overwrite,
            resume=args.resume,
        )
        return spec, backend, mode

    spec, backend, mode = cli.run(prog, plan)
    with cli.writing(args.out, mode, overwrite=args.overwrite, resume=args.resume):
        sweep(
            spec.sweep,
            args.out / EVALUATIONS,
            backend=backend,
            workers=args.workers,
            address=args.address,
            resume=mode == "resume",
            figures=False,
        )
        result = aggregate(spec, args.out, figures=not args.no_figures)
    print(_markdown(result), end="")
    print(f"wrote {args.out}/benchmark.json, benchmark.csv, report.md", file=sys.stderr)
    return result


if __name__ == "__main__":
    main()
