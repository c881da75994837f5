"""Distil the NMPC into a policy of the observation: behaviour cloning, then DAgger.

    python -m baselines.distill --out DIR [--iterations 6] [--episodes 20] [--epochs 40]
        [--scenarios none mild heavy] [--start paper|random|approach] [--actuators ...]
        [--plant ...] [--gusts ...] [--sensors ...] [--estimator ekf] [--beta 0] [--hidden 128 128]
        [--features near-berth|none] [--lr-schedule constant|cosine] [--seed 1000]
        [--action-noise 0] [--action-noise-time-constant 10] [--teacher nmpc|distilled:PATH]
        [--observation standard|estimate]
        [--backend local|ray] [--workers N] [--address HOST:PORT] [--resume | --overwrite]

Iteration 0 is behaviour cloning: the NMPC drives and each visited observation is stored with the
NMPC's action. Every later iteration is one of DAgger (Ross, Gordon & Bagnell 2011, "A reduction
of imitation learning and structured prediction to no-regret online learning"): the learner of
the previous iteration drives (the NMPC's action is taken instead with probability β_i = β^i per
step; the default β = 0 gives pure BC then pure DAgger), the NMPC labels every state the learner
visits, the data are aggregated, and the learner is refitted on all of them. The NMPC labels
from the env's measurement (its state, last input, s* and disturbance, as in evaluation), so a
label is computed where the state is: each episode is one job on the episode engine (a process
pool or Ray, ``--backend``/``--address`` as in ``baselines.running.sweep``), in a single env whose
step
costs about 1 % of one label. The learner acts from the observation alone.

The learner (:class:`~baselines.controllers.distilled_policy.DistilledPolicy`) is an MLP of the
observation
and, by default, its near-berth symlog features (``--features``), fitted by Adam on
the squared error of the normalised thrusts and of the cos and sin of the azimuth command, each
standardised (1 − R²), from scratch at every iteration with a fixed seed (repeatable). After
every iteration ``DIR`` gets:

- ``policy.npz``: the latest learner, no pickle (``--policy distilled:DIR/policy.npz``
  evaluates it), and ``policies/iteration_<i>.npz``;
- ``dataset.npz``: observations, NMPC labels, the actions applied, iteration, episode and
  scenario of each state;
- ``iterations.json``: per iteration the states added, the dataset size, the learner's
  imitation loss on the new states before refitting, the fit's options and loss per epoch, the
  driven episodes' outcomes and mean |CTE|, wall times;
- ``config.json``: everything to repeat the run.

``--action-noise σ`` adds to every applied action (whoever drives) a first-order Gauss–Markov
noise of standard deviation σ and time constant ``--action-noise-time-constant`` per component,
clipped to the action's bounds; the label stays the NMPC's action on the state reached. This is
DART (Laskey et al. 2017, "DART: Noise injection for robust imitation learning"): the data then
cover the states just off the driven trajectories, from which the learner must recover. The
noise is correlated in time because a 0.8 s white perturbation of a 700 kN thruster is averaged
out by the hull's inertia; a τ of several seconds moves the vessel as a gust does.

``--resume`` continues after the last finished iteration, with the same env, NMPC, first seed and
β. The number of iterations, the fit's options (each iteration records its fit; with other
options the aggregated data is refitted first, recorded as the last iteration's ``refit``, and
that learner drives on) and the collection's options (``--scenarios``, ``--episodes``,
``--start``, ``--action-noise``, recorded per iteration as ``collection``) may change: DAgger
aggregates whatever the iterations visited, so later iterations may, for example, drive only in
the scenarios where the learner still fails, or only the arrivals (``--start approach``).
Episode seeds are ``seed + 10000 i + e``, disjoint from the evaluation protocol's 0-29.

``--teacher distilled:PATH`` labels with a distilled policy or ensemble instead of the NMPC: a
student of it (one network of an ensemble's tracking at one member's cost). The teacher acts on
the observation as it acts in evaluation; everything else is as with the NMPC.
"""

from __future__ import annotations

import argparse
import io
import json
import math
import shlex
import sys
import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

import mooring_gym
from baselines.common import cli
from baselines.common.files import provenance_history, write_bytes, write_json
from baselines.common.run_lock import writer_lock
from baselines.controllers.distilled_policy import (
    NEAR_BERTH_FEATURES,
    OUTPUTS,
    STD_FLOOR,
    DistilledPolicy,
    as_targets,
    feature_map,
    policy_inputs,
)
from baselines.controllers.policies import check_policy_spec
from baselines.running.engine import BACKENDS, make_backend, worker_env
from baselines.running.evaluate import add_world_arguments, world_options
from baselines.running.protocol import EvalConfig
from mooring_gym.info import EPISODE_KPIS_KEY
from mooring_gym.observation import ESTIMATE_FIELDS, OBSERVATION_FIELDS
from mooring_gym.random_processes import gauss_markov
from mooring_gym.task import MAX_EPISODE_STEPS

__all__ = [
    "DistillConfig",
    "DistillationRun",
    "LabelJob",
    "LabelResult",
    "distill",
    "fit",
    "label_episode",
    "main",
    "read_finished_run",
    "read_run",
]

FIT_OPTIONS = ("hidden", "epochs", "batch_size", "learning_rate", "features", "lr_schedule")
"""The options of the fit, which a resumed run may change."""
FIT_BEFORE_OPTION = {"features": "none", "lr_schedule": "constant"}
"""What a fit did before its option existed: a record without the option is read as this, so
resuming an older run does not refit data it fitted the same way."""
COLLECTION_WORLD_OPTIONS = ("scenarios", "episodes", "start")
"""The world's options that say which episodes an iteration drives, which a resumed run may
change (the env, the NMPC and the first seed may not)."""
COLLECTION_OPTIONS = ("action_noise", "action_noise_time_constant")
"""The collection's own options, which a resumed run may change."""
FEATURES: dict[str, tuple[tuple[str, float], ...]] = {
    "near-berth": NEAR_BERTH_FEATURES,
    "none": (),
}
"""The learner's input features (``--features``): the symlog near-berth fields, or none (the
observation alone, as the runs before the features were added)."""
LR_SCHEDULES = ("constant", "cosine")
"""The fit's step size over its epochs: constant, or cosine-annealed to zero (Loshchilov & Hutter
2017, SGDR, one cycle), which ends the fit on its minimum instead of the last noisy step."""
SEED_STRIDE = 10_000
"""Episode seeds of iteration i start at ``seed + SEED_STRIDE i``."""


@dataclass(frozen=True)
class DistillConfig:
    """One distillation run.

    Attributes:
        world: The env, scenarios and NMPC (an :class:`EvalConfig` with ``policy="nmpc"``; its
            ``episodes`` are the episodes per scenario and iteration, its seed the first seed).
        iterations: Iterations, the first behaviour cloning [-].
        beta: β: the NMPC drives a step of iteration i with probability β^i [-].
        hidden: Hidden layer widths of the MLP.
        epochs: Passes over the aggregated data per fit.
        batch_size: States per Adam step.
        learning_rate: Adam's step size.
        features: The learner's input features, a key of ``FEATURES``.
        lr_schedule: The step size over the epochs, one of ``LR_SCHEDULES``.
        action_noise: σ of the noise added to each applied action component (DART) [-, action
            units]; 0 drives without noise.
        action_noise_time_constant: τ of that noise's Gauss–Markov process [s]; 0 is white.
    """

    world: EvalConfig = field(default_factory=lambda: EvalConfig(seed=1000, episodes=10))
    iterations: int = 6
    beta: float = 0.0
    hidden: tuple[int, ...] = (128, 128)
    epochs: int = 40
    batch_size: int = 256
    learning_rate: float = 1e-3
    features: str = "near-berth"
    lr_schedule: str = "constant"
    action_noise: float = 0.0
    action_noise_time_constant: float = 10.0

    def __post_init__(self) -> None:
        if self.world.policy != "nmpc" and not self.world.policy.startswith("distilled:"):
            raise ValueError(
                "world.policy (the teacher) must be 'nmpc' or 'distilled:PATH', got "
                f"{self.world.policy!r}"
            )
        checks = (
            ("iterations", self.iterations >= 1, ">= 1"),
            ("beta", 0.0 <= self.beta <= 1.0, "in [0, 1]"),
            ("hidden", bool(self.hidden) and all(1 <= h <= 4096 for h in self.hidden), "1-4096"),
            ("epochs", self.epochs >= 1, ">= 1"),
            ("batch_size", self.batch_size >= 1, ">= 1"),
            ("learning_rate", 0.0 < self.learning_rate <= 1.0, "in (0, 1]"),
            ("features", self.features in FEATURES, f"one of {sorted(FEATURES)}"),
            ("lr_schedule", self.lr_schedule in LR_SCHEDULES, f"one of {list(LR_SCHEDULES)}"),
            ("action_noise", 0.0 <= self.action_noise <= 1.0, "in [0, 1]"),
            (
                "action_noise_time_constant",
                0.0 <= self.action_noise_time_constant < math.inf,
                ">= 0 s and finite",
            ),
        )
        for name, ok, accepted in checks:
            if not ok:
                raise ValueError(f"{name} must be {accepted}, got {getattr(self, name)!r}")

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields (``config.json``)."""
        return {**asdict(self), "world": asdict(self.world), "hidden": list(self.hidden)}

    def collection(self) -> dict[str, Any]:
        """Which episodes an iteration drives, and with what noise (an iteration's record)."""
        world = json.loads(
            json.dumps({k: getattr(self.world, k) for k in COLLECTION_WORLD_OPTIONS})
        )
        return {**world, **{k: getattr(self, k) for k in COLLECTION_OPTIONS}}


@dataclass(frozen=True)
class DistillationRun:
    """A distillation run's folder as a benchmark reads it (:func:`read_run`).

    Attributes:
        seed: Its first episode seed (``--seed``), which tells its runs apart.
        finished: The iterations finished.
        planned: The iterations its last command asked for.
        labelled_states: The states in its dataset: the env steps the NMPC labelled.
        wall_time_s: Its labelling and fitting time summed over the iterations [s].
    """

    seed: int
    finished: int
    planned: int
    labelled_states: int
    wall_time_s: float


def read_run(folder: Path) -> DistillationRun | None:
    """The run in ``folder`` if its ``config.json`` is a distillation's, else None.

    Raises ValueError if the config is a distillation's but ``iterations.json`` or
    ``policy.npz`` is missing or unreadable.
    """
    try:
        config = json.loads((folder / "config.json").read_text())
    except (OSError, json.JSONDecodeError):
        return None
    world = config.get("world") if isinstance(config, dict) else None
    if not isinstance(world, dict) or "beta" not in config or world.get("policy") != "nmpc":
        return None
    try:
        history = json.loads((folder / "iterations.json").read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"{folder}: no finished iteration ({exc})") from None
    if not history or not (folder / "policy.npz").is_file():
        raise ValueError(f"{folder}: no finished iteration (iterations.json, policy.npz)")
    wall = sum(r["label_wall_time_s"] + r["fit_wall_time_s"] for r in history)
    return DistillationRun(
        seed=int(world["seed"]),
        finished=len(history),
        planned=int(config["iterations"]),
        labelled_states=int(history[-1]["dataset_states"]),
        wall_time_s=float(wall),
    )


def read_finished_run(folder: Path) -> DistillationRun | None:
    """:func:`read_run`, and ValueError if the run has iterations still to run."""
    run = read_run(folder)
    if run is not None and run.finished < run.planned:
        raise ValueError(
            f"{folder} has finished {run.finished} of its {run.planned} iterations "
            "(python -m baselines.distill --resume finishes it)"
        )
    return run


class LabelJob(NamedTuple):
    """One episode of one iteration: who drives, and where.

    ``learner`` is the previous learner's arrays (:meth:`DistilledPolicy.arrays`), None in
    behaviour cloning; ``beta`` the probability per step that the NMPC's action is applied;
    ``action_noise`` and ``action_noise_time_constant`` the DART noise on the applied action.
    """

    world: EvalConfig
    scenario: str
    iteration: int
    episode: int
    seed: int
    beta: float
    learner: dict[str, np.ndarray] | None
    action_noise: float = 0.0
    action_noise_time_constant: float = 0.0


class LabelResult(NamedTuple):
    """The states an episode visited with the NMPC's labels, and how the episode went."""

    job: LabelJob
    observations: np.ndarray  # (steps, 28) float32: the observation each action was chosen on
    labels: np.ndarray  # (steps, 3) float32: the NMPC's action there
    applied: np.ndarray  # (steps, 3) float32: the action applied (label or learner's)
    outcome: str
    mean_cte_m: float | None
    label_ms: float  # median NMPC decision time


def label_episode(job: LabelJob) -> LabelResult:
    """Run one episode (the learner or the NMPC driving) and label every state with the NMPC."""
    env, nmpc = worker_env(job.world, job.scenario, job.seed)  # world.policy: the teacher
    learner = None if job.learner is None else DistilledPolicy.from_arrays(job.learner)
    rng = np.random.default_rng(job.seed)
    noise = _action_noise(env, job)
    low, high = env.action_space.low, env.action_space.high  # type: ignore[attr-defined]
    obs, info = env.reset(seed=job.seed)
    if hasattr(nmpc, "reset"):
        nmpc.reset()
    observations: list[np.ndarray] = []
    labels: list[np.ndarray] = []
    applied: list[np.ndarray] = []
    times: list[float] = []
    while True:
        t0 = time.perf_counter()
        label, _ = nmpc.predict(obs, deterministic=True)
        times.append((time.perf_counter() - t0) * 1e3)
        nmpc_drives = learner is None or rng.random() < job.beta
        action = label if nmpc_drives else learner.predict(obs)[0]  # type: ignore[union-attr]
        if noise is not None:
            perturbed = np.asarray(action, dtype=np.float64) + noise[:, len(applied)]
            action = np.clip(perturbed, low, high).astype(np.float32)
        observations.append(obs)
        labels.append(label)
        applied.append(action)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    kpis = info.get(EPISODE_KPIS_KEY) or {}
    cte = kpis.get("mean_cte_m")
    return LabelResult(
        job,
        np.asarray(observations, dtype=np.float32),
        np.asarray(labels, dtype=np.float32),
        np.asarray(applied, dtype=np.float32),
        str(kpis.get("outcome") or "time_limit"),
        None if cte is None or not math.isfinite(cte) else float(cte),
        float(np.median(times)),
    )


def _action_noise(env: Any, job: LabelJob) -> np.ndarray | None:
    """The episode's DART noise, (action size, steps), or None without noise.

    Drawn for the whole episode at once (one definition of the Gauss–Markov process, in
    ``mooring_gym.random_processes``) from a generator of its own, so the β draws, and with them
    every run without noise, are those of a run before the option existed.
    """
    if job.action_noise == 0.0:
        return None
    steps = (env.spec.max_episode_steps if env.spec else None) or MAX_EPISODE_STEPS
    white = np.random.default_rng([job.seed, NOISE_STREAM]).standard_normal(
        (env.action_space.shape[0], steps)
    )
    dt = env.unwrapped.task.control_dt
    return gauss_markov(white, job.action_noise, job.action_noise_time_constant, dt)


NOISE_STREAM = 1
"""Second word of the noise generator's seed, ``[episode seed, NOISE_STREAM]``."""


def fit(
    observations: np.ndarray,
    labels: np.ndarray,
    hidden: Sequence[int],
    epochs: int,
    batch_size: int,
    learning_rate: float,
    seed: int,
    features: Sequence[tuple[str, float]] = (),
    lr_schedule: str = "constant",
) -> tuple[DistilledPolicy, list[float]]:
    """An MLP fitted to the labels from scratch (Adam); the loss of each epoch.

    The network is fitted to the targets (:func:`as_targets`) standardised per output, so that
    the small forces of the hold count as much as the azimuth's cos and sin; the loss is
    :func:`imitation_loss`'s (1 − R² of the four, averaged). The standardisation is folded into
    the last layer of the returned policy. ``features`` are the policy's symlog inputs beside the
    observation; ``lr_schedule`` one of ``LR_SCHEDULES``.
    """
    import torch

    torch.manual_seed(seed)
    torch.set_num_threads(1)
    x = policy_inputs(observations, *feature_map(features))
    mean, std = x.mean(axis=0), np.maximum(x.std(axis=0), STD_FLOOR)  # the policy's floor
    inputs = torch.as_tensor((x - mean) / std, dtype=torch.float32)
    targets = as_targets(labels)
    t_mean, t_std = targets.mean(axis=0), np.maximum(targets.std(axis=0), TARGET_STD_FLOOR)
    scaled = torch.as_tensor((targets - t_mean) / t_std, dtype=torch.float32)
    modules: list[torch.nn.Module] = []
    width = x.shape[1]
    for h in hidden:
        modules += [torch.nn.Linear(width, h), torch.nn.ReLU()]
        width = h
    modules.append(torch.nn.Linear(width, OUTPUTS))
    net = torch.nn.Sequential(*modules)
    optimiser = torch.optim.Adam(net.parameters(), lr=learning_rate)
    steps = epochs * math.ceil(len(inputs) / batch_size)
    scheduler = (
        torch.optim.lr_scheduler.CosineAnnealingLR(optimiser, T_max=steps)
        if lr_schedule == "cosine"
        else None
    )
    generator = torch.Generator().manual_seed(seed)
    losses = []
    for _ in range(epochs):
        order = torch.randperm(len(inputs), generator=generator)
        total = 0.0
        for start in range(0, len(order), batch_size):
            idx = order[start : start + batch_size]
            loss = torch.mean((net(inputs[idx]) - scaled[idx]) ** 2)
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            if scheduler is not None:
                scheduler.step()
            total += float(loss.detach()) * len(idx)
        losses.append(total / len(order))
    linear = [m for m in net if isinstance(m, torch.nn.Linear)]
    weights = [m.weight.detach().double().numpy() for m in linear]
    biases = [m.bias.detach().double().numpy() for m in linear]
    weights[-1], biases[-1] = t_std[:, None] * weights[-1], t_std * biases[-1] + t_mean
    size = np.asarray(observations).shape[1]
    return DistilledPolicy(mean, std, weights, biases, features, size), losses


TARGET_STD_FLOOR = 1e-3
"""Floor of a target's standard deviation in the fit (a force the data never vary)."""


def imitation_loss(policy: DistilledPolicy, observations: np.ndarray, labels: np.ndarray) -> float:
    """1 − R² of the policy's outputs against the labels' targets, averaged over the four.

    The squared error of each target (:func:`as_targets`) over its variance in ``labels``: the
    fit's loss, on any data.
    """
    targets = as_targets(labels)
    spread = np.maximum(targets.std(axis=0), TARGET_STD_FLOOR) ** 2
    return float(np.mean((policy.outputs(observations) - targets) ** 2 / spread))


def _fit(
    config: DistillConfig, data: dict[str, np.ndarray], iteration: int
) -> tuple[DistilledPolicy, list[float]]:
    """The learner of ``iteration``: the aggregated data fitted with the config's options."""
    return fit(
        data["observations"],
        data["labels"],
        config.hidden,
        config.epochs,
        config.batch_size,
        config.learning_rate,
        config.world.seed + iteration,
        FEATURES[config.features],
        config.lr_schedule,
    )


def _jobs(config: DistillConfig, iteration: int, learner: Any) -> list[LabelJob]:
    world = config.world
    beta = config.beta**iteration
    arrays = None if learner is None else learner.arrays()
    noise = (config.action_noise, config.action_noise_time_constant)
    jobs = []
    for scenario in world.scenarios:
        for e in range(world.episodes):
            seed = world.seed + SEED_STRIDE * iteration + e
            jobs.append(LabelJob(world, scenario, iteration, e, seed, beta, arrays, *noise))
    return jobs


DATASET_KEYS = ("observations", "labels", "applied", "iteration", "episode", "scenario")


def _save_dataset(path: Path, data: dict[str, np.ndarray]) -> None:
    buffer = io.BytesIO()
    np.savez(buffer, allow_pickle=False, **data)
    write_bytes(path, buffer.getvalue())


def _load_dataset(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as data:
        return {k: data[k] for k in DATASET_KEYS}


def observation_size(observation: str) -> int:
    """The observation's fields of the env option ``observation`` (28, or 40 with the EKF's)."""
    return len(OBSERVATION_FIELDS) + (len(ESTIMATE_FIELDS) if observation == "estimate" else 0)


def distill(
    config: DistillConfig,
    out: Path,
    backend: str = "local",
    workers: int = 1,
    address: str | None = None,
    resume: bool = False,
    command: str = "",
    quiet: bool = False,
) -> list[dict[str, Any]]:
    """Run the iterations (after the finished ones if ``resume``); the iteration records.

    ``out``'s writer lock (:mod:`baselines.common.run_lock`) is held while it runs.
    """
    with writer_lock(out, take_over=resume):
        return _distill(config, out, backend, workers, address, resume, command, quiet)


def _distill(
    config: DistillConfig,
    out: Path,
    backend: str,
    workers: int,
    address: str | None,
    resume: bool,
    command: str,
    quiet: bool,
) -> list[dict[str, Any]]:
    out.mkdir(parents=True, exist_ok=True)
    history, data, learner = _start(config, out, resume, command, quiet)
    engine = make_backend(backend, workers, address)
    for iteration in range(len(history), config.iterations):
        learner, data = _iterate(config, out, engine, iteration, learner, data, history, quiet)
    return history


def _start(
    config: DistillConfig, out: Path, resume: bool, command: str, quiet: bool
) -> tuple[list[dict[str, Any]], dict[str, np.ndarray], DistilledPolicy | None]:
    """The run's config written, and on ``resume`` its iterations, data set and learner so far.

    A learner fitted with other fit options than ``config``'s (or unreadable) is refitted on the
    data set before the next iteration drives.
    """
    saved_fit: dict[str, Any] = {}
    saved_collection: dict[str, Any] = {}
    saved: dict[str, Any] = {}
    if resume and (out / "config.json").is_file():  # the options of the iterations run so far
        saved = json.loads((out / "config.json").read_text())
        saved_fit = {k: saved.get(k, FIT_BEFORE_OPTION.get(k)) for k in FIT_OPTIONS}
        saved_collection = {
            **{k: saved["world"].get(k) for k in COLLECTION_WORLD_OPTIONS},
            **{k: saved.get(k, getattr(DistillConfig, k)) for k in COLLECTION_OPTIONS},
        }
    made_by = provenance_history(saved.get("provenance"))
    write_json(out / "config.json", {**config.as_dict(), "command": command, "provenance": made_by})
    history: list[dict[str, Any]] = []
    data: dict[str, np.ndarray] = {
        "observations": np.zeros((0, observation_size(config.world.observation)), np.float32),
        "labels": np.zeros((0, 3), np.float32),
        "applied": np.zeros((0, 3), np.float32),
        "iteration": np.zeros(0, np.int32),
        "episode": np.zeros(0, np.int32),
        "scenario": np.zeros(0, "<U8"),
    }
    learner: DistilledPolicy | None = None
    if resume and (out / "iterations.json").is_file():
        history = json.loads((out / "iterations.json").read_text())
        for record in history:  # records written before the options were recorded
            record.setdefault("fit", saved_fit)
            for name, legacy in FIT_BEFORE_OPTION.items():
                record["fit"].setdefault(name, legacy)
            record.setdefault("collection", saved_collection)
        data = _load_dataset(out / "dataset.npz")
        if not quiet:
            print(
                f"resuming {out}: {len(history)} of {config.iterations} iterations finished",
                file=sys.stderr,
            )
        fit_now = {k: getattr(config, k) for k in FIT_OPTIONS}
        last_fit = history[-1]["fit"] if history else None  # read from JSON
        if history and last_fit == json.loads(json.dumps(fit_now)):
            try:
                learner = DistilledPolicy.load(out / "policy.npz")
            except ValueError:  # a file of an earlier format: refitted below
                learner = None
        if history and learner is None:
            # Other fit options (or an unreadable policy): the data fitted with these drive on.
            learner, losses = _fit(config, data, len(history) - 1)
            learner.save(out / "policy.npz")
            history[-1]["refit"] = {
                "fit": fit_now,
                "fit_losses": losses,
                "loss_after_fit": imitation_loss(learner, data["observations"], data["labels"]),
            }
            write_json(out / "iterations.json", history)
    return history, data, learner


def _iterate(
    config: DistillConfig,
    out: Path,
    engine: Any,
    iteration: int,
    learner: DistilledPolicy | None,
    data: dict[str, np.ndarray],
    history: list[dict[str, Any]],
    quiet: bool,
) -> tuple[DistilledPolicy, dict[str, np.ndarray]]:
    """One DAgger iteration: episodes driven and labelled, the data set grown, the learner fit.

    Its record joins ``history`` and ``iterations.json`` last, which marks it finished.
    """
    start = time.perf_counter()
    jobs = _jobs(config, iteration, learner)
    finished = []
    for result in engine.run(jobs, label_episode):
        finished.append(result)
        if not quiet:
            print(
                f"[{len(finished)}/{len(jobs)}] iteration {iteration} {result.job.scenario} "
                f"episode {result.job.episode}: {result.outcome}, mean |CTE| "
                f"{_text(result.mean_cte_m)} m, {len(result.labels)} states labelled",
                file=sys.stderr,
                flush=True,
            )
    results = sorted(
        finished, key=lambda r: (config.world.scenarios.index(r.job.scenario), r.job.episode)
    )
    labelled = time.perf_counter() - start
    new_obs = np.concatenate([r.observations for r in results])
    new_labels = np.concatenate([r.labels for r in results])
    before = None if learner is None else imitation_loss(learner, new_obs, new_labels)
    added = {
        "observations": [new_obs],
        "labels": [new_labels],
        "applied": [r.applied for r in results],
        "iteration": [np.full(len(new_obs), iteration)],
        "episode": [np.full(len(r.labels), r.job.episode) for r in results],
        "scenario": [np.full(len(r.labels), r.job.scenario) for r in results],
    }
    data = {k: np.concatenate([data[k], *added[k]]) for k in DATASET_KEYS}
    fit_start = time.perf_counter()
    learner, losses = _fit(config, data, iteration)
    record: dict[str, Any] = {
        "iteration": iteration,
        "driver": "nmpc" if iteration == 0 else f"learner (beta {config.beta**iteration:g})",
        "episodes": len(results),
        "states_added": len(new_obs),
        "dataset_states": len(data["labels"]),
        "loss_on_new_states_before_fit": before,
        "collection": config.collection(),
        "fit": {k: getattr(config, k) for k in FIT_OPTIONS},
        "fit_losses": losses,
        "loss_after_fit": imitation_loss(learner, data["observations"], data["labels"]),
        "moored": sum(r.outcome == "moored" for r in results),
        "outcomes": dict(sorted(Counter(r.outcome for r in results).items())),
        "mean_cte_m": _mean([r.mean_cte_m for r in results]),
        "label_ms_median": float(np.median([r.label_ms for r in results])),
        "label_wall_time_s": labelled,
        "fit_wall_time_s": time.perf_counter() - fit_start,
    }
    _save_dataset(out / "dataset.npz", data)
    learner.save(out / "policies" / f"iteration_{iteration}.npz")
    learner.save(out / "policy.npz")
    history.append(record)
    write_json(out / "iterations.json", history)  # last: marks the iteration finished
    if not quiet:
        print(
            f"iteration {iteration}: {record['driver']} drove {len(results)} episodes "
            f"({record['moored']} moored, mean |CTE| {_text(record['mean_cte_m'])} m); "
            f"{record['states_added']} states labelled in {labelled:.0f} s; fit on "
            f"{record['dataset_states']}: loss {losses[0]:.2e} -> {losses[-1]:.2e}",
            file=sys.stderr,
            flush=True,
        )
    return learner, data


def _mean(values: list[float | None]) -> float | None:
    finite = [v for v in values if v is not None]
    return float(np.mean(finite)) if finite else None


def _text(value: float | None) -> str:
    return "n/a" if value is None else f"{value:.3f}"


PROG = "python -m baselines.distill"


def _parser(prog: str) -> argparse.ArgumentParser:
    """The command line of ``baselines.learning.distill``."""
    parser = cli.parser(prog, "mooring-gym-distill", "Distil the NMPC into a policy (DAgger)")
    parser.add_argument("--out", type=Path, required=True, help="the run folder")
    parser.add_argument("--iterations", type=cli.positive_int, default=6, help="BC + DAgger")
    parser.add_argument(
        "--episodes", type=cli.positive_int, default=10, help="per scenario and iteration"
    )
    parser.add_argument(
        "--scenarios",
        nargs="+",
        default=["none", "mild", "heavy"],
        choices=sorted(mooring_gym.SCENARIOS),
    )
    parser.add_argument("--seed", type=cli.non_negative_int, default=1000, help="first seed")
    parser.add_argument("--beta", type=float, default=0.0, help="NMPC share of driving, ^i")
    parser.add_argument("--hidden", type=cli.positive_int, nargs="+", default=[128, 128])
    parser.add_argument("--epochs", type=cli.positive_int, default=40)
    parser.add_argument("--batch-size", type=cli.positive_int, default=256)
    parser.add_argument("--learning-rate", type=float, default=1e-3)
    parser.add_argument(
        "--features", choices=sorted(FEATURES), default="near-berth", help="the learner's inputs"
    )
    parser.add_argument(
        "--lr-schedule", choices=LR_SCHEDULES, default="constant", help="the fit's step size"
    )
    parser.add_argument(
        "--action-noise", type=float, default=0.0, help="σ of the DART noise on each action"
    )
    parser.add_argument("--action-noise-time-constant", type=float, default=10.0, help="its τ [s]")
    parser.add_argument(
        "--teacher",
        default="nmpc",
        help="who labels: nmpc (the NMPC of the --nmpc-* options, default) or distilled:PATH "
        "(a distilled policy or ensemble: a student of it)",
    )
    add_world_arguments(parser)
    parser.add_argument("--backend", choices=BACKENDS, default=None, help="local or ray")
    parser.add_argument("--workers", type=cli.positive_int, default=1, help="local workers")
    parser.add_argument("--address", default=None, help="a running Ray cluster's address")
    parser.add_argument("--overwrite", action="store_true", help="replace --out's contents")
    parser.add_argument("--resume", action="store_true", help="continue after the last iteration")
    return parser


@cli.command(PROG, resumable=True)
def main(argv: list[str] | None = None) -> list[dict[str, Any]]:
    """The command line (see the module docstring); returns the iteration records."""
    prog = PROG
    parser = _parser(prog)
    words = sys.argv[1:] if argv is None else argv
    args = parser.parse_args(words)

    def plan() -> tuple[DistillConfig, str, str]:
        cli.require_extra("torch", "fitting the distilled policy")
        world = EvalConfig(
            policy=args.teacher,
            scenarios=tuple(args.scenarios),
            episodes=args.episodes,
            seed=args.seed,
            **world_options(args),
        )
        check_policy_spec(args.teacher, world.nmpc)
        try:
            config = DistillConfig(
                world=world,
                iterations=args.iterations,
                beta=args.beta,
                hidden=tuple(args.hidden),
                epochs=args.epochs,
                batch_size=args.batch_size,
                learning_rate=args.learning_rate,
                features=args.features,
                lr_schedule=args.lr_schedule,
                action_noise=args.action_noise,
                action_noise_time_constant=args.action_noise_time_constant,
            )
        except ValueError as exc:
            raise cli.UsageError(str(exc)) from None
        backend = args.backend or ("ray" if args.address else "local")
        if backend == "ray":
            cli.require_extra("ray", "--backend ray")
        if args.address and backend != "ray":
            raise cli.UsageError("--address is a Ray cluster's: it goes with --backend ray")
        cli.check_workers(args.workers)
        mode = cli.prepare_out(args.out, overwrite=args.overwrite, resume=args.resume)
        if mode == "resume":
            _check_resumable(args.out, config)
        return config, backend, mode

    config, backend, mode = cli.run(prog, plan)
    command = shlex.join(["python", "-m", "baselines.learning.distill", *words])
    with cli.writing(args.out, mode, overwrite=args.overwrite, resume=args.resume):
        history = distill(
            config, args.out, backend, args.workers, args.address, mode == "resume", command
        )
    last = history[-1]
    loss = (last.get("refit") or {}).get("loss_after_fit", last["loss_after_fit"])  # as written
    print(
        f"distilled {config.world.policy} in {len(history)} iterations: "
        f"{last['dataset_states']} states, "
        f"imitation loss {loss:.2e}; wrote {args.out}/policy.npz (evaluate: "
        f"python -m baselines.evaluate --policy distilled:{args.out}/policy.npz)"
    )
    return history


def _check_resumable(out: Path, config: DistillConfig) -> None:
    """UsageError unless ``out`` holds a run of the same config with its files."""
    try:
        saved = json.loads((out / "config.json").read_text())
    except (OSError, json.JSONDecodeError):
        raise cli.UsageError(f"--resume: {out} holds no distillation run (config.json)") from None
    wanted = json.loads(json.dumps(config.as_dict()))
    # The env, NMPC, first seed and β must match; the fit's and the collection's options and the
    # number of iterations may change (each iteration records those it used).
    for run in (saved, wanted):
        run["world"] = {
            k: v for k, v in (run.get("world") or {}).items() if k not in COLLECTION_WORLD_OPTIONS
        }
    differ = sorted(k for k in ("world", "beta") if saved.get(k) != wanted[k])
    if differ:
        raise cli.UsageError(
            f"--resume: {out} holds a run of another {' and '.join(differ)}; see its config.json"
        )
    if (out / "iterations.json").is_file():
        for name in ("dataset.npz", "policy.npz"):
            if not (out / name).is_file():
                raise cli.UsageError(f"--resume: {out}/{name} is missing")


if __name__ == "__main__":
    main()
