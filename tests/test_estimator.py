"""The EKF and the offset-free NMPC against the truth the env keeps."""

import dataclasses
import math
import types

import numpy as np
import pytest
from scipy.stats import chi2

from baselines.controllers.nmpc import NMPCConfig, NMPCPolicy
from mooring_gym.dynamics import ModelCoefficients
from mooring_gym.envs.inline_mooring import InlineMooringEnv
from mooring_gym.estimation import NX, DisturbanceEKF, EstimatorConfig

AT_REST = {"along_track": 0.0, "cross_track": 0.0, "heading": 0.0, "surge": 0.0}
CURRENT = (0.5, 0.3)


def _unaware(env, plant=None, substeps=1):
    """A filter that takes the env's sensors for white and current (no delay, no correlation)."""
    sensors = env.world.sensors.replace(delay_steps=0, position_time_constant=0.0)
    world = dataclasses.replace(env.world, sensors=sensors)
    bound = types.SimpleNamespace(task=env.task, world=world)
    return DisturbanceEKF(bound, plant, substeps=substeps)


def _filters_open_loop(filters, sensors="dgps", steps=250, seed=3):
    """Constant thrust and a turn in a constant current, filters on the sensors' reports.

    Per filter and step: the estimate it returns (now), ξ̂ and P (at the fix's time), and the
    truth [x, y, ψ, u_r, v_r, r, v_cN, v_cE] from the start.
    """
    env = InlineMooringEnv(sensors=sensors, current=CURRENT, wind=(0.0, 0.0), start=AT_REST)
    env.reset(seed=seed)
    ekfs = [make(env) for make in filters]
    c = ModelCoefficients.from_params(env.world.vessel, env.world.wind_coefficients)
    m = env.measurement()
    for ekf in ekfs:
        ekf.reset(m.state)
    action = np.array([0.03, 0.05, 0.3], dtype=np.float32)
    truths = [np.array([*env.physical_state, *CURRENT])]
    rows = [[] for _ in ekfs]
    for k in range(steps):
        if k == 100:  # the other way round: the vessel stays within the corridor to step 290
            action = np.array([0.05, -0.05, -0.2], dtype=np.float32)
        previous = m
        *_, terminated, truncated, _ = env.step(action)
        assert not (terminated or truncated)
        m = env.measurement()
        truths.append(np.array([*env.physical_state, *CURRENT]))
        for ekf, row in zip(ekfs, rows, strict=True):
            q = (c.q_x, c.q_y, c.q_n)
            now = ekf.update(m.state, m.applied_input, previous.thrust, (0.0, 0.0), q)
            row.append((now, ekf.estimate, ekf.covariance))
    return truths, rows


def _open_loop(sensors, steps):
    """The open loop of :func:`_filters_open_loop` for one filter: ξ's errors and P per step."""
    truths, (rows,) = _filters_open_loop([DisturbanceEKF], sensors, steps)
    errors = []
    for truth, (_, xi, _) in zip(truths[1:], rows, strict=True):
        error = np.array([*truth, 0.0, 0.0, 0.0]) - xi
        error[2] = math.remainder(error[2], 2.0 * math.pi)
        errors.append(error)
    return np.array(errors), np.array([p for *_, p in rows])


def test_ekf_current_converges_and_its_error_stays_within_the_chi_square_bound():
    errors, covariances = _open_loop("rtk", 250)
    # The current (unknown at the start: prior 0 ± 2 m/s) within 5 cm/s after 80 s, to the end.
    assert np.all(np.abs(errors[100:, 6:8]) < 0.05)
    # NEES of the vessel state and the current (8 dof) against χ²(8): the filter is never
    # over-confident (99 % quantile at 99 % of the steps after the first 16 s) ...
    pairs = zip(errors, covariances, strict=True)
    nees = np.array([e[:8] @ np.linalg.solve(p[:8, :8], e[:8]) for e, p in pairs])
    assert np.mean(nees[20:] <= chi2.ppf(0.99, 8)) >= 0.99
    # ... and its time-averaged NEES stays below the upper bound of a consistent filter's.
    t = len(nees[20:])
    assert nees[20:].mean() <= chi2.ppf(0.975, 8 * t) / t


def test_ekf_on_dgps_filters_the_delayed_correlated_fix_and_reports_the_state_now():
    truths, (aware, unaware) = _filters_open_loop([DisturbanceEKF, _unaware])
    # On its own timeline (the fix's, one step back) the filter with the error's Gauss–Markov
    # states is consistent: NEES of the vessel state and current (8 dof) against χ²(8).
    nees = []
    for k, (_, xi, p) in enumerate(aware):
        assert xi.shape == (NX + 2,)
        e = truths[k] - xi[:8]  # truths[k]: the state one step before truths[k + 1]
        e[2] = math.remainder(e[2], 2.0 * math.pi)
        nees.append(e @ np.linalg.solve(p[:8, :8], e))
    assert np.mean(np.array(nees[20:]) <= chi2.ppf(0.99, 8)) >= 0.99

    # The reported estimate is predicted to now: about half the position error of a filter
    # that takes the fix for current (0.54 m against 1.10 m median, a step's travel 0.8 m).
    def position_error(rows):
        pairs = zip(rows, truths[1:], strict=True)
        now = [np.hypot(*(np.array(r[0].state[:2]) - t[:2])) for r, t in pairs]
        return float(np.median(now[20:]))

    assert position_error(aware) < 0.7 < 1.0 < position_error(unaware)
    current = [np.hypot(*(np.array(r[0].current) - CURRENT)) for r in aware[100:]]
    assert max(current) < 0.25 and np.median(current) < 0.05


def test_preset_on_dgps_keeps_its_filter_where_one_taking_the_fix_for_white_restarts():
    # Closed loop, the realistic preset on the paper plant with DGPS (calm water, seed 2): the
    # controller acts on the estimate, so a filter a step behind feeds back its own lag. Taking
    # the fix for white and current, the filter restarted 39 times in 360 steps there.
    outcomes = {}
    for name in ("aware", "unaware"):
        env = InlineMooringEnv(sensors="dgps")
        policy = NMPCPolicy(env, NMPCConfig.preset("realistic", compiled=False))
        if name == "unaware":
            policy.estimator = _unaware(env, env.world.plant, policy.config.stage_substeps)
        obs, _ = env.reset(seed=2)
        steps = 0
        for steps in range(1, 151):  # noqa: B007  (the count is the result)
            obs, _, terminated, truncated, _ = env.step(policy.predict(obs)[0])
            if terminated or truncated:
                break
        outcomes[name] = (policy.last_info["estimator_resets"], steps)
    assert outcomes["aware"] == (0, 150)
    assert outcomes["unaware"][0] >= 3


def test_offset_free_nmpc_removes_the_offset_a_blind_predictor_keeps():
    # A 0.67 m/s current the predictor is not told of: without an estimator the NMPC tracks
    # with a steady offset; with the EKF's current and lumped force it goes to (near) zero.
    steady = {}
    for name, config in (("blind", NMPCConfig(know_disturbance=False)),
                         ("ekf", NMPCConfig(estimator="ekf"))):  # fmt: skip
        env = InlineMooringEnv(current=(0.3, 0.6), wind=(0.0, 0.0), start=AT_REST, sensors="rtk")
        policy = NMPCPolicy(env, config)
        obs, _ = env.reset(seed=0)
        ctes = []
        for _ in range(300):
            obs, *_ = env.step(policy.predict(obs)[0])
            ctes.append(abs(env.observe()[0]))  # the observation's CTE (of the RTK report)
        steady[name] = float(np.mean(ctes[250:]))
    assert steady["blind"] > 1.0
    assert steady["ekf"] < 0.05


def test_estimator_restarts_each_episode_and_a_forced_divergence_is_detected():
    env = InlineMooringEnv(scenario="mild", sensors="rtk")
    policy = NMPCPolicy(env, NMPCConfig(estimator="ekf"))
    obs, _ = env.reset(seed=1)
    for _ in range(5):
        obs, *_ = env.step(policy.predict(obs)[0])
    assert policy.last_info["estimator_resets"] == 0
    # A new episode: the filter starts again from the new measurement, nothing carried over.
    obs, _ = env.reset(seed=2)
    first = policy.predict(obs)[0]
    m = env.measurement()
    np.testing.assert_allclose(policy.last_info["estimate_state"][:2], m.state[:2], atol=0.1)
    assert policy.last_info["estimate_current"] == pytest.approx((0.0, 0.0), abs=1e-9)
    obs, *_ = env.step(first)
    # Forced: the estimate 50 m off. The innovations exceed χ²(4) and the filter restarts within
    # divergence_steps updates; the episode goes on with finite actions.
    xi = policy.estimator.estimate
    xi[0] += 50.0
    policy.estimator.force_estimate(xi)
    flagged = []
    for _ in range(EstimatorConfig().divergence_steps + 2):
        action = policy.predict(obs)[0]
        assert np.all(np.isfinite(action))
        obs, *_ = env.step(action)
        flagged.append(policy.last_info["estimator_diverged"])
    assert any(flagged) and policy.last_info["estimator_resets"] == 1
    # Restarted from a measurement: the estimate is back within a step's travel of the truth.
    assert abs(policy.last_info["estimate_state"][0] - env.physical_state.x) < 3.0


def test_bad_estimator_settings_raise_naming_the_field():
    with pytest.raises(ValueError, match=r"estimator must be one of \['none', 'ekf'\]"):
        NMPCConfig(estimator="kalman")
    with pytest.raises(ValueError, match="anemometer must be True or False"):
        NMPCConfig(estimator="ekf", anemometer="yes")
    with pytest.raises(ValueError, match=r"EstimatorConfig\.current_walk"):
        EstimatorConfig(current_walk=-1.0)
    with pytest.raises(ValueError, match="divergence_steps"):
        EstimatorConfig(divergence_steps=0)


def test_the_env_observes_the_estimate_the_preset_nmpc_decides_on():
    # observation="estimate": the env runs the realistic preset's filter on its own sensor
    # stream; at every decision the 12 fields equal those formed by hand from the NMPC's own
    # estimate (last_info) and the measurement it decided on.
    from mooring_gym.observation import ESTIMATE_FIELDS, OBSERVATION_FIELDS

    kw = {"plant": "realistic", "gusts": "standard", "sensors": "dgps", "scenario": "mild"}
    env = InlineMooringEnv(observation="estimate", **kw)
    assert env.observation_space.shape == (len(OBSERVATION_FIELDS) + len(ESTIMATE_FIELDS),)
    policy = NMPCPolicy(env, NMPCConfig.preset("realistic", compiled=False))
    obs, _ = env.reset(seed=3)
    limits = env.world.actuators
    for _ in range(40):
        m = env.measurement()
        action, _ = policy.predict(obs)
        info = policy.last_info
        x, y, psi, u_r, v_r, r = info["estimate_state"]
        mx, my, mpsi = m.state[:3]
        cn, ce = info["estimate_current"]
        fx, fy, fn = info["estimate_force"]
        by_hand = [
            math.cos(mpsi) * (x - mx) + math.sin(mpsi) * (y - my),
            -math.sin(mpsi) * (x - mx) + math.cos(mpsi) * (y - my),
            math.remainder(psi - mpsi, 2.0 * math.pi),
            u_r,
            v_r,
            r,
            math.cos(psi) * cn + math.sin(psi) * ce,
            -math.sin(psi) * cn + math.cos(psi) * ce,
            fx / limits.max_azimuth_force,
            fy / limits.max_azimuth_force,
            fn / (0.5 * limits.max_azimuth_force * env.task.loa),
            math.log10(info["covariance_trace"]),
        ]
        np.testing.assert_allclose(obs[28:], np.float32(by_hand), rtol=1e-6, atol=1e-6)
        obs, *_ = env.step(action)
    # The standard 28 are those of the env without the option (the same episode and actions).
    plain = InlineMooringEnv(**kw)
    first, _ = plain.reset(seed=3)
    again, _ = env.reset(seed=3)
    np.testing.assert_array_equal(again[:28], first)


def test_the_estimate_observation_passes_gymnasiums_and_sb3s_checkers():
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    from mooring_gym.envs.sb3 import InlineMooringSB3VecEnv

    env = InlineMooringEnv(observation="estimate", sensors="rtk")
    check_env(env)
    sb3_check_env(env)
    venv = InlineMooringSB3VecEnv(num_envs=2, observation="estimate", sensors="rtk")
    assert venv.observation_space.shape == (40,) and venv.reset().shape == (2, 40)
    with pytest.raises(ValueError, match=r"observation must be one of \['standard', 'estimate'\]"):
        InlineMooringEnv(observation="ekf")
