"""Uniform random actions behind stable-baselines3's ``predict`` signature (a lower bound)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from baselines.common.batching import act_on_each

__all__ = ["RandomPolicy", "build_policy", "check_policy"]


class RandomPolicy:
    """Samples the action space; seeded, so runs are repeatable.

    Args:
        action_space: The env's action space.
        seed: Seed of the action space's RNG.
    """

    def __init__(self, action_space: gym.spaces.Box, seed: int | None = None) -> None:
        self.action_space = action_space
        self.action_space.seed(seed)

    def seed(self, seed: int | None) -> None:
        """Restart the action stream from ``seed``.

        The evaluation calls it at every episode start with the episode's seed, so that an
        episode's actions do not depend on the episodes a worker ran before it.
        """
        self.action_space.seed(seed)

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, None]:
        """A random action (a batch of them for a batch of observations)."""
        return act_on_each(observation, lambda _: self.action_space.sample(), "RandomPolicy"), None


def check_policy(kind: str, argument: str, nmpc_options: dict[str, Any]) -> None:
    """``--policy random`` takes nothing to check (see :mod:`baselines.controllers.policies`)."""


def build_policy(kind: str, argument: str, env: Any, seed: int | None, nmpc_options: Any) -> Any:
    """``--policy random``: uniform actions of ``env``'s action space, seeded."""
    return RandomPolicy(env.action_space, seed)
