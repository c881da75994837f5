"""Runs that cannot lose or fake data: one writer per folder, records checked before they count.

Tried as a fault injector would: two real processes into one ``--out`` at once, a lock left by a
killed run, and every kind of tampered or broken record a ``--resume`` may meet.
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from baselines.common import cli
from baselines.common.run_lock import LOCK_NAME, holder, writer_lock
from baselines.running import evaluate
from baselines.running.records import INDEX, check_record

ROOT = Path(__file__).resolve().parents[1]
PD = ["--policy", "pd", "--scenarios", "none", "--no-figures"]

# Two real processes, each importing the package once, then racing for a new --out each round:
# both wait for the same instant, take the lock as the commands do (cli.writing) and write their
# name into the folder. Exactly one may write.
WRITER = textwrap.dedent(
    """
    import contextlib, io, json, sys, time
    from pathlib import Path
    from baselines.common import cli

    @cli.command("writer")
    def write(out, name, at):
        time.sleep(max(at - time.time(), 0.0))
        mode = cli.prepare_out(out, overwrite=False)
        with cli.writing(out, mode, overwrite=False):
            (out / "writer.txt").write_text(name)
            time.sleep(0.05)

    print("ready", flush=True)
    for line in sys.stdin:
        out, name, at = json.loads(line)
        err, code = io.StringIO(), 0
        with contextlib.redirect_stderr(err):
            try:
                write(Path(out), name, at)
            except SystemExit as exc:
                code = exc.code
        print(json.dumps([code, err.getvalue()]), flush=True)
    """
)


@pytest.mark.slow
def test_of_two_writers_started_at_once_exactly_one_writes_50_times_in_a_row(tmp_path):
    script = tmp_path / "writer.py"
    script.write_text(WRITER)
    writers = [
        subprocess.Popen(
            [sys.executable, str(script)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            cwd=ROOT,
        )
        for _ in range(2)
    ]
    try:
        for w in writers:
            assert w.stdout is not None and w.stdout.readline().strip() == "ready"
        for round_ in range(50):
            out = tmp_path / f"race{round_}"
            at = time.time() + 0.2
            for w, name in zip(writers, "ab", strict=True):
                assert w.stdin is not None
                w.stdin.write(json.dumps([str(out), name, at]) + "\n")
                w.stdin.flush()
            results = [json.loads(w.stdout.readline()) for w in writers]  # type: ignore[union-attr]
            assert sorted(code for code, _ in results) == [0, 2], (round_, results)
            winner = "ab"[[code for code, _ in results].index(0)]
            lines = next(err for code, err in results if code == 2).strip().splitlines()
            assert len(lines) == 1 and "Traceback" not in lines[0], lines
            # Refused while the winner writes (naming it), or, had it finished, as a full folder.
            assert "is being written by pid" in lines[0] or "already holds a run" in lines[0]
            assert (out / "writer.txt").read_text() == winner
            assert not (out / LOCK_NAME).exists()  # released when the block ended
    finally:
        for w in writers:
            w.kill()
            w.wait()


@pytest.mark.slow
def test_two_evaluations_into_one_folder_cannot_both_run(tmp_path):
    out = tmp_path / "run"
    at = time.time() + 3.0  # after both have imported the package
    go = f"import time; time.sleep(max({at} - time.time(), 0)); "
    command = [
        sys.executable,
        "-c",
        go + "import sys; from baselines.evaluate import main; sys.argv[0] = 'evaluate'; main()",
        *PD,
        "--episodes",
        "2",
        "--out",
        str(out),
    ]
    procs = [
        subprocess.Popen(command, cwd=ROOT, stderr=subprocess.PIPE, stdout=subprocess.PIPE)
        for _ in range(2)
    ]
    results = [(p.wait(timeout=300), p.stderr.read().decode()) for p in procs]  # type: ignore[union-attr]
    assert sorted(code for code, _ in results) == [0, 2], results
    refused = next(err for code, err in results if code == 2).strip().splitlines()
    assert len(refused) == 1 and "Traceback" not in refused[0]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] and summary["episodes_done"] == 2


def test_a_stale_lock_is_named_and_taken_over_only_to_finish_or_replace(tmp_path, capsys):
    out = tmp_path / "run"
    evaluate.main([*PD, "--episodes", "2", "--out", str(out)])
    # A writer killed with -9 leaves its lock: a process that no longer exists.
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (out / LOCK_NAME).write_text(
        json.dumps(
            {
                "host": os.uname().nodename,
                "pid": dead.pid,
                "process_start": 1,
                "started": "then",
                "command": "evaluate",
                "token": "x",
            }
        )
    )
    capsys.readouterr()
    with pytest.raises(SystemExit) as stopped:
        evaluate.main([*PD, "--episodes", "3", "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert stopped.value.code == 2 and len(err.splitlines()) == 1
    assert f"pid {dead.pid}" in err and "stopped without finishing" in err
    assert holder(out) is not None and holder(out).pid == dead.pid  # type: ignore[union-attr]
    summary = evaluate.main([*PD, "--episodes", "2", "--out", str(out), "--resume"])
    assert summary["complete"]
    assert "took over the lock" in capsys.readouterr().err
    assert not (out / LOCK_NAME).exists()


def test_a_live_writer_is_never_taken_over(tmp_path):
    out = tmp_path / "busy"
    with writer_lock(out):
        # This process holds it: another process asking to finish the run is refused.
        probe = (
            "import sys; from pathlib import Path\n"
            "from baselines.common.run_lock import writer_lock\n"
            "try:\n    with writer_lock(Path(sys.argv[1]), take_over=True): pass\n"
            "except Exception as exc: print(type(exc).__name__, exc)"
        )
        result = subprocess.run(
            [sys.executable, "-c", probe, str(out)], capture_output=True, text=True, cwd=ROOT
        )
        assert result.stdout.startswith("FolderBusyError") and f"pid {os.getpid()}" in result.stdout
        with writer_lock(out):  # re-entrant in the holding process
            pass
        assert (out / LOCK_NAME).exists()
    assert not (out / LOCK_NAME).exists()


# --- records -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def clean_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("clean") / "run"
    evaluate.main([*PD, "--episodes", "3", "--out", str(out)])
    return out


def _copy(run: Path, to: Path) -> Path:
    import shutil

    shutil.copytree(run, to)
    return to


def _edit(path: Path, change):
    data = json.loads(path.read_text())
    path.write_text(json.dumps(change(data)))


def _kpis(out: Path) -> list[dict[str, str]]:
    with open(out / "episodes.csv", newline="") as fh:
        return [
            {k: r[k] for k in ("episode", "seed", "outcome", "mean_cte_m", "steps")}
            for r in csv.DictReader(fh)
        ]


def _truncate(path: Path) -> None:
    path.write_text("\n".join(path.read_text().splitlines()[:40]))


def _set(key, value):
    def change(record):
        record[key] = value
        return record

    return change


TAMPERS = {
    "outcome hacked": lambda p: _edit(p, _set("outcome", "hacked")),
    "seed 99": lambda p: _edit(p, _set("seed", 99)),
    "steps 1e30": lambda p: _edit(p, _set("steps", 1e30)),
    "NaN CTE": lambda p: p.write_text(
        p.read_text().replace('"mean_cte_m": ', '"mean_cte_m": NaN, "x": ')
    ),
    "Infinity CTE": lambda p: p.write_text(
        p.read_text().replace('"max_cte_m": ', '"max_cte_m": Infinity, "x": ')
    ),
    "another scenario": lambda p: _edit(p, _set("scenario", "mild")),
    "mean_cte_m text": lambda p: _edit(p, _set("mean_cte_m", "abc")),
    "mooring_success yes": lambda p: _edit(p, _set("mooring_success", "yes")),
    "a list": lambda p: p.write_text("[1, 2, 3]"),
    "not JSON": lambda p: p.write_text('{"seed": 1,'),
    "a plausible edit": lambda p: _edit(p, _set("mean_cte_m", 0.01)),
    "trajectory truncated": lambda p: (
        p.parent.parent / "trajectories" / f"{p.stem}.csv"
    ).write_text(
        "\n".join(
            (p.parent.parent / "trajectories" / f"{p.stem}.csv").read_text().splitlines()[:40]
        )
    ),
}


@pytest.mark.parametrize("tamper", sorted(TAMPERS))
def test_a_tampered_record_is_named_and_run_again_never_summarised(
    tamper, clean_run, tmp_path, capsys
):
    out = _copy(clean_run, tmp_path / "run")
    record = out / "records" / "none_001.json"
    TAMPERS[tamper](record)
    capsys.readouterr()
    summary = evaluate.main([*PD, "--episodes", "3", "--out", str(out), "--resume"])
    err = capsys.readouterr().err
    assert "none_001.json" in err and "runs again" in err, err
    assert "resuming" in err and "2 of 3 episodes finished, 1 to run" in err
    assert summary["complete"] and _kpis(out) == _kpis(clean_run)


def test_an_unexpected_file_is_reported_and_ignored(clean_run, tmp_path, capsys):
    out = _copy(clean_run, tmp_path / "run")
    (out / "records" / "none_999.json").write_text((out / "records" / "none_000.json").read_text())
    (out / "trajectories" / "none_999.csv").write_text("x")
    capsys.readouterr()
    summary = evaluate.main([*PD, "--episodes", "3", "--out", str(out), "--resume"])
    err = capsys.readouterr().err
    assert "none_999.json: not an episode of this run; ignored" in err
    assert summary["episodes_done"] == 3 and _kpis(out) == _kpis(clean_run)


def test_a_run_file_of_another_shape_is_one_line(clean_run, tmp_path, capsys):
    out = _copy(clean_run, tmp_path / "run")
    _edit(out / "run.json", lambda d: {**d, "config": [1, 2]})
    capsys.readouterr()
    with pytest.raises(SystemExit) as stopped:
        evaluate.main([*PD, "--episodes", "3", "--out", str(out), "--resume"])
    err = capsys.readouterr().err.strip().splitlines()
    assert stopped.value.code == 2 and len(err) == 1 and "other settings" in err[0]


def test_compare_refuses_a_finished_run_with_a_tampered_record(clean_run, tmp_path, capsys):
    from baselines.running import compare

    out = _copy(clean_run, tmp_path / "pd")
    _edit(out / "records" / "none_002.json", _set("quay_contacts", 0.5))
    capsys.readouterr()
    with pytest.raises(SystemExit) as stopped:
        compare.main(["--runs", str(out), "--scenarios", "none", "--episodes", "3",
                      "--no-figures", "--out", str(tmp_path / "cmp")])  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()
    assert stopped.value.code == 2 and len(err) == 1
    assert "1 of its 3 episodes" in err[0] and "quay_contacts" in err[0]


def test_the_index_holds_each_records_and_trajectorys_hash(clean_run):
    import hashlib

    index = json.loads((clean_run / INDEX).read_text())
    assert sorted(index["episodes"]) == ["none_000", "none_001", "none_002"]
    for name, entry in index["episodes"].items():
        record = (clean_run / "records" / f"{name}.json").read_bytes()
        trajectory = (clean_run / "trajectories" / f"{name}.csv").read_bytes()
        assert entry == {
            "record": hashlib.sha256(record).hexdigest(),
            "trajectory": hashlib.sha256(trajectory).hexdigest(),
        }


def test_every_record_the_env_writes_passes_the_checks(clean_run):
    for path in sorted((clean_run / "records").glob("*.json")):
        record = json.loads(path.read_text())
        i = int(path.stem.split("_")[1])
        assert check_record(record, scenario="none", episode=i, seed=i) == []


def test_record_checks_name_what_is_wrong(clean_run):
    good = json.loads((clean_run / "records" / "none_000.json").read_text())
    assert check_record(good, scenario="none", episode=0, seed=0) == []
    problems = check_record(
        {**good, "max_he_deg": 181.0, "mooring_success": False, "duration_s": 1.0},
        scenario="none",
        episode=0,
        seed=0,
    )
    assert any(p.startswith("max_he_deg 181.0") for p in problems)
    assert any("disagrees with outcome 'moored'" in p for p in problems)
    assert any("duration_s 1.0 is not steps" in p for p in problems)
    assert check_record(good, scenario="none", episode=1, seed=1)[0].startswith("episode is 0")


def test_the_lock_file_is_not_a_result(tmp_path):
    out = tmp_path / "run"
    with writer_lock(out):
        assert cli.prepare_out(out, overwrite=False) == "new"


def test_a_folder_from_before_the_index_is_checked_then_indexed(clean_run, tmp_path, capsys):
    out = _copy(clean_run, tmp_path / "run")
    (out / INDEX).unlink()
    for name in ("none_002.json",):  # the last episode missing: the resume runs it
        (out / "records" / name).unlink()
    capsys.readouterr()
    evaluate.main([*PD, "--episodes", "3", "--out", str(out), "--resume"])
    err = capsys.readouterr().err
    assert f"has no {INDEX}" in err and "2 of 3 episodes finished, 1 to run" in err
    assert sorted(json.loads((out / INDEX).read_text())["episodes"]) == [
        "none_000",
        "none_001",
        "none_002",
    ]
    evaluate.main([*PD, "--episodes", "3", "--out", str(out), "--resume"])
    assert "3 of 3 episodes finished, 0 to run" in capsys.readouterr().err
    assert _kpis(out) == _kpis(clean_run)
