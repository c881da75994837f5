"""A stable-baselines3 model as a policy: ``--policy ALGO:PATH[@STATS]``.

``ALGO`` is one of :data:`baselines.controllers.policies.SB3_ALGORITHMS` and must be the algorithm
the file
was saved by (read from the zip's parameter names, nothing unpickled). The observation
normalisation comes from ``STATS`` if given (a ``normalization.json`` written by
``baselines.learning.train``, a stable-baselines3 ``vecnormalize.pkl`` the user trusts, or
``none``),
otherwise from the JSON beside the model (``<stem>_normalization.json`` or the folder's
``normalization.json``), otherwise none. A model trained as a residual (``baselines.learning.train
--residual-on``) acts on the base policy named by the ``residual.json`` beside it
(:mod:`baselines.controllers.residual`). A pickle is never loaded unless named. Loading the model
zip itself
uses stable-baselines3's ``load``, which unpickles parts of the
file: load only models you trust.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from baselines.common.batching import OBSERVATION_SIZES
from baselines.controllers.normalization import (
    ObservationFilter,
    announce,
    find_statistics,
    load_statistics,
)
from baselines.controllers.policies import SB3_ALGORITHMS, sb3_class
from baselines.controllers.residual import ResidualPolicy, find_residual, load_residual
from mooring_gym.observation import OBSERVATION_FIELDS

__all__ = [
    "SB3Policy",
    "build_policy",
    "check_policy",
    "frame_stack_of_model",
    "load_sb3",
    "saved_algorithm",
    "sb3_files",
]


class SB3Policy:
    """A stable-baselines3 model, with the observation filter it was trained under, if any.

    A model trained on k stacked observations (rl-zoo's ``frame_stack``, an observation space of
    k × 28 features) sees them stacked here as ``VecFrameStack`` stacked them in training: the
    normalised observations, oldest first, zeros before the episode's first; a new episode
    starts at ``episode_start`` (per vessel of a batch), at :meth:`reset`, or at the first call.
    """

    def __init__(
        self,
        model: Any,
        normalize: ObservationFilter | None = None,
        observation_size: int = len(OBSERVATION_FIELDS),
    ) -> None:
        self.model = model
        self.normalize = normalize
        self.frame_stack = frame_stack_of_model(model, observation_size)
        self._stack: Any = None

    def reset(self) -> None:
        """Forget the stacked observations (the next call starts an episode)."""
        self._stack = None

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        """The model's action for a (normalised) observation, batched as SB3's ``predict``."""
        obs = np.asarray(observation, dtype=np.float32)
        if self.normalize is not None:
            obs = self.normalize(obs)
        if self.frame_stack > 1:
            obs = self._stacked(obs, episode_start)
        return self.model.predict(
            obs, state=state, episode_start=episode_start, deterministic=deterministic
        )

    def _stacked(self, obs: np.ndarray, episode_start: Any) -> np.ndarray:
        """The last ``frame_stack`` observations of each vessel, by SB3's own stacking."""
        from gymnasium import spaces
        from stable_baselines3.common.vec_env.stacked_observations import StackedObservations

        batch = obs[None] if obs.ndim == 1 else obs
        n = batch.shape[0]
        if self._stack is None or self._stack.stacked_obs.shape[0] != n:
            space = spaces.Box(-np.inf, np.inf, shape=batch.shape[1:], dtype=np.float32)
            self._stack = StackedObservations(n, self.frame_stack, space)
            stacked = self._stack.reset(batch)
        else:
            starts = np.zeros(n, dtype=bool) if episode_start is None else episode_start
            starts = np.asarray(starts, dtype=bool).reshape(n)
            # A start empties that vessel's stack (the terminal observation is not needed).
            infos = [{"terminal_observation": batch[i]} if starts[i] else {} for i in range(n)]
            stacked, _ = self._stack.update(batch, starts, infos)
        return np.array(stacked[0] if obs.ndim == 1 else stacked)


def frame_stack_of_model(model: Any, size: int = len(OBSERVATION_FIELDS)) -> int:
    """The k of a model trained on k stacked observations of ``size`` fields (k × size)."""
    shape = getattr(getattr(model, "observation_space", None), "shape", None) or (size,)
    if len(shape) != 1 or shape[0] % size:
        raise ValueError(
            f"the model observes shape {tuple(shape)}, not a stack of the env's {size}-field "
            "observations (an observation='estimate' model needs that option on the env)"
        )
    return int(shape[0] // size)


# Keys of a model zip's "data" JSON that tell its algorithm (read as data, nothing unpickled).
_ALGORITHM_MARKS = (
    ("top_quantiles_to_drop_per_net", ("tqc",)),
    ("policy_delay", ("td3", "ddpg")),
    ("target_entropy", ("sac",)),
    ("clip_range", ("ppo",)),
    ("n_steps", ("a2c",)),
)


def saved_algorithm(path: Path) -> tuple[str, ...]:
    """The algorithm(s) a stable-baselines3 model zip was saved by, from its parameter names."""
    try:
        with zipfile.ZipFile(path) as archive:
            data = json.loads(archive.read("data"))
    except (OSError, KeyError, zipfile.BadZipFile, json.JSONDecodeError, UnicodeDecodeError):
        raise ValueError(f"{path}: not a stable-baselines3 model file") from None
    policy_class = data.get("policy_class")
    module = policy_class.get("__module__", "") if isinstance(policy_class, dict) else ""
    if module.startswith("sb3_contrib.common.recurrent"):
        return ("recurrentppo",)  # its other keys are PPO's
    for key, algorithms in _ALGORITHM_MARKS:
        if key in data:
            return algorithms
    raise ValueError(f"{path}: not a model of {list(SB3_ALGORITHMS)}")


def sb3_files(algo: str, path: str, statistics: str | None) -> tuple[Path, Path | None]:
    """The model file of ``ALGO:PATH[@STATS]`` and its statistics file, checked (ValueError).

    The model must exist and be saved by ``algo``; the statistics are ``STATS`` if given
    (``none``: no normalisation), else the JSON beside the model, if any.
    """
    file = Path(path)
    if not file.is_file():
        raise ValueError(f"--policy {algo}:{path}: no such model file")
    found = saved_algorithm(file)
    if algo not in found:
        raise ValueError(f"--policy {algo}:{path}: the file holds a {found[0].upper()} model")
    if statistics is None:
        return file, find_statistics(file)
    if statistics.lower() == "none":
        return file, None
    stats = Path(statistics)
    if not stats.is_file():
        raise ValueError(f"--policy {algo}:{path}@{statistics}: no such statistics file")
    return file, stats


def load_sb3(
    algo: str,
    path: str,
    statistics: str | None = None,
    observation_size: int = len(OBSERVATION_FIELDS),
) -> Any:
    """Load ``ALGO:PATH[@STATS]`` (see the module docstring); says what it loaded from where.

    A model trained as a residual (a ``residual.json`` beside it) acts on its base policy:
    a :class:`~baselines.controllers.residual.ResidualPolicy`. ``observation_size``: the
    env's observation (28 fields, or 40 with ``observation="estimate"``).
    """
    file, stats_path = sb3_files(algo, path, statistics)
    residual = find_residual(file)
    base = load_residual(residual) if residual is not None else None
    size = observation_size
    normalize = None if stats_path is None else load_statistics(stats_path, size)
    model = sb3_class(algo).load(str(file), device="cpu")
    announce(
        f"loaded {algo.upper()} model {file}"
        + (
            f" with observation normalization from {stats_path}"
            if normalize is not None
            else " without observation normalization"
        )
        + (f", a residual on the base policy of {residual}" if residual is not None else "")
    )
    if base is not None:
        return ResidualPolicy(base[0], SB3Policy(model, normalize, size), base[1])
    return SB3Policy(model, normalize, size)


def check_policy(kind: str, argument: str, nmpc_options: dict[str, Any]) -> None:
    """ValueError unless ``kind:argument`` loads: its file, algorithm, statistics and base.

    (Its extras, ``POLICY_KINDS[kind].extras``, are checked before this module is imported.)
    """
    model, _, statistics = argument.partition("@")
    file, stats_path = sb3_files(kind, model, statistics or None)
    residual = find_residual(file)
    if residual is not None:
        load_residual(residual)  # its base policy must load
    if stats_path is not None:  # a .pkl is opened only when the user named it
        load_statistics(stats_path, OBSERVATION_SIZES)


def build_policy(kind: str, argument: str, env: Any, seed: int | None, nmpc_options: Any) -> Any:
    """The model of ``kind:argument`` (see the module docstring)."""
    model, _, statistics = argument.partition("@")
    space = getattr(env, "single_observation_space", None) or env.observation_space
    return load_sb3(kind, model, statistics or None, int(space.shape[0]))
