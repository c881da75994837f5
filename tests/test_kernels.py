"""The CasADi kernels of the single env round exactly like the Python-float definitions."""

import copy
import math
import pickle

import gymnasium as gym
import numpy as np
import pytest

import mooring_gym
from mooring_gym.dynamics import ModelCoefficients, VesselState
from mooring_gym.episode import OUTCOME_CODES, EpisodeRecord
from mooring_gym.governor import NO_FLOOR
from mooring_gym.kernels import (
    AssessInputs,
    ObservationInputs,
    PlantInputs,
    PlantStep,
    StepKernels,
    Surroundings,
    assess,
    plant_constants,
    plant_step,
)
from mooring_gym.observation import observation_terms
from mooring_gym.ops import SCALAR, wrap_angle
from mooring_gym.tracking import Kinematics, Reference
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
    """The compiled plant_step against the same function evaluated on Python floats."""
    env = gym.make(mooring_gym.ENV_ID, plant=plant, actuators=actuators).unwrapped
    kernels = StepKernels(env.task, env.world.actuators, env.world.plant, env.world.vessel)
    task, lim = env.task, env.world.actuators
    constants, _ = plant_constants(env.world.plant, lim, env.world.vessel, task.plant_dt)
    lag = constants[1]
    rng = np.random.default_rng(0)
    for _ in range(300):
        coeffs = ModelCoefficients.from_params(
            env.world.vessel, WindCoefficients(*rng.uniform([0.5, 0.7, 0.05], [0.9, 0.95, 0.2]))
        )
        wind, current = tuple(rng.uniform(-30, 30, 2)), tuple(rng.uniform(-2, 2, 2))
        state = VesselState(*rng.uniform(-1, 1, 6) * [500, 500, 10, 5, 2, 0.1])
        action, azimuth = tuple(rng.uniform(-1, 1, 3)), rng.uniform(-4, 4)
        thrust = tuple(rng.uniform(-1, 1, 2) * [lim.max_azimuth_force, lim.max_bow_force])
        s_prev = float(rng.uniform(0, 1))
        if rng.random() < 0.2:  # calm water, no thrust, at rest: zeros (and signed zeros) too
            wind, current, action = (0.0, -0.0), (-0.0, 0.0), (0.0, -0.0, 0.0)
            state = VesselState(state.x, state.y, state.psi, 0.0, -0.0, 0.0)
            thrust = (0.0, -0.0) if lag is not None else thrust
        world = Surroundings(wind, current, coeffs, NO_FLOOR)
        kernels.set_surroundings(world)
        inputs = PlantInputs(state, action, azimuth, s_prev, task.route.evaluate(s_prev), thrust)
        expected = plant_step(task, lim, inputs, world, constants, SCALAR)
        got = kernels.plant(**inputs._asdict())
        assert type(got) is PlantStep and type(got.state) is VesselState
        np.testing.assert_array_equal(_bits(_flat(got)), _bits(_flat(expected)))


def _flat(value):
    return [v for item in value for v in (_flat(item) if isinstance(item, tuple) else [item])]


def test_observation_kernel_has_the_bits_of_the_float_terms_clipped_in_float32(env):
    kernels = StepKernels(env.task, env.world.actuators, env.world.plant, env.world.vessel)
    task = env.task
    rng = np.random.default_rng(1)
    for _ in range(200):
        # Wide ranges, so that clipping at both bounds is exercised.
        state = VesselState(*rng.uniform(-1, 1, 6) * [900, 900, 20, 60, 60, 3])
        tracked = rng.uniform(-1, 1, 7) * [80, 4, 900, 1, 60, 60, 10]
        cte, he, remaining, s, surge, sway, u_d = tracked
        psi_r = rng.uniform(-4, 4)
        kin = Kinematics(
            surge, sway, s, Reference(*rng.uniform(-500, 500, 2), psi_r), rng.uniform(0, 50),
            cte, he, remaining, u_d, tuple(rng.uniform(-1, 1, 6)),
        )  # fmt: skip
        ahead = tuple(rng.uniform(-4, 4, 2))
        wind, current = tuple(rng.uniform(-60, 60, 2)), tuple(rng.uniform(-4, 4, 2))
        prev_action = tuple(rng.uniform(-1, 1, 3))
        azimuth, hold, elapsed = rng.uniform(-4, 4), bool(rng.integers(2)), rng.uniform(0, 90)
        # Independently of the kernel's clipping in float64: cast to float32, then clip.
        terms = observation_terms(
            task.port, task.criterion, state,
            (cte, he, remaining, s, surge, sway, u_d),
            wrap_angle(ahead[0] - psi_r), wrap_angle(ahead[1] - psi_r), wind, current,
            prev_action, azimuth, hold, elapsed, SCALAR,
        )  # fmt: skip
        expected = np.array(terms, dtype=np.float32)
        np.minimum(expected, task.observation_high, out=expected)
        np.maximum(expected, task.observation_low, out=expected)
        kernels.set_surroundings(Surroundings(wind, current, env.model, NO_FLOOR))
        inputs = ObservationInputs(state, kin, ahead, prev_action, azimuth, hold, elapsed)
        got = kernels.observe(**inputs._asdict())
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
    kernels = StepKernels(env.task, env.world.actuators, env.world.plant, env.world.vessel)
    task, route = env.task, env.task.route
    rng = np.random.default_rng(2)
    seen = set()
    for _ in range(300):
        wind, current = tuple(rng.uniform(-30, 30, 2)), tuple(rng.uniform(-2, 2, 2))
        floor = NO_FLOOR if rng.random() < 0.5 else 0.25
        s = float(rng.uniform(0, 1))
        xr, yr = route.point(s)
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
        inputs = AssessInputs(
            state, surge, sway, s, route.evaluate(s), ahead, d_prev, action, prev, azimuth,
            record, steps, time, moorable, contact, limit,
        )  # fmt: skip
        world = Surroundings(wind, current, env.model, floor)
        kernels.set_surroundings(world)
        got = kernels.assess(**inputs._asdict())
        expected = assess(task, inputs, world, SCALAR)
        np.testing.assert_array_equal(
            _bits(_flat(got.kinematics)), _bits(_flat(expected.kinematics))
        )
        np.testing.assert_array_equal(_bits(got.terms), _bits(expected.terms))
        assert got.reward == expected.reward == sum(expected.terms)
        assert type(got.record) is EpisodeRecord
        assert type(got.record.hold) is bool and type(got.record.approach_steps) is int
        np.testing.assert_array_equal(_bits(list(got.record)), _bits(list(expected.record)))
        assert (got.outcome, got.hold_check) == (expected.outcome, expected.hold_check)
        assert type(got.outcome) is int and type(got.hold_check) is int
        np.testing.assert_array_equal(_bits(got.kpis), _bits(expected.kpis))
        obs = np.array(expected.observation, dtype=np.float32)
        np.testing.assert_array_equal(got.observation.view(np.uint32), obs.view(np.uint32))
        end = expected.record
        seen.add((OUTCOME_CODES[expected.outcome], expected.hold_check, end.hold > record.hold))
    outcomes = {o for o, _, _ in seen}
    assert outcomes >= {"", "moored", "mooring_failed", "quay_contact", "time_limit"}, outcomes
    assert {c for _, c, _ in seen} == {-1, 0, 1} and any(arrived for *_, arrived in seen)
