"""Single-env throughput of InlineMooring-v0 against Gymnasium's CartPole-v1, as JSON.

Both are made with ``gymnasium.make`` (default wrappers: TimeLimit, OrderEnforcing,
PassiveEnvChecker), stepped with pre-drawn random actions and reset on episode end, in the same
process, alternating repeats so that machine noise hits both alike. InlineMooring-v0 runs with the
full step ``info`` (the default), with ``info="lean"`` (for training) and with
``plant="realistic"`` (full info). Reports the medians over repeats and the median of the
per-repeat ratios to CartPole, and the realistic plant's median ratio to the paper plant's.

    python benchmarks/bench_env.py [--steps 20000] [--repeats 5] [--out results.json]
"""

from __future__ import annotations

import argparse
import statistics

from common import emit, steps_per_second

import mooring_gym


def main(argv: list[str] | None = None) -> dict[str, object]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000, help="steps per repeat")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--scenario", default="heavy", choices=sorted(mooring_gym.SCENARIOS))
    parser.add_argument("--out", help="also write the JSON to this file")
    args = parser.parse_args(argv)

    full, lean, realistic, cartpole = [], [], [], []
    for r in range(args.repeats):
        full.append(steps_per_second("InlineMooring-v0", args.steps, r, scenario=args.scenario))
        cartpole.append(steps_per_second("CartPole-v1", args.steps, r))
        lean.append(
            steps_per_second("InlineMooring-v0", args.steps, r, scenario=args.scenario, info="lean")
        )
        realistic.append(
            steps_per_second(
                "InlineMooring-v0", args.steps, r, scenario=args.scenario, plant="realistic"
            )
        )

    def figures(runs: list[float]) -> dict[str, float]:
        return {"median": statistics.median(runs), "min": min(runs), "max": max(runs)}

    def ratio(runs: list[float]) -> float:
        return statistics.median(m / c for m, c in zip(runs, cartpole, strict=True))

    result = {
        "benchmark": "single_env_random_actions",
        "env": "InlineMooring-v0",
        "scenario": args.scenario,
        "steps_per_repeat": args.steps,
        "repeats": args.repeats,
        "inline_mooring_steps_per_s": figures(full),
        "inline_mooring_lean_info_steps_per_s": figures(lean),
        "cartpole_steps_per_s": figures(cartpole),
        "ratio_to_cartpole": ratio(full),
        "lean_info_ratio_to_cartpole": ratio(lean),
        "target_ratio_to_cartpole": 0.25,
        "realistic_plant_steps_per_s": figures(realistic),
        "realistic_plant_ratio_to_cartpole": ratio(realistic),
        "realistic_plant_over_paper_plant": statistics.median(
            m / p for m, p in zip(realistic, full, strict=True)
        ),
        "target_realistic_over_paper": 0.7,
    }
    return emit(result, args.out)


if __name__ == "__main__":
    main()
