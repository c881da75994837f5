"""The CasADi kernels of the single env round exactly like the Python-float definitions."""

import copy
import math
import pickle

import gymnasium as gym
import numpy as np
import pytest

import mooring_gym
from mooring_gym.dynamics import (
    ModelCoefficients,
    VesselState,
    control_interval,
    velocity_over_ground,
)
from mooring_gym.episode import OUTCOME_CODES, EpisodeRecord, advance, approach_kpis
from mooring_gym.governor import NO_FLOOR
from mooring_gym.kernels import StepKernels, as_record
from mooring_gym.observation import observation_terms
from mooring_gym.ops import SCALAR, wrap_angle
from mooring_gym.path import newton_terms, newton_update, search_bounds
from mooring_gym.rewards import dense_reward_terms
from mooring_gym.thrusters import lag_constants, rate_limit_azimuth, scale_action
from mooring_gym.tracking import reference_errors, search_window
from mooring_gym.wind import WindCoefficients


@pytest.fixture(scope="module")
def env():
    return gym.make(mooring_gym.ENV_ID).unwrapped


def _bits(values):
    return np.array(values, dtype=np.float64).view(np.uint64)


@pytest.mark.parametrize(
    ("plant", "actuators"),
    [
        ("paper", "paper"),
        ("realistic", "paper"),
        ("realistic", "realistic"),  # with the propeller's thrust envelope
        ("paper", "realistic"),  # the envelope on the paper's hull
        (
            {"surge_resistance": "ittc1957", "thrust_time_constant": 0.7, "water_depth": 3.5},
            "paper",
        ),
    ],
)
def test_plant_kernel_has_the_bits_of_the_float_functions(plant, actuators):
    env = gym.make(mooring_gym.ENV_ID, plant=plant, actuators=actuators).unwrapped
    kernels = StepKernels(env.task, env.actuators, env.plant, env.vessel)
    task, lim = env.task, env.actuators
    tau = env.plant.thrust_time_constant
    lag = lag_constants(tau, task.plant_dt) if tau > 0.0 else None
    rng = np.random.default_rng(0)
    for _ in range(300):
        coeffs = ModelCoefficients.from_params(
            env.vessel, WindCoefficients(*rng.uniform([0.5, 0.7, 0.05], [0.9, 0.95, 0.2]))
        )
        wind, current = tuple(rng.uniform(-30, 30, 2)), tuple(rng.uniform(-2, 2, 2))
        state = VesselState(*rng.uniform(-1, 1, 6) * [500, 500, 10, 5, 2, 0.1])
        action, azimuth = tuple(rng.uniform(-1, 1, 3)), rng.uniform(-4, 4)
        thrust = tuple(rng.uniform(-1, 1, 2) * [lim.max_azimuth_force, lim.max_bow_force])
        s_prev = float(rng.uniform(0, 1))
        at_prev = task.route.evaluate(s_prev)
        if rng.random() < 0.2:  # calm water, no thrust, at rest: zeros (and signed zeros) too
            wind, current, action = (0.0, -0.0), (-0.0, 0.0), (0.0, -0.0, 0.0)
            state = VesselState(state.x, state.y, state.psi, 0.0, -0.0, 0.0)
            thrust = (0.0, -0.0) if lag is not None else thrust
        kernels.set_episode(wind, current, coeffs, NO_FLOOR)
        # The float path, function by function.
        f_t, f_b, alpha_cmd = scale_action(*action, lim)
        alpha = rate_limit_azimuth(azimuth, alpha_cmd, lim.max_azimuth_rate * task.control_dt)
        x, f_t, f_b = control_interval(
            state, (f_t, f_b, alpha), thrust, wind, current, coeffs, task.plant_dt, math, 2,
            env.hull, lag,
        )  # fmt: skip
        surge, sway = velocity_over_ground(x.psi, x.u_r, x.v_r, current)
        window = search_window(task, surge, sway, SCALAR)
        low, high = search_bounds(s_prev, window, at_prev, SCALAR)
        g, dg = newton_terms(at_prev, x.x, x.y)
        expected = (
            *x,
            surge,
            sway,
            window,
            task.port.quay.distance(x.x, x.y),
            f_t,
            f_b,
            alpha_cmd,
            alpha,
            low,
            high,
            dg,
            newton_update(s_prev, g, dg, low, high, SCALAR),
        )
        got = kernels.plant(state, action, azimuth, s_prev, at_prev, thrust)
        np.testing.assert_array_equal(_bits([*got.state, *got[1:-1], *got.search]), _bits(expected))


def test_observation_kernel_has_the_bits_of_the_float_terms_clipped_in_float32(env):
    kernels = StepKernels(env.task, env.actuators, env.plant, env.vessel)
    task = env.task
    rng = np.random.default_rng(1)
    for _ in range(200):
        # Wide ranges, so that clipping at both bounds is exercised.
        state = VesselState(*rng.uniform(-1, 1, 6) * [900, 900, 20, 60, 60, 3])
        kinematics = tuple(rng.uniform(-1, 1, 7) * [80, 4, 900, 1, 60, 60, 10])
        turns = tuple(rng.uniform(-4, 4, 2))
        wind, current = tuple(rng.uniform(-60, 60, 2)), tuple(rng.uniform(-4, 4, 2))
        prev_action = tuple(rng.uniform(-1, 1, 3))
        azimuth, hold, elapsed = rng.uniform(-4, 4), bool(rng.integers(2)), rng.uniform(0, 90)
        terms = observation_terms(
            task.port, task.criterion, state, kinematics, *turns, wind, current, prev_action,
            azimuth, hold, elapsed, SCALAR,
        )  # fmt: skip
        expected = np.array(terms, dtype=np.float32)
        np.minimum(expected, task.observation_high, out=expected)
        np.maximum(expected, task.observation_low, out=expected)
        got = kernels.observe(
            (*state, *kinematics, *turns, *wind, *current, *prev_action, azimuth, hold, elapsed)
        )
        assert got.dtype == np.float32
        np.testing.assert_array_equal(got.view(np.uint32), expected.view(np.uint32))


def test_copies_rebuild_their_kernels_and_step_alike():
    env = gym.make(mooring_gym.ENV_ID, scenario="heavy", randomize_wind_coefficients=True)
    env.reset(seed=4)
    for _ in range(5):
        env.step(np.array([0.5, -0.2, 0.1], dtype=np.float32))
    copies = [copy.deepcopy(env), pickle.loads(pickle.dumps(env))]
    action = np.array([0.3, 0.4, -0.6], dtype=np.float32)
    expected = [env.step(action)[0] for _ in range(20)]
    for other in copies:
        np.testing.assert_array_equal([other.step(action)[0] for _ in range(20)], expected)


def test_assessment_kernel_has_the_bits_of_the_float_functions(env):
    """Errors, reward terms, bookkeeping and observation of random states and records."""
    kernels = StepKernels(env.task, env.actuators, env.plant, env.vessel)
    task, route = env.task, env.task.route
    rng = np.random.default_rng(2)
    seen = set()
    for _ in range(300):
        wind, current = tuple(rng.uniform(-30, 30, 2)), tuple(rng.uniform(-2, 2, 2))
        floor = NO_FLOOR if rng.random() < 0.5 else 0.25
        kernels.set_episode(wind, current, env.model, floor)
        s = float(rng.uniform(0, 1))
        xr, yr, dxr, dyr, _, _ = route.evaluate(s)
        # Near the route, or near the berth (arrivals), with a random record and phase.
        at_berth = rng.random() < 0.3
        near, spread = (task.port.berth, 0.7) if at_berth else ((xr, yr), 2.0)
        state = VesselState(
            near[0] + rng.normal(0, spread),
            near[1] + rng.normal(0, spread),
            *rng.uniform(-1, 1, 4) * 0.2,
        )
        surge, sway = tuple(rng.uniform(-0.1, 0.1, 2) if at_berth else rng.uniform(-2, 2, 2))
        ahead = tuple(route.headings_ahead(s, (25.0, 50.0)))
        action, prev = tuple(rng.uniform(-1, 1, 3)), tuple(rng.uniform(-1, 1, 3))
        azimuth, d_prev = rng.uniform(-3, 3), route.remaining_distance(s) + rng.uniform(0, 2)
        hold = bool(rng.integers(2))
        record = EpisodeRecord(
            hold, int(rng.integers(0, 400)), rng.uniform(0, 100), rng.uniform(0, 3),
            rng.uniform(0, 9), rng.uniform(0, 1), int(rng.integers(0, 80)), rng.uniform(0, 60),
            rng.uniform(0, 500) if hold else math.nan, int(rng.integers(0, 2)),
        )  # fmt: skip
        steps, moorable, contact = int(rng.integers(1, 1001)), bool(rng.integers(2)), False
        contact = rng.random() < 0.1
        time, limit = steps * task.control_dt, int(rng.integers(1, 1001))
        # The float path, function by function, in the env's order.
        kin = reference_errors(task, state, surge, sway, s, (xr, yr, dxr, dyr), SCALAR, floor)
        berth = SCALAR.hypot(state.x - task.port.berth[0], state.y - task.port.berth[1])
        dense = dense_reward_terms(
            task.reward_weights, d_prev - kin.remaining, kin.cte, kin.he,
            surge - kin.desired_surge, task.surge_profile.cruise_speed, action, prev, berth, SCALAR,
        )  # fmt: skip
        end = advance(
            task, record, steps=steps, time=time, cte=kin.cte, he=kin.he, berth_distance=berth,
            speed=SCALAR.hypot(surge, sway), route_distance=kin.route_distance, moorable=moorable,
            contact=contact, step_limit=limit, ops=SCALAR,
        )  # fmt: skip
        terms = [*dense.values(), *end.terms.values()]
        psi_r = kin.reference[2]
        obs = np.array(
            observation_terms(
                task.port, task.criterion, state,
                (kin.cte, kin.he, kin.remaining, s, surge, sway, kin.desired_surge),
                wrap_angle(ahead[0] - psi_r), wrap_angle(ahead[1] - psi_r), wind, current, action,
                azimuth, end.record.hold, end.record.hold_elapsed, SCALAR,
            ),
            dtype=np.float32,
        )  # fmt: skip
        obs = np.maximum(np.minimum(obs, task.observation_high), task.observation_low)
        got = kernels.assess(
            (*state, surge, sway, s, xr, yr, dxr, dyr, *ahead, d_prev, *action, *prev, azimuth,
             *record, steps, time, moorable, contact, limit)
        )  # fmt: skip
        scalars = (psi_r, kin.route_distance, kin.cte, kin.he, kin.remaining, kin.desired_surge)
        np.testing.assert_array_equal(_bits(got[:6]), _bits(scalars))
        np.testing.assert_array_equal(_bits(got.terms), _bits(terms))
        assert got.reward == sum(terms)
        np.testing.assert_array_equal(_bits(got.record), _bits(list(end.record)))
        assert (got.outcome, got.hold_check) == (end.outcome, end.hold_check)
        assert as_record(got.record).hold == end.record.hold
        seen.add((OUTCOME_CODES[end.outcome], end.hold_check, end.record.hold > record.hold))
        kpis = approach_kpis(end.record, 0.0, SCALAR)
        np.testing.assert_array_equal(
            _bits(got.kpis), _bits([*kpis.values(), math.degrees(kin.he)])
        )
        np.testing.assert_array_equal(got.observation.view(np.uint32), obs.view(np.uint32))
    outcomes = {o for o, _, _ in seen}
    assert outcomes >= {"", "moored", "mooring_failed", "quay_contact", "time_limit"}, outcomes
    assert {c for _, c, _ in seen} == {-1, 0, 1} and any(arrived for *_, arrived in seen)
