"""The NMPC-distilled policy: its network and file, the fit, and DAgger on a tiny budget."""

import itertools
import json
import math
import zipfile

import gymnasium as gym
import numpy as np
import pytest

import mooring_gym
from baselines.common import cli
from baselines.controllers.distilled_policy import FIELDS, DistilledPolicy
from baselines.running.protocol import EvalConfig

SIZE = len(FIELDS)


def _random_policy(rng, hidden=(5, 4)):
    widths = [SIZE, *hidden, 4]
    weights = [rng.normal(0, 0.5, (b, a)) for a, b in itertools.pairwise(widths)]
    biases = [rng.normal(0, 0.1, b) for b in widths[1:]]
    return DistilledPolicy(rng.normal(0, 1, SIZE), rng.uniform(0.5, 2, SIZE), weights, biases)


def test_the_network_is_the_documented_formula_and_its_file_holds_no_pickle(tmp_path):
    rng = np.random.default_rng(0)
    policy = _random_policy(rng)
    obs = rng.normal(0, 3, SIZE)
    # The formula by hand, one unit at a time: ReLU layers, then the forces clipped to [-1, 1]
    # and atan2(s, c)/π.
    x = [(obs[i] - policy.mean[i]) / policy.std[i] for i in range(SIZE)]
    for k, (w, b) in enumerate(zip(policy.weights, policy.biases, strict=True)):
        z = [sum(w[j, i] * x[i] for i in range(len(x))) + b[j] for j in range(len(b))]
        x = z if k == 2 else [max(v, 0.0) for v in z]
    x = [min(max(x[0], -1.0), 1.0), min(max(x[1], -1.0), 1.0), math.atan2(x[3], x[2]) / math.pi]
    action, state = policy.predict(obs)
    assert state is None and action.shape == (3,) and action.dtype == np.float32
    np.testing.assert_allclose(action, x, rtol=1e-6)
    batch, _ = policy.predict(np.stack([obs, obs]))
    assert batch.shape == (2, 3)
    path = policy.save(tmp_path / "policy.npz")
    with zipfile.ZipFile(path) as archive:  # plain arrays only: every member is a .npy
        assert all(name.endswith(".npy") for name in archive.namelist())
    with np.load(path, allow_pickle=False) as data:
        assert list(data["fields"]) == list(FIELDS)
    np.testing.assert_array_equal(DistilledPolicy.load(path).predict(obs)[0], action)


def test_the_near_berth_features_are_symlog_of_their_fields_by_hand(tmp_path):
    from baselines.controllers.distilled_policy import NEAR_BERTH_FEATURES

    rng = np.random.default_rng(3)
    features = [("remaining_distance", 1.0), ("surge", 0.1)]
    widths = [SIZE + 2, 5, 4]
    weights = [rng.normal(0, 0.5, (b, a)) for a, b in itertools.pairwise(widths)]
    biases = [rng.normal(0, 0.1, b) for b in widths[1:]]
    mean, std = rng.normal(0, 1, SIZE + 2), rng.uniform(0.5, 2, SIZE + 2)
    policy = DistilledPolicy(mean, std, weights, biases, features)
    obs = rng.normal(0, 3, SIZE)
    names = list(FIELDS)
    d, u = obs[names.index("remaining_distance")], obs[names.index("surge")]
    # symlog by hand: sign(x) ln(1 + |x|/s), appended after the 28 fields.
    raw = [
        *obs,
        math.copysign(math.log(1 + abs(d) / 1.0), d),
        math.copysign(math.log(1 + abs(u) / 0.1), u),
    ]
    x = [(raw[i] - mean[i]) / std[i] for i in range(SIZE + 2)]
    hidden = [max(sum(weights[0][j, i] * x[i] for i in range(SIZE + 2)) + biases[0][j], 0.0)
              for j in range(5)]  # fmt: skip
    out = [sum(weights[1][j, i] * hidden[i] for i in range(5)) + biases[1][j] for j in range(4)]
    np.testing.assert_allclose(policy.outputs(obs[None])[0], out, rtol=1e-9)
    # The features travel with the file.
    again = DistilledPolicy.load(policy.save(tmp_path / "features.npz"))
    assert again.features == tuple(features)
    np.testing.assert_array_equal(again.predict(obs)[0], policy.predict(obs)[0])
    # Scales from the arrival criterion: 1 m, 0.1 m/s, and 1 m over half the 55 m hull.
    scales = dict(NEAR_BERTH_FEATURES)
    assert scales["remaining_distance"] == 1.0 and scales["surge"] == 0.1
    assert scales["heading_error"] == pytest.approx(1.0 / 27.5)
    with pytest.raises(ValueError, match="unknown fields"):
        DistilledPolicy(mean, std, weights, biases, [("draught", 1.0), ("surge", 0.1)])
    with pytest.raises(ValueError, match="scale"):
        DistilledPolicy(mean, std, weights, biases, [("surge", 0.0), ("sway", 0.1)])


def test_a_file_of_the_previous_format_without_features_still_loads(tmp_path):
    rng = np.random.default_rng(4)
    policy = _random_policy(rng)
    data = policy.arrays()
    del data["feature_fields"], data["feature_scales"]
    data["format"] = np.array("mooring-gym distilled policy v2")
    np.savez(tmp_path / "v2.npz", allow_pickle=False, **data)
    old = DistilledPolicy.load(tmp_path / "v2.npz")
    assert old.features == ()
    obs = rng.normal(0, 3, SIZE)
    np.testing.assert_array_equal(old.predict(obs)[0], policy.predict(obs)[0])


def test_bad_networks_and_files_are_refused(tmp_path):
    rng = np.random.default_rng(1)
    good = _random_policy(rng)
    with pytest.raises(ValueError, match="does not follow"):
        DistilledPolicy(good.mean, good.std, [np.zeros((4, SIZE + 1))], [np.zeros(4)])
    with pytest.raises(ValueError, match="not 4"):
        DistilledPolicy(good.mean, good.std, [np.zeros((3, SIZE))], [np.zeros(3)])
    data = good.arrays()
    del data["format"]  # a file of the first format (forces through tanh) is not misread
    with pytest.raises(ValueError, match="format"):
        DistilledPolicy.from_arrays(data)
    data = good.arrays()
    data["fields"] = data["fields"][::-1]
    with pytest.raises(ValueError, match="observation fields"):
        DistilledPolicy.from_arrays(data)
    (tmp_path / "text.npz").write_text("not an archive")
    with pytest.raises(ValueError, match=r"not an \.npz archive"):
        DistilledPolicy.load(tmp_path / "text.npz")
    with pytest.raises(ValueError, match="observation must have shape"):
        good.predict(np.zeros(5))


def test_the_fit_reduces_the_imitation_loss_on_a_known_target():
    pytest.importorskip("torch")
    from baselines.learning.distill import fit, imitation_loss

    rng = np.random.default_rng(2)
    obs = rng.normal(0, 1, (2000, SIZE)) * rng.uniform(0.1, 50, SIZE)
    target = np.tanh(obs[:, :3] / obs[:, :3].std(axis=0))  # a smooth map of three fields
    # An azimuth command that crosses ±180°: α/π jumps from 1 to -1 where the angle does not.
    angle = 0.9 + 0.3 * target[:, 2]
    target[:, 2] = (angle + 1.0) % 2.0 - 1.0
    policy, losses = fit(obs, target, (32, 32), 15, 128, 3e-3, seed=0)
    assert losses[-1] < 0.2 * losses[0]
    # The fitted angle is right across the jump: its error on the circle is small.
    fitted = policy.forward(obs)[:, 2]
    on_circle = np.abs((fitted - target[:, 2] + 1.0) % 2.0 - 1.0)
    assert np.median(on_circle) < 0.05 and (np.abs(target[:, 2]) > 0.95).any()
    assert imitation_loss(policy, obs, target) == pytest.approx(losses[-1], rel=0.5)
    again, losses_again = fit(obs, target, (32, 32), 15, 128, 3e-3, seed=0)
    assert losses_again == losses  # a fixed seed repeats the fit
    np.testing.assert_array_equal(again.weights[0], policy.weights[0])
    # Annealed to zero, the step size ends the fit at its lowest loss, not on a noisy last step.
    _, cosine = fit(obs, target, (32, 32), 15, 128, 3e-3, seed=0, lr_schedule="cosine")
    assert cosine != losses and cosine[-1] < 0.2 * cosine[0]
    assert cosine[-1] <= 1.02 * min(cosine)


def test_the_features_resolve_the_last_metre_that_the_observation_alone_does_not():
    pytest.importorskip("torch")
    from baselines.controllers.distilled_policy import NEAR_BERTH_FEATURES
    from baselines.learning.distill import fit

    rng = np.random.default_rng(5)
    obs = rng.normal(0, 1, (3000, SIZE))
    d = np.where(rng.random(3000) < 0.3, rng.uniform(0, 3, 3000), rng.uniform(0, 1000, 3000))
    obs[:, list(FIELDS).index("remaining_distance")] = d
    # A thrust that changes sign at 1 m, as the NMPC's does where it stops at the berth.
    labels = np.column_stack([np.tanh(d - 1.0), np.zeros(3000), np.zeros(3000)])
    near = d < 3.0
    rms = {}  # of the thrust within 3 m
    for name, features in (("none", ()), ("near-berth", NEAR_BERTH_FEATURES)):
        policy, _ = fit(obs, labels, (32, 32), 60, 128, 3e-3, seed=0, features=features)
        thrust = policy.forward(obs[near])[:, 0]
        rms[name] = float(np.sqrt(np.mean((thrust - labels[near, 0]) ** 2)))
    assert rms["near-berth"] < 0.5 * rms["none"], rms


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"iterations": 0}, "iterations"),
        ({"beta": 1.5}, "beta"),
        ({"beta": math.nan}, "beta"),
        ({"hidden": ()}, "hidden"),
        ({"learning_rate": 0.0}, "learning_rate"),
        ({"features": "all"}, "features"),
        ({"lr_schedule": "linear"}, "lr_schedule"),
        ({"action_noise": -0.1}, "action_noise"),
        ({"action_noise": math.nan}, "action_noise"),
        ({"action_noise_time_constant": math.inf}, "action_noise_time_constant"),
        ({"world": EvalConfig(policy="pd")}, "world.policy"),
    ],
)
def test_bad_distillation_options_are_refused(options, message):
    from baselines.learning.distill import DistillConfig

    with pytest.raises(ValueError, match=message):
        DistillConfig(**options)


@pytest.mark.slow
def test_dagger_on_a_tiny_budget_labels_what_the_learner_visits_and_resumes(tmp_path, capsys):
    pytest.importorskip("torch")
    from baselines.controllers.nmpc import NMPCPolicy
    from baselines.learning.distill import main

    out = tmp_path / "dagger"
    common = ["--out", str(out), "--episodes", "1", "--scenarios", "mild", "--epochs", "8",
              "--hidden", "32", "32"]  # fmt: skip
    first = main([*common, "--iterations", "1"])
    assert [r["driver"] for r in first] == ["nmpc"]
    # A second run into the folder is refused; --resume with more iterations extends it.
    with pytest.raises(SystemExit):
        main([*common, "--iterations", "2"])
    assert "--overwrite" in capsys.readouterr().err
    history = main([*common, "--iterations", "2", "--resume", "--epochs", "9"])
    assert "resuming" in capsys.readouterr().err
    assert [r["iteration"] for r in history] == [0, 1]
    bc, dagger = history
    # The dataset grew by exactly the states the learner visited.
    assert dagger["dataset_states"] == bc["dataset_states"] + dagger["states_added"]
    with np.load(out / "dataset.npz", allow_pickle=False) as data:
        d = {k: data[k] for k in data.files}
    assert len(d["labels"]) == dagger["dataset_states"]
    new = d["iteration"] == 1
    assert new.sum() == dagger["states_added"]
    # In behaviour cloning the NMPC drove: applied = label; in DAgger the learner did.
    np.testing.assert_array_equal(d["applied"][~new], d["labels"][~new])
    assert not np.array_equal(d["applied"][new], d["labels"][new])
    # The labels are NMPCPolicy.predict on the visited states: replay the learner's actions in
    # a fresh env with a fresh NMPC (the episode's seed: 1000 + 10000 × 1).
    config = json.loads((out / "config.json").read_text())
    assert config["world"]["seed"] == 1000
    env = gym.make(mooring_gym.ENV_ID, **EvalConfig(scenarios=("mild",)).env_kwargs("mild"))
    nmpc = NMPCPolicy(env)
    obs, _ = env.reset(seed=11000)
    for obs_saved, label, action in zip(d["observations"][new], d["labels"][new],
                                        d["applied"][new], strict=True):  # fmt: skip
        np.testing.assert_array_equal(obs.astype(np.float32), obs_saved)
        np.testing.assert_allclose(nmpc.predict(obs)[0], label, atol=1e-6)
        obs, _, terminated, truncated, _ = env.step(action)
    assert terminated or truncated
    assert [r["fit"]["epochs"] for r in history] == [8, 9]
    # The fit changed on resuming: the data of iteration 0 were refitted before the learner drove.
    assert bc["refit"]["fit"]["epochs"] == 9 and len(bc["refit"]["fit_losses"]) == 9
    assert bc["refit"]["loss_after_fit"] < bc["refit"]["fit_losses"][0]
    # Each fit lowers the imitation loss.
    for record in history:
        assert record["fit_losses"][-1] < record["fit_losses"][0]
    assert (out / "policies" / "iteration_1.npz").is_file()
    DistilledPolicy.load(out / "policy.npz")
    # A record written before an option existed is read as what the fit did then (lr_schedule:
    # constant), so resuming with the same options does not refit.
    records = json.loads((out / "iterations.json").read_text())
    for record in records:
        del record["fit"]["lr_schedule"]
    (out / "iterations.json").write_text(json.dumps(records))
    # A later iteration may drive elsewhere and with DART noise; each records its collection.
    more = ["--scenarios", "none", "--start", "approach", "--action-noise", "0.01",
            "--action-noise-time-constant", "5"]  # fmt: skip
    history = main(["--out", str(out), "--episodes", "1", *more, "--epochs", "9",
                    "--hidden", "32", "32", "--iterations", "3", "--resume"])  # fmt: skip
    assert [r["collection"] for r in history] == [
        {"scenarios": ["mild"], "episodes": 1, "start": "paper", "action_noise": 0.0,
         "action_noise_time_constant": 10.0},
    ] * 2 + [
        {"scenarios": ["none"], "episodes": 1, "start": "approach", "action_noise": 0.01,
         "action_noise_time_constant": 5.0},
    ]  # fmt: skip
    assert "refit" not in history[1]  # the fit's options did not change
    with np.load(out / "dataset.npz", allow_pickle=False) as data:
        third = data["iteration"] == 2
        assert third.sum() == history[2]["states_added"]
        assert set(data["scenario"][third]) == {"none"}
        assert set(data["scenario"][~third]) == {"mild"}


def test_resume_refuses_a_run_of_other_options(tmp_path):
    pytest.importorskip("torch")
    from baselines.learning.distill import DistillConfig, _check_resumable

    (tmp_path / "config.json").write_text(json.dumps(DistillConfig(epochs=3).as_dict()))
    _check_resumable(tmp_path, DistillConfig(epochs=9, iterations=9))  # the fit may change
    with pytest.raises(cli.UsageError, match="another beta"):
        _check_resumable(tmp_path, DistillConfig(beta=0.5))
    # Which episodes later iterations drive, and their noise, may change.
    elsewhere = EvalConfig(seed=1000, episodes=3, scenarios=("heavy",))
    _check_resumable(tmp_path, DistillConfig(world=elsewhere, action_noise=0.02))
    with pytest.raises(cli.UsageError, match="another world"):
        _check_resumable(tmp_path, DistillConfig(world=EvalConfig(seed=7, episodes=10)))
    other_world = EvalConfig(seed=1000, episodes=10, plant="realistic")
    with pytest.raises(cli.UsageError, match="another world"):
        _check_resumable(tmp_path, DistillConfig(world=other_world))


@pytest.mark.slow
def test_the_dart_noise_is_the_gauss_markov_process_it_is_configured_as():
    """The applied action minus the NMPC's (which drives) is noise of σ and e^(−Δt/τ) at lag 1."""
    from baselines.learning.distill import LabelJob, label_episode
    from mooring_gym.task import CONTROL_DT

    sigma, tau, dt = 0.01, 5.0, CONTROL_DT
    world = EvalConfig(policy="nmpc", seed=1000, episodes=1)
    job = LabelJob(world, "mild", 0, 0, 4242, 1.0, None, sigma, tau)
    result = label_episode(job)
    noise = (result.applied.astype(np.float64) - result.labels).T  # (3, steps)
    assert noise.shape[1] > 300
    inside = np.abs(result.applied.T) < 1.0  # not clipped to the action's bounds
    assert inside.mean() > 0.95
    for component, keep in zip(noise, inside, strict=True):
        x = component[keep]
        assert abs(x.std() / sigma - 1.0) < 0.25
    lag1 = [np.corrcoef(c[:-1], c[1:])[0, 1] for c in noise]
    np.testing.assert_allclose(np.mean(lag1), math.exp(-dt / tau), atol=0.1)
    # The same job draws the same noise; without noise the NMPC's action is applied as it is.
    np.testing.assert_array_equal(label_episode(job).applied, result.applied)
    quiet = label_episode(job._replace(action_noise=0.0))
    np.testing.assert_array_equal(quiet.applied, quiet.labels)


def test_a_student_of_the_estimate_observation_reads_all_forty_fields(tmp_path):
    # distill --observation estimate: the dataset holds the 40 fields the env observed, the
    # learner reads them (its file names them), acts on such an env and refuses the 28 alone.
    pytest.importorskip("torch")
    from baselines.learning.distill import main

    out = tmp_path / "estimate"
    main(["--out", str(out), "--episodes", "1", "--scenarios", "none", "--start", "approach",
          "--sensors", "rtk", "--observation", "estimate", "--epochs", "3", "--hidden", "16",
          "--iterations", "1"])  # fmt: skip
    with np.load(out / "dataset.npz", allow_pickle=False) as data:
        assert data["observations"].shape[1] == 40
    policy = DistilledPolicy.load(out / "policy.npz")
    assert policy.observation_size == 40
    env = gym.make(mooring_gym.ENV_ID, observation="estimate", sensors="rtk")
    obs, _ = env.reset(seed=0)
    assert env.action_space.contains(policy.predict(obs)[0])
    with pytest.raises(ValueError, match=r"shape \(40,\).*observation='estimate'"):
        policy.predict(obs[:28])


def test_a_student_of_a_distilled_teacher_is_labelled_by_that_teacher(tmp_path):
    # --teacher distilled:PATH: the labels are the teacher's predict on the stored observations.
    pytest.importorskip("torch")
    from baselines.learning.distill import main

    teacher = _random_policy(np.random.default_rng(3), (16,))
    teacher.save(tmp_path / "teacher.npz")
    out = tmp_path / "student"
    main(["--out", str(out), "--episodes", "1", "--scenarios", "none", "--start", "approach",
          "--teacher", f"distilled:{tmp_path / 'teacher.npz'}", "--epochs", "3",
          "--hidden", "16", "--iterations", "1"])  # fmt: skip
    with np.load(out / "dataset.npz", allow_pickle=False) as data:
        labels = teacher.predict(data["observations"])[0]
        np.testing.assert_allclose(data["labels"], labels, atol=1e-6)
    assert json.loads((out / "config.json").read_text())["world"]["policy"].startswith("distilled:")
    with pytest.raises(SystemExit):
        main(["--out", str(tmp_path / "bad"), "--teacher", "pd", "--iterations", "1"])
