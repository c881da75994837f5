import math
import os

import gymnasium as gym
import numpy as np
import pytest

from baselines.controllers.nmpc import NMPCConfig, NMPCPolicy
from mooring_gym import StartDistribution
from mooring_gym.governor import SurgeProfile, reference_horizon
from mooring_gym.path import Route

ZERO_START = StartDistribution(0.0, 0.0, 0.0, 0.0)


def make_env(scenario="none", **kwargs):
    return gym.make("InlineMooring-v0", scenario=scenario, start=ZERO_START, **kwargs)


HULL_TERMS = {  # the realistic plant's hydrodynamics and bow thruster, no thrust dynamics
    "surge_resistance": "holtrop_mennen",
    "cross_flow_drag": True,
    "speed_scaled_lift": True,
    "water_depth": 4.0,
    "bow_half_speed": 1.25,
}


REALISTIC = {**HULL_TERMS, "thrust_time_constant": 2.0, "dead_time_steps": 2}


@pytest.mark.parametrize(
    ("scenario", "plant", "actuators"),
    [
        ("none", "paper", "paper"),
        ("heavy", "paper", "paper"),
        ("heavy", HULL_TERMS, "paper"),
        ("heavy", REALISTIC, "paper"),
        # every effect of the preset (Coriolis, shallow-water resistance) and the power model
        ("heavy", "realistic", "realistic"),
    ],
    ids=["none", "heavy", "heavy-hull-terms", "heavy-lag-and-dead-time", "realistic-power"],
)
def test_one_step_prediction_equals_the_env_step(scenario, plant, actuators):
    env = make_env(scenario, plant=plant, actuators=actuators)
    env.reset(seed=3)
    base = env.unwrapped
    model = "paper" if plant == "paper" else "plant"
    for substeps, tol in ((2, 1e-9), (1, 1e-3)):
        config = NMPCConfig(stage_substeps=substeps, horizon=3, prediction_model=model)
        policy = NMPCPolicy(env, config)
        env.reset(seed=3)
        for _ in range(5):  # get under way first
            env.step(np.array([0.05, 0.01, 0.02], dtype=np.float32))
        m = base.measurement()
        # (a command exact in float32, as the env's action is: the delay line holds it)
        action = np.array([0.03, -0.2, 0.0625], dtype=np.float32)
        f_t, f_b, _ = base.scale_action(action)
        alpha = 0.0625 * math.pi  # 7.65° from the current 3.6°: within the 12° rate limit
        d, c = m.disturbance, base.model
        fu = policy.config.force_unit
        # z0 from the measurement: the state, the last command, and with thruster dynamics
        # the actual thrusts and the pending commands.
        z = policy._initial_state(m, np.array(m.state), np.array(m.applied_input))
        u = [f_t / fu, f_b / fu, alpha]
        p = [*d.wind, *d.current, c.q_x, c.q_y, c.q_n]
        predicted = np.array(policy.prediction(z, u, p)).ravel()
        *_, info = env.step(action)
        if base.world.plant.dead_time_steps == 0:
            assert info["input"]["azimuth_angle"] == pytest.approx(alpha)
        np.testing.assert_allclose(predicted[:6], base.physical_state, rtol=tol, atol=tol)
        if base.world.plant.thrust_time_constant > 0.0 and model == "plant":  # the lag's state too
            np.testing.assert_allclose(predicted[9:11] * fu, base.measurement().thrust, rtol=tol)
            # ... and the delay line: the new command joins it, the acting one leaves it.
            pending = base.measurement().pending
            np.testing.assert_allclose(predicted[-3:], u, rtol=1e-12)
            np.testing.assert_allclose(predicted[11:14] * [fu, fu, 1.0], pending[0], rtol=1e-9)
    if plant != "paper":  # the paper's model mispredicts the plant: the test can tell them apart
        paper_model = NMPCPolicy(env, NMPCConfig(stage_substeps=2, horizon=3))
        z_paper = [*z[:6], *z[6:9]]
        mispredicted = np.array(paper_model.prediction(z_paper, u, p)).ravel()[:6]
        env.reset(seed=3)
        for _ in range(5):
            env.step(np.array([0.05, 0.01, 0.02], dtype=np.float32))
        env.step(action)
        assert np.max(np.abs(mispredicted - base.physical_state)) > 1e-4


def test_the_plant_model_nmpc_plans_within_the_power_models_envelope():
    """From rest the NMPC wants full thrust, which lies on the envelope T_max(V).

    With the envelope as the plant's clamp inside the prediction, IPOPT stalled there at every
    solve (100 iterations, zero thrust applied, the vessel never left w_0); as a constraint on
    the commands every solve succeeds and the command stays within what the engine gives.
    """
    env = make_env("none", plant="paper", actuators="realistic")
    obs, _ = env.reset(seed=0)
    base = env.unwrapped
    policy = NMPCPolicy(env, NMPCConfig(prediction_model="plant"))
    envelope = base.world.plant.hull_forces(base.world.vessel, base.world.actuators).propeller
    assert envelope is not None
    for _ in range(4):
        m = base.measurement()
        action, _ = policy.predict(obs)
        assert policy.last_info["solver_success"], policy.last_info["solver_status"]
        f_t, _, alpha = policy.last_applied[:3]
        x = m.state
        inflow = x.u_r * math.cos(alpha) + (x.v_r + base.world.vessel.l_azimuth * x.r) * math.sin(
            alpha
        )
        assert f_t <= envelope.ahead(inflow) * (1 + 1e-6)
        obs, *_ = env.step(action)
    assert f_t > 0.9 * envelope.ahead(0.0)  # full ahead, as the paper's model asks
    assert base.physical_state.u_r > 0.05  # under way


def test_an_nmpc_from_values_acts_on_measurements_as_the_env_bound_one():
    """NMPCPolicy.from_values(task, world) on no env, fed measurements, decides the same."""
    env = make_env("mild", plant="realistic")
    bound = NMPCPolicy(env, NMPCConfig(horizon=8, prediction_model="plant", estimator="ekf"))
    base = env.unwrapped
    free = NMPCPolicy.from_values(base.task, base.world, bound.config)
    obs, _ = env.reset(seed=2)
    for _ in range(4):
        action, _ = bound.predict(obs)
        # (predict gives the action space's float32)
        np.testing.assert_array_equal(free.act(base.measurement()).astype(np.float32), action)
        obs, *_ = env.step(action)
    with pytest.raises(ValueError, match="act\\(measurement\\)"):
        free.predict(obs)


def test_the_nmpc_on_a_batched_env_decides_for_each_vessel_as_on_its_own_env():
    """One NLP per vessel, warm-started per vessel, on its measurement(i)."""
    options = {"scenario": "mild", "plant": "realistic", "sensors": "rtk"}
    config = NMPCConfig(horizon=8, prediction_model="plant", estimator="ekf")
    venv = gym.make_vec(
        "InlineMooring-v0", num_envs=2, vectorization_mode="vector_entry_point", **options
    )
    batched = NMPCPolicy(venv, config)
    singles = [gym.make("InlineMooring-v0", **options) for _ in range(2)]
    alone = [NMPCPolicy(env, config) for env in singles]
    observations, _ = venv.reset(seed=4)
    single_obs = [env.reset(seed=4 + i)[0] for i, env in enumerate(singles)]
    for _ in range(5):
        actions, _ = batched.predict(observations)
        assert actions.shape == (2, 3) and actions.dtype == np.float32
        for i, (env, policy) in enumerate(zip(singles, alone, strict=True)):
            expected, _ = policy.predict(single_obs[i])
            np.testing.assert_array_equal(actions[i], expected)
            single_obs[i] = env.step(expected)[0]
        observations, *_ = venv.step(actions)
    assert [m.stats.solves for m in batched.members] == [5, 5]
    with pytest.raises(ValueError, match="observations of shape"):
        batched.predict(observations[:1])


def test_reference_advances_by_desired_surge_times_step():
    route = Route(gym.make("InlineMooring-v0").unwrapped.task.port.waypoints)
    profile = SurgeProfile()
    ref = reference_horizon(route, 0.2, 2.0, 0.0, profile, 0.8, 30)
    steps = np.hypot(np.diff(ref[:, 0]), np.diff(ref[:, 1]))
    np.testing.assert_allclose(steps, ref[:-1, 3] * 0.8, rtol=5e-3)
    assert np.all(ref[:, 3] == 2.0)
    # Near the berth the profile decays and the roll-forward stops at s = 1.
    s_near = 1.0 - 30.0 / route.length
    ref = reference_horizon(route, s_near, 1.5, math.pi / 2, profile, 0.8, 40)
    assert ref[0, 3] == pytest.approx(profile.desired_surge(30.0, 1.5))
    assert np.all(np.diff(ref[:, 3]) <= 1e-12) and np.all(ref[:, 4] <= 1.0)
    # Headings are unwrapped around the measured heading.
    ref = reference_horizon(route, 0.5, 2.0, route.heading(0.5) + 2 * math.pi, profile, 0.8, 5)
    assert ref[0, 2] == pytest.approx(route.heading(0.5) + 2 * math.pi)


@pytest.mark.slow
def test_nmpc_moors_with_the_disturbance_it_knows():
    env = make_env("heavy")
    policy = NMPCPolicy(env)
    obs, info = env.reset(seed=1)
    while True:
        action, _ = policy.predict(obs)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    ep = info["episode_kpis"]
    assert ep["outcome"] == "moored"
    assert ep["max_cte_m"] < 1.0 and ep["mean_he_deg"] < 1.0
    # It follows the surge profile: the route takes about L / u_c plus the deceleration.
    assert ep["arrival_time_s"] < 1.25 * env.unwrapped.task.route.length / 2.0 + 120.0
    assert policy.stats.failures == 0


def test_solver_failure_falls_back_and_the_episode_goes_on():
    env = make_env("mild")
    policy = NMPCPolicy(env, NMPCConfig(max_iter=1))
    obs, _ = env.reset(seed=0)
    for _ in range(30):
        action, _ = policy.predict(obs)
        assert np.all(np.isfinite(action))
        obs, _, terminated, truncated, _ = env.step(action)
        assert not (terminated or truncated)
    assert policy.last_info["solver_failures"] > 0
    assert policy.last_info["solver_failures"] == policy.stats.failures
    assert policy.last_info["solves"] == 30
    assert not policy.last_info["solver_success"]
    assert {"solver_status", "solver_iterations", "solve_time_ms"} <= set(policy.last_info)


def test_shifted_plan_is_applied_on_failure():
    env = make_env("none")
    policy = NMPCPolicy(env, NMPCConfig(horizon=10))
    obs, _ = env.reset(seed=0)
    for _ in range(5):
        action, _ = policy.predict(obs)
        obs, *_ = env.step(action)
    plan = policy._plan.copy()
    # Force the next solve to fail.
    good = policy.solver
    try:
        policy.solver = _FailingSolver(good)
        applied = policy.solve()
    finally:
        policy.solver = good
    np.testing.assert_allclose(applied, plan[1])
    assert policy.stats.failures == 1


def test_warm_start_shifts_every_multiplier_by_one_stage():
    # Horizon 3: g has a stage-0 block [gap 0 (9), initial condition (9), rate 0 (1)] and
    # blocks [gap k (9), rate k (1)] for k = 1, 2; w is [z0, u0, z1, u1, z2, u2, z3].
    env = make_env("none")
    policy = NMPCPolicy(env, NMPCConfig(horizon=3))
    assert policy._g_blocks == [(0, 19), (19, 29), (29, 39)]
    lam_g = np.arange(39.0)
    w = np.arange(3 * 12 + 9.0)
    shifted = policy._shifted({"w": w, "lam_x": -w, "lam_g": lam_g})
    expected_g = np.concatenate(
        [
            np.arange(19, 28),  # new gap 0: the old gap 1
            np.arange(0, 9),  # new initial condition: the old gap 0 (costate of the old z1)
            [28],  # new rate 0: the old rate 1
            np.arange(29, 39),  # new stage 1: the old stage 2
            np.arange(29, 39),  # new stage 2: the last stage repeated
        ]
    )
    np.testing.assert_array_equal(shifted["lam_g"], expected_g)
    expected_w = np.concatenate([np.arange(12, 45), np.arange(33, 45)])
    np.testing.assert_array_equal(shifted["w"], expected_w)
    np.testing.assert_array_equal(shifted["lam_x"], -expected_w)


class _FailingSolver:
    """Wraps a solver and reports failure (what the fallback must handle)."""

    def __init__(self, solver):
        self.solver = solver

    def __call__(self, **kwargs):
        return self.solver(**kwargs)

    def stats(self):
        return {"success": False, "return_status": "Forced_Failure", "iter_count": 0}


def test_invalid_configuration_raises():
    with pytest.raises(ValueError, match="solver"):
        NMPCConfig(solver="snopt")
    with pytest.raises(ValueError, match="horizon"):
        NMPCConfig(horizon=0)
    with pytest.raises(ValueError, match="azimuth_limit"):
        NMPCConfig(azimuth_limit=4.0)
    with pytest.raises(ValueError, match=r"prediction_model must be one of \['paper', 'plant'\]"):
        NMPCConfig(prediction_model="truth")
    with pytest.raises(ValueError, match=r"creep must be one of \['env', 'on', 'off'\]"):
        NMPCConfig(creep="auto")


@pytest.mark.slow
def test_compiled_solver_is_cached_and_gives_the_same_plan(tmp_path, monkeypatch, capfd):
    import shutil
    import time

    if shutil.which("gcc") is None:
        pytest.skip("no C compiler")
    monkeypatch.setenv("MOORING_GYM_CACHE", str(tmp_path))
    env = make_env("heavy")
    env.reset(seed=2)
    plain = NMPCPolicy(env, NMPCConfig(horizon=10))
    compiled = NMPCPolicy(env, NMPCConfig(horizon=10, compiled=True))  # compiles (≈ 10 s)
    libraries = list((tmp_path / "nmpc").glob("*.so"))
    assert len(libraries) == 1
    t0 = time.perf_counter()
    NMPCPolicy(env, NMPCConfig(horizon=10, compiled=True))  # loads the cached library
    assert time.perf_counter() - t0 < 5.0
    assert list((tmp_path / "nmpc").glob("*.so")) == libraries
    for _ in range(3):
        action, _ = plain.predict(env.unwrapped.observe())
        applied = compiled.solve()  # the same measurement, the same warm-start history
        np.testing.assert_allclose(applied, plain.last_applied, rtol=1e-6, atol=1e-3)
        env.step(action)
    # User-only permissions; the working directory was never changed.
    assert (tmp_path / "nmpc").stat().st_mode & 0o077 == 0
    assert libraries[0].stat().st_mode & 0o077 == 0
    # A truncated entry is not loaded (it would kill the process): it is rebuilt, with a message.
    # (A new file replaces it: this process has the original mapped.)
    data = libraries[0].read_bytes()
    truncated = tmp_path / "truncated.so"
    truncated.write_bytes(data[: len(data) // 3])
    truncated.chmod(0o700)
    truncated.replace(libraries[0])
    cwd = os.getcwd()
    NMPCPolicy(env, NMPCConfig(horizon=10, compiled=True))
    assert os.getcwd() == cwd
    assert "rebuilding" in capfd.readouterr().err
    assert libraries[0].read_bytes() != data[: len(data) // 3]


@pytest.mark.slow
def test_nmpc_through_sb3_evaluate_policy_moors():
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    env = make_env("none")
    venv = DummyVecEnv([lambda: Monitor(env)])
    venv.seed(2)
    policy = NMPCPolicy(venv.envs[0])
    successes = []

    def record(local_vars, _globals):
        info = local_vars["info"]
        if local_vars["done"]:
            successes.append(info["is_success"])

    rewards, lengths = evaluate_policy(
        policy, venv, n_eval_episodes=1, callback=record, return_episode_rewards=True
    )
    assert successes == [True] and len(rewards) == 1 and lengths[0] > 300


def test_nmpc_predict_follows_sb3_batching_and_refuses_another_env():
    env = make_env("mild", max_duration=8.0)
    obs, _ = env.reset(seed=0)
    policy = NMPCPolicy(env, NMPCConfig(horizon=5))
    single, _ = policy.predict(obs)
    batch, _ = policy.predict(obs[None, :])
    assert single.shape == (3,) and batch.shape == (1, 3)
    np.testing.assert_allclose(batch[0], single, atol=1e-6)
    other = make_env("mild", max_duration=8.0)  # another wind and current
    other_obs, _ = other.reset(seed=5)
    with pytest.raises(ValueError, match=r"venv\.envs\[0\]"):
        policy.predict(other_obs)
    with pytest.raises(ValueError, match="one vessel"):
        policy.predict(np.stack([obs, obs]))


def test_fatrop_reaches_the_plan_of_ipopt():
    env = make_env("heavy")
    env.reset(seed=3)
    ipopt = NMPCPolicy(env, NMPCConfig(horizon=10))
    fatrop = NMPCPolicy(env, NMPCConfig(horizon=10, solver="fatrop"))
    for _ in range(4):
        action, _ = ipopt.predict(env.unwrapped.observe())
        applied = fatrop.solve()  # the same measurement and warm-start history
        assert fatrop.last_info["solver_success"]
        np.testing.assert_allclose(applied, ipopt.last_applied, rtol=1e-4, atol=5.0)
        env.step(action)


def test_hiding_the_disturbance_from_the_predictor_changes_the_plan_only_with_wind_and_current():
    for scenario, same in (("none", True), ("heavy", False)):
        env = make_env(scenario)
        env.reset(seed=4)
        knows = NMPCPolicy(env, NMPCConfig(horizon=10))
        blind = NMPCPolicy(env, NMPCConfig(horizon=10, know_disturbance=False))
        a = knows.solve()
        b = blind.solve()
        # Still air and water are what the blind predictor assumes: the same optimum there.
        assert np.allclose(a, b, rtol=1e-6, atol=1e-3) == same, (scenario, a, b)


def _interrupt_an_episode(handler, delays):
    """Run NMPC episodes under ``handler`` for SIGINT, each hit by one SIGINT after a delay.

    Returns, per delay, whether a KeyboardInterrupt ended the episode, and the solver failures.
    The delays spread the signal over the solve and the env step around it.
    """
    import signal
    import threading

    env = make_env("none")
    policy = NMPCPolicy(env)
    outcomes = []
    previous = signal.signal(signal.SIGINT, handler)
    try:
        for delay in delays:
            obs, _ = env.reset(seed=0)
            policy.reset()
            timer = threading.Timer(delay, signal.raise_signal, (signal.SIGINT,))
            timer.start()
            interrupted = False
            try:
                for _ in range(60):  # 48 s of calm water, well past the last delay
                    action, _ = policy.predict(obs)
                    obs, *_ = env.step(action)
            except KeyboardInterrupt:
                interrupted = True
            timer.join()
            outcomes.append((interrupted, policy.stats.failures))
    finally:
        signal.signal(signal.SIGINT, previous)
    return outcomes


DELAYS = [0.003 * k for k in range(1, 11)]


def test_ctrl_c_during_a_solve_interrupts_instead_of_falling_back():
    # CasADi's IPOPT interface swallows a KeyboardInterrupt raised in its callbacks and reports
    # a failed solve; the policy must not carry on with a perturbed episode. Python's own handler
    # is installed here, as an interactive session has it: a job started in the background
    # inherits SIGINT ignored.
    import signal

    assert _interrupt_an_episode(signal.default_int_handler, DELAYS) == [(True, 0)] * len(DELAYS)


def test_a_process_that_ignores_sigint_is_not_interrupted_by_a_solve():
    import signal

    assert _interrupt_an_episode(signal.SIG_IGN, DELAYS) == [(False, 0)] * len(DELAYS)


def _drifting_astern_of_the_berth(creep):
    """An NMPC at a vessel 2 m short of the berth drifting astern at 0.1 m/s, calm water."""
    from mooring_gym.berth import DEFAULT_PORT

    env = gym.make("InlineMooring-v0", scenario="none")
    x, y = DEFAULT_PORT.berth
    psi = DEFAULT_PORT.berth_heading
    state = [x - 2.0 * math.cos(psi), y - 2.0 * math.sin(psi), psi, -0.1, 0.0, 0.0]
    env.reset(seed=0, options={"state": state})
    policy = NMPCPolicy(env, NMPCConfig(horizon=10, creep=creep))
    applied = policy.solve()
    return policy.route, policy.last_info["reference"], applied


def test_nmpc_creep_setting_asks_a_vessel_drifting_astern_forward():
    route, ref_on, applied_on = _drifting_astern_of_the_berth("on")
    _, ref_off, applied_off = _drifting_astern_of_the_berth("off")
    d = route.length * (1.0 - ref_on[0, 4])
    assert 1.5 < d < 2.5
    # "off", eq. (14) as printed: u_d = min(u, ramp) = u, the reference recedes with the vessel.
    assert ref_off[0, 3] == pytest.approx(-0.1)
    assert np.all(np.diff(ref_off[:, 4]) < 0.0)
    # "on": u_d = min(max(u, 0.25), u_c cos(π/2 (L_d - d)/L_d)), the ramp by hand (u_c 2, L_d 60).
    assert ref_on[0, 3] == pytest.approx(2.0 * math.sin(math.pi * d / 120.0), rel=1e-9)
    assert np.all(np.diff(ref_on[:, 4]) > 0.0)
    # So the plan pushes ahead with "on" (azimuth thrust's surge component), not with "off".
    ahead_on = applied_on[0] * math.cos(applied_on[2])
    ahead_off = applied_off[0] * math.cos(applied_off[2])
    assert ahead_on > 0.0 and ahead_on > ahead_off + 1e3


def _build_tiny(args):
    """Compile a one-variable NLP's library in a fresh process (the test below)."""
    cache, _ = args
    os.environ["MOORING_GYM_CACHE"] = cache
    import casadi

    from baselines.controllers.nmpc import compiled_library

    x = casadi.SX.sym("x")
    solver = casadi.nlpsol("tiny", "ipopt", {"x": x, "f": (x - 1) ** 2}, {"print_time": False})
    return str(compiled_library(solver, "tiny"))


def test_processes_that_need_the_same_library_at_once_compile_it_once(tmp_path, monkeypatch):
    import multiprocessing
    import shutil

    gcc = shutil.which("gcc")
    if gcc is None:
        pytest.skip("no C compiler")
    # A compiler that records each call and takes a second, so that the two builds overlap.
    log = tmp_path / "calls.log"
    wrapper = tmp_path / "cc"
    wrapper.write_text(f'#!/bin/sh\necho call >> "{log}"\nsleep 1\nexec "{gcc}" "$@"\n')
    wrapper.chmod(0o700)
    monkeypatch.setenv("CC", str(wrapper))
    cache = str(tmp_path / "cache")
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        paths = pool.map(_build_tiny, [(cache, 0), (cache, 1)])
    assert paths[0] == paths[1] and os.path.exists(paths[0])
    assert log.read_text().count("call") == 1
