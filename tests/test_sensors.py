"""Sensors: the reported state has the configured noise and delay; the truth is untouched."""

import json
import math

import numpy as np
import pytest

import mooring_gym
from mooring_gym import SENSOR_PRESETS, SensorModel, StartDistribution
from mooring_gym.envs.inline_mooring import InlineMooringEnv
from mooring_gym.metrics import cross_track_error
from mooring_gym.random_processes import gauss_markov
from mooring_gym.sensors import sensor_noise

ZERO_START = StartDistribution(0.0, 0.0, 0.0, 0.0)
SLOW_AHEAD = np.array([0.03, 0.0, 0.0], dtype=np.float32)


def _run(sensors, steps, seed=3, actions=None, **kwargs):
    """Truth and reported states, observations and rewards of one open-loop episode."""
    env = InlineMooringEnv(sensors=sensors, start=ZERO_START, **kwargs)
    obs, _ = env.reset(seed=seed)
    truth, reported, observations, rewards = [env.physical_state], [env.measurement()], [obs], []
    for k in range(steps):
        obs, reward, terminated, truncated, info = env.step(
            SLOW_AHEAD if actions is None else actions[k]
        )
        assert list(info["state"].values())[:6] == list(env.physical_state)
        truth.append(env.physical_state)
        reported.append(env.measurement())
        observations.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            break
    return env, np.array(truth), reported, observations, rewards


def test_reported_state_has_the_configured_white_noise():
    model = SensorModel(position_sigma=0.5, heading_sigma=0.2, speed_sigma=0.05,
                        yaw_rate_sigma=0.1)  # fmt: skip
    zero = np.zeros((2000, 3), dtype=np.float32)  # at rest: the episode runs to its limit
    _, truth, reported, _, _ = _run(model, 2000, actions=zero, max_duration=2000.0)
    assert len(truth) == 2001
    errors = np.array([m.state for m in reported]) - truth
    expected = [0.5, 0.5, math.radians(0.2), 0.05, 0.05, math.radians(0.1)]
    np.testing.assert_allclose(errors.std(axis=0), expected, rtol=0.06)
    assert np.all(np.abs(errors.mean(axis=0) / expected) < 0.1)  # 4.5 standard errors
    # White: no correlation from one step to the next.
    lag1 = [np.corrcoef(errors[:-1, i], errors[1:, i])[0, 1] for i in range(6)]
    assert np.all(np.abs(lag1) < 0.08)


def test_position_error_of_dgps_is_gauss_markov_with_its_variance_and_time_constant():
    dgps = SENSOR_PRESETS["dgps"]
    ends = np.array(
        [sensor_noise(dgps, np.random.default_rng(s), 76, 0.8)[0, [0, 75]] for s in range(3000)]
    )
    assert ends.std(axis=0) == pytest.approx([0.75, 0.75], rel=0.05)
    # 75 steps of 0.8 s = one time constant (60 s): correlation e^-1.
    assert np.corrcoef(ends.T)[0, 1] == pytest.approx(math.exp(-1.0), abs=0.05)


def test_a_delay_of_k_steps_reports_the_state_of_k_steps_ago_exactly():
    _, truth, reported, _, _ = _run(SensorModel(delay_steps=3), 60, scenario="mild")
    states = [m.state for m in reported]
    for k in range(len(states)):
        assert tuple(states[k]) == tuple(truth[max(k - 3, 0)])  # the same bits


def test_the_truth_the_reward_and_the_kpis_do_not_depend_on_the_sensors():
    rng = np.random.default_rng(5)
    actions = (rng.uniform(-0.3, 0.3, (80, 3)) + np.array([0.2, 0, 0])).astype(np.float32)
    runs = {s: _run(s, 80, actions=actions, scenario="heavy") for s in ("ideal", "rtk", "dgps")}
    ideal = runs["ideal"]
    for name in ("rtk", "dgps"):
        env, truth, _, observations, rewards = runs[name]
        assert np.array_equal(truth, ideal[1]) and rewards == ideal[4]
        assert json.dumps(env.episode_summary()) == json.dumps(ideal[0].episode_summary())
        assert not np.array_equal(np.array(observations), np.array(ideal[3]))  # but it sees noise


def test_the_observation_is_computed_from_the_reported_state():
    env, _, reported, observations, _ = _run("dgps", 40, scenario="mild")
    fields = [name for name, _, _ in mooring_gym.OBSERVATION_FIELDS]
    i_cte, i_he = fields.index("cross_track_error"), fields.index("heading_error")
    for m, obs in zip(reported[1:], observations[1:], strict=True):
        x, y, psi = m.state[:3]
        # CTE of eq. (18) of the reported position at its closest point (searched globally).
        s = env.task.route.closest_point_global(x, y)
        xr, yr, dxr, dyr = env.task.route.evaluate(s)[:4]
        psi_r = math.atan2(dyr, dxr)
        cte = cross_track_error(x, y, xr, yr, psi_r, mooring_gym.ops.SCALAR)
        assert obs[i_cte] == pytest.approx(cte, abs=1e-4)
        he = (psi - psi_r + math.pi) % (2 * math.pi) - math.pi
        assert obs[i_he] == pytest.approx(he, abs=1e-6)
        assert m.path_parameter == pytest.approx(s, abs=1e-6)


def test_bad_sensor_values_raise_naming_the_field():
    cases = [
        ("gps", r"sensors must be one of \['dgps', 'ideal', 'rtk'\]"),
        ({"position_sigma": -1.0}, r"SensorModel.position_sigma must lie in \[0, 5\]"),
        ({"delay_steps": 2.5}, "SensorModel.delay_steps must be an integer"),
        ({"heading_sigma": "0.1"}, "SensorModel.heading_sigma must be a finite real number"),
        ({"noise": 1.0}, r"sensors: unknown key\(s\) \['noise'\]"),
    ]
    for value, message in cases:
        with pytest.raises(ValueError, match=message):
            InlineMooringEnv(sensors=value)


def test_gauss_markov_of_zero_time_constant_is_white_and_of_zero_sigma_is_zero():
    w = np.random.default_rng(0).standard_normal(10)
    assert np.array_equal(gauss_markov(w, 0.3, 0.0, 0.8), 0.3 * w)
    assert not gauss_markov(w, 0.0, 5.0, 0.8).any()
