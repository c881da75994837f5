"""stable-baselines3's batch convention for ``predict``, shared by the baseline policies.

One observation in, one action out; a batch of observations (an extra leading axis) in, a batch
of actions out.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

import numpy as np

from mooring_gym.observation import ESTIMATE_FIELDS, OBSERVATION_FIELDS

__all__ = ["OBSERVATION_SHAPE", "OBSERVATION_SIZES", "Policy", "act_on_each"]

OBSERVATION_SHAPE = (len(OBSERVATION_FIELDS),)
OBSERVATION_SIZES = (len(OBSERVATION_FIELDS), len(OBSERVATION_FIELDS) + len(ESTIMATE_FIELDS))
"""The observation's lengths: ``observation="standard"`` and ``"estimate"``."""


@runtime_checkable
class Policy(Protocol):
    """What the evaluation, the comparison and SB3's ``evaluate_policy`` call: SB3's ``predict``.

    Every policy of ``baselines`` (the NMPC, the PD tracker, random actions, a loaded SB3 model)
    and any object with this method can be evaluated.
    """

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        """Actions for observations (batched as SB3: (28,) → (3,), (n, 28) → (n, 3))."""
        ...


def act_on_each(
    observation: np.ndarray, act: Callable[[np.ndarray], np.ndarray], owner: str
) -> np.ndarray:
    """``act`` on one observation (28,), or on each row of a batch (n, 28), as float32 actions.

    (Or 40 fields, ``observation="estimate"``'s: the first 28 are the same.)
    """
    obs = np.asarray(observation, dtype=np.float64)
    if obs.ndim == 1 and obs.shape[0] in OBSERVATION_SIZES:
        return np.asarray(act(obs), dtype=np.float32)
    if obs.ndim == 2 and obs.shape[1] in OBSERVATION_SIZES:
        return np.stack([np.asarray(act(o), dtype=np.float32) for o in obs])
    sizes = " or ".join(str(k) for k in OBSERVATION_SIZES)
    raise ValueError(
        f"{owner}.predict: observation must have shape (k,) or (n, k), k = {sizes}, got {obs.shape}"
    )
