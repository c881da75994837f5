"""Every result says what made it: version, commit, Python, NumPy, platform; one version source.

The expected values come from outside the code under test: git itself, the interpreter, the
installed distribution's metadata and the release files a user reads.
"""

from __future__ import annotations

import importlib.metadata
import json
import platform
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import mooring_gym
from baselines.common import files
from baselines.running import evaluate

ROOT = Path(__file__).resolve().parents[1]
PD = ["--policy", "pd", "--scenarios", "none", "--no-figures"]


def _git_head() -> str | None:
    try:
        return subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


def test_the_version_is_written_once_and_every_release_file_agrees():
    version = mooring_gym.__version__
    assert importlib.metadata.version("mooring-gym") == version  # pyproject reads __init__
    assert 'version = "' not in (ROOT / "pyproject.toml").read_text().split("[project]")[1][:400]
    citation = (ROOT / "CITATION.cff").read_text()
    assert re.search(rf"^version: {re.escape(version)}$", citation, re.MULTILINE)
    changelog = (ROOT / "CHANGELOG.md").read_text()
    assert re.search(rf"^## {re.escape(version)} - \d{{4}}-\d{{2}}-\d{{2}}$", changelog, re.M)


def test_the_provenance_names_the_checkout_and_the_interpreter():
    made_by = files.provenance()
    assert made_by["version"] == mooring_gym.__version__
    assert made_by["python"] == platform.python_version()
    assert made_by["numpy"] == np.__version__
    assert made_by["platform"] == platform.platform()
    head = _git_head()
    if head is None:
        assert made_by["commit"] == "unknown" and made_by["modified"] is None
    else:
        assert made_by["commit"] == head and isinstance(made_by["modified"], bool)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("provenance") / "run"
    evaluate.main([*PD, "--episodes", "2", "--out", str(out)])
    return out


def test_run_json_and_the_summary_record_what_made_the_run(run):
    ours = files.provenance()
    assert json.loads((run / "run.json").read_text())["provenance"] == [ours]
    assert json.loads((run / "summary.json").read_text())["provenance"] == [ours]


def test_a_resume_by_other_code_is_said_and_listed(run, tmp_path, monkeypatch, capsys):
    out = tmp_path / "run"
    shutil.copytree(run, out)
    (out / "records" / "none_001.json").unlink()
    other = {**files.provenance(), "version": "9.9.9", "commit": "f" * 40}
    monkeypatch.setattr(files, "provenance", lambda: other)
    capsys.readouterr()
    evaluate.main([*PD, "--episodes", "2", "--out", str(out), "--resume"])
    err = capsys.readouterr().err
    assert "resuming a run of mooring-gym" in err and "with 9.9.9 (commit ffffffffffff)" in err
    first = json.loads((run / "run.json").read_text())["provenance"][0]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["provenance"] == [first, other]
    assert summary["complete"] and summary["episodes_done"] == 2
    # The same code resuming again adds nothing.
    evaluate.main([*PD, "--episodes", "2", "--out", str(out), "--resume"])
    assert json.loads((out / "run.json").read_text())["provenance"] == [first, other]


def test_a_folder_from_before_provenance_says_its_episodes_are_unrecorded(run, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(run, out)
    identity = json.loads((out / "run.json").read_text())
    del identity["provenance"]
    (out / "run.json").write_text(json.dumps(identity))
    evaluate.main([*PD, "--episodes", "2", "--out", str(out), "--resume"])
    made_by = json.loads((out / "summary.json").read_text())["provenance"]
    assert made_by[0]["version"] == "unknown" and made_by[1] == files.provenance()


def test_a_resumed_folder_without_kept_episodes_names_only_the_build_that_ran_them(run, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(run, out)
    identity = json.loads((out / "run.json").read_text())
    del identity["provenance"]
    (out / "run.json").write_text(json.dumps(identity))
    shutil.rmtree(out / "records")
    evaluate.main([*PD, "--episodes", "2", "--out", str(out), "--resume"])
    assert json.loads((out / "summary.json").read_text())["provenance"] == [files.provenance()]
