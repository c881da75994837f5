"""What an off-policy agent's first exploration meets: episodes under undirected action noise.

    python -m studies.explore_offpolicy [--steps 64000] [--out results/explore_offpolicy.json]

SAC and TQC act uniformly at random for their first ``learning_starts`` steps and then from a
tanh-Gaussian whose spread starts near that of the uniform draw; PPO starts from a Gaussian of
σ = exp(-1) ≈ 0.37 about zero (``log_std_init -1``, which its ablation shows it needs). Each
noise here drives 32 vessels of the off-policy training env (``baselines/hyperparams/sac.yml``:
scenario ``none``, the curriculum start anywhere on the route) for ``--steps`` env steps, on the
paper's plant and on the realistic one, and counts how the episodes end, where along the route
(the remaining distance to the berth), how long they last, the highest speed over ground and
the reward per step apart from the terminal penalty. No learner is involved. Prints JSON and
writes it to ``--out``.
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from baselines.common.files import print_json, provenance
from baselines.learning.train import load_hyperparams
from mooring_gym.envs.sb3 import InlineMooringSB3VecEnv
from mooring_gym.observation import OBSERVATION_INDEX

VESSELS = 32
_SURGE, _SWAY = OBSERVATION_INDEX["surge"], OBSERVATION_INDEX["sway"]
_REMAINING = OBSERVATION_INDEX["remaining_distance"]

NOISES = {
    "uniform on [-1, 1] (SAC/TQC before learning_starts)": None,
    "Gaussian σ 0.37 about zero, clipped (PPO's log_std_init -1)": 0.37,
}
"""Noise name → σ of a zero-mean Gaussian, or None for the uniform draw."""


def explore(plant: str, sigma: float | None, steps: int, seed: int) -> dict[str, Any]:
    """Drive the training env with the noise; the episodes' endings, lengths, speeds, rewards."""
    kwargs = dict(load_hyperparams("sac")["env_kwargs"])
    env = InlineMooringSB3VecEnv(num_envs=VESSELS, scenario="none", plant=plant, **kwargs)
    env.seed(seed)
    rng = np.random.default_rng(seed)
    obs = env.reset()
    outcomes: Counter[str] = Counter()
    where: dict[str, list[float]] = {}  # outcome -> remaining distance at the end [m]
    lengths: list[int] = []
    running = np.zeros(VESSELS, dtype=int)
    step_rewards: list[float] = []
    terminal_rewards: list[float] = []
    peak = 0.0
    for _ in range(steps // VESSELS):
        if sigma is None:
            action = rng.uniform(-1.0, 1.0, (VESSELS, 3))
        else:
            action = np.clip(rng.normal(0.0, sigma, (VESSELS, 3)), -1.0, 1.0)
        observed, reward, done, infos = env.step(action.astype(np.float32))
        obs = np.asarray(observed)
        running += 1
        for i in range(VESSELS):
            final = infos[i].get("terminal_observation") if done[i] else None
            speed_obs = final if final is not None else obs[i]
            peak = max(peak, float(np.hypot(speed_obs[_SURGE], speed_obs[_SWAY])))
            if done[i]:
                outcomes[infos[i]["outcome"]] += 1
                where.setdefault(infos[i]["outcome"], []).append(float(speed_obs[_REMAINING]))
                lengths.append(int(running[i]))
                running[i] = 0
                terminal_rewards.append(float(reward[i]))
            else:
                step_rewards.append(float(reward[i]))
    env.close()
    episodes = sum(outcomes.values())
    return {
        "plant": plant,
        "episodes": episodes,
        "outcomes": {k: v / episodes for k, v in sorted(outcomes.items())} if episodes else {},
        "episode_steps_median": float(np.median(lengths)) if lengths else None,
        "remaining_distance_quartiles_m": {
            k: [float(q) for q in np.percentile(v, [25, 50, 75])] for k, v in sorted(where.items())
        },
        "peak_speed_mps": peak,
        "reward_per_step_mean": float(np.mean(step_rewards)),
        "reward_per_step_std": float(np.std(step_rewards)),
        "terminal_reward_mean": float(np.mean(terminal_rewards)) if terminal_rewards else None,
    }


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """The command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=64_000, help="env steps per noise and plant")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("runs/explore_offpolicy.json"))
    args = parser.parse_args(argv)
    runs = [
        {"noise": name, **explore(plant, sigma, args.steps, args.seed)}
        for name, sigma in NOISES.items()
        for plant in ("paper", "realistic")
    ]
    out = {
        "benchmark": "offpolicy_exploration",
        "scenario": "none",
        "vessels": VESSELS,
        "steps_per_run": args.steps,
        "runs": runs,
    }
    return print_json({**out, "provenance": provenance()}, args.out)


if __name__ == "__main__":
    main()
