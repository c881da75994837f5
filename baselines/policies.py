"""Turn a ``--policy`` spec into an object with stable-baselines3's ``predict``.

Specs: ``nmpc``, ``pd``, ``random``, ``ALGO:PATH`` for a stable-baselines3 model file
(ALGO one of ``SB3_ALGORITHMS``; a ``vecnormalize.pkl`` beside the model, or ``PATH`` with
``.zip`` replaced by ``_vecnormalize.pkl``, is applied to the observations), or
``package.module:factory`` for a user's callable ``factory(env) -> policy``.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any

import numpy as np

from baselines.pd_tracker import PDPathTracker
from baselines.random_policy import RandomPolicy

__all__ = ["BUILTIN_POLICIES", "SB3_ALGORITHMS", "make_policy"]

BUILTIN_POLICIES = ("nmpc", "pd", "random")
SB3_ALGORITHMS = ("a2c", "ddpg", "ppo", "sac", "td3", "tqc")


class SB3Policy:
    """A stable-baselines3 model, with its VecNormalize observation statistics if saved."""

    def __init__(
        self, model: Any, obs_rms: Any = None, clip_obs: float = 10.0, epsilon: float = 1e-8
    ) -> None:
        self.model = model
        self.obs_rms, self.clip_obs, self.epsilon = obs_rms, clip_obs, epsilon

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        """The model's action for a (normalised) observation."""
        obs = np.asarray(observation, dtype=np.float32)
        if self.obs_rms is not None:
            obs = np.clip(
                (obs - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.epsilon),
                -self.clip_obs,
                self.clip_obs,
            ).astype(np.float32)
        return self.model.predict(
            obs, state=state, episode_start=episode_start, deterministic=deterministic
        )


def _load_sb3(algo: str, path: str) -> SB3Policy:
    if algo == "tqc":
        module = importlib.import_module("sb3_contrib")
    else:
        module = importlib.import_module("stable_baselines3")
    cls = getattr(module, algo.upper())
    file = Path(path)
    if not file.exists():
        raise ValueError(f"--policy {algo}:{path}: no such model file")
    model = cls.load(str(file), device="cpu")
    obs_rms, clip_obs, eps = None, 10.0, 1e-8
    for stats in (
        file.with_name("vecnormalize.pkl"),
        file.with_name(file.stem + "_vecnormalize.pkl"),
    ):
        if stats.exists():
            import pickle

            with open(stats, "rb") as fh:
                vn = pickle.load(fh)
            if getattr(vn, "norm_obs", True):
                obs_rms, clip_obs, eps = vn.obs_rms, vn.clip_obs, vn.epsilon
            break
    return SB3Policy(model, obs_rms, clip_obs, eps)


def make_policy(spec: str, env: Any, seed: int | None = None, **nmpc_options: Any) -> Any:
    """Build the policy named by ``spec`` for ``env`` (see the module docstring)."""
    if spec == "nmpc":
        from baselines.nmpc import NMPCConfig, NMPCPolicy

        return NMPCPolicy(env, NMPCConfig(**nmpc_options))
    if spec == "pd":
        return PDPathTracker.from_env(env)
    if spec == "random":
        return RandomPolicy(env.action_space, seed)
    if ":" in spec:
        head, tail = spec.split(":", 1)
        if head.lower() in SB3_ALGORITHMS:
            return _load_sb3(head.lower(), tail)
        try:
            factory = getattr(importlib.import_module(head), tail)
        except (ImportError, AttributeError) as exc:
            raise ValueError(f"--policy {spec}: cannot import {tail!r} from {head!r}") from exc
        return factory(env)
    raise ValueError(
        f"--policy must be one of {list(BUILTIN_POLICIES)}, ALGO:PATH with ALGO in "
        f"{list(SB3_ALGORITHMS)}, or module:factory; got {spec!r}"
    )
