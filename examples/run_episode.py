"""Run one InlineMooring-v0 episode, print the paper's KPIs and save a rendered picture.

    python examples/run_episode.py [--scenario none|mild|heavy] [--seed 0] [--policy pd|random]
                                   [--out runs/episode]

Writes to ``--out``: ``final.png`` (the top-down view at the end of the episode), ``kpis.json``
(the episode-end KPIs and the disturbance) and ``trajectory.csv`` (one row per 0.8 s step).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
from pathlib import Path

import gymnasium as gym
import numpy as np

import mooring_gym
from baselines import PDPathTracker, RandomPolicy
from mooring_gym.info import trajectory_row


def save_png(frame: np.ndarray, path: Path) -> None:
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    import pygame

    pygame.image.save(pygame.surfarray.make_surface(np.transpose(frame, (1, 0, 2))), str(path))


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="none", choices=sorted(mooring_gym.SCENARIOS))
    parser.add_argument("--actuators", default="paper", choices=["paper", "realistic"])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--policy", default="pd", choices=["pd", "random"])
    parser.add_argument("--out", type=Path, default=Path("runs/episode"))
    args = parser.parse_args(argv)

    env = gym.make(
        mooring_gym.ENV_ID,
        scenario=args.scenario,
        actuators=args.actuators,
        render_mode="rgb_array",
    )
    obs, info = env.reset(seed=args.seed)
    policy = (
        PDPathTracker.from_env(env)
        if args.policy == "pd"
        else RandomPolicy(env.action_space, args.seed)
    )
    rows = []
    while True:
        action, _ = policy.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        rows.append(trajectory_row(info, reward))
        if terminated or truncated:
            break
    args.out.mkdir(parents=True, exist_ok=True)
    save_png(env.render(), args.out / "final.png")
    env.close()
    with open(args.out / "trajectory.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    episode = {
        k: (None if isinstance(v, float) and math.isnan(v) else v)
        for k, v in info["episode_kpis"].items()
    }
    result = {
        "scenario": args.scenario,
        "actuators": args.actuators,
        "seed": args.seed,
        "policy": args.policy,
        "episode": episode,
        "disturbance": info["disturbance"],
        "return": float(sum(r["reward"] for r in rows)),
    }
    (args.out / "kpis.json").write_text(json.dumps(result, indent=2) + "\n")

    print(f"InlineMooring-v0  scenario={args.scenario}  seed={args.seed}  policy={args.policy}")
    print(
        f"  outcome             {episode['outcome']}  (mooring success: "
        f"{episode['mooring_success']})"
    )
    print(
        f"  approach  mean|CTE| {episode['mean_cte_m']:.3f} m   max|CTE| "
        f"{episode['max_cte_m']:.3f} m"
    )
    print(
        f"            mean|HE|  {episode['mean_he_deg']:.3f} deg max|HE|  "
        f"{episode['max_he_deg']:.3f} deg"
    )
    arrival = episode["arrival_time_s"]
    print(
        f"  arrival at {'never' if arrival is None else f'{arrival:.1f} s'}, hold checks passed "
        f"{episode['hold_checks_passed']}, duration {episode['duration_s']:.1f} s"
    )
    print(
        f"  wrote {args.out / 'final.png'}, {args.out / 'kpis.json'}, {args.out / 'trajectory.csv'}"
    )
    return result


if __name__ == "__main__":
    main()
