"""Decision time of distilled policies against CartPole-v1 in the same process, as JSON.

A policy is a distilled policy's ``.npz`` or any ``--policy`` spec (``ppo:MODEL.zip`` for a
residual on a distilled policy, for example).

Each policy drives one protocol episode per scenario (seed 0, the protocol start); every
``predict`` call is timed. Per repeat: the median and p95 over all decisions, and CartPole-v1's
steps per second measured just before; a decision's cost is reported as a ratio to a CartPole
step (median over repeats of ``decision time × CartPole steps/s``), which the machine's speed
cancels out of. The target: a median decision ≤ 0.2 ms (the distillation's), NMPC 3–4 ms.

    python benchmarks/bench_distilled.py [--policies results/distilled-fourth/policy.npz ...]
                                         [--repeats 3] [--out results.json]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from common import cartpole_steps_per_second, emit

import mooring_gym
from baselines.controllers.distilled_policy import (
    DistilledEnsemble,
    DistilledPolicy,
    load_distilled,
)
from baselines.controllers.policies import make_policy
from baselines.running.protocol import TRAJECTORY_COLUMNS, EvalConfig, run_episode

DEFAULT_POLICIES = (
    "results/distilled-fourth/policy.npz",
    "results/distilled-third/policy.npz",
)


def decision_times_ms(policy: Any, scenarios: tuple[str, ...]) -> np.ndarray:
    """Wall time of every ``predict`` over one protocol episode per scenario [ms].

    The episodes are the evaluation's own (``run_episode``), which times each decision.
    """
    config = EvalConfig(policy="pd")  # only its protocol env options are used
    column = TRAJECTORY_COLUMNS.index("decision_time_ms")
    times = []
    for scenario in scenarios:
        env = gym.make(mooring_gym.ENV_ID, **config.env_kwargs(scenario))
        _, rows = run_episode(env, policy, seed=0)
        times += [row[column] for row in rows]
        env.close()
    return np.asarray(times)


def load(spec: str) -> Any:
    """The policy of a distilled ``.npz`` (one learner or an ensemble) or of a ``--policy`` spec."""
    if spec.endswith(".npz") and ":" not in spec:
        return load_distilled(Path(spec))
    return make_policy(spec, gym.make(mooring_gym.ENV_ID))


def run(path: str, repeats: int, scenarios: tuple[str, ...]) -> dict[str, object]:
    policy = load(path)
    per_repeat = []
    for _ in range(repeats):
        cartpole = cartpole_steps_per_second()
        times = decision_times_ms(policy, scenarios)
        median = float(np.median(times))
        per_repeat.append(
            {
                "cartpole_steps_per_s": cartpole,
                "decisions": int(times.size),
                "median_ms": median,
                "p95_ms": float(np.percentile(times, 95)),
                "median_in_cartpole_steps": median * 1e-3 * cartpole,
            }
        )
    members = policy.members if isinstance(policy, DistilledEnsemble) else (policy,)
    network = members[0] if isinstance(members[0], DistilledPolicy) else None
    return {
        "policy": path,
        "members": None if network is None else len(members),
        "features": None if network is None else len(network.features),
        "hidden": None if network is None else [int(w.shape[0]) for w in network.weights[:-1]],
        "repeats": per_repeat,
        "median_ms": float(np.median([r["median_ms"] for r in per_repeat])),
        "median_in_cartpole_steps": float(
            np.median([r["median_in_cartpole_steps"] for r in per_repeat])
        ),
    }


def main(argv: list[str] | None = None) -> dict[str, object]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policies", nargs="+", default=list(DEFAULT_POLICIES))
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument(
        "--scenarios", nargs="+", default=list(mooring_gym.SCENARIOS), choices=mooring_gym.SCENARIOS
    )
    parser.add_argument("--out", help="also write the JSON to this file")
    args = parser.parse_args(argv)
    results = []
    for path in args.policies:
        print(f"timing {path} ...", file=sys.stderr, flush=True)
        results.append(run(path, args.repeats, tuple(args.scenarios)))
    out = {
        "benchmark": "distilled_decision_time",
        "scenarios": args.scenarios,
        "results": results,
        "target_median_ms": 0.2,
    }
    return emit(out, args.out)


if __name__ == "__main__":
    main()
