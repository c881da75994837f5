"""The ``info`` option: the lean info keeps the episode-end keys and changes nothing else."""

import json

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import RecordEpisodeStatistics

import mooring_gym
from mooring_gym.envs.sb3 import InlineMooringSB3VecEnv
from mooring_gym.info import EPISODE_KPIS_KEY

END_KEYS = ("outcome", EPISODE_KPIS_KEY, "is_success")


def _rollout(info: str, steps: int = 400):
    """(observations, rewards, ends, infos) of random actions on the single env."""
    env = gym.make(mooring_gym.ENV_ID, scenario="heavy", info=info)
    rng = np.random.default_rng(7)
    obs, first = env.reset(seed=3)
    trace = [(obs, None, None, first)]
    for _ in range(steps):
        obs, reward, terminated, truncated, step_info = env.step(
            rng.uniform(-1, 1, 3).astype(np.float32)
        )
        trace.append((obs, reward, (terminated, truncated), step_info))
        if terminated or truncated:
            obs, first = env.reset()
            trace.append((obs, None, None, first))
    return trace


def test_lean_info_is_empty_except_the_episode_end_keys_and_changes_nothing_else():
    full, lean = _rollout("full"), _rollout("lean")
    assert len(full) == len(lean)
    ends = 0
    for (o_f, r_f, e_f, i_f), (o_l, r_l, e_l, i_l) in zip(full, lean, strict=True):
        np.testing.assert_array_equal(o_f, o_l)
        assert (r_f, e_f) == (r_l, e_l)
        if e_f is not None and any(e_f):
            ends += 1
            assert set(i_l) == set(END_KEYS)
            # As JSON: the KPIs hold NaN (no arrival), which equals nothing, not even itself.
            assert json.dumps({k: i_f[k] for k in END_KEYS}) == json.dumps(i_l)
        else:
            assert i_l == {}
    assert ends >= 3  # random actions end episodes often: the end keys were compared


def test_lean_info_feeds_gymnasium_episode_statistics():
    env = RecordEpisodeStatistics(gym.make(mooring_gym.ENV_ID, scenario="heavy", info="lean"))
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(300):
        *_, terminated, truncated, info = env.step(rng.uniform(-1, 1, 3).astype(np.float32))
        if terminated or truncated:
            break
    assert terminated or truncated
    assert set(info) == {*END_KEYS, "episode"} and info["episode"]["l"] >= 1


def test_lean_vector_info_has_the_episode_end_keys_with_masks_only():
    kwargs = {"num_envs": 8, "vectorization_mode": "vector_entry_point", "scenario": "heavy"}
    full = gym.make_vec(mooring_gym.ENV_ID, **kwargs)
    lean = gym.make_vec(mooring_gym.ENV_ID, info="lean", **kwargs)
    _, first = lean.reset(seed=1)
    full.reset(seed=1)
    assert first == {}
    rng = np.random.default_rng(1)
    ended = 0
    for _ in range(120):
        action = rng.uniform(-1, 1, (8, 3)).astype(np.float32)
        o_f, r_f, t_f, u_f, i_f = full.step(action)
        o_l, r_l, t_l, u_l, i_l = lean.step(action)
        for a, b in ((o_f, o_l), (r_f, r_l), (t_f, t_l), (u_f, u_l)):
            np.testing.assert_array_equal(a, b)
        if not (t_f | u_f).any():
            assert i_l == {}
            continue
        ended += 1
        assert set(i_l) == {*END_KEYS, *(f"_{k}" for k in END_KEYS)}
        np.testing.assert_array_equal(i_l["_outcome"], t_f | u_f)
        np.testing.assert_array_equal(i_l["outcome"], i_f["outcome"])
        for key, value in i_f[EPISODE_KPIS_KEY].items():
            np.testing.assert_array_equal(i_l[EPISODE_KPIS_KEY][key], value)
    assert ended >= 3


def test_sb3_adapter_is_lean_by_default_and_reports_the_same_episodes():
    def episodes(**kwargs):
        env = InlineMooringSB3VecEnv(num_envs=4, scenario="heavy", **kwargs)
        env.seed(2)
        env.reset()
        rng = np.random.default_rng(2)
        out = []
        for _ in range(150):
            env.step_async(rng.uniform(-1, 1, (4, 3)).astype(np.float32))
            _, reward, dones, infos = env.step_wait()
            out += [
                (i, infos[i]["outcome"], infos[i][EPISODE_KPIS_KEY]) for i in np.flatnonzero(dones)
            ]
            out.append(reward.tobytes())
        return env, out

    lean_env, lean = episodes()
    full_env, full = episodes(info="full")
    assert lean_env.get_attr("info_level") == ["lean"] * 4
    assert full_env.get_attr("info_level") == ["full"] * 4
    assert len(lean) > 150 and repr(lean) == repr(full)


@pytest.mark.parametrize("bad", ["verbose", "", None, 1])
def test_an_unknown_info_level_is_refused_by_name(bad):
    with pytest.raises(ValueError, match=r"info must be one of \['full', 'lean'\]"):
        gym.make(mooring_gym.ENV_ID, info=bad)
    with pytest.raises(ValueError, match="info must be one of"):
        gym.make_vec(
            mooring_gym.ENV_ID, num_envs=2, vectorization_mode="vector_entry_point", info=bad
        )
