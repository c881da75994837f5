"""How precise must an imitation of the NMPC be? The NMPC's own success with its action perturbed.

    python -m studies.nmpc_action_noise [--sigmas 0 0.005 0.01 0.02] [--time-constant 10]
        [--scenarios mild heavy] [--episodes 30] [--seed 100] [--workers 2]
        [--learner results/distilled-fourth/policy.npz] [--out results/nmpc_action_noise.json]

The NMPC drives the paper protocol (the start at w_0, the default presets and NMPC) with the
DART noise of ``baselines.learning.distill`` added to every action it applies: a first-order
Gauss–Markov process of standard deviation σ per action component (normalised thrusts and
azimuth command) and time constant τ, clipped to the action's bounds; the NMPC replans from the
state the perturbed action reached. A distilled learner's error is a function of the state, not
noise, but a perturbation of the same size says what an action error of that size costs the
closed loop: if the teacher itself fails under it, so will a learner whose error is that large.
Per σ and scenario: the outcomes, the moored count, the mean |CTE| and the RMS of the applied
perturbation per action component. With ``--learner`` a distilled policy drives the same
episodes without noise and the NMPC labels every state it visits (as in a DAgger iteration):
its RMS action error against those labels is then on the same scale as the perturbations. The
azimuth command's differences are wrapped to [-1, 1) (it is an angle over π). The episodes are
seeds ``--seed`` + e (100-129 by default: not the protocol's 0-29). Prints JSON and writes it to
``--out``; progress goes to stderr.
"""

from __future__ import annotations

import argparse
import contextlib
import multiprocessing
import sys
import time
from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from baselines.common.files import print_json, provenance
from baselines.controllers.distilled_policy import DistilledPolicy
from baselines.learning.distill import LabelJob, LabelResult, label_episode
from baselines.running.protocol import EvalConfig
from mooring_gym.thrusters import wrap_azimuth_command

COMPONENTS = ("azimuth_force", "bow_force", "azimuth_command")


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """The command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sigmas", type=float, nargs="+", default=[0.0, 0.005, 0.01, 0.02])
    parser.add_argument("--time-constant", type=float, default=10.0, help="τ [s]")
    parser.add_argument("--scenarios", nargs="+", default=["mild", "heavy"])
    parser.add_argument("--episodes", type=int, default=30)
    parser.add_argument("--seed", type=int, default=100)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--learner", type=Path, default=None, help="a distilled policy.npz")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    for sigma in args.sigmas:
        if not 0.0 <= sigma <= 1.0:
            parser.error(f"--sigmas: {sigma} is not in [0, 1]")
    if not 0.0 <= args.time_constant < float("inf"):
        parser.error(f"--time-constant: {args.time_constant} is not a time >= 0 s")
    learner = None
    if args.learner is not None:
        try:
            learner = DistilledPolicy.load(args.learner).arrays()
        except (OSError, ValueError) as exc:
            parser.error(f"--learner: {exc}")
    world = EvalConfig(policy="nmpc", scenarios=tuple(args.scenarios), seed=args.seed)
    drivers: list[tuple[str, float, dict[str, np.ndarray] | None]] = [
        ("nmpc", sigma, None) for sigma in args.sigmas
    ]
    if learner is not None:
        drivers.append((str(args.learner), 0.0, learner))
    jobs = [
        LabelJob(
            world,
            scenario,
            0,
            e,
            args.seed + e,
            1.0 if arrays is None else 0.0,  # β: who drives
            arrays,
            sigma,
            args.time_constant,
        )
        for _, sigma, arrays in drivers
        for scenario in args.scenarios
        for e in range(args.episodes)
    ]
    start = time.perf_counter()
    results: list[LabelResult] = []
    with contextlib.ExitStack() as stack:
        if args.workers > 1:
            pool = stack.enter_context(multiprocessing.get_context("spawn").Pool(args.workers))
            done: Iterator[LabelResult] = pool.imap_unordered(label_episode, jobs)
        else:  # in this process
            done = map(label_episode, jobs)
        for result in done:
            results.append(result)
            job = result.job
            driver = "learner" if job.learner is not None else f"σ {job.action_noise:g}"
            print(
                f"[{len(results)}/{len(jobs)}] {driver} {job.scenario} seed "
                f"{job.seed}: {result.outcome}",
                file=sys.stderr,
                flush=True,
            )
    runs = []
    for name, sigma, arrays in drivers:
        for scenario in args.scenarios:
            mine = sorted(
                (
                    r
                    for r in results
                    if r.job.action_noise == sigma
                    and r.job.scenario == scenario
                    and (r.job.learner is None) == (arrays is None)
                ),
                key=lambda r: r.job.seed,
            )
            perturbation = np.concatenate([r.applied - r.labels for r in mine]).astype(float)
            perturbation[:, 2] = wrap_azimuth_command(perturbation[:, 2])
            ctes = [r.mean_cte_m for r in mine if r.mean_cte_m is not None]
            outcomes = Counter(r.outcome for r in mine)
            runs.append(
                {
                    "driver": name,
                    "sigma": sigma,
                    "scenario": scenario,
                    "episodes": len(mine),
                    "moored": outcomes["moored"],
                    "outcomes": dict(sorted(outcomes.items())),
                    "failed_seeds": [r.job.seed for r in mine if r.outcome != "moored"],
                    "mean_cte_m": float(np.mean(ctes)) if ctes else None,
                    "rms_perturbation": dict(
                        zip(COMPONENTS, np.sqrt(np.mean(perturbation**2, axis=0)), strict=True)
                    ),
                }
            )
    out = {
        "benchmark": "nmpc_action_noise",
        "time_constant_s": args.time_constant,
        "seeds": [args.seed, args.seed + args.episodes - 1],
        "runs": runs,
        "wall_time_s": time.perf_counter() - start,
    }
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
    return print_json({**out, "provenance": provenance()}, args.out)


if __name__ == "__main__":
    main()
