"""Evaluate any policy on InlineMooring-v0 with the paper's protocol (its §6).

    python -m baselines.evaluate --policy nmpc --episodes 30          # the paper's 3 x 30 runs
    python -m baselines.evaluate --policy pd --scenarios heavy --episodes 5 --workers 2

Every policy acts in the same env (``gymnasium.make("InlineMooring-v0", ...)``); episode i of a
scenario is reset with seed ``--seed + i``, so wind and current directions are random per
episode but the same for every policy. Writes to ``--out``: ``summary.json`` (schema in the
README), ``episodes.csv`` (one row per episode), ``trajectories/<scenario>_<i>.csv`` (one row per
0.8 s step), ``report.md`` (the paper's Tables 3 and 4 and the time per control iteration, beside
the paper's figures) and, unless ``--no-figures``, the figures of ``baselines.running.plots``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, fields
from pathlib import Path
from typing import Any

import mooring_gym
from baselines.common import cli
from baselines.common.files import plain, provenance_history, write_csv, write_json, write_text
from baselines.common.run_lock import writer_lock
from baselines.controllers.nmpc import NMPC_PRESETS
from baselines.controllers.policies import check_policy_spec
from baselines.running.engine import Backend, Job, JobResult, LocalBackend
from baselines.running.protocol import (
    START_CHOICES,
    TRAJECTORY_COLUMNS,
    WORLD_OPTIONS,
    EvalConfig,
)
from baselines.running.records import INDEX, file_hash, read_index, record_problems, write_index
from baselines.running.report import render_report, summarize
from mooring_gym.gusts import GUST_PRESETS
from mooring_gym.observation import OBSERVATIONS
from mooring_gym.plant import PLANT_PRESETS
from mooring_gym.randomisation import RANDOMISATION_PRESETS
from mooring_gym.sensors import SENSOR_PRESETS

RUN_FILE = "run.json"
"""The run's configuration, written before its first episode; ``--resume`` requires the same."""
RECORDS = "records"
"""Folder of one JSON record per finished episode (written atomically when it finishes)."""


def _task_name(scenario: str, index: int) -> str:
    return f"{scenario}_{index:03d}"


LATER_DEFAULTS = {
    f.name: f.default
    for f in fields(EvalConfig)
    if f.name in ("plant", "gusts", "sensors", "randomisation", "observation")
}
"""Settings added after the first runs were written, at their defaults: a run folder that does
not name them ran with them, so its identity leaves them out."""


def run_identity(config: EvalConfig) -> dict[str, Any]:
    """What ``run.json`` holds for a run of ``config`` (a resumed run must hold the same)."""
    return normalised_identity(
        {"format": "mooring-gym evaluation v1", "config": plain(asdict(config))}
    )


def normalised_identity(identity: Any) -> Any:
    """A run identity without the :data:`LATER_DEFAULTS` at their defaults or its provenance."""
    if not isinstance(identity, dict) or not isinstance(identity.get("config"), dict):
        return identity
    config = {k: v for k, v in identity["config"].items() if LATER_DEFAULTS.get(k, object()) != v}
    return {**{k: v for k, v in identity.items() if k != "provenance"}, "config": config}


def run_provenance(out: Path) -> list[dict[str, Any]]:
    """What wrote the folder's episodes, oldest first (:func:`baselines.common.files.provenance`).

    One entry for the first run and one for each resume by other code; empty for a folder
    written before runs recorded it.
    """
    try:
        made_by = json.loads((out / RUN_FILE).read_text()).get("provenance", [])
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, AttributeError):
        return []
    return [p for p in made_by if isinstance(p, dict)] if isinstance(made_by, list) else []


UNRECORDED = {"version": "unknown", "commit": "unknown", "note": "written before provenance"}
"""The provenance of a resumed folder's episodes from before ``run.json`` recorded it."""


def _record_provenance(out: Path, config: EvalConfig, resume: bool) -> list[dict[str, Any]]:
    """Write ``run.json`` with this process's provenance added; returns the folder's list.

    A resume by other code (another version, commit or platform) adds an entry and says so: the
    folder's episodes then come from more than one build, and its summary lists each.
    """
    earlier = (run_provenance(out) or [UNRECORDED]) if resume else []
    made_by = provenance_history(earlier)
    if made_by == earlier:
        return made_by
    if earlier:
        theirs, ours = earlier[-1], made_by[-1]
        cli.warn(
            f"{out}: resuming a run of mooring-gym {theirs.get('version')} (commit "
            f"{str(theirs.get('commit'))[:12]}) with {ours['version']} (commit "
            f"{str(ours['commit'])[:12]}); its summary lists both"
        )
    write_json(out / RUN_FILE, {**run_identity(config), "provenance": made_by})
    return made_by


LEGACY_NOTICE = "its records are checked, not hashed"
"""How a folder from before the record index is read (a notice, not a problem)."""


def finished_records(
    out: Path,
    config: EvalConfig,
    report: Callable[[str], None] | None = None,
    trajectory_required: bool = True,
) -> dict[str, dict[str, Any]]:
    """The finished, sound episodes of ``out`` by task name, if it is a run of ``config``.

    Raises UsageError when ``out`` holds a run of another configuration (its episodes would mix
    with this one's). An episode counts as finished when its record and trajectory both exist
    (each is renamed into place only when complete) and pass :mod:`baselines.running.records`'
    checks;
    ``report`` is told of every record that does not (it runs again) and of every file in
    ``records/`` that is no episode of the run (it is ignored). ``trajectory_required=False``
    also keeps a sound record whose trajectory is gone (see :func:`verified_summary`).
    """
    run_file = out / RUN_FILE
    if not run_file.is_file():
        raise cli.UsageError(f"--resume: {out} has no {RUN_FILE}; it is not an evaluation folder")
    try:
        saved = json.loads(run_file.read_text())
    except (UnicodeDecodeError, json.JSONDecodeError):
        raise cli.UsageError(f"--resume: {run_file} is not valid JSON") from None
    saved = normalised_identity(saved)
    if saved != run_identity(config):
        theirs = saved.get("config", {}) if isinstance(saved, dict) else {}
        theirs = theirs if isinstance(theirs, dict) else {}
        ours = run_identity(config)["config"]
        differ = sorted(k for k in set(theirs) | set(ours) if theirs.get(k) != ours.get(k))
        raise cli.UsageError(
            f"--resume: {out} holds a run with other settings ({', '.join(differ) or 'format'});"
            " use --overwrite or another --out"
        )
    planned = {
        _task_name(sc, i): (sc, i, config.seed + i)
        for sc in config.scenarios
        for i in range(config.episodes)
    }
    index = read_index(out)
    if index is None and report is not None and (out / RECORDS).is_dir():
        report(f"{out} has no {INDEX} (written before 0.2.1): {LEGACY_NOTICE}")
    records = {}
    for path in sorted((out / RECORDS).glob("*")):
        name = path.stem if path.suffix == ".json" else path.name
        record, problems = record_problems(
            out, name, planned, TRAJECTORY_COLUMNS, index, trajectory_required
        )
        if record is not None:
            records[name] = record
        elif report is not None and name not in planned:
            report(f"{path}: not an episode of this run; ignored")
        elif report is not None and problems != ["its trajectory is missing"]:
            report(f"{path}: {'; '.join(problems)}; the episode runs again")
    return records


def check_finished_run(out: Path, option: str = "--runs") -> EvalConfig:
    """The configuration of ``out``, a finished run every episode of which passes the checks.

    UsageError naming the folder otherwise (no run, missing episodes, a record that fails
    :mod:`baselines.running.records`' checks): what reads a finished run reads sound files only.
    """
    try:
        saved = json.loads((out / RUN_FILE).read_text())
        config = EvalConfig(**{**saved["config"], "scenarios": tuple(saved["config"]["scenarios"])})
    except FileNotFoundError:
        raise cli.UsageError(f"{option} {out}: not an evaluation folder (no {RUN_FILE})") from None
    except (OSError, UnicodeDecodeError, ValueError, TypeError, KeyError) as exc:
        raise cli.UsageError(f"{option} {out}: {RUN_FILE} is not a run's ({exc})") from None
    problems: list[str] = []
    records = finished_records(out, config, report=problems.append)
    planned = len(config.scenarios) * config.episodes
    problems = [p for p in problems if not p.endswith(LEGACY_NOTICE)]
    if len(records) < planned:
        first = f"; {problems[0]}" if problems else ""
        raise cli.UsageError(
            f"{option} {out}: {planned - len(records)} of its {planned} episodes are missing or "
            f"fail the checks{first} (finish it with evaluate --resume)"
        )
    return config


def verified_summary(out: Path, config: EvalConfig) -> tuple[dict[str, Any] | None, str]:
    """The summary of a finished run of ``config`` in ``out``, recomputed from its records.

    Every planned episode's record must pass :mod:`baselines.running.records`' checks (its
    trajectory
    too, where it is kept); ``summary.json`` itself is not trusted. Returns (None, why) otherwise.
    """
    problems: list[str] = []
    try:
        records = finished_records(out, config, problems.append, trajectory_required=False)
    except cli.UsageError as exc:
        return None, str(exc)
    planned = len(config.scenarios) * config.episodes
    problems = [p for p in problems if not p.endswith(LEGACY_NOTICE)]
    if len(records) < planned:
        first = f" ({problems[0]})" if problems else ""
        return None, f"{planned - len(records)} of its {planned} episodes are missing{first}"
    wall, made_by = _previous_wall_time(out), run_provenance(out)
    return _partial_summary(list(records.values()), config, planned, wall, made_by), ""


def _partial_summary(
    records: list[dict[str, Any]],
    config: EvalConfig,
    planned: int,
    wall: float,
    made_by: list[dict[str, Any]],
) -> dict[str, Any]:
    done = sorted(records, key=lambda r: (config.scenarios.index(r["scenario"]), r["episode"]))
    summary = summarize(done, config.scenarios) if done else {"scenarios": {}}
    summary["config"] = asdict(config)
    summary["config"]["scenarios"] = list(config.scenarios)
    summary["complete"] = len(done) == planned
    summary["episodes_done"] = len(done)
    summary["episodes_planned"] = planned
    summary["wall_time_s"] = wall
    summary["provenance"] = made_by
    return summary


def _previous_wall_time(out: Path) -> float:
    """The ``wall_time_s`` of a folder's last summary [s] (0 without a readable one)."""
    try:
        wall = json.loads((out / "summary.json").read_text()).get("wall_time_s")
    except (OSError, json.JSONDecodeError, AttributeError):
        return 0.0
    ok = isinstance(wall, int | float) and math.isfinite(wall) and wall >= 0.0
    return float(wall) if ok else 0.0


def _hashes(out: Path, name: str) -> dict[str, str]:
    """The index entry of episode ``name``: its record's and trajectory's SHA-256."""
    return {
        "record": file_hash(out / RECORDS / f"{name}.json"),
        "trajectory": file_hash(out / "trajectories" / f"{name}.csv"),
    }


class RunFolder:
    """An evaluation folder being filled: its planned episodes, the finished ones, the files.

    Each episode's record and trajectory are written atomically as it finishes, and
    ``summary.json`` is rewritten after every episode, marked ``"complete": false`` until the
    last: an interrupted run leaves a valid partial summary. ``resume=True`` keeps the finished
    episodes of a folder of the same configuration (and refuses one of another).
    """

    def __init__(self, out: Path, config: EvalConfig, resume: bool = False, key: str = "") -> None:
        self.out, self.config, self.key = out, config, key
        self.jobs = [
            Job(key, config, sc, i, config.seed + i)
            for sc in config.scenarios
            for i in range(config.episodes)
        ]
        finished = finished_records(out, config, report=cli.warn) if resume else {}
        out.mkdir(parents=True, exist_ok=True)
        # A folder none of whose episodes is kept starts its provenance afresh.
        self.provenance = _record_provenance(out, config, resume and bool(finished))
        index = read_index(out) if resume else {}
        if index is None:  # a folder from before the index: its checked records join it now
            index = {name: _hashes(out, name) for name in finished}
        self.index = {k: v for k, v in index.items() if k in finished}
        self.resumed = len(finished)
        self.records = list(finished.values())
        self.todo = [j for j in self.jobs if _task_name(j.scenario, j.episode) not in finished]
        # A resumed run's duration includes the time of the episodes it keeps (the earlier
        # summary's); a folder whose records are gone is run again from zero.
        self.wall_before = _previous_wall_time(out) if self.resumed else 0.0
        self.start = time.perf_counter()

    def add(self, result: JobResult) -> dict[str, Any]:
        """Write a finished episode's files; returns its record as a resumed run reads it."""
        job, record, rows = result
        name = _task_name(job.scenario, job.episode)
        write_csv(self.out / "trajectories" / f"{name}.csv", TRAJECTORY_COLUMNS, rows)
        write_json(self.out / RECORDS / f"{name}.json", record)
        self.index[name] = _hashes(self.out, name)
        write_index(self.out, self.index)  # last: the episode is finished
        self.records.append(json.loads(json.dumps(plain(record))))
        write_json(self.out / "summary.json", self.summary())
        return record

    def summary(self) -> dict[str, Any]:
        """The summary of the episodes finished so far."""
        wall = self.wall_before + time.perf_counter() - self.start
        return _partial_summary(self.records, self.config, len(self.jobs), wall, self.provenance)

    def finish(self, figures: bool = True) -> dict[str, Any]:
        """episodes.csv, summary.json, report.md (and the figures) of the finished run."""
        config = self.config
        self.records.sort(key=lambda r: (config.scenarios.index(r["scenario"]), r["episode"]))
        write_index(self.out, self.index)  # a resumed folder from before the index gets one
        _write_episodes(self.out / "episodes.csv", self.records)
        summary = self.summary()
        write_json(self.out / "summary.json", summary)
        write_text(self.out / "report.md", render_report(summary))
        if figures:
            from baselines.running.plots import plot_run

            plot_run(self.out)
        return summary


def progress_line(
    done: int, total: int, elapsed: float, ran: int, record: dict[str, Any], run: str = ""
) -> str:
    """One line of progress after an episode: its outcome and KPIs, elapsed time and ETA.

    ``ran`` episodes took ``elapsed`` seconds (resumed ones excluded); ``run`` names the run the
    episode belongs to (a sweep's cell), if any.
    """
    eta = elapsed / max(ran, 1) * (total - done)
    mean_cte = record["mean_cte_m"]
    cte_text = "n/a" if mean_cte is None else f"{mean_cte:.3f} m"
    where = f"{run} " if run else ""
    return (
        f"[{done}/{total}] {where}{record['scenario']} episode {record['episode']} (seed "
        f"{record['seed']}): {record['outcome']}, mean|CTE| {cte_text}, decision "
        f"{record['decision_time_ms']['median']:.2f} ms median; elapsed {elapsed:.0f} s,"
        f" ETA {eta:.0f} s"
    )


def evaluate(
    config: EvalConfig,
    out: Path,
    workers: int = 1,
    figures: bool = True,
    quiet: bool = False,
    resume: bool = False,
    backend: Backend | None = None,
) -> dict[str, Any]:
    """Run the evaluation and write its folder (see :class:`RunFolder`); returns the summary.

    The episodes run on ``backend`` (default: :class:`~baselines.running.engine.LocalBackend` with
    ``workers`` processes); the result equals an uninterrupted serial run whatever the backend
    (the episodes are independent and seeded).
    """
    with writer_lock(out, take_over=resume):
        return _evaluate(config, out, workers, figures, quiet, resume, backend)


def _evaluate(
    config: EvalConfig,
    out: Path,
    workers: int,
    figures: bool,
    quiet: bool,
    resume: bool,
    backend: Backend | None,
) -> dict[str, Any]:
    folder = RunFolder(out, config, resume)
    if folder.resumed and not quiet:
        print(
            f"resuming {out}: {folder.resumed} of {len(folder.jobs)} episodes finished, "
            f"{len(folder.todo)} to run",
            file=sys.stderr,
            flush=True,
        )
    engine = LocalBackend(workers) if backend is None else backend
    for ran, result in enumerate(engine.run(folder.todo), start=1):
        record = folder.add(result)
        if not quiet:
            elapsed = time.perf_counter() - folder.start
            line = progress_line(len(folder.records), len(folder.jobs), elapsed, ran, record)
            print(line, file=sys.stderr, flush=True)
    return folder.finish(figures)


def _episode_row(r: dict[str, Any]) -> dict[str, Any]:
    """One row of episodes.csv from an episode record."""
    row = {k: r[k] for k in ("scenario", "episode", "seed", "outcome")}
    row["mooring_success"] = int(r["mooring_success"])
    for k in (
        "mean_cte_m",
        "max_cte_m",
        "mean_he_deg",
        "max_he_deg",
        "arrival_time_s",
        "duration_s",
        "steps",
        "hold_checks_passed",
        "quay_contacts",
        "solver_failures",
    ):
        row[k] = r[k]
    for k in ("median", "p95", "max"):
        row[f"decision_{k}_ms"] = r["decision_time_ms"][k]
    for k in ("wind_north", "wind_east", "current_north", "current_east"):
        row[k] = r["disturbance"][k]
    hold = r["station_keeping"]
    row["holding_azimuth_force_N"] = hold["azimuth_force_N"]
    row["holding_bow_force_N"] = hold["bow_force_N"]
    row["holding_feasible"] = int(hold["feasible"])
    bound = r["hold_bound"]
    row["holdable"] = int(bound["holdable"])
    row["hold_violation_m"] = bound["violation_m"]
    for k, v in r.get("vessel", {}).items():  # the drawn vessel, with --randomisation only
        row[f"vessel_{k}"] = v
    return row


def _write_episodes(path: Path, records: list[dict[str, Any]]) -> None:
    rows = [_episode_row(r) for r in records]
    write_csv(path, list(rows[0]), [list(row.values()) for row in rows])


def add_world_arguments(parser: Any) -> None:
    """The world's and the NMPC's options of the evaluation's command line (also distill's)."""
    add_world_flags(parser)
    add_nmpc_flags(parser)


WORLD_FLAG_DEFAULTS: dict[str, str] = {
    f.name: str(f.default) for f in fields(EvalConfig) if f.name in WORLD_OPTIONS
}
"""The evaluation's world when a flag is left out (:class:`EvalConfig`'s: the paper's protocol)."""


def add_world_flags(parser: Any, defaults: bool = True) -> None:
    """The world's flags of a command (:data:`WORLD_FLAG_DEFAULTS`' names, ``--plant`` …).

    ``defaults``: the evaluation's (the paper's protocol); without, a flag left out is absent
    from the parsed arguments (training leaves it to its hyperparameters' ``env_kwargs``, else
    to the env), and the flags are a group of their own that says so.
    """
    if not defaults:
        parser = parser.add_argument_group(
            "world", "left out: the hyperparameters' env_kwargs, else the env's default"
        )

    def default(name: str) -> str:
        return WORLD_FLAG_DEFAULTS[name] if defaults else argparse.SUPPRESS

    parser.add_argument("--actuators", default=default("actuators"), choices=["paper", "realistic"])
    parser.add_argument("--vessel", default=default("vessel"), choices=["loaded", "ballast"])
    parser.add_argument(
        "--plant",
        default=default("plant"),
        choices=sorted(PLANT_PRESETS),
        help="paper: the paper's model; realistic: hydrodynamics and thruster dynamics",
    )
    parser.add_argument(
        "--gusts",
        default=default("gusts"),
        choices=sorted(GUST_PRESETS),
        help="none: constant wind and current; standard: Harris gusts, varying current",
    )
    parser.add_argument(
        "--sensors",
        default=default("sensors"),
        choices=sorted(SENSOR_PRESETS),
        help="ideal: the exact state; rtk, dgps: GNSS noise and delay",
    )
    parser.add_argument(
        "--randomisation",
        default=default("randomisation"),
        choices=sorted(RANDOMISATION_PRESETS),
        help="none: the vessel preset; standard: loading and coefficients drawn per episode",
    )
    parser.add_argument(
        "--start",
        default=default("start"),
        choices=START_CHOICES,
        help="paper: start on the route at rest; random: the env's default; approach: the last "
        "200 m at cruise speed",
    )
    parser.add_argument(
        "--observation",
        default=default("observation"),
        choices=list(OBSERVATIONS),
        help="standard: the 28 fields; estimate: and the EKF's estimate on the sensors' reports",
    )


def add_nmpc_flags(parser: Any) -> None:
    """The NMPC's options of a command line (:func:`nmpc_options`)."""
    parser.add_argument(
        "--nmpc-preset",
        default=None,
        choices=sorted(NMPC_PRESETS),
        help="the NMPC's settings: paper (default), or realistic: the reference controller of the "
        "realistic world (EKF, the plant's model, a planned approach; docs/nmpc.md); the other "
        "NMPC options override it",
    )
    parser.add_argument("--horizon", type=cli.positive_int, default=None, help="NMPC horizon N_p")
    parser.add_argument("--solver", default=None, choices=["ipopt", "fatrop"], help="NMPC solver")
    parser.add_argument(
        "--substeps", type=cli.positive_int, default=None, help="NMPC RK4 steps per stage"
    )
    parser.add_argument(
        "--prediction-model",
        default=None,
        choices=["paper", "plant"],
        help="NMPC prediction model: the paper's, or the env's plant's hull terms",
    )
    parser.add_argument(
        "--estimator",
        default=None,
        choices=["none", "ekf"],
        help="NMPC state: the measurement and the episode's disturbance, or an EKF's estimate",
    )
    parser.add_argument(
        "--nmpc-creep",
        default=None,
        choices=["env", "on", "off"],
        help="the NMPC reference's creep floor: the env's governor, always on, or off",
    )


def nmpc_options(args: Any) -> dict[str, Any]:
    """The NMPCConfig overrides given on the command line of :func:`add_world_arguments`."""
    return {
        k: v
        for k, v in (
            ("preset", args.nmpc_preset),
            ("horizon", args.horizon),
            ("solver", args.solver),
            ("stage_substeps", args.substeps),
            ("prediction_model", args.prediction_model),
            ("estimator", args.estimator),
            ("creep", args.nmpc_creep),
        )
        if v is not None
    }


def world_options(args: Any) -> dict[str, Any]:
    """The EvalConfig fields of the world given on the command line (and the NMPC's options)."""
    return {**{name: getattr(args, name) for name in WORLD_OPTIONS}, "nmpc": nmpc_options(args)}


PROG = "python -m baselines.evaluate"


@cli.command(PROG, resumable=True)
def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Command-line entry point (``mooring-gym-evaluate``)."""
    prog = PROG
    parser = cli.parser(prog, "mooring-gym-evaluate", __doc__.splitlines()[0].rstrip("."))
    parser.add_argument(
        "--policy",
        default="nmpc",
        help="nmpc | pd | random | ALGO:PATH[@STATS] (SB3 model) | distilled:PATH (a distilled "
        "NMPC or ensemble .npz) | module:factory",
    )
    parser.add_argument(
        "--scenarios",
        nargs="+",
        default=["none", "mild", "heavy"],
        choices=sorted(mooring_gym.SCENARIOS),
    )
    parser.add_argument(
        "--episodes", type=cli.positive_int, default=30, help="episodes per scenario"
    )
    parser.add_argument(
        "--seed", type=cli.non_negative_int, default=0, help="episode i uses seed + i"
    )
    parser.add_argument("--workers", type=cli.positive_int, default=1, help="parallel processes")
    parser.add_argument(
        "--out", type=Path, default=None, help="run folder (default runs/eval-<policy>-<actuators>)"
    )
    parser.add_argument("--overwrite", action="store_true", help="replace an existing run folder")
    parser.add_argument(
        "--resume", action="store_true", help="keep the finished episodes of --out, run the rest"
    )
    add_world_arguments(parser)
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    args = parser.parse_args(argv)
    nmpc = nmpc_options(args)
    label = args.policy.replace(":", "-").replace("/", "_").replace("@", "_")
    out = args.out or Path("runs") / f"eval-{label}-{args.actuators}"

    def plan() -> tuple[EvalConfig, str]:
        if nmpc and args.policy != "nmpc":
            raise cli.UsageError(
                "--nmpc-preset, --horizon, --solver, --substeps, --prediction-model, --estimator "
                "and --nmpc-creep apply to --policy nmpc only"
            )
        check_policy_spec(args.policy, nmpc)
        if not args.no_figures:
            cli.require_extra("matplotlib", "the figures", "pass --no-figures")
        cli.check_workers(args.workers)
        mode = cli.prepare_out(out, overwrite=args.overwrite, resume=args.resume)
        config = EvalConfig(
            policy=args.policy,
            scenarios=tuple(args.scenarios),
            episodes=args.episodes,
            seed=args.seed,
            **world_options(args),
        )
        if mode == "resume":
            try:
                finished_records(out, config)
            except ValueError as exc:
                raise cli.UsageError(str(exc)) from None
        return config, mode

    config, mode = cli.run(prog, plan)
    with cli.writing(out, mode, overwrite=args.overwrite, resume=args.resume):
        summary = evaluate(
            config, out, workers=args.workers, figures=not args.no_figures, resume=mode == "resume"
        )
    print(render_report(summary))
    print(
        f"wrote {out}/summary.json, report.md, episodes.csv, records/, trajectories/"
        + ("" if args.no_figures else ", figures")
    )
    return summary


if __name__ == "__main__":
    main()
