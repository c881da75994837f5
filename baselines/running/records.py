"""Episode records checked before they are trusted: their schema, their run, their hashes.

A run folder's ``records/<scenario>_<i>.json`` and ``trajectories/<scenario>_<i>.csv`` are what
``--resume`` keeps and what the summary is computed from. Before a record is kept it must:

* be named for a planned episode (a scenario of the run, an index below its episode count);
* hold that scenario, index and seed (``seed + i``);
* have every KPI of the right type, finite and in its physical range (|CTE| in [0, 10 km],
  |HE| in [0°, 180°], steps in [1, the step limit], the duration ``steps × 0.8 s``, …) and an
  outcome from :data:`~mooring_gym.info.OUTCOMES` agreeing with ``mooring_success``;
* have a trajectory with the trajectory file's columns and one complete row per step;
* match the SHA-256 of both files in the run's :data:`INDEX`, written after each episode.

The hashes detect a record or trajectory changed, truncated or copied in from another run after
it was written. They are not a signature: whoever can edit the files can recompute the index, so
they protect against accidents and mix-ups, not against a forger.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, TypeGuard

from baselines.common.files import write_json
from mooring_gym.info import OUTCOMES
from mooring_gym.task import CONTROL_DT, MAX_EPISODE_STEPS

__all__ = [
    "INDEX",
    "INDEX_FORMAT",
    "check_record",
    "check_trajectory",
    "file_hash",
    "read_index",
    "record_problems",
    "write_index",
]

INDEX = "records.sha256.json"
"""The run folder's index: each finished episode's record and trajectory SHA-256."""
INDEX_FORMAT = "mooring-gym record index v1"

MAX_CTE_M = 1e4
"""Bound of a cross-track error [m]: far beyond the port (the route is about 1.5 km long)."""
_NAME = re.compile(r"(?P<scenario>[a-z_]+)_(?P<index>\d{3,})")


def file_hash(path: Path) -> str:
    """The SHA-256 of a file's bytes (hex)."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def read_index(out: Path) -> dict[str, dict[str, str]] | None:
    """The run's index (task name → {"record", "trajectory"} hashes); None without one.

    An index that is not one (unreadable, another format) counts as empty: every record is then
    unconfirmed and runs again.
    """
    path = out / INDEX
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    if not isinstance(data, dict) or data.get("format") != INDEX_FORMAT:
        return {}
    entries = data.get("episodes")
    if not isinstance(entries, dict):
        return {}
    return {
        k: v
        for k, v in entries.items()
        if isinstance(v, dict) and all(isinstance(v.get(f), str) for f in ("record", "trajectory"))
    }


def write_index(out: Path, entries: Mapping[str, Mapping[str, str]]) -> None:
    """Write the index atomically."""
    write_json(out / INDEX, {"format": INDEX_FORMAT, "episodes": dict(sorted(entries.items()))})


def _is_int(value: Any) -> TypeGuard[int]:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value: Any) -> TypeGuard[float]:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _count(record: Mapping[str, Any], key: str, high: int, problems: list[str]) -> None:
    value = record.get(key)
    if not _is_int(value) or not 0 <= value <= high:
        problems.append(f"{key} {value!r} is not a whole number in [0, {high}]")


def _measure(
    record: Mapping[str, Any], key: str, high: float, problems: list[str], optional: bool = False
) -> None:
    value = record.get(key)
    if value is None and optional:
        return
    if not _is_number(value) or not 0.0 <= value <= high:
        problems.append(f"{key} {value!r} is not a finite number in [0, {high:g}]")


def _numbers(record: Mapping[str, Any], key: str, keys: Sequence[str], problems: list[str]) -> None:
    """``record[key]`` a mapping with finite numbers under ``keys`` (all of them, if empty)."""
    value = record.get(key)
    if not isinstance(value, dict):
        problems.append(f"{key} is not a mapping")
        return
    for k in keys or list(value):
        if not _is_number(value.get(k)):
            problems.append(f"{key}.{k} {value.get(k)!r} is not a finite number")


def check_record(
    record: Any,
    *,
    scenario: str,
    episode: int,
    seed: int,
    max_steps: int = MAX_EPISODE_STEPS,
    control_dt: float = CONTROL_DT,
) -> list[str]:
    """What is wrong with an episode record of ``scenario``'s episode ``episode`` (empty: none)."""
    if not isinstance(record, dict):
        return [f"it is a {type(record).__name__}, not a mapping"]
    problems: list[str] = []
    for key, expected in (("scenario", scenario), ("episode", episode), ("seed", seed)):
        value = record.get(key)
        if value != expected or isinstance(value, bool) or type(value) is not type(expected):
            problems.append(f"{key} is {value!r}, the file is of {expected!r}")
    outcome = record.get("outcome")
    if outcome not in OUTCOMES:
        problems.append(f"outcome {outcome!r} is not one of {list(OUTCOMES)}")
    success = record.get("mooring_success")
    if not isinstance(success, bool):
        problems.append(f"mooring_success {success!r} is not true or false")
    elif success != (outcome == "moored"):
        problems.append(f"mooring_success {success} disagrees with outcome {outcome!r}")
    steps = record.get("steps")
    if not _is_int(steps) or not 1 <= steps <= max_steps:
        problems.append(f"steps {steps!r} is not a whole number in [1, {max_steps}]")
        steps = max_steps
    duration = steps * control_dt
    _measure(record, "duration_s", max_steps * control_dt, problems)
    if _is_number(record.get("duration_s")) and abs(record["duration_s"] - duration) > 1e-6:
        problems.append(f"duration_s {record['duration_s']!r} is not steps x {control_dt} s")
    for key in ("approach_steps", "hold_checks_passed", "quay_contacts", "solver_failures"):
        _count(record, key, steps, problems)
    _measure(record, "arrival_time_s", duration, problems, optional=True)
    _measure(record, "hold_elapsed_s", duration, problems, optional=True)
    for key, high in (
        ("mean_cte_m", MAX_CTE_M),
        ("max_cte_m", MAX_CTE_M),
        ("mean_he_deg", 180.0),
        ("max_he_deg", 180.0),
    ):
        _measure(record, key, high, problems, optional=True)
    for mean, peak in (("mean_cte_m", "max_cte_m"), ("mean_he_deg", "max_he_deg")):
        a, b = record.get(mean), record.get(peak)
        if _is_number(a) and _is_number(b) and a > b * (1 + 1e-9) + 1e-12:
            problems.append(f"{mean} {a} exceeds {peak} {b}")
    _numbers(record, "disturbance", (), problems)
    _numbers(record, "decision_time_ms", ("median", "p95", "max", "mean"), problems)
    hold = record.get("station_keeping")
    _numbers(record, "station_keeping", ("azimuth_force_N", "bow_force_N"), problems)
    if isinstance(hold, dict) and not isinstance(hold.get("feasible"), bool):
        problems.append("station_keeping.feasible is not true or false")
    bound = record.get("hold_bound")
    if not isinstance(bound, dict) or not isinstance(bound.get("holdable"), bool):
        problems.append("hold_bound.holdable is not true or false")
    else:
        violation = bound.get("violation_m")
        if violation is not None and not (_is_number(violation) and violation >= 0.0):
            problems.append(f"hold_bound.violation_m {violation!r} is not a length >= 0")
    if "vessel" in record:
        _numbers(record, "vessel", (), problems)
    if "estimator_resets" in record:
        _count(record, "estimator_resets", steps, problems)
    return problems


def check_trajectory(path: Path, columns: Sequence[str], steps: int) -> str | None:
    """What is wrong with a trajectory file of ``steps`` rows of ``columns`` (None: nothing)."""
    try:
        with open(path, newline="") as fh:
            rows = csv.reader(fh)
            header = next(rows, None)
            if header != list(columns):
                return f"{path.name}'s columns are not the trajectory file's"
            count = 0
            for row in rows:
                if len(row) != len(columns):
                    return f"{path.name}'s row {count + 1} has {len(row)} of {len(columns)} fields"
                count += 1
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        return f"{path.name} cannot be read ({exc})"
    if count != steps:
        return f"{path.name} has {count} rows, the record {steps} steps"
    return None


def record_problems(
    out: Path,
    name: str,
    planned: Mapping[str, tuple[str, int, int]],
    columns: Sequence[str],
    index: Mapping[str, Mapping[str, str]] | None,
    trajectory_required: bool = True,
) -> tuple[dict[str, Any] | None, list[str]]:
    """Read and check ``out``'s record ``name``: (the record if it is sound, its problems).

    ``planned`` maps the run's task names to (scenario, episode, seed); ``index`` is the run's
    :func:`read_index` (None: a folder written before the index, its hashes not checked).
    Without ``trajectory_required`` a record whose trajectory is gone (a summary folder kept
    without its bulk) is checked alone: its schema and its hash.
    """
    match = _NAME.fullmatch(name)
    if match is None or name not in planned:
        return None, ["not an episode of this run"]
    scenario, episode, seed = planned[name]
    record_path = out / "records" / f"{name}.json"
    trajectory_path = out / "trajectories" / f"{name}.csv"
    has_trajectory = trajectory_path.is_file()
    if not has_trajectory and trajectory_required:
        return None, ["its trajectory is missing"]
    try:
        record = json.loads(record_path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        return None, [f"not valid JSON ({exc})"]
    problems = check_record(record, scenario=scenario, episode=episode, seed=seed)
    if not problems and has_trajectory:
        bad = check_trajectory(trajectory_path, columns, record["steps"])
        problems += [bad] if bad else []
    if not problems and index is not None:
        entry = index.get(name)
        if entry is None:
            problems.append(f"it is not in {INDEX} (written after it, or removed from it)")
        elif entry["record"] != file_hash(record_path):
            problems.append(f"it changed after it was written (its hash is not {INDEX}'s)")
        elif has_trajectory and entry["trajectory"] != file_hash(trajectory_path):
            problems.append(f"its trajectory changed after it was written (not {INDEX}'s hash)")
    return (record if not problems else None), problems
