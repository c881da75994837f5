"""Training over seeds: the aggregate's statistics, and a 2-seed sweep on Ray."""

import json

import numpy as np
import pytest

from baselines.train_sweep import aggregate, bootstrap_interval


def test_bootstrap_interval_of_a_constant_is_the_constant_and_brackets_the_mean():
    assert bootstrap_interval([0.7] * 5) == (0.7, 0.7)
    rng = np.random.default_rng(3)
    values = rng.normal(2.0, 1.0, 400)
    low, high = bootstrap_interval(values)
    # Against the normal approximation of the mean's interval (an independent formula).
    half = 1.96 * values.std(ddof=1) / np.sqrt(values.size)
    assert low < values.mean() < high
    assert abs(low - (values.mean() - half)) < 0.02 and abs(high - (values.mean() + half)) < 0.02


def test_aggregate_of_hand_made_evaluations(tmp_path):
    steps = np.array([100, 200, 300])
    runs = []
    for seed, successes in enumerate(([[0, 0], [1, 0], [1, 1]], [[0, 1], [1, 1], [1, 1]])):
        run = tmp_path / f"seed_{seed}"
        (run / "eval").mkdir(parents=True)
        np.savez(run / "eval" / "evaluations.npz", timesteps=steps,
                 results=np.zeros((3, 2)), ep_lengths=np.ones((3, 2)),
                 successes=np.array(successes, dtype=float))  # fmt: skip
        runs.append(run)
    result = aggregate(runs, tmp_path, figure=False)
    assert result["timesteps"] == [100, 200, 300]
    np.testing.assert_allclose(result["success_rate"]["mean"], [0.25, 0.75, 1.0])
    assert result["final_success_rate"]["mean"] == 1.0
    assert result["final_success_rate"]["interval"] == [1.0, 1.0]
    assert json.loads((tmp_path / "aggregate.json").read_text())["seeds"] == 2
    low, high = result["success_rate"]["low"][0], result["success_rate"]["high"][0]
    assert low == 0.0 and high == 0.5  # the two seeds' rates at step 100 are 0 and 0.5


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["local", "ray"])
def test_two_seeds_train_on_the_backend_into_run_folders_and_aggregate(tmp_path, backend):
    pytest.importorskip("stable_baselines3")
    if backend == "ray":
        pytest.importorskip("ray")
    from baselines.train import main

    out = tmp_path / "ppo"
    args = ["--algo", "ppo", "--seeds", "0", "1", "--total-timesteps", "2048", "--out", str(out),
            "--eval-freq", "1024", "--eval-episodes", "2", "--set", "n_envs=2",
            "--set", "n_steps=128", "--set", "batch_size=64", "--no-progress",
            "--backend", backend, "--workers", "2"]  # fmt: skip
    result = main(args)
    for seed in (0, 1):
        config = json.loads((out / f"seed_{seed}" / "config.json").read_text())
        assert config["seed"] == seed and (out / f"seed_{seed}" / "model.zip").is_file()
    summary = json.loads((out / "aggregate.json").read_text())
    assert summary["seeds"] == 2 and len(summary["timesteps"]) == 2
    assert [r["seed"] for r in result["runs"]] == [0, 1]
