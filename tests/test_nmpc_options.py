"""NMPCConfig as an option like the env's: every field checked by name, NumPy scalars accepted,
and every accepted configuration builds an NMPC that runs (the property test of the options)."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from baselines.controllers.nmpc import NMPCConfig, NMPCPolicy
from mooring_gym.envs.inline_mooring import InlineMooringEnv

FLAGS = ("know_disturbance", "warm_start_multipliers", "anemometer", "compiled")


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"compiled": "no"}, "NMPCConfig.compiled must be True or False"),
        ({"know_disturbance": "no"}, "NMPCConfig.know_disturbance must be True or False"),
        ({"warm_start_multipliers": 2.5}, "NMPCConfig.warm_start_multipliers must be True"),
        ({"horizon": True}, "NMPCConfig.horizon must be an integer"),
        ({"horizon": 20.0}, "NMPCConfig.horizon must be an integer"),
        ({"horizon": 10**9}, r"NMPCConfig.horizon must be an integer in \[1, 1000\]"),
        ({"azimuth_limit": "pi"}, "NMPCConfig.azimuth_limit must be a finite real number"),
        ({"azimuth_limit": 4.0}, r"NMPCConfig.azimuth_limit must lie in \(0, π\]"),
        ({"solver": ["ipopt"]}, "NMPCConfig.solver must be one of"),
        ({"estimator": None}, "NMPCConfig.estimator must be one of"),
        ({"tol": float("nan")}, "NMPCConfig.tol must be a finite real number"),
    ],
)
def test_every_field_is_checked_by_name(changes, message):
    with pytest.raises(ValueError, match=message):
        NMPCConfig(**changes)


def test_numpy_scalars_are_accepted_as_the_python_numbers_they_are():
    config = NMPCConfig(
        horizon=np.int64(12),
        max_iter=np.int32(50),
        compiled=np.False_,
        know_disturbance=np.True_,
        azimuth_limit=np.float32(3.0),
    )
    assert type(config.horizon) is int and config.horizon == 12
    assert type(config.max_iter) is int and type(config.compiled) is bool
    assert config.know_disturbance is True and config.azimuth_limit == pytest.approx(3.0)


JUNK = st.sampled_from([None, "1", "no", 1j, [1], float("nan"), float("inf"), -1, 0, 2.5, True])


def _or_junk(strategy, junk=40):
    return st.integers(1, junk).flatmap(lambda k: strategy if k > 1 else JUNK)


CONFIGS = st.fixed_dictionaries(
    {},
    optional={
        "horizon": _or_junk(st.one_of(st.integers(1, 25), st.integers(1, 25).map(np.int64))),
        "stage_substeps": _or_junk(st.integers(1, 3)),
        "max_iter": _or_junk(st.integers(1, 60)),
        "position_weight": _or_junk(st.floats(1e-2, 1e8)),
        "heading_weight": _or_junk(st.floats(1e-2, 1e9)),
        "force_change_weight": _or_junk(st.floats(1e-3, 1e5)),
        "azimuth_change_weight": _or_junk(st.floats(1e-2, 1e7)),
        "solver": _or_junk(st.sampled_from(["ipopt", "fatrop", "sqp"])),
        "tol": _or_junk(st.floats(1e-9, 1e-2)),
        "prediction_model": _or_junk(st.sampled_from(["paper", "plant", "exact"])),
        "force_unit": _or_junk(st.floats(1e3, 1e6)),
        "cost_scale": _or_junk(st.floats(1e-8, 1e-3)),
        "azimuth_limit": _or_junk(st.one_of(st.none(), st.floats(0.0, 4.0))),
        "estimator": _or_junk(st.sampled_from(["none", "ekf", "ukf"])),
        "creep": _or_junk(st.sampled_from(["env", "on", "off", "auto"])),
        # compiled=True runs the C compiler (20 s): a flag only, its build has its own test.
        **{flag: _or_junk(st.sampled_from([True, False, np.True_, np.False_])) for flag in FLAGS},
    },
)
WORLDS = st.fixed_dictionaries(
    {
        "plant": st.sampled_from(["paper", "realistic"]),
        "sensors": st.sampled_from(["ideal", "rtk"]),
        "scenario": st.sampled_from(["none", "heavy"]),
    }
)


@settings(
    max_examples=int(os.environ.get("MOORING_GYM_NMPC_EXAMPLES", "15")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(changes=CONFIGS, world=WORLDS, seed=st.integers(0, 2**31))
def test_any_nmpc_config_is_refused_by_name_or_builds_and_steps(changes, world, seed):
    if changes.get("compiled") in (True, np.True_):
        changes = {**changes, "compiled": False}
    try:
        config = NMPCConfig(**changes)
    except Exception as exc:
        assert isinstance(exc, ValueError), repr(exc)
        assert any(f"NMPCConfig.{name}" in str(exc) for name in changes), str(exc)
        event("refused")
        return
    env = InlineMooringEnv(**world)
    obs, _ = env.reset(seed=seed)
    policy = NMPCPolicy(env, config)
    policy.reset()
    for _ in range(3):
        action, _ = policy.predict(obs, deterministic=True)
        assert action.shape == (3,) and np.all(np.isfinite(action))
        obs, reward, *_ = env.step(action)
        assert env.observation_space.contains(obs) and math.isfinite(reward)
        assert all(math.isfinite(v) for v in env.physical_state)
    event("built and ran 3 steps")
