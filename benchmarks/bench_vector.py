"""Throughput of the batched InlineMooring-v0 against Gymnasium's sync/async vectorisation, as JSON.

Env-steps per second (vessels × steps / s) with random actions for the native vector env at several
N: the median of ``--repeats`` runs, each after a CartPole-v1 run, with the median ratio of the
pairs (it follows the machine's speed from run to run); also with zero thrust at N = 1024, where
episodes and so resets are rarer, and with ``info="lean"`` at N = 1024. Then ``"sync"`` and
``"async"`` at N = 16, ``"sync"`` at N = 1024, the stable-baselines3 adapter at N = 256, the
realistic plant at N = 1024 (and its ratio to the paper plant's), and the
Python memory per vessel of the native env. Run it pinned to one core for the single-process
figures:

    taskset -c 1 python benchmarks/bench_vector.py [--seconds 2] [--repeats 7] [--out results.json]

``--large`` and ``--memory-envs`` shrink the N = 1024 comparisons and the memory count (the keys
name the N used) for a smoke run.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
import tracemalloc

import gymnasium as gym
import numpy as np
from common import cartpole_steps_per_second, emit

import mooring_gym

NATIVE_SIZES = (1, 16, 256, 1024, 4096)


def rate(step, n: int, seconds: float) -> float:
    """Vessel-steps per second of ``step()`` over about ``seconds``."""
    step()  # warm up
    count, start = 0, time.perf_counter()
    while True:
        step()
        count += 1
        elapsed = time.perf_counter() - start
        if elapsed >= seconds and count >= 5:
            return n * count / elapsed


def vector(
    mode: str,
    n: int,
    seconds: float,
    scenario: str,
    repeats: int = 1,
    zero: bool = False,
    info: str = "full",
    plant: str = "paper",
) -> dict[str, object]:
    """Median env-steps/s over ``repeats`` runs (random actions, or zero thrust)."""
    env = gym.make_vec(
        mooring_gym.ENV_ID,
        num_envs=n,
        vectorization_mode=mode,
        scenario=scenario,
        info=info,
        plant=plant,
    )
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = [rng.uniform(-1, 1, (n, 3)).astype(np.float32) for _ in range(16)]
    if zero:
        actions = [np.zeros((n, 3), dtype=np.float32)]
    k = iter(range(10**12))
    runs, reference = [], []
    for _ in range(repeats):
        # CartPole just before each run: the ratio follows the machine's speed from run to run.
        reference.append(cartpole_steps_per_second(20_000))
        runs.append(rate(lambda: env.step(actions[next(k) % len(actions)]), n, seconds))
    env.close()
    return {
        "num_envs": n,
        "env_steps_per_s": float(np.median(runs)),
        # The least disturbed run (as timeit's minimum): on a shared host the median drifts.
        "best_env_steps_per_s": float(max(runs)),
        "runs": runs,
        "cartpole_steps_per_s": reference,
        "over_cartpole": float(np.median(np.array(runs) / np.array(reference))),
    }


def memory_per_env(n: int = 4096) -> float:
    """Bytes allocated by Python for one vessel of the native env (tracemalloc, after reset)."""
    tracemalloc.start()
    env = gym.make_vec(mooring_gym.ENV_ID, num_envs=n, vectorization_mode="vector_entry_point")
    env.reset(seed=0)
    env.step(np.zeros((n, 3)))
    base = gym.make_vec(mooring_gym.ENV_ID, num_envs=1, vectorization_mode="vector_entry_point")
    base.reset(seed=0)
    current, _ = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return current / (n + 1)


def sb3_adapter(n: int, seconds: float, scenario: str) -> dict[str, float]:
    from mooring_gym.envs.sb3 import InlineMooringSB3VecEnv

    env = InlineMooringSB3VecEnv(num_envs=n, scenario=scenario)
    env.seed(0)
    env.reset()
    rng = np.random.default_rng(0)
    actions = [rng.uniform(-1, 1, (n, 3)).astype(np.float32) for _ in range(16)]
    k = iter(range(10**12))

    def step() -> None:
        env.step_async(actions[next(k) % 16])
        env.step_wait()

    return {"num_envs": n, "env_steps_per_s": rate(step, n, seconds)}


def main(argv: list[str] | None = None) -> dict[str, object]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=2.0, help="per measurement")
    parser.add_argument("--scenario", default="heavy", choices=sorted(mooring_gym.SCENARIOS))
    parser.add_argument("--sizes", type=int, nargs="+", default=list(NATIVE_SIZES))
    parser.add_argument("--repeats", type=int, default=7, help="native runs per size (median)")
    parser.add_argument(
        "--large", type=int, default=1024, help="N of the zero-thrust, lean, realistic, sync runs"
    )
    parser.add_argument("--memory-envs", type=int, default=4096, help="N of the memory count")
    parser.add_argument("--out", help="also write the JSON to this file")
    args = parser.parse_args(argv)
    big = args.large
    native = []
    for n in args.sizes:
        print(f"native N={n} ...", file=sys.stderr, flush=True)
        native.append(vector("vector_entry_point", n, args.seconds, args.scenario, args.repeats))
    # Random actions end an episode every ~60 steps, so resets run every step; with zero thrust
    # (a drifting vessel) episodes last hundreds of steps, closer to a trained agent's.
    print(f"native N={big}, zero thrust ...", file=sys.stderr, flush=True)
    zero_1024 = vector("vector_entry_point", big, args.seconds, args.scenario, args.repeats, True)
    print(f'native N={big}, info="lean" ...', file=sys.stderr, flush=True)
    lean_1024 = vector(
        "vector_entry_point", big, args.seconds, args.scenario, args.repeats, info="lean"
    )
    print(f'native N={big}, plant="realistic" ...', file=sys.stderr, flush=True)
    realistic_1024 = vector(
        "vector_entry_point", big, args.seconds, args.scenario, args.repeats, plant="realistic"
    )
    print("sync / async N=16, SB3 adapter N=256 ...", file=sys.stderr, flush=True)
    sync = vector("sync", 16, args.seconds, args.scenario)
    async_ = vector("async", 16, args.seconds, args.scenario)
    print(f"sync N={big} ...", file=sys.stderr, flush=True)
    sync_1024 = vector("sync", big, args.seconds, args.scenario, 3)
    native16 = next((r for r in native if r["num_envs"] == 16), None)
    native_1024 = next((r for r in native if r["num_envs"] == big), None)
    by_n = {r["num_envs"]: r["env_steps_per_s"] for r in native}
    out = {
        "benchmark": "vector_env_throughput",
        "scenario": args.scenario,
        "actions": "uniform random",
        "native": native,
        f"native_{big}_zero_thrust": zero_1024,
        f"native_{big}_lean_info": lean_1024,
        f"native_{big}_realistic_plant": realistic_1024,
        # Each measurement's median ratio to CartPole in the same process, then their quotient.
        f"realistic_over_paper_at_{big}": (
            realistic_1024["over_cartpole"] / native_1024["over_cartpole"] if native_1024 else None
        ),
        "sync_16": sync,
        "async_16": async_,
        "sb3_adapter_256": sb3_adapter(256, args.seconds, args.scenario),
        "native_over_sync_at_16": (
            native16["env_steps_per_s"] / sync["env_steps_per_s"] if native16 else None
        ),
        f"sync_{big}": sync_1024,
        f"native_over_sync_at_{big}": (
            by_n[big] / sync_1024["env_steps_per_s"] if big in by_n else None
        ),
        "python_bytes_per_env": memory_per_env(args.memory_envs),
        "max_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "cartpole_steps_per_s": cartpole_steps_per_second(),
        "targets": {
            "native_1024_over_cartpole": 5.0,
            "native_over_sync": 30,
            "realistic_over_paper_at_1024": 0.7,
        },
    }
    return emit(out, args.out)


if __name__ == "__main__":
    main()
