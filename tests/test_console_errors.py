"""No traceback for anything a user can cause: every console script ends such a failure in one
line (exit 2, or 130 for Ctrl-C with how to resume), run as a user runs it, in a subprocess."""

from __future__ import annotations

import argparse
import errno
import importlib
import json
import os
import pickle
import resource
import shutil
import signal
import subprocess
import sys
import time
from importlib.metadata import entry_points
from pathlib import Path

import pytest

from baselines.common import cli

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = {
    e.name: e.value for e in entry_points(group="console_scripts") if e.name.startswith("mooring-")
}


def _script(name: str) -> str:
    """The installed console script (beside this interpreter, as pip puts it)."""
    path = Path(sys.executable).with_name(name)
    found = str(path) if path.is_file() else shutil.which(name)
    if found is None:
        pytest.skip(f"{name} is not installed")
    return found


def _one_line(done: subprocess.CompletedProcess[str], code: int, *needles: str) -> str:
    assert done.returncode == code, (done.returncode, done.stderr[-2000:])
    assert "Traceback" not in done.stderr, done.stderr[-3000:]
    last = done.stderr.strip().splitlines()[-1]
    for needle in needles:
        assert needle in last, last
    return last


@pytest.mark.parametrize(
    ("error", "code", "needle"),
    [
        (cli.UsageError("--out x: a mistake"), 2, "error: --out x: a mistake"),
        (OSError(errno.ENOSPC, "No space left on device", "runs/x/summary.json"), 2, "ENOSPC"),
        (OSError(errno.EFBIG, "File too large", "runs/x/trajectories/none_000.csv"), 2, "EFBIG"),
        (KeyboardInterrupt(), 130, "interrupted"),
    ],
    ids=["usage", "disk full", "file too large", "ctrl-c"],
)
def test_every_console_script_maps_what_a_user_causes_to_one_line(
    error, code, needle, monkeypatch, capsys
):
    assert len(SCRIPTS) >= 8
    for name, target in SCRIPTS.items():
        main = importlib.import_module(target.partition(":")[0]).main

        def fail(*args, **kwargs):
            raise error

        monkeypatch.setattr(argparse.ArgumentParser, "parse_args", fail)
        capsys.readouterr()
        with pytest.raises(SystemExit) as stopped:
            main([])
        err = capsys.readouterr().err.strip().splitlines()
        assert stopped.value.code == code, name
        assert len(err) == 1 and needle in err[0], (name, err)
        monkeypatch.undo()


@pytest.mark.slow
def test_a_console_script_that_succeeds_exits_0(tmp_path):
    # The entry point is main.console: main itself returns its summary, which sys.exit would
    # print to stderr as a failure.
    done = subprocess.run(
        [_script("mooring-gym-evaluate"), "--policy", "pd", "--scenarios", "none",
         "--episodes", "1", "--no-figures", "--out", str(tmp_path / "run")],
        capture_output=True, text=True,
    )  # fmt: skip
    assert done.returncode == 0 and "{'scenarios'" not in done.stderr, done.stderr[-2000:]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("script", "words"),
    [
        ("mooring-gym-evaluate", ["--policy", "pd", "--episodes", "1", "--no-figures"]),
        ("mooring-gym-sweep", ["SPEC"]),
        ("mooring-gym-train", ["--total-timesteps", "64"]),
    ],
)
def test_out_below_a_file_is_one_line(script, words, tmp_path):
    afile = tmp_path / "f"
    afile.write_text("a file")
    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps({"policies": ["pd"], "scenarios": ["none"], "episodes": 1}))
    words = [str(spec) if w == "SPEC" else w for w in words]
    done = subprocess.run(
        [_script(script), *words, "--out", str(afile / "sub")],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    _one_line(done, 2, f"{afile} is a file, not a folder")


@pytest.mark.slow
def test_a_sweep_label_too_long_for_a_file_name_is_one_line_before_any_episode(tmp_path):
    spec = tmp_path / "spec.json"
    label = "x" * 300
    spec.write_text(json.dumps({"policies": {label: "pd"}, "scenarios": ["none"], "episodes": 1}))
    done = subprocess.run(
        [_script("mooring-gym-sweep"), str(spec), "--out", str(tmp_path / "s"), "--no-figures"],
        capture_output=True,
        text=True,
    )
    _one_line(done, 2, "more than the file system's")
    assert not (tmp_path / "s").exists()


def _ctrl_c(proc: subprocess.Popen) -> None:
    """Ctrl-C in a terminal: SIGINT to the process group, the pool's workers too."""
    os.killpg(proc.pid, signal.SIGINT)


def _kill(proc: subprocess.Popen) -> None:
    """``kill``, a batch scheduler's or a container's stop: SIGTERM to the command alone."""
    proc.send_signal(signal.SIGTERM)


@pytest.mark.slow
@pytest.mark.parametrize("workers", ["1", "2"])
@pytest.mark.parametrize(
    ("stop", "status", "word"), [(_ctrl_c, 130, "interrupted"), (_kill, 143, "terminated")]
)
def test_a_stopped_run_is_one_line_releases_its_lock_and_resumes(
    stop, status, word, workers, tmp_path
):
    out = tmp_path / "run"
    command = [_script("mooring-gym-evaluate"), "--policy", "pd", "--scenarios", "none",
               "--episodes", "40", "--no-figures", "--out", str(out),
               "--workers", workers]  # fmt: skip
    # As a foreground command in a terminal: SIGINT at its default, whatever this process has
    # (a background job of a non-interactive shell, as CI may run the suite, ignores SIGINT, and
    # children inherit that).
    proc = subprocess.Popen(
        command,
        stderr=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    # Stopped once an episode is finished: its summary (written after its record) is there.
    deadline = time.time() + 300  # a loaded machine (the suite on every core) is slow
    while not (out / "summary.json").exists() and time.time() < deadline:
        time.sleep(0.2)
    assert (out / "summary.json").exists(), "no episode finished before the deadline"
    stop(proc)
    stdout, stderr = proc.communicate(timeout=60)
    done = subprocess.CompletedProcess(command, proc.returncode, stdout, stderr)
    _one_line(done, status, word, "--resume")
    assert not (out / ".writer.lock").exists()  # released: the resume finds no stale lock
    partial = json.loads((out / "summary.json").read_text())
    assert not partial["complete"] and partial["episodes_done"] >= 1
    resumed = subprocess.run([*command, "--resume"], capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert "took over" not in resumed.stderr
    assert json.loads((out / "summary.json").read_text())["episodes_done"] == 40


@pytest.mark.slow
def test_a_full_disk_is_one_line_and_keeps_the_finished_episodes(tmp_path):
    # RLIMIT_FSIZE: a file beyond 64 KiB fails with EFBIG, as on a full or capped file system.
    out = tmp_path / "run"
    limit = 64 * 1024

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    done = subprocess.run(
        [_script("mooring-gym-evaluate"), "--policy", "pd", "--scenarios", "none",
         "--episodes", "3", "--no-figures", "--out", str(out)],
        capture_output=True, text=True, preexec_fn=cap,
    )  # fmt: skip
    _one_line(done, 2, "File too large (EFBIG)", "--resume")
    assert not (out / ".writer.lock").exists()


@pytest.mark.slow
def test_a_named_pickle_that_is_not_a_vecnormalize_is_one_line(tmp_path):
    pytest.importorskip("stable_baselines3")
    stats = tmp_path / "stats.pkl"
    stats.write_bytes(pickle.dumps({"not": "a VecNormalize"}))
    model = ROOT / "examples/models/ppo_none.zip"
    done = subprocess.run(
        [_script("mooring-gym-evaluate"), "--policy", f"ppo:{model}@{stats}", "--episodes", "1",
         "--scenarios", "none", "--no-figures", "--out", str(tmp_path / "run")],
        capture_output=True, text=True,
    )  # fmt: skip
    _one_line(done, 2, "holds a dict, not a stable-baselines3 VecNormalize")


@pytest.mark.slow
def test_several_seeds_with_a_budget_below_one_evaluation_are_refused_before_training(tmp_path):
    pytest.importorskip("stable_baselines3")
    out = tmp_path / "seeds"
    done = subprocess.run(
        [_script("mooring-gym-train"), "--seeds", "0", "1", "--total-timesteps", "8192",
         "--out", str(out), "--no-progress"],
        capture_output=True, text=True, env={**os.environ, "PYTHONWARNINGS": "ignore"},
    )  # fmt: skip
    _one_line(done, 2, "ends before the first evaluation")
    assert not out.exists()
