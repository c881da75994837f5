import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import mooring_gym
from baselines import PDPathTracker
from mooring_gym import StartDistribution
from mooring_gym.envs.vector import InlineMooringVectorEnv


def assert_same(a, b, path="info"):
    """Equal nested vector infos: same keys, dtypes and values (floats to 1e-9 relative)."""
    if isinstance(a, dict):
        assert set(a) == set(b), (path, sorted(set(a) ^ set(b)))
        for k in a:
            assert_same(a[k], b[k], f"{path}/{k}")
        return
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, path
    if a.dtype == object or b.dtype == object:
        for x, y in zip(a, b, strict=True):
            if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
                np.testing.assert_allclose(x, y, rtol=1e-9, atol=1e-9, err_msg=path)
            elif isinstance(x, float) and math.isnan(x):
                assert isinstance(y, float) and math.isnan(y), path
            else:
                assert x == y, (path, x, y)
    else:
        assert a.dtype == b.dtype, (path, a.dtype, b.dtype)
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9, err_msg=path)


def make_pair(n, mode, **kwargs):
    native = gym.make_vec(
        "InlineMooring-v0",
        num_envs=n,
        vectorization_mode="vector_entry_point",
        autoreset_mode=mode,
        **kwargs,
    )
    sync = gym.make_vec(
        "InlineMooring-v0",
        num_envs=n,
        vectorization_mode="sync",
        vector_kwargs={"autoreset_mode": mode},
        **kwargs,
    )
    return native, sync


def run_pair(native, sync, actions_fn, steps, seed):
    o1, i1 = native.reset(seed=seed)
    o2, i2 = sync.reset(seed=seed)
    np.testing.assert_allclose(o1, o2, rtol=1e-9, atol=1e-5)
    assert_same(i1, i2)
    outcomes = []
    for k in range(steps):
        actions = actions_fn(o2, k)
        r1 = native.step(actions)
        r2 = sync.step(actions)
        o2 = r2[0]
        # Observations are float32: compare to its resolution; the rest to 1e-9.
        np.testing.assert_allclose(r1[0], r2[0], rtol=1e-6, atol=1e-5, err_msg=f"obs step {k}")
        for x, y, name in zip(r1[1:4], r2[1:4], ("reward", "terminated", "truncated"), strict=True):
            np.testing.assert_allclose(x, y, rtol=1e-9, atol=1e-12, err_msg=f"{name} step {k}")
        assert_same(r1[4], r2[4], f"step {k}")
        ended_info = r2[4].get("final_info", r2[4])  # SAME_STEP keeps it in final_info
        if "outcome" in ended_info:
            outcomes += list(ended_info["outcome"][ended_info["_outcome"]])
    return outcomes


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_native_vector_env_equals_single_envs_with_random_actions(mode):
    native, sync = make_pair(4, mode, scenario="heavy", max_duration=40.0)
    rng = np.random.default_rng(0)
    outcomes = run_pair(native, sync, lambda o, k: rng.uniform(-1.2, 1.2, (4, 3)), 160, seed=11)
    assert len(outcomes) >= 8  # several episodes per env, with resets


@pytest.mark.slow
def test_native_vector_env_equals_single_envs_through_mooring():
    native, sync = make_pair(3, AutoresetMode.NEXT_STEP, scenario="mild")
    pd = PDPathTracker.from_env(gym.make("InlineMooring-v0"))
    outcomes = run_pair(native, sync, lambda obs, k: pd.predict(obs)[0], 520, seed=5)
    assert outcomes.count("moored") == 3  # through the hold phase to mooring success


def test_native_vector_env_equals_single_envs_with_the_curriculum_start():
    start = StartDistribution(along_track=40.0, cross_track=2.0, heading=0.05, from_berth=True)
    native, sync = make_pair(
        4, AutoresetMode.NEXT_STEP, scenario="mild", start=start, max_duration=30.0
    )
    rng = np.random.default_rng(1)
    outcomes = run_pair(native, sync, lambda o, k: rng.uniform(-0.5, 0.5, (4, 3)), 120, seed=3)
    assert len(outcomes) >= 4


def test_env_i_behaves_like_a_single_env_seeded_s_plus_i():
    vec = InlineMooringVectorEnv(num_envs=3, scenario="heavy")
    obs, info = vec.reset(seed=40)
    for i in range(3):
        single = gym.make("InlineMooring-v0", scenario="heavy")
        o, inf = single.reset(seed=40 + i)
        np.testing.assert_allclose(obs[i], o, rtol=1e-6, atol=1e-5)
        assert info["disturbance"]["wind_north"][i] == pytest.approx(
            inf["disturbance"]["wind_north"]
        )
    assert len(set(info["disturbance"]["wind_north"].round(9))) == 3


def test_metadata_spaces_and_registration():
    vec = gym.make_vec("InlineMooring-v0", num_envs=5, vectorization_mode="vector_entry_point")
    assert isinstance(vec.unwrapped, InlineMooringVectorEnv)
    assert vec.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert vec.observation_space.shape == (5, 28) and vec.action_space.shape == (5, 3)
    obs, _ = vec.reset(seed=0)
    assert vec.observation_space.contains(obs)


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_sync_and_async_modes_keep_working(mode):
    vec = gym.make_vec("InlineMooring-v0", num_envs=2, vectorization_mode=mode, scenario="mild")
    obs, _ = vec.reset(seed=0)
    obs, reward, *_ = vec.step(np.zeros((2, 3), dtype=np.float32))
    assert obs.shape == (2, 28) and reward.shape == (2,)
    vec.close()


def test_bad_input_raises():
    vec = InlineMooringVectorEnv(num_envs=2)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(2, 3\)"):
        vec.step(np.zeros(3))
    with pytest.raises(ValueError, match="finite"):
        vec.step(np.array([[0.0, np.nan, 0.0], [0.0, 0.0, 0.0]]))
    for bad in (0, -3, 1.5):
        with pytest.raises(ValueError, match="num_envs"):
            InlineMooringVectorEnv(num_envs=bad)
    with pytest.raises(ValueError, match="scenario"):
        InlineMooringVectorEnv(num_envs=2, scenario="storm")
    with pytest.raises(ValueError, match="autoreset_mode"):
        InlineMooringVectorEnv(num_envs=2, autoreset_mode="disabled")


def test_reset_mask_resets_only_the_masked_envs():
    vec = InlineMooringVectorEnv(num_envs=3, scenario="mild")
    vec.reset(seed=0)
    for _ in range(5):
        obs, *_ = vec.step(np.full((3, 3), 0.3))
    obs2, info = vec.reset(options={"reset_mask": np.array([False, True, False])})
    np.testing.assert_array_equal(obs2[[0, 2]], obs[[0, 2]])
    assert info["time"][1] == 0.0 and info["time"][0] > 0.0


def test_rgb_array_rendering_of_the_first_env():
    pytest.importorskip("pygame")
    vec = InlineMooringVectorEnv(num_envs=2, render_mode="rgb_array")
    vec.reset(seed=0)
    vec.step(np.zeros((2, 3)))
    frame = vec.render()
    assert frame.shape == (600, 1000, 3)


def test_sb3_adapter_trains_with_vecnormalize_and_vecmonitor():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from mooring_gym.envs.sb3 import InlineMooringSB3VecEnv

    base = InlineMooringSB3VecEnv(num_envs=8, scenario="mild", max_duration=24.0)
    venv = VecNormalize(VecMonitor(base))
    venv.seed(3)
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=512)
    assert model.num_timesteps >= 512
    # Episodes of 30 steps ended: SB3's infos carry the terminal observation and the KPIs.
    obs = base.reset()
    for _ in range(30):
        obs, rewards, dones, infos = base.step(np.zeros((8, 3), dtype=np.float32))
    assert dones.all()
    assert infos[0]["terminal_observation"].shape == (28,)
    assert infos[0]["outcome"] == "time_limit" and infos[0]["TimeLimit.truncated"]
    assert "mean_cte_m" in infos[0]["episode_kpis"]
    assert rewards.dtype == np.float32 and obs.shape == (8, 28)


def test_earlier_infos_are_not_changed_by_later_steps_or_resets():
    import copy

    vec = InlineMooringVectorEnv(num_envs=6, scenario="heavy")
    vec.reset(seed=0)
    rng = np.random.default_rng(0)
    kept, snapshots = [], []
    for _ in range(60):  # random actions: vessels end and are reset along the way
        *_, info = vec.step(rng.uniform(-1, 1, (6, 3)))
        kept.append(info)
        snapshots.append(copy.deepcopy(info))
    vec.reset(seed=1)
    vec.step(np.zeros((6, 3)))
    for info, snapshot in zip(kept, snapshots, strict=True):
        assert_same(info, snapshot)


@pytest.mark.parametrize(
    "options",
    [
        {"wind": (8.0, -5.0), "current": (-0.5, 1.0)},
        {"scenario": "heavy", "randomize_wind_coefficients": True},
        {"scenario": "mild", "vessel": "ballast", "actuators": "realistic"},
        {"scenario": "heavy", "plant": "realistic"},
        {"scenario": "mild", "plant": "realistic", "vessel": "ballast", "actuators": "realistic"},
        {"scenario": "heavy", "plant": {"thrust_time_constant": 1.5, "dead_time_steps": 2}},
        {"scenario": "heavy", "plant": {"cross_flow_drag": True, "water_depth": 3.5}},
        {"scenario": "heavy", "gusts": "standard"},
        {"scenario": "mild", "sensors": "rtk"},
        {"scenario": "heavy", "sensors": "dgps", "gusts": {"current_time_constant": 20.0}},
        {"scenario": "mild", "plant": "realistic", "gusts": "standard", "sensors": "dgps"},
        {"scenario": "heavy", "plant": {"randomisation": "standard"}},
        {
            "scenario": "heavy",
            "plant": mooring_gym.REALISTIC_PLANT.replace(randomisation="standard"),
            "gusts": "standard",
            "sensors": "dgps",
            "randomize_wind_coefficients": True,
        },
        {
            "scenario": "mild",
            "plant": mooring_gym.REALISTIC_PLANT.replace(randomisation="standard"),
            "actuators": "realistic",
        },
        {
            "scenario": "heavy",
            "plant": "realistic",
            "gusts": "standard",
            "sensors": "dgps",
            "observation": "estimate",
        },
    ],
    ids=[
        "fixed-wind-and-current",
        "random-wind-coefficients",
        "ballast-realistic",
        "realistic-plant",
        "realistic-plant-ballast",
        "thrust-lag-and-dead-time",
        "cross-flow-shallow-water",
        "gusts",
        "rtk-sensors",
        "dgps-sensors-fast-current",
        "realistic-gusts-dgps",
        "randomised-vessel",
        "realistic-randomised-gusts-dgps",
        "realistic-randomised-thrusters",
        "estimate-observation",
    ],
)
def test_native_vector_env_equals_single_envs_with_other_options(options):
    # Bit for bit, except that NumPy's vectorised exp/log/log10 (the resistance curves) differ
    # from the C library's in the last bit for a few per cent of their arguments: hence 1e-9.
    native, sync = make_pair(3, AutoresetMode.NEXT_STEP, max_duration=24.0, **options)
    rng = np.random.default_rng(2)
    outcomes = run_pair(native, sync, lambda o, k: rng.uniform(-1.0, 1.0, (3, 3)), 70, seed=7)
    assert len(outcomes) >= 6
    # The options reached the vessels: the disturbance each one drew is the single env's.
    info = native.step(rng.uniform(-1, 1, (3, 3)))[4]
    if "wind" in options:
        assert np.all(info["disturbance"]["wind_north"] == 8.0)
        assert np.all(info["disturbance"]["current_east"] == 1.0)
    if "gusts" in options:  # the wind varies within each episode, as the single env's
        assert len(set(np.round(info["disturbance"]["wind_speed"], 12))) == 3
    if options.get("randomize_wind_coefficients"):
        assert len(set(np.round(info["disturbance"]["c_x"], 12))) == 3
    if "randomisation" in str(options.get("plant")):  # each vessel drew its own loading
        assert len({v.draught for v in sync.get_attr("episode_vessel")}) == 3


def test_the_estimate_observation_restarts_its_filter_with_each_same_step_autoreset():
    # SAME_STEP: a vessel's final observation carries the filter's last estimate of the ended
    # episode, its next the new episode's first (as a single env's reset gives it).
    options = {"plant": "realistic", "sensors": "dgps", "observation": "estimate"}
    native, sync = make_pair(3, AutoresetMode.SAME_STEP, max_duration=8.0, **options)
    rng = np.random.default_rng(4)
    outcomes = run_pair(native, sync, lambda o, k: rng.uniform(-1.0, 1.0, (3, 3)), 25, seed=9)
    assert len(outcomes) >= 6
    assert native.single_observation_space.shape == (40,)


def test_sb3_adapter_attributes_and_methods_are_those_of_the_shared_configuration():
    from mooring_gym.envs.sb3 import InlineMooringSB3VecEnv

    venv = InlineMooringSB3VecEnv(num_envs=3, scenario="mild", vessel="ballast")
    assert venv.get_attr("scenario") == [mooring_gym.SCENARIOS["mild"]] * 3
    assert [v.name for v in venv.get_attr("vessel", indices=[0, 2])] == ["ballast", "ballast"]
    scaled = venv.env_method("scale_action", np.array([1.0, -1.0, 0.5]), indices=1)
    assert scaled == [(7.0e5, -1.5e5, math.pi / 2)]
    assert venv.env_is_wrapped(gym.Wrapper) == [False, False, False]
    with pytest.raises(AttributeError, match="share one configuration"):
        venv.set_attr("scenario", "heavy")


def test_native_vector_env_equals_single_envs_when_vessels_stall_within_the_ramp():
    # No thrust against a 1 m/s head current from starts up to 75 m out at 0.8 m/s: vessels stop
    # within L_d and the creep floor switches on mid-episode, in each env as in the single env.
    heading = gym.make("InlineMooring-v0").unwrapped.task.port.berth_heading
    options = {
        "current": (-math.cos(heading), -math.sin(heading)),
        "wind": (0.0, 0.0),
        "start": {"along_track": 75.0, "cross_track": 0.0, "heading": 0.0, "surge": 0.8,
                  "from_berth": True},
        "max_duration": 48.0,
    }  # fmt: skip
    native, sync = make_pair(6, AutoresetMode.NEXT_STEP, **options)
    floors = []
    for k in range(70):
        if k == 0:
            run_pair(native, sync, lambda o, j: np.zeros((6, 3)), 1, seed=0)
        else:
            actions = np.zeros((6, 3))
            r1, r2 = native.step(actions), sync.step(actions)
            np.testing.assert_allclose(r1[0], r2[0], rtol=1e-6, atol=1e-5, err_msg=f"step {k}")
            np.testing.assert_array_equal(r1[1], r2[1])
            assert_same(r1[4], r2[4], f"step {k}")
        floors.append([m.surge_floor for m in sync.call("measurement")])
    floors = np.array(floors)
    # Some vessels started beyond L_d without a floor and got it mid-episode.
    late = [(floors[:, i] == 0.25).argmax() for i in range(6) if floors[0, i] != 0.25]
    assert any(k > 0 for k in late) and np.any(floors[-1] == 0.25)


def _batch_and_singles(n, options, seed):
    """The batched env and n single envs with the same options, reset on the same seeds."""
    venv = gym.make_vec(
        "InlineMooring-v0", num_envs=n, vectorization_mode="vector_entry_point", **options
    ).unwrapped
    singles = [gym.make("InlineMooring-v0", **options).unwrapped for _ in range(n)]
    venv.reset(seed=seed)
    for i, env in enumerate(singles):
        env.reset(seed=seed + i)
    return venv, singles


@pytest.mark.parametrize(
    "options",
    [
        {},
        {"scenario": "heavy", "randomize_wind_coefficients": True,
         "plant": {"thrust_time_constant": 0.7, "dead_time_steps": 2}},
        {"scenario": "heavy", "plant": "realistic", "gusts": "standard", "sensors": "dgps",
         "actuators": "realistic"},
    ],
    ids=["paper", "lag-and-dead-time", "every-effect"],
)  # fmt: skip
def test_each_vessels_measurement_is_the_single_envs(options):
    """What the NMPC and the EKF read, vessel by vessel, against single envs on the same seeds."""
    n = 3
    venv, singles = _batch_and_singles(n, options, seed=7)
    rng = np.random.default_rng(0)
    for _ in range(25):
        for i, env in enumerate(singles):
            got, expected = venv.measurement(i), env.measurement()
            # The reported state's closest point: the batched and the scalar Newton search
            # agree to an ulp or so (the truth's agree exactly; the observation is float32).
            assert got.path_parameter == pytest.approx(expected.path_parameter, rel=1e-12)
            assert got.surge == pytest.approx(expected.surge, rel=1e-9, abs=1e-12)
            same = {"path_parameter": expected.path_parameter, "surge": expected.surge}
            assert dataclasses.replace(got, **same) == expected
        actions = (rng.uniform(-1, 1, (n, 3)) * [0.2, 0.5, 0.05] + [0.3, 0, 0]).astype(np.float32)
        venv.step(actions)
        ended = [any(env.step(a)[2:4]) for env, a in zip(singles, actions, strict=True)]
        assert not any(ended)  # (25 steps of slow ahead end no episode)
    with pytest.raises(ValueError, match="index must lie in"):
        venv.measurement(n)


def test_each_vessels_hold_phase_in_its_measurement_is_the_single_envs():
    """``Measurement.holding`` (the hold station's switch) against single envs through arrival."""
    n = 2
    start = StartDistribution(along_track=15.0, cross_track=0.3, heading=0.01, from_berth=True)
    venv, singles = _batch_and_singles(n, {"scenario": "none", "start": start}, seed=3)
    pd = PDPathTracker.from_env(singles[0])
    held = []
    for _ in range(200):  # until the first episode ends (the autoresets are the vector's own)
        flags = [venv.measurement(i).holding for i in range(n)]
        assert flags == [env.measurement().holding for env in singles]
        assert flags == [env.phase == "hold" for env in singles]
        held.append(flags)
        actions = np.stack([pd.predict(env.observe())[0] for env in singles])
        venv.step(actions)
        if any([any(env.step(a)[2:4]) for env, a in zip(singles, actions, strict=True)]):
            break
    assert any(all(f) for f in held) and not any(held[0])  # both arrive, neither at the start
