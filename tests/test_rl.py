"""Training (baselines.learning.train), the curriculum start, the beacon reward and the
comparison."""

import json
import math

import gymnasium as gym
import numpy as np
import pytest
from scipy.integrate import quad

import mooring_gym
from baselines.controllers.policies import make_policy
from baselines.learning.train import ALGORITHMS, env_options, load_hyperparams, train
from baselines.running.compare import compare, episode_metrics
from baselines.running.evaluate import evaluate
from baselines.running.protocol import EvalConfig
from mooring_gym import StartDistribution
from mooring_gym.berth import DEFAULT_PORT
from mooring_gym.path import Route

TINY = {
    "ppo": {"n_envs": 2, "n_steps": 64, "batch_size": 64, "n_epochs": 1},
    "recurrentppo": {"n_envs": 2, "n_steps": 64, "batch_size": 64, "n_epochs": 1},
    "sac": {"n_envs": 2, "learning_starts": 64, "batch_size": 32, "buffer_size": 2000},
    "td3": {"n_envs": 2, "learning_starts": 64, "batch_size": 32, "buffer_size": 2000},
    "tqc": {"n_envs": 2, "learning_starts": 64, "batch_size": 32, "buffer_size": 2000},
}
LSTM = {"recurrentppo": {"lstm_hidden_size": 8}}


@pytest.mark.parametrize(
    "algo",
    [pytest.param(a, marks=pytest.mark.slow) if a in ("sac", "tqc") else a for a in ALGORITHMS],
)
def test_training_a_few_hundred_steps_saves_a_loadable_model(tmp_path, algo):
    out = tmp_path / algo
    result = train(
        algo,
        out,
        total_timesteps=256,
        overrides={**TINY[algo], "policy_kwargs": {"net_arch": [16, 16], **LSTM.get(algo, {})}},
        eval_freq=128,
        eval_episodes=1,
        checkpoint_freq=128,
        progress_bar=False,
    )
    assert result["timesteps"] >= 256
    for name in ("model.zip", "normalization.json", "vecnormalize.pkl", "config.json"):
        assert (out / name).exists(), name
    assert (out / "best" / "best_model.zip").exists()
    assert (out / "best" / "normalization.json").exists()
    assert list((out / "checkpoints").glob(f"{algo}_*_steps.zip"))
    assert list((out / "tb").iterdir()), "no TensorBoard log"
    config = json.loads((out / "config.json").read_text())
    assert config["hyperparams"]["n_envs"] == 2 and config["algo"] == algo
    env = gym.make(mooring_gym.ENV_ID)
    policy = make_policy(f"{algo}:{out / 'model.zip'}", env)
    assert policy.normalize is not None  # the JSON statistics were found and applied
    obs, _ = env.reset(seed=0)
    action, _ = policy.predict(obs, deterministic=True)
    assert env.action_space.contains(np.asarray(action, dtype=np.float32))


def test_a_recurrent_policy_carries_its_lstm_state_through_the_evaluation(tmp_path):
    # RecurrentPPO through the evaluation's predict(obs, state, episode_start): the episode's
    # actions are those of SB3's own loop with the state fed back and reset at the start; an
    # action depends on the state (the same observation, a fresh state, another action).
    from sb3_contrib import RecurrentPPO

    out = tmp_path / "rppo"
    tiny = {**TINY["recurrentppo"], "policy_kwargs": {"net_arch": [16], "lstm_hidden_size": 8}}
    train("recurrentppo", out, total_timesteps=128, overrides=tiny, eval_freq=128,
          eval_episodes=1, checkpoint_freq=128, progress_bar=False)  # fmt: skip
    env = gym.make(mooring_gym.ENV_ID)
    policy = make_policy(f"recurrentppo:{out / 'model.zip'}", env)
    model = RecurrentPPO.load(str(out / "model.zip"), device="cpu")
    obs, _ = env.reset(seed=4)
    state, start, actions = None, np.ones(1, dtype=bool), []
    for _ in range(12):
        action, state = policy.predict(obs, state=state, episode_start=start)
        raw = policy.normalize(np.asarray(obs, dtype=np.float32))
        if not actions:
            first_state = state
        actions.append(action)
        start = np.zeros(1, dtype=bool)
        obs, *_ = env.step(action)
    by_hand, hand_state, start = [], None, np.ones(1, dtype=bool)
    obs, _ = env.reset(seed=4)
    for _ in range(12):
        normalised = policy.normalize(np.asarray(obs, dtype=np.float32))
        action, hand_state = model.predict(
            normalised, state=hand_state, episode_start=start, deterministic=True
        )
        by_hand.append(action)
        start = np.zeros(1, dtype=bool)
        obs, *_ = env.step(action)
    np.testing.assert_array_equal(np.array(actions), np.array(by_hand))
    fresh, _ = model.predict(raw, state=None, episode_start=np.ones(1, dtype=bool))
    carried, _ = model.predict(raw, state=state, episode_start=np.zeros(1, dtype=bool))
    assert not np.allclose(fresh, carried)
    assert first_state is not None and len(first_state) == 2  # (h, c) of the LSTM
    # The evaluation command runs it with its records (the engine feeds the state back).
    summary = evaluate(
        EvalConfig(policy=f"recurrentppo:{out / 'model.zip'}", scenarios=("none",), episodes=1),
        tmp_path / "eval", figures=False, quiet=True,
    )  # fmt: skip
    assert summary["scenarios"]["none"]["episodes"] == 1


def test_frame_stack_trains_on_the_last_k_observations_and_evaluates_on_the_same_history(tmp_path):
    # rl-zoo's frame_stack: k = 3 normalised observations, oldest first, zeros before the first.
    from stable_baselines3 import PPO

    out = tmp_path / "stacked"
    tiny = {**TINY["ppo"], "frame_stack": 3, "policy_kwargs": {"net_arch": [16]}}
    train("ppo", out, total_timesteps=128, overrides=tiny, eval_freq=128, eval_episodes=1,
          checkpoint_freq=128, progress_bar=False)  # fmt: skip
    assert json.loads((out / "config.json").read_text())["hyperparams"]["frame_stack"] == 3
    env = gym.make(mooring_gym.ENV_ID)
    policy = make_policy(f"ppo:{out / 'model.zip'}", env)
    model = PPO.load(str(out / "model.zip"), device="cpu")
    assert model.observation_space.shape == (84,) and policy.frame_stack == 3
    history, by_hand, actions = [np.zeros(28, np.float32)] * 2, [], []
    obs, _ = env.reset(seed=5)
    start = np.ones(1, dtype=bool)
    for _ in range(8):
        actions.append(policy.predict(obs, episode_start=start)[0])
        history.append(policy.normalize(np.asarray(obs, dtype=np.float32)))
        by_hand.append(model.predict(np.concatenate(history[-3:]), deterministic=True)[0])
        start = np.zeros(1, dtype=bool)
        obs, *_ = env.step(actions[-1])
    np.testing.assert_array_equal(np.array(actions), np.array(by_hand))
    # A new episode empties the history: its first action is that of [0, 0, o_0].
    obs, _ = env.reset(seed=6)
    first = policy.predict(obs, episode_start=np.ones(1, dtype=bool))[0]
    fresh = np.concatenate([np.zeros(56, np.float32), policy.normalize(obs.astype(np.float32))])
    np.testing.assert_array_equal(first, model.predict(fresh, deterministic=True)[0])
    with pytest.raises(ValueError, match="frame_stack must be a whole number"):
        train("ppo", tmp_path / "bad", total_timesteps=10, overrides={"frame_stack": 0},
              progress_bar=False)  # fmt: skip


def test_the_training_env_stacks_each_vessels_history_across_its_own_resets():
    # VecFrameStack over the batched env: at a vessel's truncation its terminal observation is
    # its last three, and its next observation starts a new stack (zeros, zeros, o_0).
    from baselines.learning.train import make_vec_env

    venv = make_vec_env(2, "none", {"max_duration": 4.0}, None, 0.99, 0, frame_stack=3)
    stacked = venv.reset()
    assert stacked.shape == (2, 84) and np.all(stacked[:, :56] == 0.0)
    seen = [stacked[:, 56:].copy()]
    for step in range(5):  # noqa: B007  (the step that truncates is checked below)
        stacked, _, dones, infos = venv.step(np.zeros((2, 3), dtype=np.float32))
        if dones.any():
            break
        seen.append(stacked[:, 56:].copy())
        np.testing.assert_array_equal(stacked[:, 28:56], seen[-2])
    assert dones.all() and step == 4  # 4 s at 0.8 s a step: the 5th step truncates
    for i in range(2):
        terminal = infos[i]["terminal_observation"]
        np.testing.assert_array_equal(terminal[:56], np.concatenate([seen[-2][i], seen[-1][i]]))
        assert np.all(stacked[i, :56] == 0.0) and not np.array_equal(stacked[i, 56:], terminal[56:])


def test_hyperparams_file_has_every_algorithm_and_rejects_unknown_entries(tmp_path):
    for algo in ALGORITHMS:
        params = load_hyperparams(algo)
        assert params["n_envs"] >= 1 and params["n_timesteps"] >= 1
        env_options(params.get("env_kwargs", {}))  # builds its StartDistribution
    with pytest.raises(ValueError, match="algo must be one of"):
        load_hyperparams("dqn")
    other = tmp_path / "h.yml"
    other.write_text("CartPole-v1:\n  n_timesteps: 10\n")
    with pytest.raises(ValueError, match="no entry for env 'InlineMooring-v0'"):
        load_hyperparams("ppo", other)
    other.write_text("InlineMooring-v0:\n  ppo: {n_envs: 2}\n")
    with pytest.raises(ValueError, match="one file per algorithm"):
        load_hyperparams("ppo", other)
    other.write_text("InlineMooring-v0:\n  n_envs: [2\n")
    with pytest.raises(ValueError, match="malformed YAML at line"):
        load_hyperparams("ppo", other)
    with pytest.raises(ValueError, match="unknown key"):
        env_options({"start": {"along": 3.0}})
    with pytest.raises(ValueError, match="scenario must be one of"):
        train("ppo", tmp_path / "x", scenario="storm", total_timesteps=10, progress_bar=False)


def _arc_length(route, s):
    def speed(t):
        _, _, dx, dy, _, _ = route.evaluate(t)
        return math.hypot(dx, dy)

    return quad(speed, 0.0, s, limit=200, points=[0.25, 0.5, 0.75])[0]


def test_parameter_at_inverts_an_independent_arc_length_integral():
    route = Route(DEFAULT_PORT.waypoints)
    for s in (0.0, 0.1, 0.37, 0.5, 0.83, 1.0):
        arc = _arc_length(route, s)
        assert route.parameter_at(arc) == pytest.approx(s, abs=1e-5)
    assert route.parameter_at(route.arc_length + 50.0) == 1.0
    batch = route.parameter_at(np.array([0.0, 100.0, 300.0]))
    assert batch.shape == (3,) and batch[0] == 0.0


def test_curriculum_start_from_the_berth_lies_within_along_track_of_the_route_end():
    along = 120.0
    start = StartDistribution(along_track=along, cross_track=0.0, heading=0.0, from_berth=True)
    env = gym.make(mooring_gym.ENV_ID, start=start)
    route = env.unwrapped.task.route
    remaining = []
    for seed in range(40):
        env.reset(seed=seed)
        x, y = env.unwrapped.physical_state[:2]
        s = route.closest_point_global(x, y)
        remaining.append(route.arc_length - _arc_length(route, s))
    remaining = np.array(remaining)
    assert remaining.min() >= -1e-3 and remaining.max() <= along + 1e-3
    assert remaining.max() - remaining.min() > 0.5 * along  # spread over the interval
    with pytest.raises(ValueError, match="from_berth"):
        StartDistribution(from_berth="yes")


def test_berth_beacon_and_arrival_terms():
    env = gym.make(mooring_gym.ENV_ID)
    w = env.unwrapped.task.reward_weights
    bx, by = DEFAULT_PORT.berth
    psi = DEFAULT_PORT.berth_heading
    # 30 m short of the berth along the quay heading, at rest: the cone gives w (1 - 30 / R).
    state = [bx - 30.0 * math.cos(psi), by - 30.0 * math.sin(psi), psi, 0.0, 0.0, 0.0]
    env.reset(seed=0, options={"state": state})
    _, _, _, _, info = env.step(np.zeros(3))
    x, y = info["state"]["x"], info["state"]["y"]
    expected = w.berth * (1.0 - math.hypot(x - bx, y - by) / w.berth_radius)
    assert info["reward_terms"]["berth"] == pytest.approx(expected, rel=1e-12)
    assert info["reward_terms"]["arrival"] == 0.0
    # At the berth and at rest: arrival on the first step, paid once.
    env.reset(seed=0, options={"state": [bx, by, psi, 0.0, 0.0, 0.0]})
    _, _, _, _, info = env.step(np.zeros(3))
    assert info["phase"] == "hold"
    assert info["reward_terms"]["arrival"] == w.arrival
    assert info["reward_terms"]["berth"] == pytest.approx(w.berth, rel=1e-9)
    _, _, _, _, info = env.step(np.zeros(3))
    assert info["reward_terms"]["arrival"] == 0.0


def test_episode_metrics_on_a_hand_made_trajectory():
    n = 5
    traj = {
        "azimuth_force_N": np.full(n, 7.0e5),
        "bow_force_N": np.array([0.0, 1.5e5, 1.5e5, -1.5e5, 0.0]),
        "azimuth_angle_rad": np.array([0.0, 0.2, 0.2, math.pi - 0.1, -math.pi + 0.1]),
        "phase": np.array(["approach", "approach", "hold", "hold", "hold"]),
        "u_mps": np.array([0.0, 1.0, 3.0, -2.0, 0.5]),
        "v_mps": np.array([0.0, 0.0, 4.0, 0.0, -0.5]),
    }
    m = episode_metrics(traj, "paper")
    assert m["peak_speed_mps"] == 5.0  # |(3, 4)|: over ground, any direction
    # Impulse: 0.7 MN each step, plus 0.15 MN in three steps, 0.8 s per step.
    assert m["thrust_impulse_MNs"] == pytest.approx((5 * 0.7 + 3 * 0.15) * 0.8)
    assert m["thrust_impulse_to_berth_MNs"] == pytest.approx((3 * 0.7 + 2 * 0.15) * 0.8)
    # Changes from the zero start: F_T 1, 0, 0, 0, 0; F_B 0, 1, 0, 2, 1; α (wrapped) / π.
    d_alpha = np.array([0.0, 0.2, 0.0, math.pi - 0.3, 0.2]) / math.pi
    expected = (np.array([1, 0, 0, 0, 0]) + np.array([0, 1, 0, 2, 1]) + d_alpha) / 3.0
    assert m["input_change"] == pytest.approx(expected.mean())


def test_comparison_writes_one_report_from_evaluation_folders(tmp_path):
    cfg = dict(scenarios=("none",), episodes=1, seed=3)
    evaluate(EvalConfig(policy="pd", **cfg), tmp_path / "pd", figures=False, quiet=True)
    rows = compare(
        tmp_path / "cmp",
        agents=["rand=random"],
        runs=[tmp_path / "pd"],
        scenarios=("none",),
        episodes=1,
        seed=3,
    )
    assert [(r["agent"], r["scenario"]) for r in rows] == [("pd", "none"), ("rand", "none")]
    pd = rows[0]
    assert pd["success_rate"] == 1.0 and pd["arrived"] == 1 and pd["time_to_berth_s"] > 0
    summary = json.loads((tmp_path / "pd" / "summary.json").read_text())["scenarios"]["none"]
    assert pd["mean_abs_cte_m"] == pytest.approx(summary["mean_cte_m"])
    for name in ("report.md", "comparison.json", "comparison.csv", "trajectories.png"):
        assert (tmp_path / "cmp" / name).stat().st_size > 0, name
    report = (tmp_path / "cmp" / "report.md").read_text()
    assert "| pd | 1 | 1.00 |" in report and "| rand | 1 | 0.00 |" in report
    assert {r["actuators"] for r in rows} == {"paper"}
    with pytest.raises(ValueError, match="not an evaluation folder"):
        compare(tmp_path / "c2", runs=[tmp_path])
    # Another actuator preset reaches the agents' evaluations and is reported per row.
    weak = compare(
        tmp_path / "c3",
        agents=["pd"],
        scenarios=("none",),
        episodes=1,
        actuators="realistic",
        figures=False,
    )
    config = json.loads((tmp_path / "c3" / "pd" / "summary.json").read_text())["config"]
    assert config["actuators"] == "realistic" and weak[0]["actuators"] == "realistic"


def test_train_command_line_with_overrides(tmp_path):
    from baselines.learning.train import main

    out = tmp_path / "cli"
    result = main(
        [
            "--algo",
            "ppo",
            "--total-timesteps",
            "128",
            "--set",
            "n_envs=2",
            "--set",
            "n_steps=64",
            "--set",
            "batch_size=64",
            "--set",
            "policy_kwargs={net_arch: [8]}",
            "--eval-freq",
            "1000000",
            "--no-progress",
            "--out",
            str(out),
        ]
    )
    assert result["hyperparams"]["policy_kwargs"] == {"net_arch": [8]}
    assert "--set 'policy_kwargs={net_arch: [8]}'" in result["command"]  # quoted, repeatable
    assert json.loads((out / "training.json").read_text())["timesteps"] == result["timesteps"]
    with pytest.raises(SystemExit):
        main(["--set", "no-equals-sign", "--out", str(tmp_path / "bad")])


@pytest.mark.parametrize(
    ("model", "scenario", "seed"),
    [("ppo_none", "none", 0), ("ppo_heavy", "heavy", 0), ("ppo_heavy_profile", "mild", 0)],
)
def test_shipped_ppo_models_moor_from_the_protocol_start(model, scenario, seed):
    from pathlib import Path

    from baselines.running.protocol import run_episode

    path = Path(__file__).resolve().parents[1] / "examples" / "models" / f"{model}.zip"
    config = EvalConfig(policy=f"ppo:{path}", scenarios=(scenario,))
    env = gym.make(mooring_gym.ENV_ID, **config.env_kwargs(scenario))
    policy = make_policy(config.policy, env)
    assert policy.normalize is not None  # <model>_normalization.json was found
    record, rows = run_episode(env, policy, seed)
    assert record["outcome"] == "moored"
    assert record["hold_checks_passed"] == 75
    assert len(rows) == record["steps"]


def test_the_world_flags_of_training_merge_into_env_kwargs_and_are_recorded(tmp_path, capsys):
    from baselines.learning.train import load_hyperparams, main, plan_training
    from baselines.running.protocol import APPROACH_START
    from mooring_gym.plant import PlantModel, resolve_plant

    # Each flag becomes the env's option; randomisation goes into the plant, start by name;
    # a flag wins over the packaged hyperparameters' env_kwargs (their curriculum start), with
    # a line that says so.
    plan = plan_training(
        "ppo",
        tmp_path / "plan",
        world={"plant": "realistic", "sensors": "rtk", "start": "approach", "gusts": None},
    )
    assert plan.env_kwargs["plant"] == "realistic" and plan.env_kwargs["sensors"] == "rtk"
    assert plan.env_kwargs["start"] == APPROACH_START and "gusts" not in plan.env_kwargs
    assert plan.world == {"plant": "realistic", "sensors": "rtk", "start": "approach"}
    assert (
        "--start approach replaces the hyperparameters' env_kwargs start" in capsys.readouterr().err
    )
    kept = plan_training("ppo", tmp_path / "k", world={"plant": "realistic"})
    assert kept.env_kwargs["start"] == load_hyperparams("ppo")["env_kwargs"]["start"]
    drawn = plan_training("ppo", tmp_path / "r", world={"randomisation": "standard"})
    assert isinstance(drawn.env_kwargs["plant"], PlantModel)
    assert drawn.env_kwargs["plant"].randomisation != PlantModel().randomisation
    # The draws apply to the file's plant where no --plant is given.
    realistic_file = {"env_kwargs": {"plant": "realistic"}}
    on_file = plan_training(
        "ppo", tmp_path / "f", overrides=realistic_file, world={"randomisation": "standard"}
    )
    assert on_file.env_kwargs["plant"] == resolve_plant("realistic").replace(
        randomisation="standard"
    )
    with pytest.raises(ValueError, match="start must be one of"):
        plan_training("ppo", tmp_path / "s", world={"start": "somewhere"})
    # On the command line: recorded in config.json and training.json, and a wrong flag value
    # is argparse's one-line error.
    out = tmp_path / "cli"
    result = main(
        ["--algo", "ppo", "--total-timesteps", "64", "--set", "n_envs=1", "--set", "n_steps=64",
         "--set", "batch_size=64", "--set", "policy_kwargs={net_arch: [8]}",
         "--eval-freq", "1000000", "--no-progress", "--out", str(out),
         "--plant", "realistic", "--sensors", "rtk"]
    )  # fmt: skip
    assert result["world"] == {"plant": "realistic", "sensors": "rtk"}
    assert json.loads((out / "config.json").read_text())["world"] == result["world"]
    with pytest.raises(SystemExit):
        main(["--plant", "storm", "--out", str(tmp_path / "bad")])
