"""Train a stable-baselines3 agent on InlineMooring-v0 (the batched env), zoo-style.

    python -m baselines.train --algo ppo --scenario none --out runs/ppo-none
    mooring-gym-train --algo sac --total-timesteps 200000 --seed 1

Hyperparameters come from ``baselines/hyperparams/<algo>.yml`` (or ``--hyperparams FILE``), in
rl-baselines3-zoo's own layout: one file per algorithm, keyed by env id, the same file that
``python -m rl_zoo3.train -conf FILE`` reads. ``--set key=value`` overrides one (YAML-parsed).
Nothing in them is evaluated as code: where rl-zoo takes Python strings (``policy_kwargs``,
``normalize``), write YAML mappings. Training runs on ``InlineMooringSB3VecEnv`` (all vessels in
one NumPy simulation) under ``VecMonitor`` and ``VecNormalize``. An ``EvalCallback`` (each
episode's mean |CTE| added to its ``evaluations.npz``) runs the evaluation protocol's start (the
first way-point, at rest) deterministically every ``--eval-freq`` steps and keeps the best
model; checkpoints go to ``checkpoints/`` with their normalisation statistics, TensorBoard logs
to ``tb/``.

The run folder gets ``model.zip`` with ``normalization.json`` (the observation statistics as
data; ``vecnormalize.pkl`` is SB3's pickle of the same, to resume training), ``best/`` (the same
for the best evaluation), ``config.json`` (everything needed to repeat the run) and
``training.json`` (budget, wall time, final evaluation). An existing run folder is refused
unless ``--overwrite``. ``python -m baselines.evaluate --policy ppo:RUN/model.zip`` evaluates the
agent like the NMPC.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import inspect
import math
import os
import platform
import shlex
import sys
import time
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

import mooring_gym
from baselines.common import cli
from baselines.common.files import provenance, write_json
from baselines.common.run_lock import writer_lock
from baselines.controllers.policies import SB3_CONTRIB_CLASSES, sb3_class
from baselines.running.engine import BACKENDS
from baselines.running.evaluate import add_world_flags
from baselines.running.protocol import WORLD_OPTIONS
from mooring_gym import StartDistribution
from mooring_gym.envs.inline_mooring import InlineMooringEnv

__all__ = [
    "ALGORITHMS",
    "LinearSchedule",
    "TrainingPlan",
    "hyperparams_path",
    "load_hyperparams",
    "plan_training",
    "run_training",
    "train",
]

ALGORITHMS = ("ppo", "recurrentppo", "sac", "td3", "tqc")
#: Keys of a hyperparameter entry that configure the run rather than the algorithm.
RUN_KEYS = ("n_envs", "n_timesteps", "policy", "normalize", "env_kwargs", "frame_stack")
#: rl-zoo keys that name Python code or wrappers; this trainer does not evaluate code.
ZOO_CODE_KEYS = ("env_wrapper", "vec_env_wrapper", "callback", "monitor_kwargs")
#: The longest observation history ``frame_stack`` may ask for [observations] (80 s).
MAX_FRAME_STACK = 100
#: The evaluation protocol's start (``baselines.evaluate --start paper``).
PROTOCOL_START = StartDistribution(0.0, 0.0, 0.0, 0.0)
#: Whole-rollout algorithms: they collect n_steps x n_envs steps between updates.
ON_POLICY = ("ppo", "recurrentppo", "a2c")
#: The residual's largest change of a normalised action component (``--residual-scale``).
DEFAULT_RESIDUAL_SCALE = 0.1


class LinearSchedule:
    """rl-zoo's ``lin_X``: the value X at the start, falling linearly to 0 at the end."""

    def __init__(self, initial: float) -> None:
        self.initial = initial

    def __call__(self, progress_remaining: float) -> float:
        """The value at ``progress_remaining`` (1 at the start, 0 at the end)."""
        return progress_remaining * self.initial

    def __repr__(self) -> str:
        return f"lin_{self.initial}"


def hyperparams_path(algo: str) -> Path:
    """The packaged hyperparameter file of ``algo`` (rl-zoo layout)."""
    return Path(str(resources.files("baselines").joinpath("hyperparams").joinpath(f"{algo}.yml")))


def load_hyperparams(
    algo: str, path: Path | None = None, env_id: str = mooring_gym.ENV_ID
) -> dict[str, Any]:
    """The ``env_id`` entry of an rl-zoo hyperparameter file (default: the packaged one)."""
    import yaml

    if algo not in ALGORITHMS:
        raise ValueError(f"algo must be one of {list(ALGORITHMS)}, got {algo!r}")
    file = hyperparams_path(algo) if path is None else Path(path)
    if not file.is_file():
        raise ValueError(f"hyperparams {file}: no such file")
    try:
        table = yaml.safe_load(file.read_text())
    except yaml.YAMLError as exc:
        where = getattr(exc, "problem_mark", None)
        line = f" at line {where.line + 1}" if where is not None else ""
        raise ValueError(f"hyperparams {file}: malformed YAML{line}") from None
    if not isinstance(table, dict) or env_id not in table:
        found = sorted(table) if isinstance(table, dict) else []
        raise ValueError(f"hyperparams {file}: no entry for env {env_id!r}; found {found}")
    entry = table[env_id]
    if not isinstance(entry, dict):
        raise ValueError(f"hyperparams {file}: the entry {env_id!r} must be a mapping")
    if set(entry) & set(ALGORITHMS) and "n_timesteps" not in entry:
        raise ValueError(
            f"hyperparams {file}: keyed by algorithm under {env_id!r}; rl-zoo's layout is one "
            "file per algorithm with the parameters directly under the env id"
        )
    return dict(entry)


def env_options(env_kwargs: Any) -> dict[str, Any]:
    """The ``env_kwargs`` mapping, checked by building the env once (options are plain data)."""
    if not isinstance(env_kwargs, Mapping):
        raise ValueError(
            f"env_kwargs must be a mapping of InlineMooring-v0 options, got {env_kwargs!r}"
        )
    kwargs = dict(env_kwargs)
    InlineMooringEnv(**kwargs).close()  # the env's own validation, with its own messages
    return kwargs


def _with_world(env_kwargs: Any, world: Mapping[str, str]) -> Any:
    """``env_kwargs`` with the world flags' options (``protocol.world_kwargs``).

    A flag wins over the hyperparameters' ``env_kwargs`` (rl-zoo's ``--env-kwargs`` over its
    file's), with a line that says which setting it replaced.
    """
    from baselines.running.protocol import world_kwargs

    if not isinstance(env_kwargs, Mapping) or not world:
        return env_kwargs
    combined = dict(world)
    if "randomisation" in world and "plant" not in world and "plant" in env_kwargs:
        combined["plant"] = env_kwargs["plant"]  # the draws apply to the file's plant
    options = world_kwargs(**combined)
    for key in sorted(set(env_kwargs) & set(options) & set(world)):
        flags = [f for f in world if f == key or (key == "plant" and f == "randomisation")]
        given = " ".join(f"--{f} {world[f]}" for f in flags)
        cli.warn(f"{given} replaces the hyperparameters' env_kwargs {key}: {env_kwargs[key]!r}")
    return {**env_kwargs, **options}


def make_vec_env(
    n_envs: int,
    scenario: str,
    env_kwargs: Mapping[str, Any],
    normalize: Mapping[str, Any] | None,
    gamma: float,
    seed: int,
    evaluation: bool = False,
    residual: Any = None,
    frame_stack: int = 1,
) -> Any:
    """The batched env under VecMonitor (VecNormalize, VecFrameStack), to train or evaluate on.

    ``residual`` (a :class:`~baselines.controllers.residual.ResidualSpec`): the actions are
    corrections of its base policy, which reads the raw observations (the wrapper sits below the
    others). ``frame_stack`` k > 1: the policy sees the last k (normalised) observations, oldest
    first, zeros before the episode's first, as rl-zoo stacks them (``VecFrameStack`` over
    ``VecNormalize``); each observation carries the previous action, so that is the last k
    commands too.
    """
    from stable_baselines3.common.vec_env import VecFrameStack, VecMonitor, VecNormalize

    from mooring_gym.envs.sb3 import InlineMooringSB3VecEnv

    kwargs = dict(env_kwargs)
    if evaluation:
        kwargs["start"] = PROTOCOL_START
    venv: Any = InlineMooringSB3VecEnv(num_envs=n_envs, scenario=scenario, **kwargs)
    if residual is not None:
        from baselines.learning.residual_env import ResidualVecEnv

        venv = ResidualVecEnv(venv, residual.policy, residual.scale)
    venv = VecMonitor(venv)
    if normalize is not None:
        options = {"gamma": gamma, **dict(normalize)}
        if evaluation:
            options.update(training=False, norm_reward=False)
        venv = VecNormalize(venv, **options)
    if frame_stack > 1:
        venv = VecFrameStack(venv, frame_stack)
    venv.seed(seed)
    return venv


def _normalize_options(value: Any) -> dict[str, Any] | None:
    """rl-zoo's ``normalize``: true/false or a mapping of VecNormalize options."""
    if value is None or value is False:
        return None
    if value is True:
        return {}
    if isinstance(value, Mapping):
        return dict(value)
    raise ValueError(
        "hyperparams normalize must be true, false or a mapping of VecNormalize options "
        f"(rl-zoo's Python strings are not evaluated here), got {value!r}"
    )


def frame_stack_of(params: Mapping[str, Any]) -> int:
    """rl-zoo's ``frame_stack``: the observations the policy sees at once (absent: 1)."""
    value = params.get("frame_stack", 1)
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_FRAME_STACK:
        raise ValueError(
            f"hyperparams frame_stack must be a whole number in [1, {MAX_FRAME_STACK}], "
            f"got {value!r}"
        )
    return value


def _algorithm_kwargs(algo: str, params: Mapping[str, Any], n_actions: int) -> dict[str, Any]:
    """Constructor keywords of the algorithm from an rl-zoo entry; unknown keys are refused."""
    code = sorted(set(params) & set(ZOO_CODE_KEYS))
    if code:
        raise ValueError(
            f"hyperparams: {code} name Python code, which baselines.learning.train does not run"
        )
    kwargs = {k: v for k, v in params.items() if k not in RUN_KEYS}
    noise_type, noise_std = kwargs.pop("noise_type", None), kwargs.pop("noise_std", None)
    if noise_type is not None:
        from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

        noises = {"normal": NormalActionNoise, "ornstein-uhlenbeck": OrnsteinUhlenbeckActionNoise}
        if noise_type not in noises or not isinstance(noise_std, int | float):
            raise ValueError(
                f"hyperparams noise_type must be one of {sorted(noises)} with a number noise_std, "
                f"got {noise_type!r} / {noise_std!r}"
            )
        kwargs["action_noise"] = noises[noise_type](
            np.zeros(n_actions), float(noise_std) * np.ones(n_actions)
        )
    for key in ("learning_rate", "clip_range", "clip_range_vf"):
        value = kwargs.get(key)
        if isinstance(value, str):
            kind, _, number = value.partition("_")
            try:
                initial = float(number)
            except ValueError:
                initial = math.nan
            if kind != "lin" or not math.isfinite(initial):
                raise ValueError(f"hyperparams {key}: expected a number or lin_X, got {value!r}")
            kwargs[key] = LinearSchedule(initial)
    if "train_freq" in kwargs and isinstance(kwargs["train_freq"], list):
        kwargs["train_freq"] = tuple(kwargs["train_freq"])
    policy_kwargs = kwargs.get("policy_kwargs")
    if policy_kwargs is not None and not isinstance(policy_kwargs, Mapping):
        raise ValueError(
            "hyperparams policy_kwargs must be a YAML mapping (rl-zoo's Python strings are not "
            f"evaluated here), got {policy_kwargs!r}"
        )
    accepted = set(inspect.signature(sb3_class(algo)).parameters) - {"policy", "env"}
    unknown = sorted(set(kwargs) - accepted)
    if unknown:
        raise ValueError(
            f"hyperparams: unknown key(s) {unknown} for {algo.upper()}; accepted: "
            f"{sorted(accepted | set(RUN_KEYS) | {'noise_type', 'noise_std'})}"
        )
    return kwargs


def _parse_override(text: str) -> tuple[str, Any]:
    import yaml

    if "=" not in text:
        raise argparse.ArgumentTypeError(f"--set takes key=value, got {text!r}")
    key, value = text.split("=", 1)
    try:
        return key.strip(), yaml.safe_load(value)
    except yaml.YAMLError:
        raise argparse.ArgumentTypeError(f"--set {key.strip()}: malformed YAML value") from None


def _budget_warnings(
    algo: str,
    budget: int,
    n_envs: int,
    params: Mapping[str, Any],
    eval_freq: int,
    evaluation_required: bool = False,
) -> int:
    """Warn where the run will differ from what was asked; returns the steps it will take.

    ``evaluation_required`` (a run of several seeds, whose learning curves are aggregated): a
    budget below the first evaluation is a ValueError instead of a warning.
    """
    if algo in ON_POLICY:
        rollout = int(params.get("n_steps", 2048)) * n_envs
        steps = -(-budget // rollout) * rollout
        if steps != budget:
            cli.warn(
                f"{algo.upper()} collects whole rollouts of n_steps x n_envs = {rollout} steps: "
                f"the budget of {budget} becomes {steps}"
            )
    else:
        steps = -(-budget // n_envs) * n_envs
        if steps != budget:
            cli.warn(f"the budget of {budget} becomes {steps} (whole steps of {n_envs} vessels)")
    first_evaluation = max(eval_freq // n_envs, 1) * n_envs  # the callback counts vector steps
    if steps < first_evaluation and evaluation_required:
        raise ValueError(
            f"total_timesteps {budget} ends before the first evaluation (eval_freq {eval_freq}): "
            "a run of several seeds needs their evaluations; raise the budget or lower eval_freq"
        )
    if steps < first_evaluation:
        cli.warn(
            f"the budget of {steps} steps is below --eval-freq {eval_freq}: no evaluation will "
            "run and best/ will not be written"
        )
    return steps


@dataclasses.dataclass(frozen=True)
class TrainingPlan:
    """A validated training run: what :func:`run_training` does, decided before it starts."""

    algo: str
    out: Path
    fresh_out: bool
    scenario: str
    seed: int
    budget: int
    params: dict[str, Any]
    algo_kwargs: dict[str, Any]
    env_kwargs: dict[str, Any]
    normalize: dict[str, Any] | None
    n_envs: int
    eval_freq: int
    eval_episodes: int
    checkpoint_freq: int
    progress_bar: bool
    verbose: int
    command: str | None
    residual: tuple[str, float] | None = None
    """``(distilled:PATH, scale)`` of a residual run (:mod:`baselines.controllers.residual`),
    checked."""
    world: dict[str, str] = dataclasses.field(default_factory=dict)
    """The world's options given as flags (``--plant realistic`` …), merged into ``env_kwargs``
    and recorded in ``config.json`` and ``training.json``."""


def plan_training(
    algo: str,
    out: Path,
    scenario: str = "none",
    seed: int = 0,
    total_timesteps: int | None = None,
    hyperparams: Path | None = None,
    overrides: Mapping[str, Any] | None = None,
    eval_freq: int = 100_000,
    eval_episodes: int = 4,
    checkpoint_freq: int = 1_000_000,
    progress_bar: bool = True,
    verbose: int = 0,
    command: str | None = None,
    overwrite: bool = False,
    residual_on: str | None = None,
    residual_scale: float = DEFAULT_RESIDUAL_SCALE,
    evaluation_required: bool = False,
    world: Mapping[str, str | None] | None = None,
) -> TrainingPlan:
    """Check every input of a run (``ValueError`` naming it); nothing is written here.

    An existing non-empty ``out`` is refused unless ``overwrite``; warnings say where the run will
    differ from what was asked (budget rounded to whole rollouts, no evaluation within it).
    ``residual_on`` (``distilled:PATH``) trains a correction of that policy, each action
    component changed by at most ``residual_scale`` (:mod:`baselines.controllers.residual`).
    ``world``: the world's options by their flags' names (``{"plant": "realistic"}``,
    :data:`~baselines.running.protocol.WORLD_OPTIONS`; None values left out), merged into the
    hyperparameters' ``env_kwargs``, a flag over the file (with a warning).
    """
    if scenario not in mooring_gym.SCENARIOS:
        raise ValueError(
            f"scenario must be one of {sorted(mooring_gym.SCENARIOS)}, got {scenario!r}"
        )
    if not (isinstance(seed, int) and seed >= 0):
        raise ValueError(f"seed must be a whole number >= 0, got {seed!r}")
    params = load_hyperparams(algo, hyperparams)
    params.update(overrides or {})
    budget = int(total_timesteps if total_timesteps is not None else params["n_timesteps"])
    if budget < 1:
        raise ValueError(f"total_timesteps must be >= 1, got {budget}")
    frequencies = {
        "eval_freq": eval_freq,
        "eval_episodes": eval_episodes,
        "checkpoint_freq": checkpoint_freq,
    }
    for key, value in frequencies.items():
        if value < 1:
            raise ValueError(f"{key} must be >= 1, got {value}")
    n_envs = params.get("n_envs", 1)
    if not (isinstance(n_envs, int) and n_envs >= 1):
        raise ValueError(f"hyperparams n_envs must be a whole number >= 1, got {n_envs!r}")
    normalize = _normalize_options(params.get("normalize"))
    frame_stack_of(params)
    given = {k: v for k, v in (world or {}).items() if v is not None}
    env_kwargs = env_options(_with_world(params.get("env_kwargs") or {}, given))
    algo_kwargs = _algorithm_kwargs(algo, params, 3)
    residual = None
    if residual_on is not None:
        from baselines.controllers.residual import ResidualSpec

        spec = ResidualSpec(residual_on, residual_scale)  # ValueError naming the option
        residual = (spec.base, spec.scale)
    try:
        mode = cli.prepare_out(out, overwrite=overwrite)
    except cli.UsageError as exc:
        raise ValueError(str(exc)) from None
    _budget_warnings(algo, budget, n_envs, params, eval_freq, evaluation_required)
    if mode == "overwrite":
        cli.warn(f"--overwrite: replacing the run in {out}")
    return TrainingPlan(
        algo, out, mode == "overwrite", scenario, seed, budget, params, algo_kwargs,
        env_kwargs, normalize, n_envs, eval_freq, eval_episodes, checkpoint_freq, progress_bar,
        verbose, command, residual, given,
    )  # fmt: skip


def run_training(plan: TrainingPlan) -> dict[str, Any]:
    """Train as planned and write the run folder; returns the contents of ``training.json``.

    The folder's writer lock (:mod:`baselines.common.run_lock`) is held while it is written.
    """
    with writer_lock(plan.out, take_over=plan.fresh_out):
        return _train(plan)


def _callbacks(plan: TrainingPlan, eval_env: Any) -> tuple[Any, Any]:
    """The run's evaluation (best model, success rate) and checkpoint callbacks."""
    from stable_baselines3.common.callbacks import CheckpointCallback

    from baselines.learning.evaluation_callback import TrackingEvalCallback

    out, n_envs, normalize = plan.out, plan.n_envs, plan.normalize
    # Callback frequencies count calls, i.e. steps of the whole batch.
    best = out / "best"
    eval_cb = TrackingEvalCallback(
        eval_env,
        n_eval_episodes=plan.eval_episodes,
        eval_freq=max(plan.eval_freq // n_envs, 1),
        best_model_save_path=str(best),
        log_path=str(out / "eval"),
        deterministic=True,
        verbose=plan.verbose,
        callback_on_new_best=_normalization_saver(best) if normalize is not None else None,
    )
    checkpoints = CheckpointCallback(
        save_freq=max(plan.checkpoint_freq // n_envs, 1),
        save_path=str(out / "checkpoints"),
        name_prefix=plan.algo,
        save_vecnormalize=normalize is not None,
    )
    return eval_cb, checkpoints


def _result(
    config: dict[str, Any], model: Any, wall: float, out: Path, eval_cb: Any
) -> dict[str, Any]:
    """``training.json``: the run's config, budget spent, speed and success rates."""
    return {
        **config,
        "timesteps": int(model.num_timesteps),
        "wall_time_s": wall,
        "steps_per_s": model.num_timesteps / wall,
        "best_eval_success_rate": _best_success(out / "eval" / "evaluations.npz"),
        # SB3 keeps the outcomes of the last 100 training episodes (training start distribution).
        "train_success_rate_last_100": (
            float(np.mean(model.ep_success_buffer)) if len(model.ep_success_buffer) else None
        ),
        "last_eval_mean_reward": float(eval_cb.last_mean_reward),
        "machine": {"python": platform.python_version(), "processor": platform.machine()},
    }


def _train(plan: TrainingPlan) -> dict[str, Any]:
    import torch
    from stable_baselines3.common.callbacks import CallbackList

    out, params, n_envs, normalize = plan.out, plan.params, plan.n_envs, plan.normalize
    if plan.fresh_out:
        cli.clear_out(out)
    out.mkdir(parents=True, exist_ok=True)
    # One thread: the networks are small, and the env runs in this process too.
    torch.set_num_threads(1)
    gamma = float(params.get("gamma", 0.99))
    residual = None
    if plan.residual is not None:
        from baselines.controllers.residual import ResidualSpec, write_residual

        residual = ResidualSpec(*plan.residual)
        for folder in (out, out / "best", out / "checkpoints"):  # beside every model saved
            write_residual(residual, folder)
    stack = frame_stack_of(params)
    venv = make_vec_env(
        n_envs,
        plan.scenario,
        plan.env_kwargs,
        normalize,
        gamma,
        plan.seed,
        residual=residual,
        frame_stack=stack,
    )
    eval_env = make_vec_env(
        min(plan.eval_episodes, 8),
        plan.scenario,
        plan.env_kwargs,
        normalize,
        gamma,
        plan.seed + 10_000,
        True,
        residual,
        stack,
    )
    model = sb3_class(plan.algo)(
        params.get("policy", "MlpPolicy"),
        venv,
        seed=plan.seed,
        device="cpu",
        verbose=plan.verbose,
        tensorboard_log=str(out / "tb"),
        **plan.algo_kwargs,
    )
    config = {
        "env_id": mooring_gym.ENV_ID,
        "algo": plan.algo,
        "scenario": plan.scenario,
        "seed": plan.seed,
        "total_timesteps": plan.budget,
        "hyperparams": params,
        "world": plan.world,
        "command": plan.command,
        "provenance": provenance(),
    }
    if residual is not None:
        config["residual"] = residual.as_dict()
    write_json(out / "config.json", config)
    eval_cb, checkpoints = _callbacks(plan, eval_env)
    start = time.perf_counter()
    model.learn(
        total_timesteps=plan.budget,
        callback=CallbackList([checkpoints, eval_cb]),
        progress_bar=plan.progress_bar,
        tb_log_name=plan.algo,
    )
    wall = time.perf_counter() - start
    _save_model(model, out / "model.zip")
    if normalize is not None:
        _save_normalization(model.get_vec_normalize_env(), out)
    result = _result(config, model, wall, out, eval_cb)
    write_json(out / "training.json", result)
    venv.close()
    eval_env.close()
    return result


def train(algo: str, out: Path, **options: Any) -> dict[str, Any]:
    """Plan and run one training (the keywords of :func:`plan_training`)."""
    return run_training(plan_training(algo, out, **options))


def _save_model(model: Any, path: Path) -> None:
    """``model.save`` to a temporary name, then renamed: no half-written model file."""
    partial = path.with_name(f".{path.stem}.partial.zip")
    model.save(partial)
    os.replace(partial, path)


def _save_normalization(vec_normalize: Any, folder: Path) -> None:
    """The statistics as JSON (what evaluation loads) and as SB3's pickle (to resume training)."""
    from baselines.controllers.normalization import save_statistics

    folder.mkdir(parents=True, exist_ok=True)
    save_statistics(vec_normalize, folder / "normalization.json")
    partial = folder / ".vecnormalize.partial.pkl"
    vec_normalize.save(str(partial))
    os.replace(partial, folder / "vecnormalize.pkl")


def _normalization_saver(folder: Path) -> Any:
    """EvalCallback's ``callback_on_new_best``: store the normalisation statistics beside best."""
    from stable_baselines3.common.callbacks import BaseCallback

    class SaveNormalization(BaseCallback):
        def _on_step(self) -> bool:
            normalizer = self.model.get_vec_normalize_env()
            if normalizer is not None:
                _save_normalization(normalizer, folder)
            return True

    return SaveNormalization()


def _best_success(path: Path) -> float | None:
    if not path.exists():
        return None
    data = np.load(path)
    if "successes" not in data or data["successes"].size == 0:
        return None
    return float(np.max(np.mean(data["successes"], axis=1)))


def _holds_something(path: Path) -> bool:
    return path.is_file() or (path.is_dir() and any(path.iterdir()))


def _written(out: Path) -> str:
    names = [
        name
        for name in (
            "model.zip",
            "normalization.json",
            "vecnormalize.pkl",
            "best/",
            "checkpoints/",
            "eval/",
            "tb/",
            "config.json",
            "training.json",
        )
        if _holds_something(out / name.rstrip("/"))
    ]
    return ", ".join(names)


def _parser(prog: str) -> argparse.ArgumentParser:
    """The command line of ``baselines.learning.train``."""
    parser = cli.parser(prog, "mooring-gym-train", __doc__.splitlines()[0].rstrip("."))
    parser.add_argument("--algo", default="ppo", choices=ALGORITHMS)
    parser.add_argument("--scenario", default="none", choices=sorted(mooring_gym.SCENARIOS))
    parser.add_argument("--seed", type=cli.non_negative_int, default=0)
    parser.add_argument(
        "--seeds",
        type=cli.non_negative_int,
        nargs="+",
        default=None,
        help="train one run per seed into --out/seed_<s>/ and aggregate them (instead of --seed)",
    )
    parser.add_argument(
        "--backend",
        choices=BACKENDS,
        default=None,
        help="with --seeds: local (a process pool) or ray (default: ray with --address)",
    )
    parser.add_argument("--workers", type=cli.positive_int, default=1, help="with --seeds")
    parser.add_argument("--address", default=None, help="with --seeds: a Ray cluster's address")
    parser.add_argument(
        "--total-timesteps",
        type=cli.positive_int,
        default=None,
        help="training budget in env steps (default: n_timesteps of the hyperparameter file)",
    )
    parser.add_argument(
        "--out", type=Path, default=None, help="run folder (default runs/<algo>-<scenario>)"
    )
    parser.add_argument("--overwrite", action="store_true", help="replace an existing run folder")
    parser.add_argument(
        "--hyperparams",
        type=Path,
        default=None,
        help="rl-zoo hyperparameter file (default: the packaged hyperparams/<algo>.yml)",
    )
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        type=_parse_override,
        default=[],
        metavar="KEY=VALUE",
        help="override one hyperparameter, e.g. --set n_envs=16 --set learning_rate=1e-4",
    )
    parser.add_argument(
        "--eval-freq", type=cli.positive_int, default=100_000, help="env steps between evaluations"
    )
    parser.add_argument("--eval-episodes", type=cli.positive_int, default=4)
    parser.add_argument(
        "--checkpoint-freq", type=cli.positive_int, default=1_000_000, help="env steps"
    )
    parser.add_argument(
        "--residual-on",
        default=None,
        metavar="distilled:PATH",
        help="learn a correction of this distilled NMPC instead of a policy from scratch",
    )
    parser.add_argument(
        "--residual-scale",
        type=float,
        default=None,
        help="with --residual-on: the largest change of each normalised action component "
        f"(default {DEFAULT_RESIDUAL_SCALE})",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--verbose", type=int, default=0)
    # A world flag left out: the hyperparameters' env_kwargs, else the env's default.
    add_world_flags(parser, defaults=False)
    return parser


def _plan_one(
    args: argparse.Namespace, seed: int, folder: Path, command: str, evaluation_required: bool
) -> TrainingPlan:
    """The training plan of one seed from the command line (UsageError for a bad option)."""
    try:
        return plan_training(
            args.algo,
            folder,
            scenario=args.scenario,
            seed=seed,
            total_timesteps=args.total_timesteps,
            hyperparams=args.hyperparams,
            overrides=dict(args.overrides),
            eval_freq=args.eval_freq,
            eval_episodes=args.eval_episodes,
            checkpoint_freq=args.checkpoint_freq,
            progress_bar=not args.no_progress,
            verbose=args.verbose,
            command=command,
            overwrite=args.overwrite,
            residual_on=args.residual_on,
            residual_scale=(
                DEFAULT_RESIDUAL_SCALE if args.residual_scale is None else args.residual_scale
            ),
            evaluation_required=evaluation_required,
            world={name: getattr(args, name, None) for name in WORLD_OPTIONS},
        )
    except ValueError as exc:
        raise cli.UsageError(str(exc)) from None


@cli.command("python -m baselines.train")
def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Command-line entry point (``mooring-gym-train``)."""
    prog = "python -m baselines.train"
    parser = _parser(prog)
    words = sys.argv[1:] if argv is None else argv
    args = parser.parse_args(words)
    out = args.out or Path("runs") / f"{args.algo}-{args.scenario}"
    command = shlex.join(["python", "-m", "baselines.learning.train", *words])

    seeds = args.seeds
    backend = args.backend or ("ray" if args.address else "local")

    def plan_one(seed: int, folder: Path) -> TrainingPlan:
        return _plan_one(args, seed, folder, command, evaluation_required=seeds is not None)

    def plan() -> tuple[list[TrainingPlan], str]:
        contrib = ("sb3_contrib",) * (args.algo in SB3_CONTRIB_CLASSES)
        needed = ("yaml", "stable_baselines3", "torch", *contrib)
        for module in needed:
            cli.require_extra(module, f"training {args.algo}")
        if args.residual_scale is not None and args.residual_on is None:
            raise cli.UsageError("--residual-scale goes with --residual-on")
        if seeds is None:
            if args.backend or args.address or args.workers != 1:
                raise cli.UsageError("--backend, --workers and --address go with --seeds")
            one = plan_one(args.seed, out)
            return [one], "overwrite" if one.fresh_out else "new"
        if len(set(seeds)) != len(seeds):
            raise cli.UsageError(f"--seeds repeats a seed: {seeds}")
        if backend == "ray":
            cli.require_extra("ray", "--backend ray")
        if args.address and backend != "ray":
            raise cli.UsageError("--address is a Ray cluster's: it goes with --backend ray")
        cli.check_workers(args.workers)
        mode = cli.prepare_out(out, overwrite=args.overwrite)
        return [plan_one(seed, out / f"seed_{seed}") for seed in seeds], mode

    plans, mode = cli.run(prog, plan)
    if seeds is None:
        with cli.writing(out, mode, overwrite=args.overwrite):
            result = run_training(plans[0])
        print(
            f"trained {args.algo} for {result['timesteps']} steps in {result['wall_time_s']:.0f} "
            f"s ({result['steps_per_s']:.0f} steps/s); best evaluation success rate "
            f"{result['best_eval_success_rate']}; wrote {out}/: {_written(out)}"
        )
        return result
    from baselines.learning.train_sweep import aggregate, train_seeds

    with cli.writing(out, mode, overwrite=args.overwrite):
        results = train_seeds(plans, run_training, backend, args.workers, args.address)
        figure = importlib.util.find_spec("matplotlib") is not None
        summary = aggregate([p.out for p in plans], out, figure=figure)
    final = summary["final_success_rate"]
    print(
        f"trained {args.algo} with seeds {seeds}; final evaluation success "
        f"{final['value']:.2f} (95 % interval {final['low']:.2f}–"
        f"{final['high']:.2f}); wrote {out}/seed_*/, aggregate.json"
        + (", learning_curves.png" if figure else "")
    )
    return {"runs": results, "aggregate": summary}


if __name__ == "__main__":
    main()
