"""What makes an agent learn InlineMooring-v0: short training runs with one setting changed.

    python -m studies.ablate_learning [--algo ppo|sac|tqc] [--steps 1500000] [--seeds 0 1]
                                         [--workers 2] [--out runs/ablation] [--variants 0 7]

Each variant trains ``--algo`` with its packaged hyperparameters (``baselines/hyperparams/``) and
one change, for ``--steps`` env steps per seed, through ``baselines.learning.train``, on scenario
``none``; it reports the success rate of the last 100 training episodes (from the variant's own
start distribution), the best success of the evaluation callback (the protocol start), the
throughput, and how and where the final model's episode from the protocol start ends (its
outcome, remaining distance to the berth, closest approach and peak speed; the evaluation
folder is ``protocol/`` in the run's). PPO's variants remove one learning aid; the off-policy
agents' (SAC, TQC) test the suspects of their failure: the reward's scale, exploration (gSDE),
the entropy target, the gradient steps per transition, the paper plant's unphysical top speed
(the realistic-plant variant trains and evaluates on ``plant="realistic"``) and the crash
penalties. Prints JSON and writes ``ablation.json`` to ``--out``; progress goes to stderr. A
variant and seed whose run folder in ``--out`` holds a finished training (``training.json``, of
the same ``--steps``) is read from it, not trained again, so an interrupted or extended ablation
runs only what is missing (its wall time is then the training's own). ``--variants`` runs the
variants of those numbers only (their order in ``VARIANTS``, which also numbers the run folders).
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import json
import multiprocessing
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from baselines.common.files import print_json, provenance
from baselines.learning.train import load_hyperparams, train
from baselines.running.compare import peak_speed
from baselines.running.evaluate import evaluate
from baselines.running.plots import load_trajectory
from baselines.running.protocol import EvalConfig

_PPO = load_hyperparams("ppo")
_OFF_POLICY = load_hyperparams("sac")
_OFF_POLICY_VARIANTS: dict[str, dict[str, Any]] = {
    "shipped configuration": {},
    # PPO learns with VecNormalize's reward scaling; the off-policy files leave the raw reward.
    "reward normalisation (norm_reward, as PPO)": {
        "normalize": {**_OFF_POLICY["normalize"], "norm_reward": True}
    },
    # State-dependent exploration: smooth noise instead of a new draw every 0.8 s step.
    "gSDE exploration (use_sde)": {"use_sde": True},
    # SB3's automatic target is -dim(A) = -3; half the entropy per action dimension.
    "lower entropy target (-6)": {"target_entropy": -6.0},
    # 16 vessels with 4 gradient steps per batch: 1/4 update per transition instead of 1/8.
    "twice the updates per transition (16 vessels)": {"n_envs": 16},
    # The paper's plant has a top speed of tens of m/s (linear damping frozen at 2 m/s); the
    # realistic plant's resistance curve sets a real Kempenaar's.
    "the realistic plant (quadratic resistance, thrust lag)": {
        "env_kwargs": {**_OFF_POLICY["env_kwargs"], "plant": "realistic"}
    },
    # Undirected exploration ends every early episode on a -100 crash, the quay contacts in the
    # last 100 m (studies/explore_offpolicy.py); a tenth of it against the same shaping.
    "crash penalties a tenth (-10)": {
        "env_kwargs": {
            **_OFF_POLICY["env_kwargs"],
            "reward_weights": {"quay_contact": 10.0, "left_area": 10.0},
        }
    },
    # The one suspect that moved the agent, with PPO's reward scaling: the two changes together.
    "crash penalties a tenth with reward normalisation": {
        "normalize": {**_OFF_POLICY["normalize"], "norm_reward": True},
        "env_kwargs": {
            **_OFF_POLICY["env_kwargs"],
            "reward_weights": {"quay_contact": 10.0, "left_area": 10.0},
        },
    },
}

VARIANTS: dict[str, dict[str, dict[str, Any]]] = {
    "ppo": {
        "shipped configuration": {},
        "without the berth beacon and arrival bonus": {
            "env_kwargs": {**_PPO["env_kwargs"], "reward_weights": {"berth": 0.0, "arrival": 0.0}}
        },
        "SB3's default initial action noise (log_std_init 0)": {
            "policy_kwargs": {**_PPO["policy_kwargs"], "log_std_init": 0.0}
        },
        "the default start near w_0 (no curriculum)": {"env_kwargs": {}},
    },
    "sac": _OFF_POLICY_VARIANTS,
    "tqc": _OFF_POLICY_VARIANTS,
}
"""Algorithm → variant name → hyperparameter overrides."""


def _protocol_episode(algo: str, folder: Path, overrides: dict[str, Any]) -> dict[str, Any]:
    """The final model's episode from the protocol start in calm water: how and where it ends.

    Scenario ``none`` from w_0 at rest has no random draw, so one episode is the agent's; it is
    evaluated on the variant's plant, into ``folder/protocol`` (kept, and read if there).
    """
    out = folder / "protocol"
    if not (out / "summary.json").is_file():
        plant = overrides.get("env_kwargs", {}).get("plant", "paper")
        config = EvalConfig(
            policy=f"{algo}:{folder / 'model.zip'}", scenarios=("none",), episodes=1, plant=plant
        )
        evaluate(config, out, figures=False, quiet=True)
    with open(out / "episodes.csv", newline="") as fh:
        (episode,) = csv.DictReader(fh)
    traj = load_trajectory(out / "trajectories" / "none_000.csv")
    remaining = traj["remaining_m"]
    return {
        "outcome": episode["outcome"],
        "duration_s": float(episode["duration_s"]),
        "remaining_distance_m": float(remaining[-1]),
        "closest_to_berth_m": float(remaining.min()),
        "peak_speed_mps": peak_speed(traj),
        "mean_cte_m": float(episode["mean_cte_m"]),
    }


def _folder(out: str, algo: str, name: str, seed: int) -> Path:
    """The run folder of a variant and seed inside ``--out``."""
    return Path(out) / f"{list(VARIANTS[algo]).index(name)}-seed{seed}"


def _run(task: tuple[str, str, int, int, str]) -> dict[str, Any]:
    algo, name, seed, steps, out = task
    folder = _folder(out, algo, name, seed)
    finished = folder / "training.json"
    if finished.is_file():  # a run of an earlier invocation: read, not trained again
        result = json.loads(finished.read_text())
        wall_time = result["wall_time_s"]
    else:
        start = time.perf_counter()
        result = train(
            algo,
            folder,
            seed=seed,
            total_timesteps=steps,
            overrides=VARIANTS[algo][name],
            eval_freq=100_000,
            checkpoint_freq=10 * steps,
            progress_bar=False,
        )
        wall_time = time.perf_counter() - start
    return {
        "variant": name,
        "seed": seed,
        "train_success_rate_last_100": result["train_success_rate_last_100"],
        "best_eval_success_rate": result["best_eval_success_rate"],
        "steps_per_s": result["steps_per_s"],
        "wall_time_s": wall_time,
        "protocol_episode": _protocol_episode(algo, folder, VARIANTS[algo][name]),
    }


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """The command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--algo", choices=sorted(VARIANTS), default="ppo")
    parser.add_argument("--steps", type=int, default=1_500_000)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("runs/ablation"))
    parser.add_argument(
        "--variants", type=int, nargs="+", default=None, help="their numbers (default: all)"
    )
    args = parser.parse_args(argv)
    every = list(VARIANTS[args.algo])
    chosen = every if args.variants is None else []
    for number in dict.fromkeys(args.variants or []):  # each once, in the order given
        if not 0 <= number < len(every):
            parser.error(f"--variants: {number} is not one of 0-{len(every) - 1} ({args.algo})")
        chosen.append(every[number])
    variants = {name: VARIANTS[args.algo][name] for name in chosen}
    tasks = [
        (args.algo, name, seed, args.steps, str(args.out))
        for name in variants
        for seed in args.seeds
    ]
    for algo, name, seed, steps, out in tasks:  # before the first run: no mixed budgets
        finished = _folder(out, algo, name, seed) / "training.json"
        if finished.is_file():
            budget = json.loads(finished.read_text()).get("total_timesteps")
            if budget != steps:
                parser.error(f"{finished.parent}: a run of {budget} steps, not --steps {steps}")
    runs: list[dict[str, Any]] = []
    results: Iterator[dict[str, Any]]
    with contextlib.ExitStack() as stack:
        if args.workers > 1:
            pool = stack.enter_context(multiprocessing.get_context("spawn").Pool(args.workers))
            results = pool.imap_unordered(_run, tasks)
        else:
            results = map(_run, tasks)
        for run in results:
            runs.append(run)
            print(
                f"[{len(runs)}/{len(tasks)}] {run['variant']}, seed {run['seed']}: training "
                f"success {run['train_success_rate_last_100']}, best evaluation "
                f"{run['best_eval_success_rate']} ({run['wall_time_s']:.0f} s)",
                file=sys.stderr,
                flush=True,
            )
    runs.sort(key=lambda r: (list(variants).index(r["variant"]), r["seed"]))
    summary = {
        name: {
            "train_success_rate_last_100": [
                r["train_success_rate_last_100"] for r in runs if r["variant"] == name
            ],
            "best_eval_success_rate": [
                r["best_eval_success_rate"] for r in runs if r["variant"] == name
            ],
            "steps_per_s": [r["steps_per_s"] for r in runs if r["variant"] == name],
        }
        for name in variants
    }
    result = {
        "benchmark": f"{args.algo}_learning_ablation",
        "scenario": "none",
        "steps_per_run": args.steps,
        "seeds": args.seeds,
        "variants": summary,
        "runs": runs,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    return print_json({**result, "provenance": provenance()}, args.out / "ablation.json")


if __name__ == "__main__":
    main()
