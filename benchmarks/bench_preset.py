"""Decision time of an NMPC preset on the all-effects world, as CartPole step-times, as JSON.

A decision is the whole ``predict`` (the EKF's update, the reference, the NLP solve). The
all-effects world: the realistic plant, standard gusts and RTK sensors, the paper's thrusters.
CartPole-v1's step time is measured in the same process before and after each variant (the
machine's speed varies severalfold); the figure is the median decision over the median of the
two CartPole step times. The issue's target: the realistic preset at ≤ 10 ms, ≤ 1,650 of them.

    python benchmarks/bench_preset.py [--variants default uncompiled] [--seeds 0 1]
                                      [--scenario heavy] [--steps N] [--out results.json]
"""

from __future__ import annotations

import argparse
import sys
import time

import gymnasium as gym
import numpy as np
from common import cartpole_steps_per_second, emit

import mooring_gym
from baselines.controllers.nmpc import NMPCPolicy, nmpc_config

VARIANTS: dict[str, dict[str, object]] = {
    "default": {"preset": "realistic"},  # the preset as it is: compiled IPOPT
    "uncompiled": {"preset": "realistic", "compiled": False},
    "fatrop": {"preset": "realistic", "solver": "fatrop"},
}
WORLD = {"plant": "realistic", "gusts": "standard", "sensors": "rtk"}
TARGET_CARTPOLE_STEPS = 1650


def run(
    options: dict[str, object], seed: int, scenario: str, steps: int | None
) -> dict[str, object]:
    """One episode from the protocol start (or its first ``steps``): decision times [ms]."""
    env = gym.make(
        mooring_gym.ENV_ID,
        scenario=scenario,
        start=mooring_gym.StartDistribution(0.0, 0.0, 0.0, 0.0),
        **WORLD,
    )
    policy = NMPCPolicy(env, nmpc_config(options))
    obs, info = env.reset(seed=seed)
    times = []
    while True:
        t0 = time.perf_counter()
        action, _ = policy.predict(obs)
        times.append((time.perf_counter() - t0) * 1e3)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated or len(times) == steps:
            break
    outcome = info["episode_kpis"]["outcome"] if "episode_kpis" in info else "unfinished"
    return {"seed": seed, "decisions_ms": times, "outcome": outcome}


def main(argv: list[str] | None = None) -> dict[str, object]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", nargs="+", default=["default"], choices=list(VARIANTS))
    parser.add_argument("--seeds", nargs="+", type=int, default=[0])
    parser.add_argument("--scenario", default="heavy", choices=sorted(mooring_gym.SCENARIOS))
    parser.add_argument("--steps", type=int, default=None, help="decisions per episode at most")
    parser.add_argument("--out", help="also write the JSON to this file")
    args = parser.parse_args(argv)
    results = []
    for name in args.variants:
        print(f"running {name} ...", file=sys.stderr, flush=True)
        before = cartpole_steps_per_second()
        episodes = [run(VARIANTS[name], seed, args.scenario, args.steps) for seed in args.seeds]
        after = cartpole_steps_per_second()
        step_ms = 1e3 / float(np.median([before, after]))
        decisions = np.concatenate([e["decisions_ms"] for e in episodes])
        median = float(np.median(decisions))
        results.append(
            {
                "variant": name,
                "options": VARIANTS[name],
                "decision_ms": {
                    "median": median,
                    "p95": float(np.percentile(decisions, 95)),
                    "max": float(decisions.max()),
                },
                "cartpole_step_ms": step_ms,
                "cartpole_steps_per_s": [before, after],
                "decision_in_cartpole_steps": median / step_ms,
                "meets_target": median / step_ms <= TARGET_CARTPOLE_STEPS,
                "outcomes": {str(e["seed"]): e["outcome"] for e in episodes},
            }
        )
    out = {
        "benchmark": "nmpc_preset_decision_time",
        "world": WORLD,
        "scenario": args.scenario,
        "seeds": args.seeds,
        "target_cartpole_steps": TARGET_CARTPOLE_STEPS,
        "results": results,
    }
    return emit(out, args.out)


if __name__ == "__main__":
    main()
