"""stable-baselines3's ``VecEnv`` interface on the native batched InlineMooring-v0.

    from mooring_gym.envs.sb3 import InlineMooringSB3VecEnv
    venv = VecNormalize(VecMonitor(InlineMooringSB3VecEnv(num_envs=64, scenario="mild")))
    PPO("MlpPolicy", venv).learn(100_000)

SB3 resets finished envs itself and expects the last observation of an episode in
``infos[i]["terminal_observation"]``; the batched env runs in Gymnasium's SAME_STEP autoreset mode,
which gives exactly that. Each ``infos[i]`` of a finished episode also carries ``outcome``,
``episode_kpis`` (the single env's ``info["episode_kpis"]``), ``is_success`` (mooring success, which
SB3's callbacks log as a success rate) and ``TimeLimit.truncated``. Needs the ``rl`` extra.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from mooring_gym.envs.vector import InlineMooringVectorEnv
from mooring_gym.info import EPISODE_KPIS_KEY
from mooring_gym.task import MAX_EPISODE_STEPS

__all__ = ["InlineMooringSB3VecEnv"]


class InlineMooringSB3VecEnv(VecEnv):
    """The batched env as a stable-baselines3 ``VecEnv``.

    Args:
        num_envs: Number of vessels.
        max_episode_steps: Truncation after this many steps (default: the registration's 1000).
        **kwargs: The single env's options (scenario, vessel, actuators, ...), and render_mode.
            ``info`` defaults to ``"lean"`` here: SB3's ``infos`` are built from the episode-end
            keys only, so the batched env need not form the full layout every step.
    """

    def __init__(
        self, num_envs: int = 1, max_episode_steps: int | None = MAX_EPISODE_STEPS, **kwargs: Any
    ) -> None:
        self.venv = InlineMooringVectorEnv(
            num_envs=num_envs,
            max_episode_steps=max_episode_steps,
            autoreset_mode=AutoresetMode.SAME_STEP,
            **{"info": "lean", **kwargs},
        )
        self._actions: np.ndarray | None = None
        super().__init__(
            self.venv.num_envs, self.venv.single_observation_space, self.venv.single_action_space
        )

    def reset(self) -> np.ndarray:
        """Reset all vessels (with the seeds of :meth:`seed`, once)."""
        seeds = None if all(s is None for s in self._seeds) else list(self._seeds)
        obs, _ = self.venv.reset(seed=seeds)
        self._reset_seeds()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        """Store the actions of the next step."""
        self._actions = np.asarray(actions)

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        """Step all vessels; finished ones are reset and their last observation kept in infos."""
        if self._actions is None:
            raise RuntimeError("InlineMooringSB3VecEnv: step_async() must come before step_wait()")
        obs, reward, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if dones.any():
            final = info["final_info"]
            episode = final[EPISODE_KPIS_KEY]
            for i in np.flatnonzero(dones):
                kpis = {k: v[i] for k, v in episode.items() if not k.startswith("_")}
                infos[i] = {
                    "terminal_observation": info["final_obs"][i],
                    "TimeLimit.truncated": bool(truncated[i] and not terminated[i]),
                    "outcome": final["outcome"][i],
                    "is_success": bool(final["is_success"][i]),
                    EPISODE_KPIS_KEY: kpis,
                }
        return obs, reward.astype(np.float32), dones, infos

    def close(self) -> None:
        """Close the batched env."""
        self.venv.close()

    def render(self, mode: str | None = None) -> np.ndarray | None:
        """The first vessel's top-down view (``render_mode="rgb_array"``)."""
        return self.venv.render()

    def get_images(self) -> Sequence[np.ndarray | None]:
        """The first vessel's view (the others are not drawn)."""
        return [self.venv.render()]

    # The vessels share one configuration: the batched env's, its world's and its task's.
    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """An attribute of the (shared) configuration, once per index.

        Looked up on the batched env, then its ``World``, then its ``Task``.
        """
        for source in (self.venv, self.venv.world, self.venv.task):
            if hasattr(source, attr_name):
                value = getattr(source, attr_name)
                return [value for _ in self._indices(indices)]
        raise AttributeError(f"InlineMooringSB3VecEnv: no attribute {attr_name!r}")

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Not supported: the vessels share one configuration."""
        raise AttributeError(
            "InlineMooringSB3VecEnv: the vessels share one configuration; "
            "build a new env to change it"
        )

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        """Call a method of the batched env (the vessels share its configuration), per index."""
        method = getattr(self.venv, method_name)
        return [method(*method_args, **method_kwargs) for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        """No vessel is wrapped."""
        return [False for _ in self._indices(indices)]

    def _indices(self, indices: VecEnvIndices) -> Iterable[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices
