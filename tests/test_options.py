"""Options as plain data: every option takes its dataclass or a mapping of its fields, specs
round-trip through JSON, and no accepted input can crash a step or yield non-finite values."""

from __future__ import annotations

import dataclasses
import json
import math
import os

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.registration import EnvSpec
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from mooring_gym import (
    DEFAULT_PORT,
    ENV_ID,
    KEMPENAAR_BALLAST,
    MooringCriterion,
    RewardWeights,
    Scenario,
    StartDistribution,
    SurgeProfile,
    WindCoefficients,
)
from mooring_gym.envs.inline_mooring import InlineMooringEnv
from mooring_gym.gusts import STANDARD_GUSTS
from mooring_gym.hydrodynamics import KEMPENAAR_HULL_FORM
from mooring_gym.plant import REALISTIC_PLANT
from mooring_gym.randomisation import STANDARD_RANDOMISATION
from mooring_gym.sensors import SENSOR_PRESETS
from mooring_gym.thrusters import REALISTIC_ACTUATORS

AS_OBJECTS = {
    "scenario": Scenario("gusty", 12.0, 0.5),
    "vessel": KEMPENAAR_BALLAST,
    "actuators": REALISTIC_ACTUATORS,
    "port": DEFAULT_PORT,
    "wind_coefficients": WindCoefficients(0.6, 0.8, 0.1),
    "criterion": MooringCriterion(reach=14.0, hold_duration=30.0),
    "surge_profile": SurgeProfile(cruise_speed=1.5),
    "reward_weights": RewardWeights(progress=0.1),
    "start": StartDistribution(along_track=20.0, from_berth=True),
    "plant": REALISTIC_PLANT.replace(
        name="deeper",
        water_depth=5.0,
        dead_time_steps=2,
        randomisation=STANDARD_RANDOMISATION.replace(name="wider", lift_damping=0.3),
    ),
    "gusts": STANDARD_GUSTS.replace(name="gustier", turbulence_intensity=0.2),
    "sensors": SENSOR_PRESETS["dgps"].replace(name="worse", position_sigma=1.5, delay_steps=2),
}


def _resolved(env, name):
    """The value an option resolved to: a part of the env's world or of its task."""
    return getattr(env.world, name) if hasattr(env.world, name) else getattr(env.task, name)


def _fields(obj):
    return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj) if f.init}


def _as_json_data(obj):
    """The mapping a YAML or JSON config would hold: lists for tuples, nested mappings."""
    return json.loads(json.dumps(dataclasses.asdict(obj)))


@pytest.mark.parametrize("name", sorted(AS_OBJECTS))
def test_every_option_takes_a_mapping_of_its_fields(name):
    value = AS_OBJECTS[name]
    env = InlineMooringEnv(**{name: _as_json_data(value)})
    assert _resolved(env, name) == value
    with pytest.raises(ValueError, match=rf"{name}: unknown key\(s\) \['nonsense'\]"):
        InlineMooringEnv(**{name: {**_fields(value), "nonsense": 1.0}})
    for wrong in (3.5, ["a"], object()):
        with pytest.raises(ValueError, match=name):
            InlineMooringEnv(**{name: wrong})


@pytest.mark.parametrize("name", sorted(AS_OBJECTS))
def test_spec_round_trips_through_json(name):
    env = gym.make(ENV_ID, **{name: AS_OBJECTS[name]})
    text = env.spec.to_json()
    again = gym.make(EnvSpec.from_json(text))
    assert _resolved(again.unwrapped, name) == AS_OBJECTS[name]
    a, _ = env.reset(seed=4)
    b, _ = again.reset(seed=4)
    np.testing.assert_array_equal(a, b)
    action = np.array([0.3, -0.2, 0.1], dtype=np.float32)
    np.testing.assert_array_equal(env.step(action)[0], again.step(action)[0])


def test_numbers_accept_numpy_scalars_and_refuse_bools_strings_complex_and_non_finite():
    env = InlineMooringEnv(start={"along_track": np.float32(5.0), "cross_track": np.int64(2)})
    assert env.task.start.along_track == 5.0 and type(env.task.start.cross_track) is float
    for bad in (True, "5", 1j, math.nan, math.inf):
        with pytest.raises(ValueError, match="along_track"):
            InlineMooringEnv(start={"along_track": bad})
    with pytest.raises(ValueError, match="max_duration"):
        InlineMooringEnv(max_duration="800")
    with pytest.raises(ValueError, match="randomize_wind_coefficients"):
        InlineMooringEnv(randomize_wind_coefficients="no")


def test_physical_inputs_are_bounded():
    with pytest.raises(ValueError, match=r"wind: speed 1\.5e\+06 m/s exceeds 50"):
        InlineMooringEnv(wind=(1.5e6, 0.0))
    with pytest.raises(ValueError, match="current: speed"):
        InlineMooringEnv(current=(0.0, 6.0))
    with pytest.raises(ValueError, match=r"start\.surge must lie in"):
        InlineMooringEnv(start={"surge": 1e200})
    with pytest.raises(ValueError, match="max_azimuth_force must lie in"):
        InlineMooringEnv(actuators={**_fields(REALISTIC_ACTUATORS), "max_azimuth_force": 1e9})
    env = InlineMooringEnv()
    with pytest.raises(ValueError, match=r"reset option 'state': \|u_r\|"):
        env.reset(options={"state": [0.0, 0.0, 0.0, 1e200, 0.0, 0.0]})
    with pytest.raises(ValueError, match="reset option 'disturbance'"):
        env.reset(options={"disturbance": {"wind": (100.0, 0.0)}})
    # A vessel that RK4 at 0.4 s cannot integrate is refused at construction.
    with pytest.raises(ValueError, match="damping time constant"):
        InlineMooringEnv(
            vessel={**_fields(KEMPENAAR_BALLAST), "mass": 1e3, "inertia_z": 1e5, "X_udot": 0.0,
                    "Y_vdot": -500.0, "Y_rdot": 0.0, "N_vdot": 0.0, "N_rdot": -5e4}
        )  # fmt: skip
    # A thruster's lever arm outside the hull (found by the fuzz: NaN states behind finite
    # observations) and inertia no mass distribution of the hull can have.
    with pytest.raises(ValueError, match=r"l_azimuth must lie in \[-loa, 0\)"):
        InlineMooringEnv(vessel=KEMPENAAR_BALLAST.replace(l_azimuth=-1e253))
    with pytest.raises(ValueError, match="inertia_z must lie within"):
        InlineMooringEnv(vessel=KEMPENAAR_BALLAST.replace(inertia_z=1e20))


# ---------------------------------------------------------------- property test

JUNK = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**300), 10**300),
    st.sampled_from([True, "1.0", 1j, None, [1.0]]),
)


def _number(low, high, junk=20):
    """A number in [low, high], except one time in ``junk``: anything (far out, not a number)."""
    return st.integers(1, junk).flatmap(lambda k: st.floats(low, high) if k > 1 else JUNK)


FLAGS = st.integers(1, 20).flatmap(
    lambda k: st.sampled_from([True, False, np.True_, np.False_]) if k > 1 else JUNK
)


def _count(low, high):
    """A whole number in [low, high] (Python's or NumPy's), one time in 20 anything."""
    good = st.one_of(st.integers(low, high), st.integers(low, high).map(np.int64))
    return st.integers(1, 20).flatmap(lambda k: good if k > 1 else JUNK)


def _mapping_of(obj, ranges, nested=None):
    """Mappings of ``obj``'s fields: each number, flag and count changed or not, and the nested
    dataclasses in ``nested`` (field name -> their strategy) replaced by one of their own."""
    fields = _fields(obj)
    changes = {}
    for name, v in fields.items():
        if isinstance(v, bool):
            changes[name] = FLAGS
        elif isinstance(v, int):
            changes[name] = _count(*ranges.get(name, (0, 2 * abs(v) + 1)))
        elif isinstance(v, float):
            changes[name] = _number(*ranges.get(name, (0.0, 2 * abs(v) + 1.0)))
    changes.update(nested or {})
    return st.fixed_dictionaries({}, optional=changes).map(lambda c: {**fields, **c})


OPTIONS = st.fixed_dictionaries(
    {},
    optional={
        "scenario": st.one_of(
            st.sampled_from(["none", "mild", "heavy", "storm"]),
            st.builds(lambda w, c: {"name": "x", "wind_speed": w, "current_speed": c},
                      _number(0, 50), _number(0, 5)),
        ),
        "vessel": st.one_of(
            st.sampled_from(["loaded", "ballast", "tanker"]),
            _mapping_of(KEMPENAAR_BALLAST, {"mass": (1e4, 1e7), "d11": (1e2, 1e6),
                                            "l_azimuth": (-60.0, 0.0), "l_bow": (0.0, 60.0),
                                            "inertia_z": (1e5, 1e9)}),
        ),
        "actuators": st.one_of(
            st.sampled_from(["paper", "realistic"]),
            _mapping_of(REALISTIC_ACTUATORS, {"max_azimuth_rate": (0.01, 6.0)},
                        {"power": _mapping_of(REALISTIC_ACTUATORS.power, {}, {
                            name: _mapping_of(getattr(REALISTIC_ACTUATORS.power, name), {})
                            for name in ("propeller", "engine", "bow")})}),
            st.builds(lambda f, b, r: {"name": "x", "max_azimuth_force": f, "max_bow_force": b,
                                       "max_azimuth_rate": r},
                      _number(1e3, 1e7), _number(1e3, 1e7), _number(0.01, 6.0)),
        ),
        "wind": st.tuples(_number(-40, 40), _number(-40, 40)),
        "current": st.tuples(_number(-3, 3), _number(-3, 3)),
        "wind_coefficients": st.builds(lambda a, b, c: {"c_x": a, "c_y": b, "c_n": c},
                                       _number(0.5, 0.9), _number(0.7, 0.95), _number(0.05, 0.2)),
        "randomize_wind_coefficients": st.sampled_from([True, False, "yes", 1]),
        "criterion": _mapping_of(MooringCriterion(), {}),
        "surge_profile": _mapping_of(SurgeProfile(), {"cruise_speed": (0.1, 10.0)}),
        "reward_weights": _mapping_of(RewardWeights(), {}),
        "start": _mapping_of(StartDistribution(), {"surge": (0.0, 10.0), "heading": (0, 3)}),
        "max_duration": _number(0.8, 1000.0),
        "plant": st.one_of(
            st.sampled_from(["paper", "realistic", "tank"]),
            _mapping_of(REALISTIC_PLANT, {"water_depth": (0.5, 50.0),
                                          "thrust_time_constant": (0.0, 60.0),
                                          "bow_half_speed": (0.1, 20.0),
                                          "dead_time_steps": (0, 6)},
                        {"hull_form": _mapping_of(KEMPENAAR_HULL_FORM,
                                                  {"midship_coefficient": (0.4, 1.0),
                                                   "waterplane_coefficient": (0.4, 1.0),
                                                   "lcb": (-12.0, 12.0),
                                                   "stern_shape": (-12.0, 12.0),
                                                   "rho_water": (980.0, 1040.0),
                                                   "kinematic_viscosity": (0.5e-6, 2e-6)}),
                         "randomisation": st.one_of(
                             st.sampled_from([None, "none", "standard"]),
                             _mapping_of(STANDARD_RANDOMISATION, {}))}),
            st.builds(lambda r, spread: {"randomisation": r if r else {"added_mass": spread}},
                      st.sampled_from(["none", "standard", "wide", None, ""]),
                      _number(0.0, 0.7)),
        ),
        "gusts": st.one_of(
            st.sampled_from(["none", "standard", "storm"]),
            _mapping_of(STANDARD_GUSTS, {"turbulence_intensity": (0.0, 0.6),
                                         "lowest_frequency": (1e-5, 0.1),
                                         "highest_frequency": (1e-3, 0.7)}),
        ),
        "sensors": st.one_of(
            st.sampled_from(["ideal", "rtk", "dgps", "gps"]),
            _mapping_of(SENSOR_PRESETS["dgps"], {"position_sigma": (0.0, 6.0),
                                                 "heading_sigma": (0.0, 12.0)}),
        ),
    },
)  # fmt: skip
ACTIONS = st.lists(
    st.tuples(*(_number(-3, 3, junk=300) for _ in range(3))), min_size=30, max_size=30
)
RESET_OPTIONS = st.one_of(
    st.none(),
    st.fixed_dictionaries(
        {"state": st.tuples(*(_number(-100, 100) for _ in range(2)),
                            *(_number(-3, 3) for _ in range(4)))}
    ),
    st.fixed_dictionaries(
        {"disturbance": st.builds(lambda w, c: {"wind": w, "current": c},
                                  st.tuples(_number(-30, 30), _number(-30, 30)),
                                  st.tuples(_number(-2, 2), _number(-2, 2)))}
    ),
)  # fmt: skip


def _refused(exc, named):
    """A refusal must be a ValueError or TypeError whose message names what it refuses."""
    assert isinstance(exc, ValueError | TypeError), repr(exc)
    assert any(name in str(exc) for name in named), f"{exc} names none of {named}"


@settings(
    max_examples=int(os.environ.get("MOORING_GYM_EXAMPLES", "100")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(kwargs=OPTIONS, reset_options=RESET_OPTIONS, actions=ACTIONS, seed=st.integers(0, 2**31))
def test_any_input_is_refused_by_name_or_runs_30_finite_steps(kwargs, reset_options, actions, seed):
    try:
        env = InlineMooringEnv(**kwargs)
    except Exception as exc:
        _refused(exc, [*kwargs, "vessel"])
        event("refused at construction")
        return
    try:
        obs, _ = env.reset(seed=seed, options=reset_options)
    except Exception as exc:
        _refused(exc, ["reset option"])
        event("refused at reset")
        return
    assert env.observation_space.contains(obs)
    for action in actions:
        try:
            obs, reward, terminated, truncated, info = env.step(np.array(action, dtype=object))
        except Exception as exc:
            _refused(exc, ["action"])
            event("refused an action")
            return
        assert env.observation_space.contains(obs) and math.isfinite(reward)
        assert all(math.isfinite(v) for v in info["state"].values())
        assert all(math.isfinite(v) for v in env.physical_state)  # behind the observation too
        if terminated or truncated:
            obs, _ = env.reset()
    event("ran 30 steps")


def test_a_scenario_at_the_speed_limits_draws_valid_episodes():
    # Found by the property test: a drawn 50 m/s wind could round to just above 50 m/s.
    env = InlineMooringEnv(scenario={"name": "limit", "wind_speed": 50.0, "current_speed": 5.0})
    for seed in range(200):
        env.reset(seed=seed)
        assert env.disturbance.wind_speed == pytest.approx(50.0)
