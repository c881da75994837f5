"""Result files: written atomically (temporary file + rename), JSON strict (no NaN/Infinity)."""

from __future__ import annotations

import csv
import io
import json
import math
import os
import platform
import subprocess
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "file_beside",
    "plain",
    "print_json",
    "provenance",
    "provenance_history",
    "read_format_json",
    "write_bytes",
    "write_csv",
    "write_json",
    "write_text",
]


def provenance() -> dict[str, Any]:
    """What made a result: the package version, the commit, Python, NumPy and the platform.

    ``commit`` is ``"unknown"`` outside a git checkout (an installed wheel), and ``modified``
    then None; in a checkout ``modified`` says whether the code that makes results (the package,
    the baselines, the benchmark scripts, the project file) had uncommitted changes. Changes in
    ``results/``, which a run itself rewrites, do not count.
    """
    from mooring_gym import __version__

    made_by = {
        "version": __version__,
        "commit": "unknown",
        "modified": None,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "platform": platform.platform(),
    }
    here = Path(__file__).resolve().parents[2]  # the checkout (when installed editable)
    if not (here / ".git").exists():
        return made_by
    try:
        commit = _git(here, "rev-parse", "HEAD")
        code = ("mooring_gym", "baselines", "benchmarks", "pyproject.toml")
        dirty = _git(here, "status", "--porcelain", "--untracked-files=no", "--", *code)
    except (OSError, subprocess.CalledProcessError):
        return made_by
    return {**made_by, "commit": commit, "modified": bool(dirty)}


def provenance_history(earlier: Any) -> list[dict[str, Any]]:
    """``earlier`` (a run's provenance list as read from its file) with this process's added.

    Added only when it differs from the last entry, so a list has one entry per build that
    wrote into the run; a value that is no list (a file from before provenance) counts as none.
    """
    made_by = [p for p in earlier if isinstance(p, dict)] if isinstance(earlier, list) else []
    ours = provenance()
    return made_by if made_by and made_by[-1] == ours else [*made_by, ours]


def _git(checkout: Path, *arguments: str) -> str:
    return subprocess.run(
        ["git", *arguments], cwd=checkout, capture_output=True, text=True, check=True
    ).stdout.strip()


def file_beside(model: Path, name: str) -> Path | None:
    """The file ``name`` that goes with a model file; None if there is none.

    ``<stem>_<name>``, else the folder's ``name`` (the layout of ``baselines.learning.train``).
    """
    for candidate in (model.with_name(f"{model.stem}_{name}"), model.with_name(name)):
        if candidate.is_file():
            return candidate
    return None


def read_format_json(path: Path, file_format: str, what: str) -> dict[str, Any]:
    """The mapping in a JSON file whose ``format`` is ``file_format``; ValueError otherwise.

    ``what`` names the file in the message (``"normalization statistics"``).
    """
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"{what} {path}: not valid JSON ({exc})") from exc
    if not isinstance(data, dict) or data.get("format") != file_format:
        raise ValueError(f"{what} {path}: not a {file_format!r} file")
    return data


def write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically: a reader sees the old file or the new, never half."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_text(path: Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    write_bytes(path, text.encode("utf-8"))


def plain(value: Any) -> Any:
    """``value`` as strict-JSON data: NaN and ±inf become None, NumPy scalars and arrays Python."""
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_json(path: Path, data: Any) -> None:
    """Write ``data`` as indented strict JSON (``allow_nan=False`` after :func:`plain`)."""
    write_text(path, json.dumps(plain(data), indent=2, allow_nan=False, default=str) + "\n")


def print_json(result: dict[str, Any], out: Path | None) -> dict[str, Any]:
    """Print ``result`` as strict JSON and, with ``out``, write it there too (atomically)."""
    print(json.dumps(plain(result), indent=2, allow_nan=False, default=str))
    if out is not None:
        write_json(out, result)
    return result


def write_csv(path: Path, header: Sequence[str], rows: Iterable[Sequence[Any]]) -> None:
    """Write a CSV file (header + rows) atomically."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    write_text(path, buffer.getvalue())
