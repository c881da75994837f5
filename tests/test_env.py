import math
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import mooring_gym
from baselines import PDPathTracker
from mooring_gym import DEFAULT_PORT, OBSERVATION_FIELDS, Disturbance, InlineMooringEnv
from mooring_gym.berth import mooring_success
from mooring_gym.metrics import cross_track_error, heading_error
from mooring_gym.rewards import REWARD_TERMS

IDX = {name: i for i, (name, _, _) in enumerate(OBSERVATION_FIELDS)}
BERTH_STATE = [*DEFAULT_PORT.berth, DEFAULT_PORT.berth_heading, 0.0, 0.0, 0.0]


def rollout(env, seed, policy=None, steps=None):
    obs, info = env.reset(seed=seed)
    policy = policy or PDPathTracker.from_env(env)
    traj = [(obs, 0.0, False, False, info)]
    k = 0
    while steps is None or k < steps:
        action, _ = policy.predict(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        traj.append((obs, reward, terminated, truncated, info))
        k += 1
        if terminated or truncated:
            break
    return traj


@pytest.mark.parametrize("scenario", ["none", "mild", "heavy"])
def test_gymnasium_and_sb3_checkers_pass_without_warnings(scenario):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make("InlineMooring-v0", scenario=scenario)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
        sb3_check_env(env.unwrapped, warn=True)


def test_registered_with_time_limit():
    env = gym.make("InlineMooring-v0")
    assert env.spec.max_episode_steps == mooring_gym.MAX_EPISODE_STEPS
    assert env.unwrapped.task.max_duration == pytest.approx(mooring_gym.MAX_EPISODE_STEPS * 0.8)


def test_same_seed_same_episode_different_seed_different_disturbance():
    env = gym.make("InlineMooring-v0", scenario="heavy")
    a = rollout(env, seed=7, steps=60)
    b = rollout(env, seed=7, steps=60)
    for (oa, ra, *_, ia), (ob, rb, *_, ib) in zip(a, b, strict=True):
        np.testing.assert_array_equal(oa, ob)
        assert ra == rb and ia == ib
    _, info7 = env.reset(seed=7)
    _, info8 = env.reset(seed=8)
    assert info7["disturbance"]["wind_north"] != info8["disturbance"]["wind_north"]
    assert info7["state"]["x"] != info8["state"]["x"]


def test_pickled_env_continues_identically():
    env = InlineMooringEnv(scenario="mild")
    env.reset(seed=3)
    for _ in range(10):
        env.step(np.array([0.2, 0.1, 0.05], dtype=np.float32))
    clone = pickle.loads(pickle.dumps(env))
    for _ in range(20):
        a = np.array([0.1, -0.2, 0.3], dtype=np.float32)
        o1, r1, *_ = env.step(a)
        o2, r2, *_ = clone.step(a)
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2


def test_no_constant_observation_element_over_an_episode():
    env = gym.make("InlineMooring-v0", scenario="mild")
    obs = np.array([t[0] for t in rollout(env, seed=1)])
    assert rollout(env, seed=1)[-1][4]["outcome"] == "moored"
    spread = obs.max(axis=0) - obs.min(axis=0)
    constant = [OBSERVATION_FIELDS[i][0] for i in np.flatnonzero(spread == 0)]
    assert not constant


def test_pd_tracker_moors_and_episode_kpis_equal_recomputation():
    env = gym.make("InlineMooring-v0", scenario="mild")
    traj = rollout(env, seed=4)
    final = traj[-1][4]
    assert final["outcome"] == "moored" and final["episode_kpis"]["mooring_success"]
    # Recompute eqs. (18)-(19) from the per-step state and reference of the approach phase.
    approach = [t[4] for t in traj[1:] if t[4]["phase"] == "approach"]
    # The arrival step is the last approach step; it is logged with phase "hold".
    arrival = next(t[4] for t in traj[1:] if t[4]["phase"] == "hold")
    approach.append(arrival)
    cte = [
        cross_track_error(
            i["state"]["x"],
            i["state"]["y"],
            i["reference"]["x"],
            i["reference"]["y"],
            i["reference"]["psi"],
        )
        for i in approach
    ]
    he = [heading_error(i["state"]["psi"], i["reference"]["psi"]) for i in approach]
    ep = final["episode_kpis"]
    assert ep["approach_steps"] == len(approach)
    assert ep["mean_cte_m"] == pytest.approx(np.mean(np.abs(cte)), rel=1e-12)
    assert ep["max_cte_m"] == pytest.approx(np.max(np.abs(cte)), rel=1e-12)
    assert ep["mean_he_deg"] == pytest.approx(np.degrees(np.mean(np.abs(he))), rel=1e-12)
    assert ep["max_he_deg"] == pytest.approx(np.degrees(np.max(np.abs(he))), rel=1e-12)
    # Eq. (21) held at every hold step, and the hold lasted the hold duration.
    hold = [t[4] for t in traj[1:] if t[4]["phase"] == "hold"][1:]
    crit = env.unwrapped.task.criterion
    assert len(hold) == round(crit.hold_duration / 0.8)
    for i in hold:
        assert mooring_success(
            DEFAULT_PORT, crit, i["state"]["x"], i["state"]["y"], i["state"]["psi"]
        )[0]


def test_holding_at_the_berth_succeeds_after_the_hold_duration():
    env = gym.make("InlineMooring-v0")
    env.reset(seed=0, options={"state": BERTH_STATE})
    zero = np.zeros(3, dtype=np.float32)
    steps, total = 0, 0.0
    while True:
        _, reward, terminated, truncated, info = env.step(zero)
        steps += 1
        total += reward
        if terminated or truncated:
            break
    assert info["outcome"] == "moored" and terminated and not truncated
    assert steps == 1 + 75  # arrival step, then 60 s of checks at 0.8 s
    assert info["reward_terms"]["success"] == env.unwrapped.task.reward_weights.success


def test_drifting_off_the_berth_fails_the_mooring():
    env = gym.make("InlineMooring-v0")
    env.reset(seed=0, options={"state": BERTH_STATE})
    env.step(np.zeros(3, dtype=np.float32))  # arrive
    for _ in range(200):
        # A little astern thrust (F_T < 0 with the azimuth ahead) moves the hooks out of reach.
        _, _, terminated, _, info = env.step(np.array([-0.05, 0.0, 0.0], dtype=np.float32))
        if terminated:
            break
    assert info["outcome"] == "mooring_failed"
    assert not info["episode_kpis"]["mooring_success"]


def test_quay_contact_terminates_with_penalty():
    env = gym.make("InlineMooring-v0")
    north, east = DEFAULT_PORT.berth
    # Sway 2 m/s to starboard, towards the quay 7 m away.
    env.reset(seed=0, options={"state": [north, east, DEFAULT_PORT.berth_heading, 0.0, 2.0, 0.0]})
    for _ in range(20):
        _, _, terminated, _, info = env.step(np.zeros(3, dtype=np.float32))
        if terminated:
            break
    assert info["outcome"] == "quay_contact"
    assert info["reward_terms"]["quay_contact"] == -env.unwrapped.task.reward_weights.quay_contact


def test_leaving_the_corridor_terminates():
    env = gym.make("InlineMooring-v0")
    env.reset(seed=0, options={"state": [100.0, -38.0, -math.pi / 2, 3.0, 0.0, 0.0]})
    _, _, terminated, _, info = env.step(np.zeros(3, dtype=np.float32))
    assert terminated and info["outcome"] == "left_area"


def test_time_limit_truncates_with_kpis():
    env = gym.make("InlineMooring-v0", max_duration=8.0)
    env.reset(seed=0)
    for _ in range(10):
        _, _, terminated, truncated, info = env.step(np.zeros(3, dtype=np.float32))
    assert truncated and not terminated and info["outcome"] == "time_limit"
    assert info["episode_kpis"]["approach_steps"] == 10


def test_explicit_wind_and_current_are_used():
    env = gym.make("InlineMooring-v0", scenario="heavy", wind=(3.0, 4.0), current=(0.0, -1.0))
    _, info = env.reset(seed=5)
    assert info["disturbance"]["wind_north"] == 3.0 and info["disturbance"]["wind_east"] == 4.0
    assert info["disturbance"]["current_east"] == -1.0
    fixed = Disturbance(wind=(0.0, 0.0), current=(0.5, 0.0))
    _, info = env.reset(seed=5, options={"disturbance": fixed})
    assert info["disturbance"]["current_north"] == 0.5 and info["disturbance"]["wind_speed"] == 0


def test_scenario_speeds_and_random_directions():
    env = gym.make("InlineMooring-v0", scenario="heavy")
    directions = set()
    for seed in range(5):
        _, info = env.reset(seed=seed)
        d = info["disturbance"]
        assert d["wind_speed"] == pytest.approx(20.0) and d["current_speed"] == pytest.approx(2.0)
        directions.add(round(d["wind_towards_rad"], 6))
    assert len(directions) == 5


def test_randomised_wind_coefficients_stay_in_range():
    env = gym.make("InlineMooring-v0", scenario="mild", randomize_wind_coefficients=True)
    seen = set()
    for seed in range(10):
        _, info = env.reset(seed=seed)
        d = info["disturbance"]
        assert 0.5 <= d["c_x"] <= 0.9 and 0.7 <= d["c_y"] <= 0.95 and 0.05 <= d["c_n"] <= 0.2
        seen.add(d["c_x"])
    assert len(seen) == 10


def test_out_of_range_actions_are_clipped_and_non_finite_raise():
    a = gym.make("InlineMooring-v0").unwrapped
    b = gym.make("InlineMooring-v0").unwrapped
    a.reset(seed=1)
    b.reset(seed=1)
    oa, ra, *_ = a.step(np.array([5.0, -3.0, 2.0]))
    ob, rb, *_ = b.step(np.array([1.0, -1.0, 1.0]))
    np.testing.assert_array_equal(oa, ob)
    assert ra == rb
    with pytest.raises(ValueError, match="finite"):
        a.step(np.array([np.nan, 0.0, 0.0]))
    with pytest.raises(ValueError, match="finite"):
        a.step(np.array([0.0, np.inf, 0.0]))
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        a.step(np.zeros(2))


def test_step_applies_the_documented_action_scaling():
    env = gym.make("InlineMooring-v0", actuators="realistic").unwrapped
    _, info = env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([0.5, -0.25, 1.0]))
    # The realistic limits: the bollard pull of the power model (40.6 kN, docs/plant.md) and
    # the tunnel thruster's 0.9 (1.0 m x 130 kW)^(2/3) kN.
    assert info["input"]["azimuth_force"] == pytest.approx(0.5 * 40.58e3, rel=1e-3)
    assert info["input"]["bow_force"] == pytest.approx(-0.25 * 0.9e3 * 130.0 ** (2 / 3))
    assert info["input"]["azimuth_command"] == pytest.approx(math.pi)
    # Rate limited: 15 °/s over the 0.8 s step.
    assert abs(info["input"]["azimuth_angle"]) == pytest.approx(math.radians(12.0))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"scenario": "storm"}, "heavy"),
        ({"vessel": "empty"}, "ballast"),
        ({"actuators": "big"}, "realistic"),
        ({"windspeed": 3}, "accepted"),
        ({"reward_weights": {"sucess": 1.0}}, "success"),
        ({"reward_weights": {"success": -1.0}}, "success"),
        ({"render_mode": "ascii"}, "rgb_array"),
        ({"max_duration": -1.0}, "max_duration"),
        ({"wind": (1.0, float("nan"))}, "wind"),
    ],
)
def test_bad_configuration_raises_value_error(kwargs, match):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # gymnasium.make warns about the render mode first
        with pytest.raises(ValueError, match=match):
            gym.make("InlineMooring-v0", **kwargs)


def test_bad_reset_options_raise():
    env = gym.make("InlineMooring-v0")
    with pytest.raises(ValueError, match="disturbance"):
        env.reset(options={"wind": (1, 1)})
    with pytest.raises(ValueError, match="state"):
        env.reset(options={"state": [0, 0, 0]})


def test_info_carries_state_reference_input_disturbance_and_kpis():
    env = gym.make("InlineMooring-v0", scenario="mild")
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.zeros(3, dtype=np.float32))
    for key in ("state", "reference", "input", "disturbance", "reward_terms", "kpis", "phase"):
        assert key in info
    assert set(info["reference"]) >= {"x", "y", "psi", "u", "v", "r"}
    assert set(info["kpis"]) >= {"cte_m", "he_deg", "mean_cte_m", "max_cte_m"}


def test_rgb_array_rendering_and_record_video(tmp_path):
    pytest.importorskip("pygame")
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    env = gym.make("InlineMooring-v0", scenario="mild", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (600, 1000, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 10
    video = RecordVideo(
        env, str(tmp_path / "videos"), episode_trigger=lambda e: True, disable_logger=True
    )
    video.reset(seed=0)
    for _ in range(12):
        video.step(np.array([0.1, 0.0, 0.0], dtype=np.float32))
    video.close()
    assert list((tmp_path / "videos").glob("*.mp4"))


def test_human_rendering_opens_a_window_headless(monkeypatch):
    pytest.importorskip("pygame")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    env = gym.make("InlineMooring-v0", render_mode="human")
    env.reset(seed=0)  # human mode renders on reset and step
    env.step(np.zeros(3, dtype=np.float32))
    assert env.render() is None  # human mode draws into its window, not into an array
    window = env.unwrapped._renderer.window
    assert window is not None and window.get_size() == (1000, 600)
    # The window shows the frame an rgb_array env draws of the same state.
    twin = gym.make("InlineMooring-v0", render_mode="rgb_array")
    twin.reset(seed=0)
    twin.step(np.zeros(3, dtype=np.float32))
    import pygame

    shown = np.transpose(pygame.surfarray.array3d(window), (1, 0, 2))
    np.testing.assert_array_equal(shown, twin.render())
    env.close()


def test_batched_disturbance_and_start_numbers_are_numpys_own_uniform_draws():
    from mooring_gym.disturbances import DISTURBANCE_DRAWS, disturbance_numbers
    from mooring_gym.start import START_DRAWS, start_numbers
    from mooring_gym.wind import COEFFICIENT_RANGES

    ranges = [(0.0, 2 * math.pi)] * 2 + [COEFFICIENT_RANGES[k] for k in ("c_x", "c_y", "c_n")]
    for seed in range(50):
        one_by_one = np.random.default_rng(seed)
        expected = [one_by_one.uniform(lo, hi) for lo, hi in ranges]
        expected += list(one_by_one.uniform(-1.0, 1.0, size=3))
        uniform = np.random.default_rng(seed).random(DISTURBANCE_DRAWS + START_DRAWS)
        got = [*disturbance_numbers(uniform[:DISTURBANCE_DRAWS])]
        got += list(start_numbers(uniform[DISTURBANCE_DRAWS:]))
        assert got == expected  # bit for bit


@pytest.mark.parametrize(
    "start",
    [
        mooring_gym.StartDistribution(),
        mooring_gym.StartDistribution(along_track=700.0, cross_track=20.0, from_berth=True),
    ],
)
def test_a_drawn_start_is_placed_at_its_global_closest_point(start):
    # The first step tracks the route from the start's own parameter; that is only right if the
    # parameter is where an independent global search of the route puts the start position.
    env = InlineMooringEnv(start=start)
    for seed in range(40):
        _, state, s_start, _ = env.draw_episode(np.random.default_rng(seed))
        s_grid = np.linspace(0.0, 1.0, 200_001)
        pts = np.stack([sp(s_grid) for sp in env.task.route._splines], axis=1)
        d = np.hypot(pts[:, 0] - state[0], pts[:, 1] - state[1])
        k = int(np.argmin(d))
        assert s_start == pytest.approx(s_grid[k], abs=2.0 / len(s_grid))
        # No point of the dense grid is nearer than the route point at s_start.
        assert math.hypot(*(np.array(env.task.route.point(s_start)) - state[:2])) <= d[k] + 1e-9
    _, _, s_given, _ = env.draw_episode(np.random.default_rng(0), {"state": BERTH_STATE})
    assert s_given is None  # a given state is located by the global search at reset


def test_each_reward_term_equals_a_hand_computation_at_a_hand_placed_state():
    from mooring_gym import DEFAULT_PORT, RewardWeights

    w = RewardWeights()
    env = gym.make("InlineMooring-v0", scenario="none")
    (bn, be), psi_b = DEFAULT_PORT.berth, DEFAULT_PORT.berth_heading
    # 40 m before the berth on the final leg, 3 m to port of it, 10° off, at 1.5 m/s.
    x0 = bn - 40 * math.cos(psi_b) + 3 * math.sin(psi_b)
    y0 = be - 40 * math.sin(psi_b) - 3 * math.cos(psi_b)
    _, info0 = env.reset(seed=0, options={"state": [x0, y0, psi_b + math.radians(10), 1.5, 0, 0]})
    action = np.array([0.2, -0.4, 0.1], dtype=np.float32)
    _, reward, _, _, info = env.step(action)
    s, ref = info["state"], info["reference"]
    # Eq. (18) and (19), written out here rather than through the package's functions.
    cte = -(s["x"] - ref["x"]) * math.sin(ref["psi"]) + (s["y"] - ref["y"]) * math.cos(ref["psi"])
    he = (s["psi"] - ref["psi"] + math.pi) % (2 * math.pi) - math.pi
    rho = math.hypot(s["x"] - bn, s["y"] - be)
    a = action.astype(float)
    expected = {
        "progress": w.progress
        * (info0["reference"]["remaining_distance"] - ref["remaining_distance"]),
        "cross_track": -w.cross_track * min((cte / 10.0) ** 2, 1.0),
        "heading": -w.heading * min((he / math.radians(30)) ** 2, 1.0),
        "surge_tracking": -w.surge_tracking * min(((s["u"] - ref["u"]) / 2.0) ** 2, 1.0),
        "input_change": -w.input_change * float(np.sum(a**2)) / 12.0,
        "berth": w.berth * max(1.0 - rho / 100.0, 0.0),
    }
    terms = info["reward_terms"]
    assert set(terms) == set(REWARD_TERMS)
    for name, value in expected.items():
        assert terms[name] == pytest.approx(value, rel=1e-6, abs=1e-12), name
    assert expected["berth"] > 0 and expected["cross_track"] < 0 and expected["progress"] > 0
    assert all(terms[k] == 0.0 for k in set(terms) - set(expected))  # no event this step
    assert reward == pytest.approx(sum(expected.values()), rel=1e-6)
