"""What every benchmark script shares: the machine's description, the CartPole reference, output."""

from __future__ import annotations

import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from baselines.common.files import print_json, provenance


def platform_info() -> dict[str, Any]:
    """Versions and machine, to read a figure against."""
    return {
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "gymnasium": gym.__version__,
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
    }


def steps_per_second(env_id: str, steps: int, seed: int = 0, **kwargs: object) -> float:
    """Steps per second of ``gymnasium.make(env_id, **kwargs)``.

    Pre-drawn random actions; the env is reset on episode end.
    """
    env = gym.make(env_id, **kwargs)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(1024)]
    start = time.perf_counter()
    for k in range(steps):
        _, _, terminated, truncated, _ = env.step(actions[k & 1023])
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed


def cartpole_steps_per_second(steps: int = 50_000) -> float:
    """Gymnasium's CartPole-v1 through ``gymnasium.make``: the machine's speed right now."""
    return steps_per_second("CartPole-v1", steps)


def emit(result: dict[str, Any], out: str | None) -> dict[str, Any]:
    """Print the result as JSON with the machine and, with ``out``, write it to that file too."""
    made = {**result, **platform_info(), "provenance": provenance()}
    return print_json(made, Path(out) if out else None)
