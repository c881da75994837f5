"""The command lines never lose or mix results, fail in one line, and write strict, atomic files."""

from __future__ import annotations

import csv
import importlib
import json
import subprocess
import sys
from importlib.metadata import entry_points
from pathlib import Path

import pytest

import baselines.running.engine as engine_module
from baselines.learning import train
from baselines.running import compare, evaluate

ROOT = Path(__file__).resolve().parents[1]
PD = ["--policy", "pd", "--scenarios", "none", "--no-figures"]
KPI_COLUMNS = ("scenario", "episode", "seed", "outcome", "mean_cte_m", "max_cte_m", "steps")


def _one_line_error(capsys, call, *needles):
    capsys.readouterr()  # what earlier calls printed
    with pytest.raises(SystemExit) as exit_info:
        call()
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in err[0], err
    for needle in needles:
        assert needle in err[0], err[0]
    return err[0]


def _kpis(out):
    with open(out / "episodes.csv", newline="") as fh:
        return [{k: row[k] for k in KPI_COLUMNS} for row in csv.DictReader(fh)]


def test_user_mistakes_are_one_line_exit_2_and_leave_no_folder(tmp_path, capsys):
    out = tmp_path / "never"
    mistakes = [
        (["--policy", "mpc"], "--policy must be one of"),
        (["--policy", "ppo:missing.zip"], "no such model file"),
        (["--policy", f"sac:{ROOT / 'examples/models/ppo_heavy.zip'}"], "holds a PPO model"),
        (["--policy", "nmpc", "--horizon", "0"], "--horizon"),
        (["--policy", "pd", "--horizon", "10"], "apply to --policy nmpc only"),
        (["--nmpc-preset", "fast"], "--nmpc-preset"),
        (["--policy", "pd", "--nmpc-preset", "realistic"], "apply to --policy nmpc only"),
        (["--policy", "no_such_module:factory"], "cannot import"),
        (["--seed", "-1"], "--seed"),
        (["--workers", "0"], "--workers"),
    ]
    for words, needle in mistakes:
        _one_line_error(
            capsys, lambda w=words: evaluate.main([*w, "--out", str(out), "--no-figures"]), needle
        )
        assert not out.exists()


def test_existing_output_is_refused_unless_overwrite_or_resume(tmp_path, capsys):
    out = tmp_path / "run"
    evaluate.main([*PD, "--episodes", "1", "--out", str(out)])
    before = (out / "summary.json").read_text()
    _one_line_error(
        capsys,
        lambda: evaluate.main([*PD, "--episodes", "1", "--out", str(out)]),
        "already holds a run",
        "--overwrite",
        "--resume",
    )
    assert (out / "summary.json").read_text() == before
    # Resuming with other settings would mix two runs: refused, naming what differs.
    _one_line_error(
        capsys,
        lambda: evaluate.main(
            [*PD, "--episodes", "1", "--seed", "3", "--out", str(out), "--resume"]
        ),
        "seed",
    )
    (out / "stray.txt").write_text("not of this run")
    evaluate.main([*PD, "--episodes", "1", "--seed", "3", "--out", str(out), "--overwrite"])
    assert not (out / "stray.txt").exists()
    assert json.loads((out / "summary.json").read_text())["config"]["seed"] == 3


def test_interrupted_run_leaves_a_partial_summary_and_resume_completes_it(
    tmp_path, monkeypatch, capsys
):
    full = tmp_path / "full"
    evaluate.main([*PD, "--episodes", "3", "--out", str(full)])
    out = tmp_path / "interrupted"
    real = engine_module.run_episode
    calls = []

    def interrupt_third(*args, **kwargs):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(engine_module, "run_episode", interrupt_third)
    capsys.readouterr()
    with pytest.raises(SystemExit) as stopped:
        evaluate.main([*PD, "--episodes", "3", "--out", str(out)])
    # Ctrl-C: exit 130, one line saying how to finish, the lock released.
    assert stopped.value.code == 130
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert last.startswith("python -m baselines.evaluate: interrupted") and "--resume" in last
    assert not (out / ".writer.lock").exists()
    partial = json.loads((out / "summary.json").read_text())
    assert partial["complete"] is False and partial["episodes_done"] == 2
    assert partial["episodes_planned"] == 3 and partial["scenarios"]["none"]["episodes"] == 2
    monkeypatch.setattr(engine_module, "run_episode", real)
    summary = evaluate.main([*PD, "--episodes", "3", "--out", str(out), "--resume"])
    assert summary["complete"] is True and summary["episodes_done"] == 3
    # The duration covers both invocations, not only the resumed one's episode.
    assert summary["wall_time_s"] > partial["wall_time_s"] > 0.0
    assert _kpis(out) == _kpis(full)
    for name in ("none_000.csv", "none_002.csv"):
        assert (out / "trajectories" / name).read_text().splitlines()[5].split(",")[:26] == (
            (full / "trajectories" / name).read_text().splitlines()[5].split(",")[:26]
        )


def test_json_is_strict(tmp_path):
    out = tmp_path / "run"
    # A random policy never arrives: the arrival time is undefined (NaN in the env).
    evaluate.main(["--policy", "random", "--scenarios", "none", "--episodes", "1", "--no-figures",
                   "--out", str(out)])  # fmt: skip

    def refuse(name):
        raise AssertionError(f"non-standard JSON constant {name}")

    for path in [out / "summary.json", *sorted((out / "records").glob("*.json"))]:
        json.loads(path.read_text(), parse_constant=refuse)


def test_help_shows_defaults_and_the_console_script(capsys):
    # Every installed console script of the project: its --help names it and shows defaults.
    scripts = {e.name: e.value for e in entry_points(group="console_scripts")}
    ours = {name: value for name, value in scripts.items() if name.startswith("mooring-gym-")}
    assert len(ours) >= 7
    for script, target in ours.items():
        module, _, attributes = target.partition(":")
        assert attributes == "main.console", target  # main wrapped by cli.command
        with pytest.raises(SystemExit):
            importlib.import_module(module).main(["--help"])
        text = capsys.readouterr().out
        assert script in text and "(default:" in text, script


def test_compare_validates_every_agent_before_running_and_keeps_labels_inside_out(tmp_path, capsys):
    out = tmp_path / "cmp"
    for agents, needle in (
        (["pd", "ppo:missing.zip"], "no such model file"),
        (["../escape=pd"], "label '../escape'"),
        (["pd", "pd"], "given twice"),
    ):
        _one_line_error(
            capsys,
            lambda a=agents: compare.main(["--agents", *a, "--episodes", "1", "--scenarios",
                                           "none", "--no-figures", "--out", str(out)]),
            needle,
        )  # fmt: skip
        assert not out.exists()
    assert not (tmp_path / "escape").exists()


def test_train_refuses_an_existing_run_and_bad_hyperparameters(tmp_path, capsys):
    pytest.importorskip("stable_baselines3")
    out = tmp_path / "ppo"
    out.mkdir()
    (out / "model.zip").write_bytes(b"a 26-minute model")
    _one_line_error(capsys, lambda: train.main(["--out", str(out)]), "already holds a run")
    assert (out / "model.zip").read_bytes() == b"a 26-minute model"
    fresh = tmp_path / "fresh"
    for words, needle in (
        (["--set", "n_epoch=3"], "unknown key(s) ['n_epoch'] for PPO"),
        (["--set", "policy_kwargs=dict(net_arch=[8])"], "policy_kwargs must be a YAML mapping"),
        (["--set", "env_kwargs={scenario: storm}"], "scenario must be one of"),
        (["--hyperparams", str(tmp_path / "none.yml")], "no such file"),
    ):
        _one_line_error(capsys, lambda w=words: train.main([*w, "--out", str(fresh)]), needle)
        assert not fresh.exists()
    bad = tmp_path / "bad.yml"
    bad.write_text("InlineMooring-v0:\n  n_envs: [1\n")
    _one_line_error(
        capsys,
        lambda: train.main(["--hyperparams", str(bad), "--out", str(fresh)]),
        "malformed YAML",
    )


def test_train_warns_where_the_run_differs_from_the_request(tmp_path, capsys):
    pytest.importorskip("stable_baselines3")
    train.main(["--total-timesteps", "100", "--set", "n_envs=2", "--set", "n_steps=64",
                "--set", "batch_size=64", "--eval-freq", "1000", "--no-progress",
                "--out", str(tmp_path / "ppo")])  # fmt: skip
    captured = capsys.readouterr()
    assert "the budget of 100 becomes 128" in captured.err
    assert "no evaluation will run" in captured.err
    assert "best/" not in captured.out.split("wrote", 1)[1]  # it reports only what it wrote


def test_missing_extra_names_the_install_command(tmp_path):
    # A Python that cannot see matplotlib: the figures need the plot extra.
    code = (
        "import sys; sys.modules['matplotlib'] = None\n"
        "import importlib.util as u; f = u.find_spec\n"
        "u.find_spec = lambda n, *a: None if n == 'matplotlib' else f(n, *a)\n"
        "from baselines.running.evaluate import main\n"
        f"main(['--policy', 'pd', '--episodes', '1', '--out', {str(tmp_path / 'x')!r}])\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 2
    assert 'pip install -e ".[plot]"' in done.stderr and "Traceback" not in done.stderr


def test_compare_resume_refuses_agents_run_with_other_settings(tmp_path, capsys):
    out = tmp_path / "cmp"
    words = ["--agents", "pd", "--scenarios", "none", "--no-figures", "--out", str(out)]
    compare.main([*words, "--episodes", "1"])
    first = (out / "pd" / "summary.json").read_text()
    # The same settings resume (nothing left to run); other settings would mix: refused.
    compare.main([*words, "--episodes", "1", "--resume"])
    assert (
        json.loads((out / "pd" / "summary.json").read_text())["scenarios"]
        == (json.loads(first)["scenarios"])
    )
    _one_line_error(capsys, lambda: compare.main([*words, "--episodes", "2", "--seed", "5",
                                                  "--resume"]), "pd:", "seed")  # fmt: skip
