"""What the command lines share: one-line user errors, run folders that never mix, input checks.

A user's mistake (a bad option, a missing file, an occupied ``--out``) raises :class:`UsageError`
before anything is written. Every console script's ``main`` is wrapped by :func:`command`, which
prints one line for what a user can cause and exits: 2 for a :class:`UsageError` or an ``OSError``
(a full disk, a folder below a file, a name too long), 130 for Ctrl-C and 143 for SIGTERM,
saying how to resume.
Anything else is a bug and keeps its traceback. :func:`writing` holds ``--out``'s writer lock
(:mod:`baselines.common.run_lock`) for the run.
"""

from __future__ import annotations

import argparse
import errno
import functools
import importlib.util
import os
import shutil
import signal
import sys
import textwrap
import threading
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any, NoReturn, TypeVar

from baselines.common.run_lock import LOCK_NAME, FolderBusyError, holder, writer_lock

__all__ = [
    "UsageError",
    "check_workers",
    "check_writable_path",
    "clear_out",
    "command",
    "non_negative_int",
    "parser",
    "positive_int",
    "prepare_out",
    "require_extra",
    "run",
    "warn",
    "writing",
]


class UsageError(ValueError):
    """A mistake in what the user asked for: printed as one line, exit status 2."""


class _OneLineParser(argparse.ArgumentParser):
    """argparse, with its errors in one line (no usage block): ``prog: error: ...``."""

    def error(self, message: str) -> NoReturn:
        _fail(self.prog, f"{message} (see --help)")


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """argparse's help with the defaults, never breaking a name at its hyphens.

    argparse wraps with textwrap's default, which splits ``mooring-gym-benchmark`` across lines.
    """

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        return textwrap.fill(
            " ".join(text.split()),
            width,
            initial_indent=indent,
            subsequent_indent=indent,
            break_on_hyphens=False,
        )

    def _split_lines(self, text: str, width: int) -> list[str]:
        return textwrap.wrap(" ".join(text.split()), width, break_on_hyphens=False)


def parser(prog: str, script: str, description: str) -> argparse.ArgumentParser:
    """An argument parser whose ``--help`` names the console script and shows the defaults."""
    return _OneLineParser(
        prog=prog,
        description=f"{description} (also installed as `{script}`).",
        formatter_class=_HelpFormatter,
    )


def run(prog: str, main: Callable[[], Any]) -> Any:
    """Call ``main``; a UsageError is printed as one line and exits 2."""
    try:
        return main()
    except UsageError as exc:
        _fail(prog, str(exc))


_Main = TypeVar("_Main", bound=Callable[..., Any])

INTERRUPTED = 130
"""Exit status after Ctrl-C (128 + SIGINT, as a shell reports it)."""

TERMINATED = 128 + signal.SIGTERM
"""Exit status after SIGTERM (``kill``, a batch scheduler's stop, a container's shutdown)."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the command runs so that it stops as it does for Ctrl-C."""


@contextmanager
def _stopping_on_sigterm() -> Iterator[None]:
    """SIGTERM raises :class:`Terminated` in the ``with`` block (in the main thread).

    By default SIGTERM ends Python at once: no ``finally`` runs, so the run folder's writer lock
    stays behind (stale, taken over only by ``--resume`` or ``--overwrite``), a process pool's
    workers outlive their parent and the user reads nothing. Raised instead, it unwinds like
    Ctrl-C: the pool is terminated, the lock released, and one line says what is kept.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum: int, frame: Any) -> None:
        raise Terminated

    previous = signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def os_error_text(exc: OSError) -> str:
    """An OSError as a user reads it: what failed, on which file, and why."""
    name = errno.errorcode.get(exc.errno or 0, "")
    where = " -> ".join(str(f) for f in (exc.filename, exc.filename2) if f is not None)
    reason = exc.strerror or str(exc)
    hint = {
        errno.ENOSPC: "free some space",
        errno.EFBIG: "the file system or a limit refuses files this large",
        errno.ENAMETOOLONG: "choose shorter names",
        errno.ENOTDIR: "a part of the path is a file, not a folder",
        errno.EACCES: "check the permissions",
        errno.EROFS: "choose a writable folder",
    }.get(exc.errno or 0)
    return f"{where + ': ' if where else ''}{reason}{f' ({name})' if name else ''}" + (
        f": {hint}" if hint else ""
    )


def command(prog: str, resumable: bool = False) -> Callable[[_Main], _Main]:
    """Wrap a console script's ``main``: what a user can cause ends in one line, not a traceback.

    A :class:`UsageError` and an ``OSError`` print ``prog: error: ...`` and exit 2; Ctrl-C prints
    ``prog: interrupted ...`` and exits 130, SIGTERM ``prog: terminated ...`` and exits 143,
    saying that the finished work is kept and how to finish it (``resumable``: the command
    takes ``--resume``). The wrapped ``main`` keeps its return value for callers; its
    ``console`` attribute is the console script's entry point (``module:main.console`` in
    ``pyproject.toml``), which exits 0 on success.
    """

    def wrap(main: _Main) -> _Main:
        @functools.wraps(main)
        def guarded(*args: Any, **kwargs: Any) -> Any:
            _WRITTEN.clear()
            try:
                with _stopping_on_sigterm():
                    return main(*args, **kwargs)
            except UsageError as exc:
                _fail(prog, str(exc))
            except OSError as exc:
                _fail(prog, os_error_text(exc) + _kept(resumable))
            except KeyboardInterrupt as exc:
                terminated = isinstance(exc, Terminated)
                what = "terminated" if terminated else "interrupted"
                print(f"{prog}: {what}{_kept(resumable)}", file=sys.stderr, flush=True)
                raise SystemExit(TERMINATED if terminated else INTERRUPTED) from None

        def console() -> int:
            # A console script does sys.exit(entry()): main's return value (a summary) would
            # be printed to stderr as an exit status of 1. The script's status is 0.
            guarded()
            return 0

        guarded.console = console  # type: ignore[attr-defined]
        return guarded  # type: ignore[return-value]

    return wrap


_WRITTEN: list[Path] = []
"""The folders :func:`writing` began to write in this command (for the last line's advice)."""


def _kept(resumable: bool) -> str:
    """What a command stopped midway leaves, and how to go on (nothing: before it wrote)."""
    if not _WRITTEN:
        return "; nothing was written"
    if resumable:
        return (
            "; what finished is kept in --out: run the same command with --resume to finish "
            "(or --overwrite to start again)"
        )
    return "; --out holds an unfinished run: run the command again with --overwrite"


@contextmanager
def writing(out: Path, mode: str, *, overwrite: bool, resume: bool | None = None) -> Iterator[None]:
    """Be ``out``'s only writer for the ``with`` block; ``mode`` is :func:`prepare_out`'s answer.

    Takes the folder's lock (a stale one only with ``--resume``/``--overwrite``), checks ``out``
    again under it (another command may have written it since the first check) and, for
    ``"overwrite"``, empties it. The lock is released when the block ends, however it ends.
    """
    try:
        with writer_lock(out, take_over=mode in ("resume", "overwrite")) as taken:
            if taken:
                warn(taken)
            again = prepare_out(out, overwrite=overwrite, resume=resume)
            if again != mode:
                raise UsageError(f"--out {out} changed while this command started; run it again")
            if mode == "overwrite":
                clear_out(out)
            _WRITTEN.append(out)
            yield
    except FolderBusyError as exc:
        raise UsageError(f"--out {exc}") from None


def _fail(prog: str, message: str) -> NoReturn:
    first = " ".join(message.split())  # one line, whatever the message held
    print(f"{prog}: error: {first}", file=sys.stderr, flush=True)
    raise SystemExit(2)


def warn(message: str) -> None:
    """A warning for the user of a command line (stderr, one line)."""
    print(f"warning: {message}", file=sys.stderr, flush=True)


def _int(text: str, low: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < low:
        raise argparse.ArgumentTypeError(f"must be >= {low}, got {value}")
    return value


def positive_int(text: str) -> int:
    """Argparse type: a whole number >= 1."""
    return _int(text, 1)


def non_negative_int(text: str) -> int:
    """Argparse type: a whole number >= 0 (seeds)."""
    return _int(text, 0)


def check_workers(workers: int) -> int:
    """Workers must be >= 1; more than twice the cores only oversubscribes them (a warning)."""
    if workers < 1:
        raise UsageError(f"--workers must be >= 1, got {workers}")
    cores = os.cpu_count() or 1
    if workers > 2 * cores:
        warn(f"--workers {workers} is more than twice the {cores} cores: runs will be slower")
    return workers


EXTRAS = {
    "stable_baselines3": ("stable-baselines3", "rl"),
    "sb3_contrib": ("sb3-contrib", "rl"),
    "torch": ("torch", "rl"),
    "yaml": ("pyyaml", "specs"),
    "matplotlib": ("matplotlib", "plot"),
    "pygame": ("pygame", "render"),
    "ray": ("ray", "ray"),
    "casadi": ("casadi", ""),  # a dependency of the package itself
}
"""Optional module -> (its distribution, the smallest extra of ``pyproject.toml`` holding it)."""


def require_extra(module: str, purpose: str, alternative: str = "") -> None:
    """UsageError saying which extra to install when ``module`` is missing.

    ``purpose`` names what needs it (``"the figures"``), ``alternative`` what does without it
    (``"pass --no-figures"``).
    """
    if importlib.util.find_spec(module) is None:
        package, extra = EXTRAS.get(module, (module, "dev"))
        instead = f" (or {alternative})" if alternative else ""
        target = f'".[{extra}]"' if extra else "."
        raise UsageError(
            f"{package} is not installed and {purpose} needs it: pip install -e {target}{instead}"
        )


def check_keys(what: str, data: Any, keys: Sequence[str]) -> None:
    """UsageError unless ``data`` is a mapping whose keys are among ``keys`` (a spec file's)."""
    if not isinstance(data, Mapping):
        raise UsageError(f"{what}: expected a mapping of {list(keys)}, got {type(data).__name__}")
    unknown = sorted(set(data) - set(keys))
    if unknown:
        raise UsageError(f"{what}: unknown key(s) {unknown}; accepted: {list(keys)}")


def prepare_out(out: Path, *, overwrite: bool, resume: bool | None = None) -> str:
    """Check ``--out`` before the run: ``"new"``, ``"overwrite"`` or ``"resume"``.

    An existing non-empty folder is refused unless ``--overwrite`` (its contents are replaced:
    call :func:`clear_out` once every other input is validated) or ``--resume`` (for commands
    that offer it; ``resume=None`` for those that do not). Nothing is created or removed here, so
    a refused run leaves nothing behind.
    """
    if overwrite and resume:
        raise UsageError("--overwrite and --resume exclude each other")
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a folder")
    check_writable_path(out, "--out")
    occupied = out.is_dir() and any(p.name != LOCK_NAME for p in out.iterdir())
    if not occupied:
        if resume:
            raise UsageError(f"--resume: {out} holds no run to resume")
        return "new"
    if overwrite:
        return "overwrite"
    if resume:
        return "resume"
    finish = " or --resume to finish it" if resume is not None else ""
    raise UsageError(
        f"--out {out} already holds a run{_writer(out)}: pass --overwrite to replace it{finish}, "
        "or choose another folder"
    )


def _writer(out: Path) -> str:
    """Who writes ``out`` (its lock's holder), for a message: empty without a lock."""
    found = holder(out)
    if found is None:
        return ""
    if found.alive() is False:
        return f" (written by {found.describe()}, which stopped without finishing)"
    return f" (being written by {found.describe()})"


def check_writable_path(path: Path, option: str) -> None:
    """UsageError unless ``path`` can be a folder: no part of it a file, no name too long."""
    for parent in (path, *path.parents):
        if parent.exists():
            if not parent.is_dir():
                raise UsageError(f"{option} {path}: {parent} is a file, not a folder")
            break
    limit = _name_max(path)
    for part in path.parts:
        if len(os.fsencode(part)) > limit:
            raise UsageError(
                f"{option} {path}: the name {part[:40]}... has {len(os.fsencode(part))} bytes, "
                f"more than the file system's {limit}"
            )


def _name_max(path: Path) -> int:
    """The longest file name the file system of ``path``'s nearest existing parent takes."""
    for parent in (path, *path.parents):
        if parent.is_dir():
            try:
                return int(os.pathconf(parent, "PC_NAME_MAX"))
            except (OSError, ValueError):
                break
    return 255


def clear_out(out: Path) -> None:
    """Empty ``out`` (after ``--overwrite`` and all validation), creating it if needed.

    The writer lock (:mod:`baselines.common.run_lock`) stays: the command emptying the folder holds
    it.
    """
    out.mkdir(parents=True, exist_ok=True)
    for entry in out.iterdir():
        if entry.name == LOCK_NAME:
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink()
