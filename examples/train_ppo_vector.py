"""Train PPO for a few thousand steps on the native batched InlineMooring-v0 (smoke-sized).

    python examples/train_ppo_vector.py [--num-envs 64] [--total-timesteps 8192]
                                        [--scenario none] [--out runs/ppo-vector]

stable-baselines3 drives the batched env through its ``VecEnv`` adapter, with ``VecMonitor``
(episode statistics) and ``VecNormalize`` (observation and reward normalisation) on top. It saves
``model.zip``, ``normalization.json`` (the observation statistics as data, which the
evaluation loads) and ``vecnormalize.pkl`` (SB3's pickle, to resume training);
``python -m baselines.evaluate --policy ppo:runs/ppo-vector/model.zip`` evaluates the result like
any other policy. This is the plumbing; a budget that learns to moor is the subject of the RL
benchmark.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

import mooring_gym
from baselines.controllers.normalization import save_statistics
from mooring_gym.envs.sb3 import InlineMooringSB3VecEnv


def main(argv: list[str] | None = None) -> PPO:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-envs", type=int, default=64)
    parser.add_argument("--total-timesteps", type=int, default=8192)
    parser.add_argument("--scenario", default="none", choices=sorted(mooring_gym.SCENARIOS))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("runs/ppo-vector"))
    args = parser.parse_args(argv)

    venv = VecNormalize(
        VecMonitor(InlineMooringSB3VecEnv(num_envs=args.num_envs, scenario=args.scenario))
    )
    venv.seed(args.seed)
    n_steps = max(8, min(128, args.total_timesteps // args.num_envs))
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=n_steps,
        batch_size=min(256, n_steps * args.num_envs),
        seed=args.seed,
        device="cpu",
        verbose=0,
    )
    start = time.perf_counter()
    model.learn(total_timesteps=args.total_timesteps, progress_bar=False)
    elapsed = time.perf_counter() - start
    args.out.mkdir(parents=True, exist_ok=True)
    model.save(args.out / "model.zip")
    venv.save(str(args.out / "vecnormalize.pkl"))  # to resume training (a pickle)
    save_statistics(venv, args.out / "normalization.json")  # to act (plain data)
    print(
        f"trained {model.num_timesteps} steps on {args.num_envs} vessels in {elapsed:.1f} s "
        f"({model.num_timesteps / elapsed:.0f} steps/s); wrote {args.out}/model.zip, "
        "normalization.json and vecnormalize.pkl"
    )
    return model


if __name__ == "__main__":
    main()
