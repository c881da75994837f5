"""The learning benchmark: its spec's checks, and a 2-seed, tiny-budget run end to end."""

import csv
import json
import zipfile
from pathlib import Path

import pytest

from baselines.common import cli
from baselines.learning.benchmark import load_benchmark, main


def _write(path, text):
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ({"agents": {}, "controllers": {}}, "at least one"),
        ({"controllers": {"pd": "pd"}, "colour": 1}, "unknown key"),
        ({"controllers": {"pd": "pd"}, "model": "last"}, "model must be one of"),
        ({"controllers": {"pd": "pd"}, "baseline": "nmpc"}, "baseline 'nmpc'"),
        ({"controllers": {"pd": "pd"}, "world": {"plant": "realistic", "tide": 1}}, "world"),
        ({"agents": {"ppo": "/nonexistent/run"}}, "is not a folder"),
        ({"controllers": {"pd": "pd"}, "world": {"plant": "marsh"}}, "plant"),
        ({"controllers": {"pd": "pd"}, "episodes": 0}, "episodes"),
        ({"controllers": {"m": {"policy": "nmpc", "horizon": 5}}}, r"key\(s\) \['horizon'\]"),
        ({"controllers": {"m": {"policy": "pd", "nmpc": {"horizon": 5}}}}, "need policy nmpc"),
        ({"controllers": {"m": {"policy": "nmpc", "nmpc": {"estimator": "ukf"}}}}, "estimator"),
        ({"controllers": {"m": {"nmpc": {}}}}, "policy must be a --policy spec"),
    ],
)
def test_bad_specs_are_refused_with_what_is_wrong(spec, message):
    with pytest.raises(cli.UsageError, match=message):
        load_benchmark(spec)


def test_controllers_with_nmpc_settings_each_get_their_own_cell_only():
    spec = load_benchmark(
        {
            "controllers": {
                "nmpc": "nmpc",
                "nmpc_ekf": {"policy": "nmpc", "nmpc": {"estimator": "ekf"}},
                "nmpc_plant": {
                    "policy": "nmpc",
                    "nmpc": {"estimator": "ekf", "prediction_model": "plant"},
                },
                "pd": {"policy": "pd"},
            },
            "world": {"plant": "realistic"},
        }
    )
    # Four cells, not every NMPC controller crossed with every setting (3 x 3 + 1).
    configs = {c.labels["policy"]: c.config for c in spec.sweep.cells}
    assert sorted(configs) == ["nmpc", "nmpc_ekf", "nmpc_plant", "pd"]
    assert configs["nmpc"].nmpc == {}
    assert configs["nmpc_ekf"].nmpc == {"estimator": "ekf"}
    assert configs["nmpc_plant"].nmpc == {"estimator": "ekf", "prediction_model": "plant"}
    assert configs["pd"].nmpc == {} and configs["pd"].plant == "realistic"
    rows = {a.label: a.cells[None] for a in spec.agents}
    assert {c.labels["policy"]: c.name for c in spec.sweep.cells} == rows


def test_a_training_folder_without_seeds_is_refused(tmp_path):
    (tmp_path / "run").mkdir()
    with pytest.raises(cli.UsageError, match="no seed_<s>/ runs"):
        load_benchmark({"agents": {"ppo": str(tmp_path / "run")}})
    (tmp_path / "run" / "seed_0").mkdir()
    _write(tmp_path / "run" / "seed_0" / "config.json", json.dumps({"algo": "ppo"}))
    with pytest.raises(cli.UsageError, match=r"model\.zip does not exist"):
        load_benchmark({"agents": {"ppo": str(tmp_path / "run")}})


def _csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.mark.slow
def test_two_seeds_tiny_budget_benchmark_writes_intervals_curves_and_resumes(tmp_path, capsys):
    pytest.importorskip("stable_baselines3")
    from baselines.learning.train import main as train

    runs = tmp_path / "ppo"
    train(["--algo", "ppo", "--seeds", "0", "1", "--total-timesteps", "512", "--out", str(runs),
           "--eval-freq", "256", "--eval-episodes", "2", "--set", "n_envs=4",
           "--set", "n_steps=64", "--set", "batch_size=64", "--no-progress",
           "--workers", "2"])  # fmt: skip
    spec = _write(
        tmp_path / "bench.yaml",
        f"agents: {{ppo: {runs}}}\ncontrollers: {{pd: pd}}\nbaseline: pd\n"
        "scenarios: [none, mild]\nepisodes: 2\n",
    )
    out = tmp_path / "bench"
    result = main([str(spec), "--out", str(out), "--workers", "2"])
    for name in ("benchmark.json", "benchmark.csv", "report.md", "intervals.png"):
        assert (out / name).is_file(), name
    assert (out / "learning_curves.png").is_file()
    rows = {r["agent"]: r for r in result["rows"]}
    assert (rows["ppo"]["runs"], rows["ppo"]["episodes"]) == (2, 8)
    assert (rows["pd"]["runs"], rows["pd"]["episodes"]) == (1, 4)
    # The point estimates against the evaluation folders' own episode files.
    evaluations = out / "evaluations"
    cells = {c.name.split("__")[0]: c for c in evaluations.iterdir() if c.is_dir()}
    assert sorted(cells) == ["pd", "ppo.seed_0", "ppo.seed_1"]
    pd_episodes = _csv(cells["pd"] / "episodes.csv")
    pd_rate = sum(int(e["mooring_success"]) for e in pd_episodes) / len(pd_episodes)
    assert rows["pd"]["estimates"]["success_mean"]["value"] == pytest.approx(pd_rate)
    seed_ctes = [
        [float(e["mean_cte_m"]) for e in _csv(cells[f"ppo.seed_{s}"] / "episodes.csv")]
        for s in (0, 1)
    ]
    mean_cte = sum(sum(c) / len(c) for c in seed_ctes) / 2  # 2 episodes per scenario: equal
    assert rows["ppo"]["estimates"]["cte_mean"]["value"] == pytest.approx(mean_cte)
    for row in rows.values():
        for est in row["estimates"].values():
            assert est["low"] <= est["value"] <= est["high"]
    assert set(rows["ppo"]["improvement_on_baseline"]) == {"success", "cte"}
    assert rows["pd"]["improvement_on_baseline"] == {}
    curves = rows["ppo"]["learning_curves"]
    assert curves["timesteps"] == [256, 512] and len(curves["mean_cte_m"]) == 2
    assert set(rows["ppo"]["training"]) == {"0", "1"}
    assert rows["ppo"]["peak_speed_mps"] > 0
    report = (out / "report.md").read_text()
    assert "| ppo | 2 |" in report and "baseline" in report and " [" in report
    # Never mixed: a second run into the same folder is refused; --resume runs nothing again.
    capsys.readouterr()
    with pytest.raises(SystemExit):
        main([str(spec), "--out", str(out)])
    assert "--overwrite" in capsys.readouterr().err
    again = main([str(spec), "--out", str(out), "--resume", "--no-figures"])
    assert "resuming" in capsys.readouterr().err
    assert json.dumps(again["rows"], default=str) == json.dumps(result["rows"], default=str)


@pytest.mark.parametrize("name", ["paper", "realistic"])
def test_the_shipped_benchmark_specs_load_with_their_trainings(tmp_path, monkeypatch, name):
    # The specs name the folders their header's training commands write; with five seed folders
    # there, each spec gives one cell per seed and per controller, in its own world.
    import yaml

    root = Path(__file__).resolve().parents[1]
    text = (root / "examples" / "benchmarks" / f"{name}.yaml").read_text()
    data = yaml.safe_load(text)
    folder = data["agents"]["ppo"]
    assert f"--out {folder}" in text and "--seeds 0 1 2 3 4" in text
    distilled = data["agents"].get("distilled", [])  # the shipped distillation runs
    monkeypatch.chdir(tmp_path)
    (tmp_path / "results").symlink_to(root / "results")  # the shipped distilled policy
    for seed in range(5):
        run = tmp_path / folder / f"seed_{seed}"
        run.mkdir(parents=True)
        _write(run / "config.json", json.dumps({"algo": "ppo"}))
        with zipfile.ZipFile(run / "model.zip", "w") as archive:  # what the spec check reads
            archive.writestr("data", json.dumps({"clip_range": 0.2, "n_steps": 256}))
    spec = load_benchmark(data)
    assert len(spec.sweep.cells) == 5 + len(distilled) + len(data["controllers"])
    assert spec.baseline in data["controllers"]
    for cell in spec.sweep.cells:
        assert cell.config.episodes == 30 and cell.config.scenarios == ("none", "mild", "heavy")
        assert cell.config.plant == data["world"]["plant"]
        assert cell.config.sensors == data["world"]["sensors"]
    if name == "realistic":  # the agents train in the world they are evaluated in
        for key in ("plant", "gusts", "sensors"):
            assert f"--{key} {data['world'][key]} " in text


def _distillation(out, seed, iterations=1):
    from baselines.learning.distill import main as distill

    distill(["--out", str(out), "--iterations", str(iterations), "--episodes", "1",
             "--scenarios", "mild", "--epochs", "4", "--hidden", "16", "--seed", str(seed),
             "--start", "approach"])  # fmt: skip
    return out


@pytest.mark.slow
def test_distillation_runs_are_an_agent_with_one_row_over_their_seeds(tmp_path, capsys):
    # Two tiny distillations (behaviour cloning only) listed as one agent: one cell per run,
    # named by its --seed, their policies the runs' own, the training columns their records.
    pytest.importorskip("torch")
    runs = [_distillation(tmp_path / f"d{seed}", seed) for seed in (1000, 2000)]
    spec = _write(
        tmp_path / "bench.yaml",
        f"agents: {{distilled: [{runs[0]}, {runs[1]}]}}\ncontrollers: {{pd: pd}}\nbaseline: pd\n"
        "scenarios: [mild]\nepisodes: 2\n",
    )
    loaded = load_benchmark(
        {"agents": {"distilled": [str(r) for r in runs]}, "controllers": {"pd": "pd"}}
    )
    policies = {c.labels["policy"]: c.config.policy for c in loaded.sweep.cells}
    assert policies == {
        "distilled.seed_1000": f"distilled:{runs[0] / 'policy.npz'}",
        "distilled.seed_2000": f"distilled:{runs[1] / 'policy.npz'}",
        "pd": "pd",
    }
    out = tmp_path / "bench"
    result = main([str(spec), "--out", str(out), "--no-figures"])
    row = next(r for r in result["rows"] if r["agent"] == "distilled")
    assert (row["kind"], row["runs"], row["episodes"]) == ("agent", 2, 4)
    for seed, run in zip((1000, 2000), runs, strict=True):
        (record,) = json.loads((run / "iterations.json").read_text())
        wall = record["label_wall_time_s"] + record["fit_wall_time_s"]
        assert row["training"][str(seed)] == {
            "timesteps": record["dataset_states"],
            "steps_per_s": pytest.approx(record["dataset_states"] / wall),
            "wall_time_s": pytest.approx(wall),
            # The world it labelled in, from its config.json: the evaluation's defaults.
            "world": {"actuators": "paper", "plant": "paper", "gusts": "none", "sensors": "ideal"},
        }
    assert row["learning_curves"] is None  # a distillation has no training-time evaluations
    assert "| distilled | 1000 |" in (out / "report.md").read_text()
    # A run listed twice, or one with iterations still to run, is refused before any episode.
    with pytest.raises(cli.UsageError, match="are both seed 1000"):
        load_benchmark({"agents": {"d": [str(runs[0]), str(runs[0])]}})
    config = json.loads((runs[1] / "config.json").read_text())
    (runs[1] / "config.json").write_text(json.dumps({**config, "iterations": 3}))
    with pytest.raises(cli.UsageError, match="has finished 1 of its 3 iterations"):
        load_benchmark({"agents": {"d": [str(runs[1])]}})
    (runs[1] / "policy.npz").unlink()
    with pytest.raises(cli.UsageError, match="no finished iteration"):
        load_benchmark({"agents": {"d": [str(runs[1])]}})
    other = tmp_path / "evaluation"
    other.mkdir()
    _write(other / "config.json", json.dumps({"world": {"policy": "pd"}}))
    with pytest.raises(cli.UsageError, match=r"neither a seed of python -m baselines\.train"):
        load_benchmark({"agents": {"d": [str(other)]}})
    with pytest.raises(cli.UsageError, match="must name a folder or a list of runs"):
        load_benchmark({"agents": {"d": 3}})


def test_an_agent_trained_in_another_world_is_named_and_its_world_recorded(tmp_path, capsys):
    from baselines.learning.benchmark import trained_world

    def run(folder, env_kwargs, flags):
        folder.mkdir(parents=True)
        record = {"algo": "ppo", "hyperparams": {"env_kwargs": env_kwargs}, "world": flags}
        _write(folder / "config.json", json.dumps(record))
        with zipfile.ZipFile(folder / "model.zip", "w") as archive:
            archive.writestr("data", json.dumps({"clip_range": 0.2, "n_steps": 256}))
        return folder

    # The hyperparameters' env_kwargs under the flags, the env's defaults for the rest.
    realistic = run(
        tmp_path / "r/seed_0", {"plant": "paper", "sensors": "rtk"}, {"plant": "realistic"}
    )
    assert trained_world(realistic) == {
        "actuators": "paper", "plant": "realistic", "gusts": "none", "sensors": "rtk"
    }  # fmt: skip
    paper = run(tmp_path / "p/seed_0", {}, {})
    assert trained_world(paper) == {
        "actuators": "paper", "plant": "paper", "gusts": "none", "sensors": "ideal"
    }  # fmt: skip
    assert trained_world(tmp_path) is None  # no training record
    # A distillation's config.json names the world it labelled in (the shipped one's).
    root = Path(__file__).resolve().parents[1]
    assert trained_world(root / "results" / "distilled-realistic") == {
        "actuators": "paper", "plant": "realistic", "gusts": "standard", "sensors": "rtk"
    }  # fmt: skip
    spec = {"agents": {"realistic": str(tmp_path / "r"), "paper": str(tmp_path / "p")},
            "world": {"plant": "paper"}, "episodes": 1, "scenarios": ["none"]}  # fmt: skip
    load_benchmark(spec)
    err = capsys.readouterr().err
    assert "agent 'realistic' seed 0 trained with {'plant': 'realistic', 'sensors': 'rtk'}" in err
    assert err.count("warning: agent") == 1  # the paper-trained agent fits the paper world
