"""The same NMPC sweep through the local process pool and through a local Ray, as JSON.

3 scenarios × 10 episodes of the NMPC from the protocol start, on ``--workers`` cores: the wall
time of each backend, Ray's start apart (a sweep on a running cluster does not pay it), Ray's
overhead over the pool with and without it, and whether the records are equal (they must be: the
backends only schedule).

    python benchmarks/bench_sweep.py [--episodes 10] [--workers 2] [--out results.json]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from common import cartpole_steps_per_second, emit

from baselines.running.sweep import comparable_records, load_spec, sweep


def main(argv: list[str] | None = None) -> dict[str, object]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", help="also write the JSON to this file")
    args = parser.parse_args(argv)
    spec = load_spec(
        {"policies": ["nmpc"], "scenarios": ["none", "mild", "heavy"], "episodes": args.episodes}
    )
    import ray

    times: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        sweep(spec, Path(tmp) / "local", "local", args.workers, figures=False, quiet=True)
        times["local"] = time.perf_counter() - start
        # Ray's start apart: a sweep on a running cluster does not pay it.
        start = time.perf_counter()
        ray.init(num_cpus=args.workers, log_to_driver=False)
        times["ray_start"] = time.perf_counter() - start
        start = time.perf_counter()
        sweep(spec, Path(tmp) / "ray", "ray", args.workers, figures=False, quiet=True)
        times["ray"] = time.perf_counter() - start
        ray.shutdown()
        equal = comparable_records(Path(tmp) / "local") == comparable_records(Path(tmp) / "ray")
    result = {
        "benchmark": "sweep_backends",
        "episodes": spec.episodes,
        "workers": args.workers,
        "pool_wall_time_s": times["local"],
        "ray_start_s": times["ray_start"],
        "ray_wall_time_s": times["ray"],
        "ray_overhead": times["ray"] / times["local"] - 1.0,
        "ray_overhead_with_start": (times["ray"] + times["ray_start"]) / times["local"] - 1.0,
        "target_ray_overhead": 0.10,
        "records_equal": equal,
        "cartpole_steps_per_s": cartpole_steps_per_second(),
    }
    return emit(result, args.out)


if __name__ == "__main__":
    main()
