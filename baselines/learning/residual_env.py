"""The SB3 VecEnv of residual training: the agent's actions are corrections on a base policy.

See :mod:`baselines.controllers.residual` for the composition. The wrapper sits directly on the
batched env
(below ``VecMonitor`` and ``VecNormalize``), so the base policy reads raw observations while the
agent reads normalised ones, as each was trained.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from baselines.controllers.distilled_policy import OutputPolicy
from baselines.controllers.residual import compose

__all__ = ["ResidualVecEnv"]


class ResidualVecEnv(VecEnvWrapper):
    """``venv`` acting on ``compose(base(o), action, scale)`` for the agent's ``action``."""

    def __init__(self, venv: VecEnv, base: OutputPolicy, scale: float) -> None:
        super().__init__(venv)
        self.base, self.scale = base, scale
        self._observations: Any = None  # the batched env's (n, 28) array

    def reset(self) -> Any:
        """Reset the vessels; their observations are the base policy's next input."""
        self._observations = self.venv.reset()
        return self._observations

    def step_async(self, actions: np.ndarray) -> None:
        """Apply the agent's residuals on the base policy's actions for the last observations."""
        if self._observations is None:
            raise RuntimeError("ResidualVecEnv: step_async before reset")
        base, _ = self.base.predict(self._observations)
        self.venv.step_async(compose(base, actions, self.scale))

    def step_wait(self) -> Any:
        """The step's results; their observations are the base policy's next input."""
        observations, rewards, dones, infos = self.venv.step_wait()
        self._observations = observations  # after an episode's end: the next one's first
        return observations, rewards, dones, infos
