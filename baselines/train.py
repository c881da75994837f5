"""Train a stable-baselines3 agent on InlineMooring-v0 (the batched env), zoo-style.

    python -m baselines.train --algo ppo --scenario none --out runs/ppo-none
    mooring-gym-train --algo sac --total-timesteps 200000 --seed 1

Hyperparameters come from ``baselines/hyperparams.yml`` (or ``--hyperparams FILE``), keyed by env
id and algorithm; ``--set key=value`` overrides one (YAML-parsed). Training runs on
``InlineMooringSB3VecEnv`` (all vessels in one NumPy simulation) under ``VecMonitor`` and
``VecNormalize``. An ``EvalCallback`` runs the evaluation protocol's start (the first way-point,
at rest) deterministically every ``--eval-freq`` steps and keeps the best model; checkpoints go
to ``checkpoints/`` with their normalisation statistics, TensorBoard logs to ``tb/``.

The run folder gets ``model.zip`` + ``vecnormalize.pkl`` (the final agent), ``best/`` (the same
for the best evaluation), ``config.json`` (everything needed to repeat the run) and
``training.json`` (budget, wall time, final evaluation). ``python -m baselines.evaluate --policy
ppo:RUN/model.zip`` evaluates the agent like the NMPC.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import platform
import shlex
import sys
import time
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from stable_baselines3.common.callbacks import (
    BaseCallback,
    CallbackList,
    CheckpointCallback,
    EvalCallback,
)

import mooring_gym
from mooring_gym import StartDistribution

__all__ = ["ALGORITHMS", "load_hyperparams", "make_vec_env", "train"]

ALGORITHMS = ("ppo", "sac", "td3", "tqc")
#: Keys of a hyperparameter entry that configure the run rather than the algorithm.
RUN_KEYS = ("n_envs", "n_timesteps", "policy", "normalize", "env_kwargs", "policy_kwargs")
#: The evaluation protocol's start (``baselines.evaluate --start paper``).
PROTOCOL_START = StartDistribution(0.0, 0.0, 0.0, 0.0)


def _algorithm_class(algo: str) -> type:
    if algo == "tqc":
        from sb3_contrib import TQC

        return TQC
    import stable_baselines3

    return getattr(stable_baselines3, algo.upper())


def load_hyperparams(
    algo: str, path: Path | None = None, env_id: str = mooring_gym.ENV_ID
) -> dict[str, Any]:
    """The entry ``env_id`` / ``algo`` of a hyperparameter YAML file (default: the packaged one)."""
    if algo not in ALGORITHMS:
        raise ValueError(f"algo must be one of {list(ALGORITHMS)}, got {algo!r}")
    if path is None:
        text = resources.files("baselines").joinpath("hyperparams.yml").read_text()
    else:
        text = Path(path).read_text()
    table = yaml.safe_load(text) or {}
    if env_id not in table:
        raise ValueError(f"hyperparams: no entry for env {env_id!r}; found {sorted(table)}")
    if algo not in table[env_id]:
        raise ValueError(
            f"hyperparams: no entry for {env_id} / {algo}; found {sorted(table[env_id])}"
        )
    return dict(table[env_id][algo])


def env_options(env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """InlineMooring-v0 kwargs from a YAML mapping (``start`` becomes a StartDistribution)."""
    kwargs = dict(env_kwargs)
    start = kwargs.get("start")
    if isinstance(start, Mapping):
        start = dict(start)
        if "heading_deg" in start:
            start["heading"] = math.radians(float(start.pop("heading_deg")))
        fields = {f.name for f in dataclasses.fields(StartDistribution)}
        unknown = sorted(set(start) - fields)
        if unknown:
            raise ValueError(
                f"env_kwargs.start: unknown key(s) {unknown}; accepted: {sorted(fields)} "
                "and heading_deg"
            )
        kwargs["start"] = StartDistribution(**start)
    return kwargs


def make_vec_env(
    n_envs: int,
    scenario: str,
    env_kwargs: Mapping[str, Any],
    normalize: Mapping[str, Any] | None,
    gamma: float,
    seed: int,
    evaluation: bool = False,
) -> Any:
    """The batched env under VecMonitor (and VecNormalize), for training or for evaluation."""
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from mooring_gym.envs.sb3 import InlineMooringSB3VecEnv

    kwargs = env_options(env_kwargs)
    if evaluation:
        kwargs["start"] = PROTOCOL_START
    venv: Any = VecMonitor(InlineMooringSB3VecEnv(num_envs=n_envs, scenario=scenario, **kwargs))
    if normalize is not None:
        options = {"gamma": gamma, **dict(normalize)}
        if evaluation:
            options.update(training=False, norm_reward=False)
        venv = VecNormalize(venv, **options)
    venv.seed(seed)
    return venv


def _algorithm_kwargs(algo: str, params: Mapping[str, Any], n_actions: int) -> dict[str, Any]:
    kwargs = {k: v for k, v in params.items() if k not in RUN_KEYS}
    noise = kwargs.pop("action_noise", None)
    if noise is not None:
        from stable_baselines3.common.noise import NormalActionNoise

        if noise.get("type", "normal") != "normal":
            raise ValueError("action_noise.type: only 'normal' is supported")
        sigma = float(noise["sigma"])
        kwargs["action_noise"] = NormalActionNoise(np.zeros(n_actions), sigma * np.ones(n_actions))
    policy_kwargs = dict(params.get("policy_kwargs") or {})
    if policy_kwargs:
        kwargs["policy_kwargs"] = policy_kwargs
    return kwargs


def _parse_override(text: str) -> tuple[str, Any]:
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"--set takes key=value, got {text!r}")
    key, value = text.split("=", 1)
    return key.strip(), yaml.safe_load(value)


def train(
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
) -> dict[str, Any]:
    """Train one agent and write its run folder (see the module docstring).

    ``command`` is recorded in ``config.json`` (the command line, when run as one). Returns the
    contents of ``training.json``.
    """
    import torch

    if scenario not in mooring_gym.SCENARIOS:
        raise ValueError(
            f"scenario must be one of {sorted(mooring_gym.SCENARIOS)}, got {scenario!r}"
        )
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
    n_envs = int(params.get("n_envs", 1))
    gamma = float(params.get("gamma", 0.99))
    normalize = params.get("normalize")
    env_kwargs = dict(params.get("env_kwargs") or {})
    out.mkdir(parents=True, exist_ok=True)
    # One thread: the networks are small, and the env runs in this process too.
    torch.set_num_threads(1)

    venv = make_vec_env(n_envs, scenario, env_kwargs, normalize, gamma, seed)
    eval_env = make_vec_env(
        min(eval_episodes, 8), scenario, env_kwargs, normalize, gamma, seed + 10_000, True
    )
    cls = _algorithm_class(algo)
    model = cls(
        params.get("policy", "MlpPolicy"),
        venv,
        seed=seed,
        device="cpu",
        verbose=verbose,
        tensorboard_log=str(out / "tb"),
        **_algorithm_kwargs(algo, params, venv.action_space.shape[0]),
    )
    config = {
        "env_id": mooring_gym.ENV_ID,
        "algo": algo,
        "scenario": scenario,
        "seed": seed,
        "total_timesteps": budget,
        "hyperparams": params,
        "command": command,
    }
    (out / "config.json").write_text(json.dumps(config, indent=2, default=str) + "\n")
    # Callback frequencies count calls, i.e. steps of the whole batch.
    best = out / "best"
    eval_cb = EvalCallback(
        eval_env,
        n_eval_episodes=eval_episodes,
        eval_freq=max(eval_freq // n_envs, 1),
        best_model_save_path=str(best),
        log_path=str(out / "eval"),
        deterministic=True,
        verbose=verbose,
        callback_on_new_best=_SaveNormalization(best) if normalize is not None else None,
    )
    checkpoints = CheckpointCallback(
        save_freq=max(checkpoint_freq // n_envs, 1),
        save_path=str(out / "checkpoints"),
        name_prefix=algo,
        save_vecnormalize=normalize is not None,
    )
    start = time.perf_counter()
    model.learn(
        total_timesteps=budget,
        callback=CallbackList([checkpoints, eval_cb]),
        progress_bar=progress_bar,
        tb_log_name=algo,
    )
    wall = time.perf_counter() - start
    model.save(out / "model.zip")
    if normalize is not None:
        venv.save(str(out / "vecnormalize.pkl"))
    result = {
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
    (out / "training.json").write_text(json.dumps(result, indent=2, default=str) + "\n")
    venv.close()
    eval_env.close()
    return result


class _SaveNormalization(BaseCallback):
    """EvalCallback's ``callback_on_new_best``: store the VecNormalize statistics beside best."""

    def __init__(self, folder: Path) -> None:
        super().__init__()
        self.folder = folder

    def _on_step(self) -> bool:
        normalizer = self.model.get_vec_normalize_env()
        if normalizer is not None:
            self.folder.mkdir(parents=True, exist_ok=True)
            normalizer.save(str(self.folder / "vecnormalize.pkl"))
        return True


def _best_success(path: Path) -> float | None:
    if not path.exists():
        return None
    data = np.load(path)
    if "successes" not in data or data["successes"].size == 0:
        return None
    return float(np.max(np.mean(data["successes"], axis=1)))


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Command-line entry point (``mooring-gym-train``)."""
    parser = argparse.ArgumentParser(
        prog="python -m baselines.train", description=__doc__.splitlines()[0]
    )
    parser.add_argument("--algo", default="ppo", choices=ALGORITHMS)
    parser.add_argument("--scenario", default="none", choices=sorted(mooring_gym.SCENARIOS))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--total-timesteps", type=int, default=None, help="default: n_timesteps of the YAML"
    )
    parser.add_argument("--out", type=Path, default=None, help="default runs/<algo>-<scenario>")
    parser.add_argument("--hyperparams", type=Path, default=None, help="YAML file (zoo layout)")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        type=_parse_override,
        default=[],
        metavar="KEY=VALUE",
        help="override one hyperparameter, e.g. --set n_envs=16 --set learning_rate=1e-4",
    )
    parser.add_argument("--eval-freq", type=int, default=100_000, help="env steps between evals")
    parser.add_argument("--eval-episodes", type=int, default=4)
    parser.add_argument("--checkpoint-freq", type=int, default=1_000_000, help="env steps")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--verbose", type=int, default=0)
    args = parser.parse_args(argv)
    out = args.out or Path("runs") / f"{args.algo}-{args.scenario}"
    words = sys.argv[1:] if argv is None else argv
    command = shlex.join(["python", "-m", "baselines.train", *words])
    try:
        result = train(
            args.algo,
            out,
            scenario=args.scenario,
            seed=args.seed,
            total_timesteps=args.total_timesteps,
            hyperparams=args.hyperparams,
            overrides=dict(args.overrides),
            eval_freq=args.eval_freq,
            eval_episodes=args.eval_episodes,
            checkpoint_freq=args.checkpoint_freq,
            progress_bar=not args.no_progress,
            verbose=args.verbose,
            command=command,
        )
    except ValueError as exc:
        parser.error(str(exc))
    print(
        f"trained {args.algo} for {result['timesteps']} steps in {result['wall_time_s']:.0f} s "
        f"({result['steps_per_s']:.0f} steps/s); best evaluation success rate "
        f"{result['best_eval_success_rate']}; wrote {out}/model.zip, vecnormalize.pkl, best/, "
        "checkpoints/, tb/, training.json"
    )
    return result


if __name__ == "__main__":
    main()
