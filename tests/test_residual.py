"""Residual RL on a distilled NMPC: the composition, its wrapper, training and loading."""

import itertools
import json

import gymnasium as gym
import numpy as np
import pytest

import mooring_gym
from baselines.common import cli
from baselines.controllers.distilled_policy import FIELDS, DistilledPolicy
from baselines.controllers.residual import ResidualPolicy, ResidualSpec, compose

SIZE = len(FIELDS)


def _base(path, seed=0):
    rng = np.random.default_rng(seed)
    widths = [SIZE, 6, 4]
    weights = [rng.normal(0, 0.5, (b, a)) for a, b in itertools.pairwise(widths)]
    biases = [rng.normal(0, 0.1, b) for b in widths[1:]]
    policy = DistilledPolicy(rng.normal(0, 1, SIZE), rng.uniform(0.5, 2, SIZE), weights, biases)
    return policy.save(path)


def test_composition_clips_the_forces_and_wraps_the_azimuth_by_hand():
    base = np.array([[0.95, -0.5, 0.98], [0.0, 0.0, -0.97]])
    residual = np.array([[1.0, -1.0, 1.0], [3.0, 0.5, -0.5]])  # 3 is read as 1 (the agent's bound)
    got = compose(base, residual, 0.1)
    # 0.95 + 0.1 -> 1 (clipped); -0.5 - 0.1; 0.98 + 0.1 = 1.08 is the angle -0.92 (x π rad).
    expected = [[1.0, -0.6, -0.92], [0.1, 0.05, 0.98]]
    np.testing.assert_allclose(got, expected, atol=1e-6)
    assert got.dtype == np.float32


@pytest.mark.parametrize(
    ("base", "scale", "message"),
    [
        ("pd", 0.1, "must be distilled:PATH"),
        ("distilled:/nonexistent.npz", 0.1, "no such policy file"),
        (None, 0.0, r"--residual-scale must be in \(0, 1\]"),
        (None, 1.5, r"--residual-scale must be in \(0, 1\]"),
    ],
)
def test_bad_residual_options_are_refused(tmp_path, base, scale, message):
    path = _base(tmp_path / "base.npz")
    with pytest.raises(ValueError, match=message):
        ResidualSpec(base or f"distilled:{path}", scale)


def test_the_wrapper_applies_the_composed_action_to_the_batched_env(tmp_path):
    pytest.importorskip("stable_baselines3")
    from baselines.learning.residual_env import ResidualVecEnv
    from mooring_gym.envs.sb3 import InlineMooringSB3VecEnv

    base = DistilledPolicy.load(_base(tmp_path / "base.npz"))
    wrapped = ResidualVecEnv(InlineMooringSB3VecEnv(num_envs=3, scenario="mild"), base, 0.2)
    plain = InlineMooringSB3VecEnv(num_envs=3, scenario="mild")
    wrapped.seed(4)
    plain.seed(4)
    obs_w, obs_p = wrapped.reset(), plain.reset()
    rng = np.random.default_rng(1)
    for _ in range(40):  # across episode ends: the base reads each next episode's first obs
        residual = rng.uniform(-1, 1, (3, 3)).astype(np.float32)
        applied = compose(base.predict(obs_p)[0], residual, 0.2)
        obs_w, reward_w, done_w, _ = wrapped.step(residual)
        obs_p, reward_p, done_p, _ = plain.step(applied)
        np.testing.assert_array_equal(obs_w, obs_p)
        np.testing.assert_array_equal(reward_w, reward_p)
        np.testing.assert_array_equal(done_w, done_p)


@pytest.mark.slow
def test_a_residual_run_saves_its_base_beside_every_model_and_acts_on_it(tmp_path):
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO

    from baselines.controllers.normalization import load_statistics
    from baselines.controllers.policies import check_policy_spec, make_policy
    from baselines.learning.train import main

    base_path = _base(tmp_path / "base.npz")
    out = tmp_path / "residual"
    main(["--algo", "ppo", "--total-timesteps", "128", "--set", "n_envs=2", "--set",
          "n_steps=64", "--set", "batch_size=64", "--set", "policy_kwargs={net_arch: [8]}",
          "--eval-freq", "128", "--eval-episodes", "1", "--checkpoint-freq", "128",
          "--residual-on", f"distilled:{base_path}", "--residual-scale", "0.3",
          "--no-progress", "--out", str(out)])  # fmt: skip
    config = json.loads((out / "config.json").read_text())
    assert config["residual"] == {"base": f"distilled:{base_path}", "scale": 0.3}
    for folder in (out, out / "best", out / "checkpoints"):
        assert json.loads((folder / "residual.json").read_text())["scale"] == 0.3
        assert (folder / "residual_base.npz").read_bytes() == base_path.read_bytes()
    spec = f"ppo:{out / 'model.zip'}"
    check_policy_spec(spec)
    env = gym.make(mooring_gym.ENV_ID, scenario="mild")
    policy = make_policy(spec, env)
    assert isinstance(policy, ResidualPolicy)
    # Its action against the parts computed apart: the base on the raw observation, the agent
    # on the observation normalised by the run's statistics.
    model = PPO.load(out / "model.zip", device="cpu")
    stats = load_statistics(out / "normalization.json", SIZE)
    base = DistilledPolicy.load(base_path)
    obs, _ = env.reset(seed=3)
    for _ in range(5):
        residual, _ = model.predict(stats(obs), deterministic=True)
        expected = compose(base.predict(obs)[0], residual, 0.3)
        action, _ = policy.predict(obs)
        np.testing.assert_array_equal(action, expected)
        obs, *_ = env.step(action)
    # A residual file whose base is gone is refused before any episode.
    (out / "residual_base.npz").unlink()
    with pytest.raises(cli.UsageError, match=r"residual_base\.npz"):
        check_policy_spec(spec)


def test_residual_scale_without_a_base_is_refused(tmp_path, capsys):
    pytest.importorskip("stable_baselines3")
    from baselines.learning.train import main

    with pytest.raises(SystemExit):
        main(["--residual-scale", "0.2", "--out", str(tmp_path / "r")])
    assert "--residual-scale goes with --residual-on" in capsys.readouterr().err
