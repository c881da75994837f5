"""What the estimator costs per decision: the NMPC with and without the EKF, paired, as JSON.

Each seed runs one episode with the NMPC alone (the measured state and the episode's
disturbance) and one with the NMPC and the EKF (``estimator="ekf"``), in the same process,
alternating, with RTK sensors and the protocol start; a decision is the whole ``predict`` call
(filter update, reference, NLP solve). Reported: the median decision time of each, their ratio
(the issue's target: at most 1.3), the filter update's own median, and CartPole-v1 steps per
second measured in the same process.

    taskset -c 1 python benchmarks/bench_estimator.py --seeds 3 --out results/bench_estimator.json
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np
from common import cartpole_steps_per_second, emit

from baselines.controllers.nmpc import NMPCConfig, NMPCPolicy
from mooring_gym import StartDistribution
from mooring_gym.envs.inline_mooring import InlineMooringEnv


def episode(config: NMPCConfig, seed: int, scenario: str) -> dict[str, Any]:
    """One episode's decision times [ms] (whole predict calls) and outcome."""
    env = InlineMooringEnv(
        scenario=scenario, sensors="rtk", start=StartDistribution(0.0, 0.0, 0.0, 0.0)
    )
    policy = NMPCPolicy(env, config)
    obs, _ = env.reset(seed=seed)
    times = []
    updates = []
    while True:
        t0 = time.perf_counter()
        action, _ = policy.predict(obs)
        times.append((time.perf_counter() - t0) * 1e3)
        if "solve_time_ms" in policy.last_info:
            updates.append(times[-1] - policy.last_info["solve_time_ms"])
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    return {"times_ms": times, "outside_solve_ms": updates, "outcome": info["outcome"]}


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--scenario", default="heavy")
    parser.add_argument("--out", default=None)
    args = parser.parse_args(argv)
    runs: dict[str, list[dict[str, Any]]] = {"nmpc": [], "nmpc_ekf": []}
    configs = {"nmpc": NMPCConfig(), "nmpc_ekf": NMPCConfig(estimator="ekf")}
    cartpole = [cartpole_steps_per_second()]
    for seed in range(args.seeds):
        for name, config in configs.items():
            runs[name].append(episode(config, seed, args.scenario))
        cartpole.append(cartpole_steps_per_second())
    result: dict[str, Any] = {
        "scenario": args.scenario,
        "sensors": "rtk",
        "seeds": args.seeds,
        "cartpole_steps_per_s_median": float(np.median(cartpole)),
    }
    for name, episodes in runs.items():
        times = np.concatenate([e["times_ms"] for e in episodes])
        outside = np.concatenate([e["outside_solve_ms"] for e in episodes])
        result[name] = {
            "decisions": int(times.size),
            "decision_median_ms": float(np.median(times)),
            "decision_p95_ms": float(np.percentile(times, 95)),
            "outside_solve_median_ms": float(np.median(outside)),
            "outcomes": [e["outcome"] for e in episodes],
        }
    result["decision_ratio_ekf_to_nmpc"] = (
        result["nmpc_ekf"]["decision_median_ms"] / result["nmpc"]["decision_median_ms"]
    )
    emit(result, args.out)
    return result


if __name__ == "__main__":
    main()
