"""One writer per run folder: an exclusive lock file, created atomically, released at exit.

Two commands started at once into the same ``--out`` both see an empty folder; without a lock
both would run and one's episodes would be lost. The writer creates ``<out>/.writer.lock`` with
``O_CREAT | O_EXCL`` (atomic on a local file system and on NFSv3 and later), holding its host,
process id, the process's start time and when it started writing; a second writer is refused
with that holder named. A lock whose process is gone (same host, no such process, or another
process under the same id) is *stale*: reported, and taken over only when the user asks to
finish (``--resume``) or replace (``--overwrite``) the run, or when the folder holds nothing
else. A lock held on another host cannot be checked and is never taken over.
"""

from __future__ import annotations

import json
import os
import secrets
import socket
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["LOCK_NAME", "FolderBusyError", "Holder", "holder", "writer_lock"]

LOCK_NAME = ".writer.lock"
"""The lock's file name inside the run folder (not a result: ``--out``'s checks ignore it)."""

# Locks this process holds: folder -> token. A command that locks ``--out`` and then calls a
# library function that locks it again (evaluate inside a sweep cell) is one writer.
_HELD: dict[Path, str] = {}


class FolderBusyError(RuntimeError):
    """The folder has another writer (or a stale lock the caller may not take over)."""


@dataclass(frozen=True)
class Holder:
    """Who holds a lock, as its file says.

    Attributes:
        host: Host name of the writer.
        pid: Its process id.
        process_start: The process's start time in clock ticks since boot (Linux), else None:
            tells a reused pid from the writer.
        started: When it took the lock (ISO 8601, UTC).
        command: Its command line.
    """

    host: str
    pid: int
    process_start: int | None
    started: str
    command: str

    def describe(self) -> str:
        """``pid 123 on host h since 2026-12-21T10:00:00Z (python -m baselines.sweep …)``."""
        return f"pid {self.pid} on host {self.host} since {self.started} ({self.command})"

    def alive(self) -> bool | None:
        """Whether the writer still runs: None when it cannot be told (another host)."""
        if self.host != socket.gethostname():
            return None
        try:
            os.kill(self.pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:  # another user's process under that id
            pass
        ours = _process_start(self.pid)
        return self.process_start is None or ours is None or ours == self.process_start


def _process_start(pid: int) -> int | None:
    """The start time of process ``pid`` in clock ticks since boot (Linux ``/proc``), or None."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    # Field 22; the command name (field 2) is parenthesised and may hold spaces.
    fields = stat[stat.rfind(")") + 2 :].split()
    return int(fields[19]) if len(fields) > 19 else None


def holder(folder: Path) -> Holder | None:
    """The lock's holder; None if the folder has no lock.

    An unreadable lock is a live writer still writing it (the file is created empty, then filled).
    """
    path = folder / LOCK_NAME
    try:
        data: Any = json.loads(path.read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError):
        data = None
    try:
        return Holder(
            host=str(data["host"]),
            pid=int(data["pid"]),
            process_start=None if data["process_start"] is None else int(data["process_start"]),
            started=str(data["started"]),
            command=str(data["command"]),
        )
    except (TypeError, KeyError, ValueError):
        return Holder(socket.gethostname(), -1, None, "an unknown time", "lock file unreadable")


def _write_new(path: Path, token: str) -> bool:
    """Create the lock file if there is none; False if one exists."""
    try:
        fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
    except FileExistsError:
        return False
    content = {
        "host": socket.gethostname(),
        "pid": os.getpid(),
        "process_start": _process_start(os.getpid()),
        "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "command": " ".join(sys.argv),
        "token": token,
    }
    with os.fdopen(fd, "w") as f:
        json.dump(content, f)
        f.flush()
        os.fsync(f.fileno())
    return True


def _only_lock(folder: Path) -> bool:
    return all(p.name == LOCK_NAME for p in folder.iterdir())


def _acquire(folder: Path, token: str, take_over: bool) -> str | None:
    """Take the lock; returns a warning for a stale lock taken over, raises FolderBusyError."""
    path = folder / LOCK_NAME
    if _write_new(path, token):
        return None
    found = holder(folder)
    if found is None:  # released between our attempt and the read: try once more
        if _write_new(path, token):
            return None
        found = holder(folder)
        assert found is not None
    alive = found.alive() if found.pid >= 0 else True
    if alive is None:
        raise FolderBusyError(
            f"{folder} is locked by {found.describe()}, on another host: if that run is gone, "
            f"delete {path}"
        )
    if alive:
        raise FolderBusyError(f"{folder} is being written by {found.describe()}")
    if not (take_over or _only_lock(folder)):
        raise FolderBusyError(
            f"{folder} was being written by {found.describe()}, which stopped without finishing:"
            " pass --resume to finish that run (or --overwrite to replace it)"
        )
    # Move the stale lock aside atomically: of two processes taking it over, one renames it and
    # goes on; the other's rename fails and it meets the new holder's lock.
    aside = folder / f"{LOCK_NAME}.stale-{token}"
    try:
        os.rename(path, aside)
    except FileNotFoundError:
        raise FolderBusyError(f"{folder}: another process took over its stale lock first") from None
    aside.unlink()
    if not _write_new(path, token):
        raise FolderBusyError(f"{folder}: another process took over its stale lock first")
    return f"took over the lock of {found.describe()}, which had stopped"


def _release(folder: Path, token: str) -> None:
    path = folder / LOCK_NAME
    try:
        if json.loads(path.read_text()).get("token") == token:
            path.unlink()
    except (OSError, ValueError, AttributeError):
        pass  # gone, or no longer ours: nothing to release


@contextmanager
def writer_lock(folder: Path, *, take_over: bool = False) -> Iterator[str | None]:
    """Hold ``folder``'s writer lock for the ``with`` block (creating the folder).

    Yields None, or a warning when a stale lock was taken over. Raises :class:`FolderBusyError` when
    another process writes the folder, or a stale lock may not be taken over (``take_over``
    false and the folder holds more than the lock). Re-entrant within one process.
    """
    folder = Path(os.path.abspath(folder))
    if folder in _HELD:  # the outer holder releases it
        yield None
        return
    folder.mkdir(parents=True, exist_ok=True)
    token = secrets.token_hex(8)
    warning = _acquire(folder, token, take_over)
    _HELD[folder] = token
    try:
        yield warning
    finally:
        del _HELD[folder]
        _release(folder, token)
