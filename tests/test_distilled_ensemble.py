"""An ensemble of distilled policies: the members' mean, its file, and its command line."""

import itertools
import json
import math
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import mooring_gym
from baselines.controllers.distilled_policy import (
    FIELDS,
    NEAR_BERTH_FEATURES,
    DistilledEnsemble,
    DistilledPolicy,
    load_distilled,
)
from baselines.controllers.policies import check_policy_spec, make_policy
from baselines.learning.distilled_ensemble import main

SIZE = len(FIELDS)


def _member(rng, hidden=(6, 5), features=NEAR_BERTH_FEATURES):
    widths = [SIZE + len(features), *hidden, 4]
    weights = [rng.normal(0, 0.5, (b, a)) for a, b in itertools.pairwise(widths)]
    biases = [rng.normal(0, 0.1, b) for b in widths[1:]]
    mean, std = rng.normal(0, 1, widths[0]), rng.uniform(0.5, 2, widths[0])
    return DistilledPolicy(mean, std, weights, biases, features)


def _constant(forces, angle):
    """A member whose outputs are (F_T, F_B, cos θ, sin θ) whatever it observes."""
    weights = [np.zeros((4, SIZE))]
    biases = [np.array([forces[0], forces[1], math.cos(angle), math.sin(angle)])]
    return DistilledPolicy(np.zeros(SIZE), np.ones(SIZE), weights, biases)


def test_the_outputs_are_the_members_outputs_averaged():
    rng = np.random.default_rng(0)
    members = [_member(rng) for _ in range(3)]
    ensemble = DistilledEnsemble(members)
    obs = rng.normal(0, 3, (64, SIZE))
    # Each member on its own (its network is checked against its formula in test_distill.py).
    expected = sum(m.outputs(obs) for m in members) / 3
    np.testing.assert_allclose(ensemble.outputs(obs), expected, rtol=1e-5, atol=1e-6)
    action, state = ensemble.predict(obs[0])
    assert state is None and action.shape == (3,) and action.dtype == np.float32
    assert ensemble.predict(obs)[0].shape == (64, 3)


def test_the_forces_average_and_the_azimuth_command_is_the_circular_mean():
    # Two commands 20° apart across ±180° (where the NMPC turns the pod to brake): their mean is
    # 180°, not the 0° of averaging α/π; the forces are the plain means.
    ensemble = DistilledEnsemble(
        [_constant((0.2, -0.4), math.radians(170.0)), _constant((0.6, 0.0), math.radians(-170.0))]
    )
    action, _ = ensemble.predict(np.zeros(SIZE))
    np.testing.assert_allclose(action[:2], [0.4, -0.2], atol=1e-6)
    assert abs(abs(action[2]) - 1.0) < 1e-6  # ±π / π
    # Three members at 10°, 20° and 60°: the direction of the summed unit vectors.
    angles = [math.radians(a) for a in (10.0, 20.0, 60.0)]
    ensemble = DistilledEnsemble([_constant((0.0, 0.0), a) for a in angles])
    bearing = math.atan2(sum(map(math.sin, angles)), sum(map(math.cos, angles)))
    assert ensemble.predict(np.zeros(SIZE))[0][2] == pytest.approx(bearing / math.pi, abs=1e-6)


def test_the_file_holds_the_members_unchanged_and_no_pickle(tmp_path):
    rng = np.random.default_rng(1)
    members = [_member(rng) for _ in range(2)]
    path = DistilledEnsemble(members, ["a/policy.npz", "b/policy.npz"]).save(tmp_path / "e.npz")
    with zipfile.ZipFile(path) as archive:
        assert all(name.endswith(".npy") for name in archive.namelist())
    loaded = load_distilled(path)
    assert isinstance(loaded, DistilledEnsemble)
    assert loaded.sources == ("a/policy.npz", "b/policy.npz")
    for original, member in zip(members, loaded.members, strict=True):
        stored = member.weights + member.biases
        for a, b in zip(original.weights + original.biases, stored, strict=True):
            np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(original.mean, member.mean)
        assert member.features == original.features
    obs = rng.normal(0, 3, (8, SIZE))
    np.testing.assert_array_equal(loaded.forward(obs), DistilledEnsemble(members).forward(obs))
    # One member's file still loads as one member.
    single = members[0].save(tmp_path / "one.npz")
    assert isinstance(load_distilled(single), DistilledPolicy)


def test_members_that_do_not_stack_are_refused():
    rng = np.random.default_rng(2)
    with pytest.raises(ValueError, match="2 or more members"):
        DistilledEnsemble([_member(rng)])
    with pytest.raises(ValueError, match="other features"):
        DistilledEnsemble([_member(rng), _member(rng, features=())])
    with pytest.raises(ValueError, match="--hidden"):
        DistilledEnsemble([_member(rng), _member(rng, hidden=(6, 6))])
    data = DistilledEnsemble([_member(rng), _member(rng)]).arrays()
    data["format"] = np.array("mooring-gym distilled policy v3")
    with pytest.raises(ValueError, match="format"):
        DistilledEnsemble.from_arrays(data)


def _run(folder, policy, finished=1, planned=1):
    """A baselines.distill run folder as read_run reads it."""
    folder.mkdir()
    config = {"world": {"policy": "nmpc", "seed": 1000}, "beta": 0.5, "iterations": planned}
    (folder / "config.json").write_text(json.dumps(config))
    record = {"label_wall_time_s": 1.0, "fit_wall_time_s": 1.0, "dataset_states": 10}
    (folder / "iterations.json").write_text(json.dumps([record] * finished))
    policy.save(folder / "policy.npz")
    return folder


def test_the_command_joins_runs_and_files_and_refuses_what_would_lose_or_mix(tmp_path, capsys):
    rng = np.random.default_rng(3)
    runs = [_run(tmp_path / f"run{k}", _member(rng)) for k in range(2)]
    extra = _member(rng).save(tmp_path / "extra.npz")
    out = tmp_path / "ensemble.npz"
    main(["--out", str(out), str(runs[0]), str(runs[1]), str(extra)])
    ensemble = load_distilled(out)
    assert isinstance(ensemble, DistilledEnsemble) and len(ensemble.members) == 3
    assert ensemble.sources[0] == (runs[0] / "policy.npz").as_posix()
    before = out.read_bytes()

    def refused(*argv, message):
        with pytest.raises(SystemExit) as exit_info:
            main(list(argv))
        err = capsys.readouterr().err
        assert exit_info.value.code == 2 and message in err and len(err.strip().splitlines()) == 1

    refused("--out", str(out), str(runs[0]), str(extra), message="exists (--overwrite")
    assert out.read_bytes() == before  # nothing lost
    unfinished = _run(tmp_path / "unfinished", _member(rng), finished=1, planned=3)
    new = tmp_path / "new.npz"
    refused("--out", str(new), str(runs[0]), str(unfinished), message="1 of its 3 iterations")
    refused("--out", str(new), str(runs[0]), str(runs[0]), message="named twice")
    refused("--out", str(new), str(runs[0]), str(tmp_path / "none.npz"), message="no such policy")
    refused("--out", str(new), str(runs[0]), str(out), message="an ensemble, not one member")
    refused("--out", str(tmp_path / "e.json"), str(runs[0]), str(extra), message=".npz file")
    other = _member(rng, hidden=(3, 3)).save(tmp_path / "other.npz")
    refused("--out", str(new), str(runs[0]), str(other), message="--hidden")
    assert not new.exists()
    main(["--out", str(out), str(runs[0]), str(extra), "--overwrite"])
    assert len(load_distilled(out).members) == 2


def test_the_policy_spec_acts_with_an_ensemble_in_the_env(tmp_path):
    rng = np.random.default_rng(4)
    path = DistilledEnsemble([_member(rng) for _ in range(2)]).save(tmp_path / "e.npz")
    spec = f"distilled:{path}"
    check_policy_spec(spec)
    env = gym.make(mooring_gym.ENV_ID)
    policy = make_policy(spec, env)
    obs, _ = env.reset(seed=0)
    for _ in range(5):
        action, _ = policy.predict(obs, deterministic=True)
        assert env.action_space.contains(action)
        obs, *_ = env.step(action)
    env.close()


def test_the_shipped_ensemble_is_the_five_shipped_seeds_learners():
    # Its members, byte for byte the learners of the runs the benchmark lists as its seeds.
    root = Path(__file__).resolve().parents[1]
    ensemble = load_distilled(root / "results/distilled-fourth/ensemble.npz")
    assert isinstance(ensemble, DistilledEnsemble)
    spec = yaml.safe_load((root / "examples/benchmarks/paper.yaml").read_text())
    runs = [f"{run}/policy.npz" for run in spec["agents"]["distilled"]]
    assert list(ensemble.sources) == runs and len(runs) == 5
    for source, member in zip(ensemble.sources, ensemble.members, strict=True):
        original = DistilledPolicy.load(root / source)
        stored = member.weights + member.biases
        for a, b in zip(original.weights + original.biases, stored, strict=True):
            np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(original.mean, member.mean)
        np.testing.assert_array_equal(original.std, member.std)
