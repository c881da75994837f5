"""Solve time of the NMPC per control iteration over one heavy-disturbance episode, as JSON.

For each solver configuration: median / p95 / max wall time of a solve [ms], iterations, solver
failures, and the episode's KPIs; Gymnasium's CartPole-v1 steps per second in the same process
as a reference for the machine's speed.

    python benchmarks/bench_nmpc.py [--configs default fatrop substeps2] [--horizon 20]
                                    [--seed 0] [--out results.json]
"""

from __future__ import annotations

import argparse
import sys
import time

import gymnasium as gym
import numpy as np
from common import cartpole_steps_per_second, emit

import mooring_gym
from baselines.controllers.nmpc import NMPCConfig, NMPCPolicy
from mooring_gym import StartDistribution

CONFIGS: dict[str, dict[str, object]] = {
    "default": {},
    "fatrop": {"solver": "fatrop"},
    "ipopt_compiled": {"compiled": True},
    "fast": {"solver": "fatrop", "compiled": True},
    "substeps2": {"stage_substeps": 2},
    "paper_azimuth_bounds": {"azimuth_limit": 3.141592653589793},
}


def run(
    name: str, overrides: dict[str, object], horizon: int, seed: int, scenario: str
) -> dict[str, object]:
    env = gym.make(
        mooring_gym.ENV_ID, scenario=scenario, start=StartDistribution(0.0, 0.0, 0.0, 0.0)
    )
    t0 = time.perf_counter()
    policy = NMPCPolicy(env, NMPCConfig(horizon=horizon, **overrides))
    build_s = time.perf_counter() - t0
    obs, info = env.reset(seed=seed)
    while True:
        action, _ = policy.predict(obs)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    times = np.array(policy.stats.times_ms)
    iters = np.array(policy.stats.iterations)
    ep = info["episode_kpis"]
    return {
        "config": name,
        "overrides": overrides,
        "horizon": horizon,
        "build_s": build_s,
        "solves": int(times.size),
        "solve_ms": {
            "median": float(np.median(times)),
            "p95": float(np.percentile(times, 95)),
            "max": float(times.max()),
            "mean": float(times.mean()),
        },
        "iterations": {
            "median": float(np.median(iters)),
            "mean": float(iters.mean()),
            "max": int(iters.max()),
        },
        "failures": policy.stats.failures,
        "outcome": ep["outcome"],
        "kpis": {k: ep[k] for k in ("mean_cte_m", "max_cte_m", "mean_he_deg", "max_he_deg")},
    }


def main(argv: list[str] | None = None) -> dict[str, object]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configs", nargs="+", default=list(CONFIGS), choices=list(CONFIGS))
    parser.add_argument("--horizon", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--scenario", default="heavy", choices=sorted(mooring_gym.SCENARIOS))
    parser.add_argument("--out", help="also write the JSON to this file")
    args = parser.parse_args(argv)
    results = []
    for name in args.configs:
        print(f"running {name} ...", file=sys.stderr, flush=True)
        results.append(run(name, CONFIGS[name], args.horizon, args.seed, args.scenario))
    out = {
        "benchmark": "nmpc_solve_time",
        "scenario": args.scenario,
        "seed": args.seed,
        "results": results,
        "cartpole_steps_per_s": cartpole_steps_per_second(),
        "targets_ms": {"default_median": 5, "default_max": 100, "fast_median": 2},
    }
    return emit(out, args.out)


if __name__ == "__main__":
    main()
