import csv
import importlib
import json
import runpy
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).parents[1]


def _benchmark(name: str):
    """A script of benchmarks/ as a module (they import their neighbour ``common``)."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        return importlib.import_module(name)
    finally:
        sys.path.pop(0)


def test_run_episode_example_writes_its_files(tmp_path, monkeypatch):
    pytest.importorskip("pygame")
    out = tmp_path / "episode"
    monkeypatch.setattr(sys, "argv", ["run_episode.py", "--scenario", "mild", "--out", str(out)])
    runpy.run_path(str(ROOT / "examples" / "run_episode.py"), run_name="__main__")
    result = json.loads((out / "kpis.json").read_text())
    assert result["episode"]["outcome"] == "moored"
    assert (out / "final.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    lines = (out / "trajectory.csv").read_text().splitlines()
    assert len(lines) == result["episode"]["steps"] + 1


def test_env_benchmark_prints_json(capsys):
    bench_env = _benchmark("bench_env")
    result = bench_env.main(["--steps", "200", "--repeats", "1"])
    printed = json.loads(capsys.readouterr().out)
    assert printed["inline_mooring_steps_per_s"]["median"] > 0
    assert set(printed) >= {"cartpole_steps_per_s", "ratio_to_cartpole"}
    assert result == printed


def test_distilled_benchmark_times_every_decision_against_cartpole(capsys):
    bench = _benchmark("bench_distilled")
    args = ["--policies", str(ROOT / "results/distilled-fourth/policy.npz"), "--repeats", "2"]
    result = bench.main([*args, "--scenarios", "none"])
    assert json.loads(capsys.readouterr().out) == result
    (run,) = result["results"]
    assert run["features"] == 13 and len(run["repeats"]) == 2
    # One protocol episode in calm water: its steps, as the committed evaluation counted them.
    with open(ROOT / "results/distilled-fourth/evaluation/episodes.csv", newline="") as fh:
        steps = next(int(r["steps"]) for r in csv.DictReader(fh) if r["scenario"] == "none")
    for r in run["repeats"]:
        assert r["decisions"] == steps
        assert r["median_in_cartpole_steps"] == pytest.approx(
            r["median_ms"] * 1e-3 * r["cartpole_steps_per_s"]
        )
    ratios = [r["median_in_cartpole_steps"] for r in run["repeats"]]
    assert run["median_in_cartpole_steps"] == pytest.approx(float(np.median(ratios)))


@pytest.mark.slow
def test_distilled_benchmark_times_a_policy_spec_too(capsys):
    # A residual on the distilled learner, given as its --policy spec: every decision of its
    # calm protocol episode, as the committed evaluation counted them.
    pytest.importorskip("stable_baselines3")
    bench = _benchmark("bench_distilled")
    run_folder = ROOT / "results/residual-distilled/route-k0.1"
    spec = f"ppo:{run_folder / 'model.zip'}"
    result = bench.main(["--policies", spec, "--repeats", "1", "--scenarios", "none"])
    capsys.readouterr()
    (run,) = result["results"]
    assert run["policy"] == spec and run["features"] is None
    with open(run_folder / "evaluation/episodes.csv", newline="") as fh:
        steps = next(int(r["steps"]) for r in csv.DictReader(fh) if r["scenario"] == "none")
    assert run["repeats"][0]["decisions"] == steps


@pytest.mark.slow
def test_vector_benchmark_prints_and_saves_its_json(tmp_path, capsys):
    bench_vector = _benchmark("bench_vector")
    out = tmp_path / "bench.json"
    args = ["--seconds", "0.01", "--sizes", "16", "64", "--repeats", "2", "--large", "64",
            "--memory-envs", "64", "--out", str(out)]  # fmt: skip
    result = bench_vector.main(args)
    assert json.loads(capsys.readouterr().out) == json.loads(out.read_text()) == result
    native, _ = result["native"]
    assert native["num_envs"] == 16 and len(native["runs"]) == 2
    ratios = np.array(native["runs"]) / np.array(native["cartpole_steps_per_s"])
    assert native["over_cartpole"] == pytest.approx(float(np.median(ratios)))
    for key in ("sync_16", "async_16", "sb3_adapter_256", "sync_64", "native_64_zero_thrust"):
        assert result[key]["env_steps_per_s"] > 0
    assert result["native_over_sync_at_64"] > 0 and result["realistic_over_paper_at_64"] > 0
    assert result["python_bytes_per_env"] > 0


def test_ppo_on_the_batched_env_example_saves_a_loadable_model(tmp_path, monkeypatch):
    pytest.importorskip("stable_baselines3")
    from baselines.controllers.policies import make_policy

    out = tmp_path / "ppo"
    monkeypatch.setattr(
        sys,
        "argv",
        ["train_ppo_vector.py", "--num-envs", "8", "--total-timesteps", "512", "--out", str(out)],
    )
    runpy.run_path(str(ROOT / "examples" / "train_ppo_vector.py"), run_name="__main__")
    assert (out / "model.zip").exists() and (out / "normalization.json").exists()
    import gymnasium as gym

    env = gym.make("InlineMooring-v0")
    policy = make_policy(f"ppo:{out / 'model.zip'}", env)
    obs, _ = env.reset(seed=0)
    action, _ = policy.predict(obs)
    assert policy.normalize is not None and env.action_space.contains(action.astype("float32"))
    # The pickle beside it is SB3's own; its statistics are those of the JSON.
    named = make_policy(f"ppo:{out / 'model.zip'}@{out / 'vecnormalize.pkl'}", env)
    np.testing.assert_array_equal(named.normalize.mean, policy.normalize.mean)


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_learning_ablation_script_writes_its_json(tmp_path, capsys, algo):
    ablate_learning = importlib.import_module("studies.ablate_learning")
    out = tmp_path / "ablation"
    result = ablate_learning.main(
        ["--algo", algo, "--steps", "64", "--seeds", "0", "--workers", "1", "--out", str(out)]
    )
    saved = json.loads((out / "ablation.json").read_text())
    assert saved == json.loads(capsys.readouterr().out) == result
    variants = ablate_learning.VARIANTS[algo]
    assert saved["benchmark"] == f"{algo}_learning_ablation"
    assert set(saved["variants"]) == set(variants)
    assert len(saved["runs"]) == len(variants)
    # One rollout per variant (PPO: 32 vessels x 256 steps), each in its own run folder, with the
    # variant's settings in its config.json.
    for run in saved["runs"]:
        rate = run["train_success_rate_last_100"]
        assert rate is None or 0.0 <= rate <= 1.0
        assert run["steps_per_s"] > 0.0
        # The final model's protocol episode, read back from its own evaluation folder.
        episode = run["protocol_episode"]
        folder = out / f"{list(variants).index(run['variant'])}-seed0" / "protocol"
        summary = json.loads((folder / "summary.json").read_text())["scenarios"]["none"]
        assert episode["mean_cte_m"] == pytest.approx(summary["mean_cte_m"])
        assert 0.0 <= episode["closest_to_berth_m"] <= episode["remaining_distance_m"] <= 620.0
        assert episode["outcome"] in {
            "moored",
            "mooring_failed",
            "quay_contact",
            "left_area",
            "time_limit",
        }
    assert len(list(out.glob("*-seed0/model.zip"))) == len(variants)
    if algo == "sac":
        configs = {
            name: json.loads((out / f"{i}-seed0" / "config.json").read_text())["hyperparams"]
            for i, name in enumerate(variants)
        }
        assert configs["gSDE exploration (use_sde)"]["use_sde"] is True
        assert configs["lower entropy target (-6)"]["target_entropy"] == -6.0
        assert configs["twice the updates per transition (16 vessels)"]["n_envs"] == 16
        assert "use_sde" not in configs["shipped configuration"]
        realistic = configs["the realistic plant (quadratic resistance, thrust lag)"]
        assert realistic["env_kwargs"]["plant"] == "realistic"
        assert "plant" not in configs["shipped configuration"]["env_kwargs"]
        crash = configs["crash penalties a tenth (-10)"]["env_kwargs"]["reward_weights"]
        assert crash == {"quay_contact": 10.0, "left_area": 10.0}
        both = configs["crash penalties a tenth with reward normalisation"]
        assert both["env_kwargs"]["reward_weights"] == crash
        assert both["normalize"]["norm_reward"] is True
        assert configs["shipped configuration"]["normalize"]["norm_reward"] is False
        # Run again: every variant is read from its finished folder, none trained again; another
        # budget into the same folders is refused before anything runs.
        models = {p: p.stat().st_mtime_ns for p in out.glob("*-seed0/model.zip")}
        again = ablate_learning.main(
            ["--algo", algo, "--steps", "64", "--seeds", "0", "--workers", "1", "--out", str(out)]
        )
        capsys.readouterr()
        assert [r["best_eval_success_rate"] for r in again["runs"]] == [
            r["best_eval_success_rate"] for r in saved["runs"]
        ]
        assert {p: p.stat().st_mtime_ns for p in out.glob("*-seed0/model.zip")} == models
        # --variants runs those alone, in folders numbered as in the full run; others are refused.
        last = len(variants) - 1
        subset = ablate_learning.main(
            ["--algo", algo, "--steps", "64", "--seeds", "0", "--workers", "1", "--out",
             str(out / "subset"), "--variants", str(last)]
        )  # fmt: skip
        capsys.readouterr()
        assert [r["variant"] for r in subset["runs"]] == [list(variants)[last]]
        assert (out / "subset" / f"{last}-seed0" / "training.json").is_file()
        with pytest.raises(SystemExit) as refused:
            ablate_learning.main(["--algo", algo, "--variants", str(last + 1), "--out", str(out)])
        assert refused.value.code == 2
        assert "--variants" in capsys.readouterr().err
        with pytest.raises(SystemExit) as refused:
            ablate_learning.main(
                ["--algo", algo, "--steps", "96", "--seeds", "0", "--out", str(out)]
            )
        assert refused.value.code == 2
        assert "not --steps 96" in capsys.readouterr().err


def test_offpolicy_exploration_script_counts_the_noises_episodes(tmp_path, capsys):
    explore = importlib.import_module("studies.explore_offpolicy")
    out = tmp_path / "explore.json"
    result = explore.main(["--steps", "6400", "--out", str(out)])
    saved = json.loads(out.read_text())
    assert saved == json.loads(capsys.readouterr().out) == result
    assert [(r["noise"], r["plant"]) for r in saved["runs"]] == [
        (noise, plant) for noise in explore.NOISES for plant in ("paper", "realistic")
    ]
    for run in saved["runs"]:
        # 200 steps of undirected noise from anywhere on the route: every finished episode is
        # a crash (no time limit within 200 steps, no arrival), each ending on the -100 penalty
        # of RewardWeights plus a step's shaping terms (|.| < 0.5).
        assert run["episodes"] > 0
        assert set(run["outcomes"]) <= {"left_area", "quay_contact"}
        assert sum(run["outcomes"].values()) == pytest.approx(1.0)
        assert -100.5 < run["terminal_reward_mean"] < -99.5
        assert run["episode_steps_median"] <= 200
        assert abs(run["reward_per_step_mean"]) < 0.5
        # Where they end: quartiles of the remaining distance, on the 618 m route.
        assert set(run["remaining_distance_quartiles_m"]) == set(run["outcomes"])
        for low, median, high in run["remaining_distance_quartiles_m"].values():
            assert 0.0 <= low <= median <= high <= 620.0


@pytest.mark.slow
def test_nmpc_action_noise_script_perturbs_by_sigma_and_labels_the_learners_states(tmp_path):
    from baselines.running.evaluate import evaluate
    from baselines.running.protocol import EvalConfig

    script = importlib.import_module("studies.nmpc_action_noise")
    learner = ROOT / "results" / "distilled-fourth" / "policy.npz"
    out = tmp_path / "noise.json"
    argv = ["--sigmas", "0", "0.02", "--time-constant", "0", "--scenarios", "mild",
            "--episodes", "1", "--workers", "1", "--learner", str(learner),
            "--out", str(out)]  # fmt: skip
    result = script.main(argv)
    assert json.loads(out.read_text()) == result
    runs = {(r["driver"], r["sigma"]): r for r in result["runs"]}
    assert set(runs) == {("nmpc", 0.0), ("nmpc", 0.02), (str(learner), 0.0)}
    assert runs[("nmpc", 0.0)]["rms_perturbation"] == dict.fromkeys(script.COMPONENTS, 0.0)
    # White noise of σ 0.02 on some hundred steps: the sample RMS within a quarter of σ.
    for rms in runs[("nmpc", 0.02)]["rms_perturbation"].values():
        assert rms == pytest.approx(0.02, rel=0.25)
    # The learner drove as in an evaluation of it: the same outcome and mean |CTE| as
    # baselines.running.evaluate gives on that seed, and an action error that is not zero.
    mine = runs[(str(learner), 0.0)]
    config = EvalConfig(policy=f"distilled:{learner}", scenarios=("mild",), episodes=1, seed=100)
    summary = evaluate(config, tmp_path / "eval", figures=False, quiet=True)
    assert mine["moored"] == summary["scenarios"]["mild"]["successes"]
    assert mine["mean_cte_m"] == pytest.approx(summary["scenarios"]["mild"]["mean_cte_m"])
    assert all(v > 0.0 for v in mine["rms_perturbation"].values())


def test_preset_benchmark_times_the_realistic_preset_against_cartpole(capsys):
    bench = _benchmark("bench_preset")
    # (uncompiled: the preset's compiled library takes minutes to build on a fresh machine)
    result = bench.main(["--steps", "5", "--variants", "uncompiled"])
    assert json.loads(capsys.readouterr().out)["benchmark"] == "nmpc_preset_decision_time"
    (entry,) = result["results"]
    assert entry["options"] == {"preset": "realistic", "compiled": False}
    assert entry["outcomes"] == {"0": "unfinished"}
    assert 0 < entry["decision_ms"]["median"] <= entry["decision_ms"]["max"]
    assert all(rate > 1_000 for rate in entry["cartpole_steps_per_s"])
