"""What ``observation="estimate"`` costs the batched env, as JSON.

Vessel-steps per second of the native batched env on the realistic world (realistic plant,
standard gusts, RTK sensors) with random actions, with the standard observation and with the
EKF's estimate appended (one filter per vessel, updated in Python every step): the median of
``--repeats`` paired runs, each after a CartPole-v1 run, and the ratios. Run it pinned to one
core:

    taskset -c 1 python benchmarks/bench_estimate_observation.py [--envs 32] [--out FILE]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from common import cartpole_steps_per_second, emit

from mooring_gym.envs.vector import InlineMooringVectorEnv

WORLD = {"plant": "realistic", "gusts": "standard", "sensors": "rtk", "scenario": "mild"}


def vessel_steps_per_second(observation: str, n: int, seconds: float, seed: int) -> float:
    """Vessel-steps per second of the batched env of ``n`` vessels with ``observation``."""
    env = InlineMooringVectorEnv(num_envs=n, observation=observation, info="lean", **WORLD)
    env.reset(seed=seed)
    actions = np.random.default_rng(seed).uniform(-1.0, 1.0, (64, n, 3))
    env.step(actions[0])  # warm up
    count, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        env.step(actions[count & 63])
        count += 1
    return count * n / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=32, help="vessels of the batched env")
    parser.add_argument("--seconds", type=float, default=3.0, help="per measurement")
    parser.add_argument("--repeats", type=int, default=5, help="paired runs (median)")
    parser.add_argument("--out", help="also write the JSON to this file")
    args = parser.parse_args()
    runs: dict[str, list[float]] = {"standard": [], "estimate": [], "cartpole": []}
    for k in range(args.repeats):
        runs["cartpole"].append(cartpole_steps_per_second())
        for observation in ("standard", "estimate"):
            rate = vessel_steps_per_second(observation, args.envs, args.seconds, k)
            runs[observation].append(rate)
    ratios = [e / s for e, s in zip(runs["estimate"], runs["standard"], strict=True)]
    medians = {name: statistics.median(values) for name, values in runs.items()}
    emit(
        {
            "what": "vessel-steps/s of the batched env, the realistic world, random actions",
            "world": WORLD,
            "num_envs": args.envs,
            "standard_steps_per_s": medians["standard"],
            "estimate_steps_per_s": medians["estimate"],
            "cartpole_steps_per_s": medians["cartpole"],
            "estimate_to_standard": statistics.median(ratios),
            "estimate_step_in_cartpole_steps": medians["cartpole"] / medians["estimate"],
            "standard_step_in_cartpole_steps": medians["cartpole"] / medians["standard"],
            "runs": runs,
        },
        args.out,
    )


if __name__ == "__main__":
    main()
