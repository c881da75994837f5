"""Third-party clients run unchanged against InlineMooring-v0: their own wrappers, checkers, loops.

Each path runs through at least two episode ends (short episodes: ``max_duration`` of 10 steps)
and checks that the client's own statistics and the env's KPIs both arrive intact.
"""

from __future__ import annotations

import copy
import pickle

import gymnasium as gym
import numpy as np
import pytest

import mooring_gym
from mooring_gym import ENV_ID

SHORT = {"max_duration": 8.0}  # 10 steps of 0.8 s: every episode ends by the env's time limit
KPI_KEYS = {"outcome", "mooring_success", "mean_cte_m", "max_cte_m", "steps", "duration_s"}


def _run_single(env: gym.Env, episodes: int, seed: int = 0) -> list[dict]:
    """Random actions until ``episodes`` episodes ended; the last info of each."""
    finals = []
    env.action_space.seed(seed)
    env.reset(seed=seed)
    while len(finals) < episodes:
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
        if terminated or truncated:
            finals.append(info)
            env.reset()
    return finals


def test_record_episode_statistics_single_env_keeps_the_kpis():
    env = gym.wrappers.RecordEpisodeStatistics(gym.make(ENV_ID, **SHORT))
    finals = _run_single(env, 2)
    for info in finals:
        assert set(info["episode"]) >= {"r", "l", "t"}
        assert info["episode"]["l"] == 10
        assert KPI_KEYS <= set(info["episode_kpis"])
        assert info["episode_kpis"]["steps"] == 10
        assert info["outcome"] == "time_limit" and info["is_success"] is False


@pytest.mark.parametrize("mode", ["vector_entry_point", "sync"])
def test_record_episode_statistics_vector_keeps_the_kpis(mode):
    from gymnasium.wrappers.vector import RecordEpisodeStatistics

    envs = RecordEpisodeStatistics(gym.make_vec(ENV_ID, 3, vectorization_mode=mode, **SHORT))
    envs.action_space.seed(0)
    envs.reset(seed=0)
    ended = 0
    for _ in range(25):
        _, _, term, trunc, info = envs.step(envs.action_space.sample())
        done = term | trunc
        if done.any():
            # The native env ends episodes in the step's info (its SAME_STEP mode would put
            # them in final_info); sync ends them in the step's info too (NEXT_STEP).
            assert np.array_equal(info["_episode"], done)
            assert np.all(info["episode"]["l"][done] == 10)
            kpis = info["episode_kpis"]
            assert np.array_equal(info["_episode_kpis"], done)
            assert np.all(kpis["steps"][done] == 10)
            assert list(info["outcome"][done]) == ["time_limit"] * int(done.sum())
            assert not info["is_success"][done].any()
            ended += int(done.sum())
    envs.close()
    assert ended >= 6


def _learn_ppo(venv, steps: int = 64):
    from stable_baselines3 import PPO

    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=32, n_epochs=1, seed=0, device="cpu")
    model.learn(steps)
    return model


def test_sb3_ppo_on_dummy_vec_env_without_monitor():
    from stable_baselines3.common.vec_env import DummyVecEnv

    venv = DummyVecEnv([lambda: gym.make(ENV_ID, **SHORT)] * 2)
    model = _learn_ppo(venv)
    # No Monitor: SB3 has no episode statistics, but it saw the env's success flags.
    assert len(model.ep_info_buffer) == 0
    assert len(model.ep_success_buffer) >= 2 and not any(model.ep_success_buffer)


def _final_infos(venv, steps):
    """SB3 VecEnv infos of the episodes that ended within ``steps`` zero-thrust steps."""
    venv.seed(0)
    venv.reset()
    finals = []
    for _ in range(steps):
        _, _, dones, infos = venv.step(np.zeros((venv.num_envs, 3), dtype=np.float32))
        finals += [info for info, done in zip(infos, dones, strict=True) if done]
    return finals


def test_sb3_monitor_and_vec_monitor_keep_the_kpis():
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

    for venv in (
        DummyVecEnv([lambda: Monitor(gym.make(ENV_ID, **SHORT))] * 2),
        VecMonitor(DummyVecEnv([lambda: gym.make(ENV_ID, **SHORT)] * 2)),
    ):
        finals = _final_infos(venv, 12)
        assert len(finals) == 2
        for info in finals:
            assert info["episode"]["l"] == 10 and set(info["episode"]) >= {"r", "l", "t"}
            assert KPI_KEYS <= set(info["episode_kpis"])
            assert info["is_success"] is False
        model = _learn_ppo(venv)
        assert len(model.ep_info_buffer) >= 2


def test_sb3_adapter_under_vec_monitor_keeps_the_kpis():
    from stable_baselines3.common.vec_env import VecMonitor

    from mooring_gym.envs.sb3 import InlineMooringSB3VecEnv

    finals = _final_infos(VecMonitor(InlineMooringSB3VecEnv(num_envs=2, **SHORT)), 10)
    assert len(finals) == 2
    for info in finals:
        assert info["episode"]["l"] == 10
        assert KPI_KEYS <= set(info["episode_kpis"]) and info["is_success"] is False


def test_outer_time_limit_still_ends_with_outcome_and_kpis():
    # gym.make's max_episode_steps wraps a TimeLimit outside the env; the env adopts it.
    env = gym.make(ENV_ID, max_episode_steps=7)
    (info,) = _run_single(env, 1)
    assert info["outcome"] == "time_limit" and info["episode_kpis"]["steps"] == 7
    # A limit longer than the env's own ends at the env's, with the same record.
    env = gym.make(ENV_ID, max_episode_steps=50, **SHORT)
    (info,) = _run_single(env, 1)
    assert info["outcome"] == "time_limit" and info["episode_kpis"]["steps"] == 10


def test_env_checkers_pass():
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    check_env(gym.make(ENV_ID).unwrapped)
    sb3_check_env(gym.make(ENV_ID).unwrapped)


PRESETS = [
    *({"plant": p, "vessel": v, "scenario": "heavy"}
      for p in ("paper", "realistic") for v in ("loaded", "ballast")),
    *({"gusts": g, "scenario": "heavy"} for g in ("none", "standard")),
    *({"sensors": s, "gusts": "standard", "scenario": "heavy"} for s in ("ideal", "rtk", "dgps")),
    *({"plant": {"water_depth": 4.0, "randomisation": r}, "scenario": "heavy"}
      for r in ("none", "standard")),
]  # fmt: skip


@pytest.mark.parametrize("options", PRESETS, ids=lambda o: "-".join(map(str, o.values())))
def test_env_checkers_pass_for_each_preset(options):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(ENV_ID, **options)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=True)


def test_deepcopy_and_pickle_after_render():
    pytest.importorskip("pygame")
    env = gym.make(ENV_ID, render_mode="rgb_array").unwrapped
    env.reset(seed=3)
    env.step(np.zeros(3, dtype=np.float32))
    assert env.render().ndim == 3
    for clone in (copy.deepcopy(env), pickle.loads(pickle.dumps(env))):
        obs_a = clone.step(np.ones(3, dtype=np.float32))[0]
        obs_b = copy.deepcopy(env).step(np.ones(3, dtype=np.float32))[0]
        np.testing.assert_array_equal(obs_a, obs_b)
        assert clone.render().shape == env.render().shape


def test_package_registers_once():
    assert mooring_gym.ENV_ID in gym.registry


@pytest.mark.slow
@pytest.mark.parametrize(("algo", "zoo_algo"), [("ppo", "ppo"), ("td3", "td3"),
                                               ("recurrentppo", "ppo_lstm")])  # fmt: skip
def test_rl_zoo_trains_with_the_packaged_hyperparameter_file(tmp_path, algo, zoo_algo):
    """rl-baselines3-zoo's own trainer reads our file unchanged (a few hundred steps)."""
    import subprocess
    import sys

    from baselines.learning.train import hyperparams_path

    pytest.importorskip("rl_zoo3")
    small = {
        "ppo": ["n_envs:2", "n_steps:64", "batch_size:64"],
        "recurrentppo": ["n_envs:2", "n_steps:64", "batch_size:64"],
        "td3": ["n_envs:2", "learning_starts:64", "batch_size:32", "buffer_size:1000"],
    }[algo]
    command = [
        sys.executable, "-m", "rl_zoo3.train", "--algo", zoo_algo, "--env", ENV_ID,
        "--gym-packages", "mooring_gym", "-conf", str(hyperparams_path(algo)), "-n", "256",
        "--eval-freq", "128", "--eval-episodes", "1", "--seed", "0", "-f", str(tmp_path),
        "-params", *small,
    ]  # fmt: skip
    done = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    (run,) = (tmp_path / zoo_algo).iterdir()
    assert (run / f"{ENV_ID}.zip").is_file()
    evaluations = np.load(run / "evaluations.npz")
    assert evaluations["successes"].size >= 1  # zoo's EvalCallback read info["is_success"]
    # The zoo's model evaluates here like ours, with its pickle named explicitly.
    from baselines.controllers.policies import make_policy

    env = gym.make(ENV_ID)
    policy = make_policy(f"{algo}:{run / f'{ENV_ID}.zip'}@{run / ENV_ID / 'vecnormalize.pkl'}", env)
    obs, _ = env.reset(seed=0)
    assert env.action_space.contains(policy.predict(obs)[0])


def test_check_env_passes_on_the_base_install_without_pygame():
    """Gymnasium's checker renders every declared mode; without pygame none is declared."""
    import subprocess
    import sys

    code = (
        "import importlib.util as u; f = u.find_spec\n"
        "u.find_spec = lambda n, *a: None if n == 'pygame' else f(n, *a)\n"
        "import sys; sys.modules['pygame'] = None\n"
        "import gymnasium as gym, mooring_gym\n"
        "from gymnasium.utils.env_checker import check_env\n"
        "env = gym.make('InlineMooring-v0')\n"
        "assert env.metadata['render_modes'] == []\n"
        "check_env(env.unwrapped)\n"
        "try:\n"
        "    gym.make('InlineMooring-v0', render_mode='rgb_array')\n"
        "except ValueError as exc:\n"
        "    assert 'mooring-gym[render]' in str(exc)\n"
        "else:\n"
        "    raise AssertionError('render_mode accepted without pygame')\n"
        "print('ok')\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr[-2000:]


def test_cleanrl_style_vector_loop_with_gymnasium_wrappers():
    """CleanRL's continuous-action PPO wraps each env like this and reads infos["episode"]."""

    def make_env():
        env = gym.make(ENV_ID, **SHORT)
        env = gym.wrappers.FlattenObservation(env)
        env = gym.wrappers.RecordEpisodeStatistics(env)
        env = gym.wrappers.ClipAction(env)
        env = gym.wrappers.NormalizeObservation(env)
        env = gym.wrappers.TransformObservation(
            env, lambda obs: np.clip(obs, -10, 10), env.observation_space
        )
        env = gym.wrappers.NormalizeReward(env, gamma=0.99)
        return gym.wrappers.TransformReward(env, lambda r: float(np.clip(r, -10, 10)))

    envs = gym.vector.SyncVectorEnv([make_env for _ in range(2)])
    envs.action_space.seed(1)
    obs, _ = envs.reset(seed=1)
    returns, successes = [], []
    for _ in range(25):
        action = envs.action_space.sample() * 2.0  # ClipAction brings it back into the box
        obs, reward, _, _, infos = envs.step(action)
        assert (
            np.all(np.isfinite(obs)) and np.all(np.abs(obs) <= 10) and np.all(np.isfinite(reward))
        )
        if "episode" in infos:
            ended = infos["_episode"]
            returns += list(infos["episode"]["r"][ended])
            successes += list(infos["is_success"][infos["_is_success"]])
            assert np.all(infos["episode_kpis"]["steps"][ended] == 10)
    assert len(returns) >= 4 and len(successes) == len(returns) and not any(successes)
