"""Training over seeds: the aggregate's statistics, and a 2-seed sweep on Ray."""

import json

import numpy as np
import pytest

from baselines.learning.train_sweep import aggregate


def test_aggregate_of_hand_made_evaluations(tmp_path):
    steps = np.array([100, 200, 300])
    runs = []
    for seed, successes in enumerate(([[0, 0], [1, 0], [1, 1]], [[0, 1], [1, 1], [1, 1]])):
        run = tmp_path / f"seed_{seed}"
        (run / "eval").mkdir(parents=True)
        cte = np.array([[4.0, 2.0], [1.0, np.nan], [0.5, 0.5]]) * (seed + 1)
        np.savez(run / "eval" / "evaluations.npz", timesteps=steps,
                 results=np.zeros((3, 2)), ep_lengths=np.ones((3, 2)),
                 successes=np.array(successes, dtype=float), mean_cte_m=cte)  # fmt: skip
        runs.append(run)
    result = aggregate(runs, tmp_path, figure=False)
    assert result["timesteps"] == [100, 200, 300]
    success = result["success_rate"]
    np.testing.assert_allclose([p["value"] for p in success], [0.25, 0.75, 1.0])
    assert result["final_success_rate"]["per_seed"] == [1.0, 1.0]
    assert (result["final_success_rate"]["low"], result["final_success_rate"]["high"]) == (1, 1)
    assert json.loads((tmp_path / "aggregate.json").read_text())["seeds"] == 2
    # At step 100 the seeds' episodes are [0, 0] and [0, 1]: the two-level bootstrap's 95 %
    # interval is [0, 0.75] (worked out by hand in test_intervals).
    assert (success[0]["low"], success[0]["high"]) == (0.0, 0.75)
    # The CTE curve: the mean of the two seeds' run means, a NaN episode left out.
    cte = result["mean_cte_m"]
    np.testing.assert_allclose([p["value"] for p in cte], [(3 + 6) / 2, (1 + 2) / 2, 0.75])


@pytest.mark.slow
# Ray's tests share one pytest-xdist worker (see tests/test_sweep.py): a cluster's `ray stop` ends
# every Ray on the machine.
@pytest.mark.parametrize(
    "backend", ["local", pytest.param("ray", marks=pytest.mark.xdist_group("ray"))]
)
def test_two_seeds_train_on_the_backend_into_run_folders_and_aggregate(tmp_path, backend):
    pytest.importorskip("stable_baselines3")
    if backend == "ray":
        pytest.importorskip("ray")
    from baselines.learning.train import main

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
