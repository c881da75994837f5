"""What makes PPO learn InlineMooring-v0: short training runs with one learning aid removed.

    python benchmarks/ablate_learning.py [--steps 1500000] [--seeds 0 1] [--workers 2]
                                         [--out runs/ablation]

Each variant trains PPO with the packaged hyperparameters (``baselines/hyperparams/ppo.yml``) and
one change, for ``--steps`` env steps per seed, through ``baselines.train``; it reports the success
rate of the last 100 training episodes (from the variant's own start distribution) and the best
success of the evaluation callback (the protocol start). Prints JSON and writes
``ablation.json`` to ``--out``; progress goes to stderr.
"""

from __future__ import annotations

import argparse
import contextlib
import multiprocessing
import sys
import time
from pathlib import Path
from typing import Any

from common import emit

from baselines.train import load_hyperparams, train

_BASE_ENV = load_hyperparams("ppo")["env_kwargs"]
_BASE_POLICY = load_hyperparams("ppo")["policy_kwargs"]

VARIANTS: dict[str, dict[str, Any]] = {
    "shipped configuration": {},
    "without the berth beacon and arrival bonus": {
        "env_kwargs": {**_BASE_ENV, "reward_weights": {"berth": 0.0, "arrival": 0.0}}
    },
    "SB3's default initial action noise (log_std_init 0)": {
        "policy_kwargs": {**_BASE_POLICY, "log_std_init": 0.0}
    },
    "the default start near w_0 (no curriculum)": {"env_kwargs": {}},
}
"""Variant name → hyperparameter overrides."""


def _run(task: tuple[str, int, int, str]) -> dict[str, Any]:
    name, seed, steps, out = task
    folder = Path(out) / f"{list(VARIANTS).index(name)}-seed{seed}"
    start = time.perf_counter()
    result = train(
        "ppo",
        folder,
        seed=seed,
        total_timesteps=steps,
        overrides=VARIANTS[name],
        eval_freq=100_000,
        checkpoint_freq=10 * steps,
        progress_bar=False,
    )
    return {
        "variant": name,
        "seed": seed,
        "train_success_rate_last_100": result["train_success_rate_last_100"],
        "best_eval_success_rate": result["best_eval_success_rate"],
        "wall_time_s": time.perf_counter() - start,
    }


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1_500_000)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("runs/ablation"))
    args = parser.parse_args(argv)
    tasks = [(name, seed, args.steps, str(args.out)) for name in VARIANTS for seed in args.seeds]
    runs: list[dict[str, Any]] = []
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
    runs.sort(key=lambda r: (list(VARIANTS).index(r["variant"]), r["seed"]))
    summary = {
        name: {
            "train_success_rate_last_100": [
                r["train_success_rate_last_100"] for r in runs if r["variant"] == name
            ],
            "best_eval_success_rate": [
                r["best_eval_success_rate"] for r in runs if r["variant"] == name
            ],
        }
        for name in VARIANTS
    }
    out = {
        "benchmark": "ppo_learning_ablation",
        "scenario": "none",
        "steps_per_run": args.steps,
        "seeds": args.seeds,
        "variants": summary,
        "runs": runs,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    return emit(out, str(args.out / "ablation.json"))


if __name__ == "__main__":
    main()
