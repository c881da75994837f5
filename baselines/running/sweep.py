"""Evaluation grids: every combination of a spec's axes is a cell, every episode a job.

    python -m baselines.sweep SPEC.yaml --out DIR [--backend local|ray] [--workers N]
                              [--address HOST:PORT] [--resume | --overwrite] [--no-figures]

SPEC (YAML or JSON) names the axes; every key but ``episodes``, ``seed`` and ``start`` is a list::

    policies: [nmpc, pd]            # --policy specs; or a mapping label: spec
    scenarios: [none, mild, heavy]  # inside every cell, as in baselines.running.evaluate
    actuators: [paper, realistic]
    plants: [paper, realistic]      # presets, or a mapping label: preset or PlantModel fields
    gusts: [none, standard]         # presets, or a mapping label: preset or GustModel fields
    sensors: [ideal, rtk, dgps]     # presets, or a mapping label: preset or SensorModel fields
    randomisation: [none, standard] # the vessel drawn per episode (ParameterRandomisation)
    effects:                        # instead of those four axes: named bundles of them
      paper: {}
      all-rtk: {plant: realistic, gusts: standard, sensors: rtk}
    vessels: [loaded]
    nmpc: [{}, {preset: realistic}] # NMPCConfig overrides, a preset (NMPC cells only)
    episodes: 10
    seed: 0
    start: paper

Each cell's folder under DIR has exactly the files of ``baselines.running.evaluate`` (run.json,
summary.json, episodes.csv, records/, trajectories/, report.md, figures); DIR gets the combined
table ``sweep.md`` / ``sweep.csv`` / ``sweep.json`` and a figure per varied axis
(``sweep_<axis>.png``). All episodes of all cells go to one
scheduler (``baselines.running.engine``), one job an episode, so a cluster balances the load; each
episode's record is written atomically when it finishes, ``--resume`` runs only the missing
ones, and the results equal a serial run's whatever the backend and the number of workers.
``--backend ray`` (the default when ``--address`` is given and Ray is installed) runs them as Ray
tasks on a local Ray or on the cluster at ``--address``; ``--backend local`` on a process pool.
"""

from __future__ import annotations

import importlib.util
import itertools
import json
import re
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from baselines.common import cli
from baselines.common.files import plain, provenance, write_csv, write_json, write_text
from baselines.common.run_lock import writer_lock
from baselines.controllers.nmpc import nmpc_config
from baselines.controllers.policies import check_policy_spec
from baselines.running.engine import BACKENDS, Job, make_backend
from baselines.running.evaluate import (
    LATER_DEFAULTS,
    RUN_FILE,
    RunFolder,
    finished_records,
    progress_line,
    verified_summary,
)
from baselines.running.protocol import START_CHOICES, EvalConfig
from mooring_gym.disturbances import SCENARIOS
from mooring_gym.gusts import GUST_PRESETS, resolve_gusts
from mooring_gym.plant import PLANT_PRESETS, resolve_plant
from mooring_gym.randomisation import RANDOMISATION_PRESETS, resolve_randomisation
from mooring_gym.sensors import SENSOR_PRESETS, resolve_sensors
from mooring_gym.thrusters import ACTUATOR_PRESETS
from mooring_gym.vessel import VESSEL_PRESETS

__all__ = [
    "Cell",
    "SweepSpec",
    "check_run",
    "comparable_records",
    "load_spec",
    "main",
    "nmpc_label",
    "read_spec",
    "select_cells",
    "sweep",
]

AXES = (
    "policies",
    "actuators",
    "effects",
    "plants",
    "gusts",
    "sensors",
    "randomisation",
    "vessels",
    "nmpc",
)
"""The keys of a spec whose combinations are the cells (scenarios are inside each cell)."""
KEYS = (*AXES, "scenarios", "episodes", "seed", "start")
TABLE_COLUMNS = (
    "cell",
    "policy",
    "actuators",
    "effects",
    "plant",
    "gusts",
    "sensors",
    "randomisation",
    "vessel",
    "nmpc",
    "scenario",
    "episodes",
    "successes",
    "mooring_success_rate",
    "mean_cte_m",
    "max_cte_m",
    "mean_he_deg",
    "max_he_deg",
    "quay_contacts",
    "solver_failures",
    "decision_median_ms",
)


@dataclass(frozen=True)
class Cell:
    """One combination of the axes: a folder name and the evaluation it runs."""

    name: str
    labels: dict[str, str]
    config: EvalConfig


@dataclass(frozen=True)
class SweepSpec:
    """A validated spec: its cells, in the order of the axes."""

    cells: tuple[Cell, ...]
    source: dict[str, Any]

    @property
    def episodes(self) -> int:
        """All episodes of all cells."""
        return sum(len(c.config.scenarios) * c.config.episodes for c in self.cells)


def _as_list(spec: Mapping[str, Any], key: str, default: list[Any]) -> list[Any]:
    value = spec.get(key, default)
    if not isinstance(value, list) or not value:
        raise cli.UsageError(f"spec: {key} must be a non-empty list, got {value!r}")
    return value


def _choice(key: str, value: Any, accepted: Mapping[str, Any] | tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in accepted:
        raise cli.UsageError(f"spec: {key} {value!r} is not one of {sorted(accepted)}")
    return value


def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.=-]+", "_", text).strip("_") or "default"


def nmpc_label(options: Mapping[str, Any]) -> str:
    """A cell's ``nmpc`` label: its NMPCConfig overrides as ``k=v,…`` (sorted), or "default"."""
    return ",".join(f"{k}={v}" for k, v in sorted(options.items())) or "default"


def load_spec(data: Any) -> SweepSpec:
    """The cells of a spec mapping (parsed YAML or JSON); UsageError naming what is wrong."""
    cli.check_keys("spec", data, KEYS)
    raw_policies = data.get("policies", ["nmpc"])
    if isinstance(raw_policies, Mapping):
        policies = {str(k): v for k, v in raw_policies.items()}
    else:
        policies = {_safe(str(p)): p for p in _as_list(data, "policies", ["nmpc"])}
    for label, policy in policies.items():
        if not isinstance(policy, str):
            raise cli.UsageError(f"spec: policy {label!r} must be a --policy spec, got {policy!r}")
    scenarios = tuple(
        _choice("scenario", s, SCENARIOS)
        for s in _as_list(data, "scenarios", ["none", "mild", "heavy"])
    )
    actuators = [
        _choice("actuators", a, ACTUATOR_PRESETS) for a in _as_list(data, "actuators", ["paper"])
    ]
    vessels = [_choice("vessel", v, VESSEL_PRESETS) for v in _as_list(data, "vessels", ["loaded"])]
    worlds = _worlds(data)
    nmpc = _as_list(data, "nmpc", [{}])
    for overrides in nmpc:
        if not isinstance(overrides, Mapping):
            raise cli.UsageError(f"spec: nmpc entries must be mappings, got {overrides!r}")
        try:
            nmpc_config(overrides)
        except (TypeError, ValueError) as exc:
            raise cli.UsageError(f"spec: nmpc {dict(overrides)}: {exc}") from None
    episodes, seed = data.get("episodes", 30), data.get("seed", 0)
    for key, value, low in (("episodes", episodes, 1), ("seed", seed, 0)):
        if not isinstance(value, int) or isinstance(value, bool) or value < low:
            raise cli.UsageError(f"spec: {key} must be a whole number >= {low}, got {value!r}")
    start = _choice("start", data.get("start", "paper"), START_CHOICES)

    cells: list[Cell] = []
    for (label, policy), act, world, vessel, overrides in itertools.product(
        policies.items(), actuators, worlds, vessels, nmpc
    ):
        plant, gust, sensor, draws = world.plant, world.gusts, world.sensors, world.randomisation
        try:  # the plant must fit the vessel (water depth, the resistance regression's hulls)
            model = resolve_plant(plant)
            if draws != "none":
                model = model.replace(randomisation=draws)
            model.fit_vessel(VESSEL_PRESETS[vessel])
        except ValueError as exc:
            raise cli.UsageError(
                f"spec: plant {world.plant_label!r} with vessel {vessel!r}: {exc}"
            ) from None
        options = dict(overrides) if policy == "nmpc" else {}  # they vary the NMPC's cells only
        try:
            check_policy_spec(policy, options)
        except ValueError as exc:
            raise cli.UsageError(f"spec: policy {label!r}: {exc}") from None
        labels = {"policy": label, "actuators": act, **world.labels}
        labels |= {"vessel": vessel, "nmpc": nmpc_label(options)}
        name = "__".join(_safe(v) for k, v in labels.items() if k not in world.unnamed)
        if any(c.name == name for c in cells):
            continue  # a policy other than the NMPC, once whatever the NMPC settings
        config = EvalConfig(
            policy=policy,
            scenarios=scenarios,
            episodes=episodes,
            seed=seed,
            actuators=act,
            vessel=vessel,
            plant=plant,
            gusts=gust,
            sensors=sensor,
            randomisation=draws,
            start=start,
            nmpc=options,
        )
        cells.append(Cell(name, labels, config))
    return SweepSpec(tuple(cells), dict(data))


def select_cells(spec: SweepSpec, selection: Mapping[str, str]) -> SweepSpec:
    """The cells whose labels match every ``axis=value`` of ``selection``; the source is kept.

    UsageError names an unknown axis or a value no cell has. A large sweep can so run part
    by part (each into the same folder, with ``--resume``), on different days or machines, with
    the records of one run of the whole.
    """
    if not selection:
        return spec
    for axis, value in selection.items():
        values = sorted({c.labels[axis] for c in spec.cells if axis in c.labels})
        if not values:
            axes = sorted({k for c in spec.cells for k in c.labels})
            raise cli.UsageError(f"--select {axis}={value}: no such axis; the cells have {axes}")
        if value not in values:
            raise cli.UsageError(f"--select {axis}={value}: the cells' {axis} values are {values}")
    cells = tuple(c for c in spec.cells if all(c.labels.get(k) == v for k, v in selection.items()))
    if not cells:
        raise cli.UsageError(f"--select {dict(selection)}: no cell matches all of them")
    return SweepSpec(cells, spec.source)


def _selection(text: str) -> tuple[str, str]:
    axis, sep, value = text.partition("=")
    if not sep or not axis or not value:
        raise cli.UsageError(f"--select expects AXIS=VALUE (e.g. actuators=paper), got {text!r}")
    return axis, value


@dataclass(frozen=True)
class World:
    """What a cell's env simulates beside the thrusters and the vessel.

    One entry of ``effects``, or one combination of the ``plants``, ``gusts``, ``sensors`` and
    ``randomisation`` axes.

    Attributes:
        plant, gusts, sensors, randomisation: The env's options (preset names or mappings).
        labels: The cell's labels of the axes the spec names (``effects`` and what each entry
            sets, or those axes).
        plant_label: The plant's label (for messages).
        unnamed: Labels left out of the cell's name (an effect's options: its label names it).
    """

    plant: Any
    gusts: Any
    sensors: Any
    randomisation: Any
    labels: dict[str, str]
    plant_label: str
    unnamed: tuple[str, ...] = ()


WORLD_KEYS = ("plant", "gusts", "sensors", "randomisation")
"""The keys of an ``effects`` entry: the options it sets (the rest stay at their defaults)."""


def _worlds(data: Mapping[str, Any]) -> list[World]:
    """The worlds of a spec: its ``effects`` entries, or the product of the four preset axes."""
    axes: dict[str, tuple[str, Mapping[str, Any], Any, str]] = {
        "plants": ("plant", PLANT_PRESETS, resolve_plant, "PlantModel"),
        "gusts": ("gusts", GUST_PRESETS, resolve_gusts, "GustModel"),
        "sensors": ("sensors", SENSOR_PRESETS, resolve_sensors, "SensorModel"),
        "randomisation": (
            "randomisation",
            RANDOMISATION_PRESETS,
            resolve_randomisation,
            "ParameterRandomisation",
        ),
    }
    if "effects" in data:
        both = sorted(k for k in axes if k in data)
        if both:
            raise cli.UsageError(
                f"spec: 'effects' bundles the plant, gusts, sensors and randomisation of each "
                f"entry; give either it or the axes {both}"
            )
        effects = data["effects"]
        if not isinstance(effects, Mapping) or not effects:
            raise cli.UsageError(
                f"spec: effects must be a non-empty mapping label: {{{', '.join(WORLD_KEYS)}}}, "
                f"got {effects!r}"
            )
        worlds = []
        for label, entry in effects.items():
            if not isinstance(entry, Mapping) or set(entry) - set(WORLD_KEYS):
                raise cli.UsageError(
                    f"spec: effects {label!r} must be a mapping of {list(WORLD_KEYS)}, "
                    f"got {entry!r}"
                )
            values: dict[str, Any] = {}
            for (key, (name, presets, resolve, model)), option in zip(
                axes.items(), WORLD_KEYS, strict=True
            ):
                value = entry.get(option, next(iter(presets)))
                values[option] = _preset_axis(
                    {key: {str(label): value}}, key, name, presets, resolve, model
                )[str(label)]
            shown = {k: v if isinstance(v, str) else "custom" for k, v in values.items()}
            worlds.append(
                World(
                    **values,
                    labels={"effects": str(label), **shown},
                    plant_label=str(label),
                    unnamed=WORLD_KEYS,
                )
            )
        return worlds
    found = {key: _preset_axis(data, key, *spec) for key, spec in axes.items()}
    worlds = []
    for (p_label, plant), (g_label, gust), (s_label, sensor), (r_label, draws) in itertools.product(
        *(found[k].items() for k in axes)
    ):
        # (specs without an axis keep their cells' names)
        named = zip(axes, ("plant", "gusts", "sensors", "randomisation"),
                    (p_label, g_label, s_label, r_label), strict=True)  # fmt: skip
        labels = {column: value for key, column, value in named if key in data}
        worlds.append(World(plant, gust, sensor, draws, labels, p_label))
    return worlds


def _preset_axis(
    data: Mapping[str, Any],
    key: str,
    name: str,
    presets: Mapping[str, Any],
    resolve: Any,
    model: str,
) -> dict[str, Any]:
    """An axis of presets (``plants``, ``gusts``, ...): label → preset or field mapping.

    A list names presets (the first one is the default); a mapping gives each entry a label.
    Every entry is validated by ``resolve`` before the first episode.
    """
    default = next(iter(presets))
    raw = data.get(key, [default])
    if isinstance(raw, Mapping):
        values = {str(k): v for k, v in raw.items()}
    else:
        values = {}
        for value in _as_list(data, key, [default]):
            values[_choice(name, value, presets)] = value
    if not values:
        raise cli.UsageError(f"spec: {key} must not be empty")
    for label, value in values.items():
        if not isinstance(value, str | Mapping):
            raise cli.UsageError(
                f"spec: {name} {label!r} must be one of {sorted(presets)} or a mapping of "
                f"{model} fields, got {value!r}"
            )
        try:
            resolve(value)
        except ValueError as exc:
            raise cli.UsageError(f"spec: {name} {label!r}: {exc}") from None
        if isinstance(value, Mapping):
            values[label] = dict(value)
    return values


def comparable_records(out: Path) -> dict[str, dict[str, Any]]:
    """Every episode record under ``out``'s cells, without what differs between runs.

    The decision times and the hold bound's solve time (timing) and the ``worker`` that ran the
    episode; what remains is the same for every backend and number of workers.
    """
    found = {}
    for path in sorted(out.glob("*/records/*.json")):
        record = json.loads(path.read_text())
        record.pop("decision_time_ms")
        record["hold_bound"].pop("solve_time_s")
        record.pop("worker")
        found[f"{path.parent.parent.name}/{path.name}"] = record
    return found


def _table_rows(spec: SweepSpec, summaries: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    rows = []
    for cell in spec.cells:
        for scenario, s in summaries[cell.name]["scenarios"].items():
            rows.append(
                {
                    "cell": cell.name,
                    "effects": "",
                    **LATER_DEFAULTS,  # the columns of axes a spec leaves out
                    **cell.labels,
                    "scenario": scenario,
                    "episodes": s["episodes"],
                    "successes": s["successes"],
                    "mooring_success_rate": s["mooring_success_rate"],
                    "mean_cte_m": s["mean_cte_m"],
                    "max_cte_m": s["max_cte_m"],
                    "mean_he_deg": s["mean_he_deg"],
                    "max_he_deg": s["max_he_deg"],
                    "quay_contacts": s["quay_contacts"],
                    "solver_failures": s["solver_failures"],
                    "decision_median_ms": s["decision_time_ms"]["median"],
                }
            )
    return rows


def _markdown(rows: list[dict[str, Any]]) -> str:
    head = [c for c in TABLE_COLUMNS if c != "cell"]

    def cell(value: Any) -> str:
        if isinstance(value, float):
            return f"{value:.4g}"
        return "" if value is None else str(value)

    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(cell(r[c]) for c in head) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def plot_axes(rows: list[dict[str, Any]], out: Path) -> list[Path]:
    """One figure per varied axis: mooring success and mean |CTE| against the axis' values.

    Each bar is one value of the axis, one colour per scenario, averaged over the other axes'
    cells; returns the figures' paths.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from baselines.running.plots import caption, save_figure

    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    written = []
    for axis in TABLE_COLUMNS[1 : TABLE_COLUMNS.index("scenario")]:  # the cells' axes
        values = list(dict.fromkeys(r[axis] for r in rows))
        if len(values) < 2:
            continue
        fig, (ax_ms, ax_cte) = plt.subplots(1, 2, figsize=(10, 4))
        width = 0.8 / len(scenarios)
        for k, scenario in enumerate(scenarios):
            ms, cte = [], []
            for value in values:
                sel = [r for r in rows if r[axis] == value and r["scenario"] == scenario]
                ms.append(sum(r["mooring_success_rate"] for r in sel) / len(sel))
                ctes = [r["mean_cte_m"] for r in sel if r["mean_cte_m"] is not None]
                cte.append(sum(ctes) / len(ctes) if ctes else float("nan"))
            x = [i + (k - (len(scenarios) - 1) / 2) * width for i in range(len(values))]
            ax_ms.bar(x, ms, width, label=scenario)
            ax_cte.bar(x, cte, width, label=scenario)
        for ax, label in ((ax_ms, "mooring success rate"), (ax_cte, "mean |CTE| [m] (log)")):
            ax.set_xticks(range(len(values)), values)
            ax.set_xlabel(axis)
            ax.set_ylabel(label)
            ax.grid(alpha=0.3, axis="y")
            ax.legend(title="scenario")
        ax_ms.set_ylim(0, 1.05)
        ax_cte.set_yscale("log")
        fig.suptitle(f"The sweep by {axis}")
        caption(
            fig,
            f"Left: the share of episodes moored (eq. 21 over the hold) per value of {axis} and "
            "scenario; right: mean |CTE| over the approach (eq. 18). Each bar averages the cells "
            "of that value over the sweep's other axes.",
        )
        written.append(save_figure(fig, out / f"sweep_{axis}.png"))
    return written


def _progress_bar(total: int, done: int) -> Any:
    """A tqdm bar over the sweep's episodes with its ETA (None without tqdm: progress lines)."""
    if importlib.util.find_spec("tqdm") is None or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=done, unit="episode", file=sys.stderr, smoothing=0.1)


def sweep(
    spec: SweepSpec,
    out: Path,
    backend: str = "local",
    workers: int = 1,
    address: str | None = None,
    resume: bool = False,
    figures: bool = True,
    quiet: bool = False,
) -> list[dict[str, Any]]:
    """Run every cell's missing episodes on one backend; write the cells and the table."""
    """Run every cell's missing episodes on one backend; write the cells and the table.

    The sweep's folder is locked for its one writer (:mod:`baselines.common.run_lock`) while it
    runs.
    """
    with writer_lock(out, take_over=resume):
        folders = {
            c.name: RunFolder(
                out / c.name, c.config, resume and (out / c.name / RUN_FILE).is_file(), key=c.name
            )
            for c in spec.cells
        }
        write_json(out / "sweep_spec.json", {"format": "mooring-gym sweep v1", "spec": spec.source})
        todo: list[Job] = [job for f in folders.values() for job in f.todo]
        total, finished = spec.episodes, spec.episodes - len(todo)
        if finished and not quiet:
            print(f"resuming {out}: {finished} of {total} episodes finished", file=sys.stderr)
        start = time.perf_counter()
        engine = make_backend(backend, workers, address)
        bar = _progress_bar(total, finished) if not quiet else None
        for ran, result in enumerate(engine.run(todo), start=1):
            record = folders[result.job.key].add(result)
            if bar is not None:
                bar.set_postfix_str(f"{result.job.key} {record['scenario']}: {record['outcome']}")
                bar.update()
            elif not quiet:
                elapsed = time.perf_counter() - start
                line = progress_line(finished + ran, total, elapsed, ran, record, result.job.key)
                print(line, file=sys.stderr, flush=True)
        if bar is not None:
            bar.close()
        summaries = {name: f.finish(figures) for name, f in folders.items()}
        # The table is the whole sweep's: a --select run adds the other cells finished earlier.
        whole = load_spec(spec.source)
        for cell in whole.cells:
            if cell.name not in summaries:
                earlier = _finished_summary(out / cell.name, cell.config, quiet)
                if earlier is not None:
                    summaries[cell.name] = earlier
        table = SweepSpec(tuple(c for c in whole.cells if c.name in summaries), whole.source)
        rows = _table_rows(table, summaries)
        write_json(
            out / "sweep.json",
            {"columns": list(TABLE_COLUMNS), "rows": plain(rows), "provenance": provenance()},
        )
        write_csv(
            out / "sweep.csv", list(TABLE_COLUMNS), [[r[c] for c in TABLE_COLUMNS] for r in rows]
        )
        write_text(out / "sweep.md", _markdown(rows))
        if figures:
            plot_axes(rows, out)
        return rows


def _finished_summary(folder: Path, config: EvalConfig, quiet: bool) -> dict[str, Any] | None:
    """The summary of a cell this run did not touch, recomputed from its checked records."""
    if not (folder / RUN_FILE).is_file():
        return None
    summary, why = verified_summary(folder, config)
    if summary is None and not quiet:
        cli.warn(f"{folder}: {why}; left out of the sweep's table")
    return summary


def read_spec(path: Path) -> Any:
    """A spec file's mapping (YAML or JSON); UsageError naming what is wrong with it."""
    if not path.is_file():
        raise cli.UsageError(f"spec {path}: no such file")
    text = path.read_text()
    if path.suffix == ".json":
        try:
            return json.loads(text)
        except json.JSONDecodeError as exc:
            raise cli.UsageError(f"spec {path}: not valid JSON ({exc})") from None
    cli.require_extra("yaml", "a YAML spec", "write it as JSON")
    import yaml

    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise cli.UsageError(f"spec {path}: not valid YAML ({exc})") from None


def check_run(
    spec: SweepSpec,
    out: Path,
    cells: Path,
    *,
    backend: str | None,
    address: str | None,
    workers: int,
    figures: bool,
    overwrite: bool,
    resume: bool,
) -> tuple[str, str]:
    """A run's backend and ``--out`` mode, checked before any episode (UsageError otherwise).

    ``out`` is the command's folder, ``cells`` where the spec's cells are (the same for a sweep);
    with ``resume`` every cell already there must be a run of its own settings.
    """
    has_ray = importlib.util.find_spec("ray") is not None
    chosen = backend or ("ray" if address and has_ray else "local")
    if chosen == "ray" and not has_ray:
        raise cli.UsageError('--backend ray needs ray: pip install -e ".[ray]"')
    if address and chosen != "ray":
        raise cli.UsageError("--address is a Ray cluster's: it goes with --backend ray")
    if figures:
        cli.require_extra("matplotlib", "the figures", "pass --no-figures")
    cli.check_workers(workers)
    mode = cli.prepare_out(out, overwrite=overwrite, resume=resume)
    for cell in spec.cells:  # a label too long for a file name fails here, not mid-sweep
        cli.check_writable_path(cells / cell.name, "cell")
    if mode == "resume":
        for cell in spec.cells:
            if (cells / cell.name / RUN_FILE).is_file():
                try:
                    finished_records(cells / cell.name, cell.config)
                except ValueError as exc:
                    raise cli.UsageError(f"{cell.name}: {exc}") from None
    return chosen, mode


PROG = "python -m baselines.sweep"


@cli.command(PROG, resumable=True)
def main(argv: list[str] | None = None) -> list[dict[str, Any]]:
    """The command line (see the module docstring); returns the combined table's rows."""
    prog = PROG
    parser = cli.parser(prog, "mooring-gym-sweep", "Run an evaluation grid")
    parser.add_argument("spec", type=Path, help="the sweep spec (YAML or JSON)")
    parser.add_argument("--out", type=Path, required=True, help="the sweep's folder")
    parser.add_argument(
        "--backend",
        choices=BACKENDS,
        default=None,
        help="local: a process pool; ray: Ray tasks (default: ray with --address, else local)",
    )
    parser.add_argument("--workers", type=cli.positive_int, default=1, help="local workers")
    parser.add_argument("--address", default=None, help="a running Ray cluster's address")
    parser.add_argument("--overwrite", action="store_true", help="replace --out's contents")
    parser.add_argument("--resume", action="store_true", help="run only the missing episodes")
    parser.add_argument("--no-figures", action="store_true", help="skip the cells' figures")
    parser.add_argument(
        "--select",
        action="append",
        default=[],
        metavar="AXIS=VALUE",
        help="run only the cells with this label (repeatable: all must match), e.g. "
        "--select actuators=paper; the other cells of --out are left as they are",
    )
    args = parser.parse_args(argv)

    def plan() -> tuple[SweepSpec, str, str]:
        spec = select_cells(
            load_spec(read_spec(args.spec)), dict(_selection(t) for t in args.select)
        )
        backend, mode = check_run(
            spec,
            args.out,
            args.out,
            backend=args.backend,
            address=args.address,
            workers=args.workers,
            figures=not args.no_figures,
            overwrite=args.overwrite,
            resume=args.resume,
        )
        if mode == "overwrite" and args.select:
            raise cli.UsageError(
                "--overwrite replaces the whole folder, the cells --select leaves out too: "
                "run the selection into another folder, or add it with --resume"
            )
        return spec, backend, mode

    spec, backend, mode = cli.run(prog, plan)
    with cli.writing(args.out, mode, overwrite=args.overwrite, resume=args.resume):
        rows = sweep(
            spec,
            args.out,
            backend=backend,
            workers=args.workers,
            address=args.address,
            resume=mode == "resume",
            figures=not args.no_figures,
        )
    print(_markdown(rows))
    print(f"wrote {args.out}/sweep.md, sweep.csv, sweep.json and {len(spec.cells)} cell folders")
    return rows


if __name__ == "__main__":
    main()
