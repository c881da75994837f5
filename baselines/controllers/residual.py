"""Residual reinforcement learning on a distilled NMPC: the agent learns a correction.

The applied action is the base policy's plus the agent's, scaled (Silver, Allen, Tenenbaum &
Kaelbling 2018, "Residual policy learning"; Johannink et al. 2019, "Residual reinforcement
learning for robot control")::

    a = compose(a_base(o), r) = (clip(a_T + k r_T), clip(a_B + k r_B), wrap(a_α + k r_α))

with the agent's action r in [-1, 1]³, k the residual scale, clip to [-1, 1] and wrap the azimuth
command (α/π) to [-1, 1) (it is an angle). An agent whose r starts near zero (SB3's action net is
initialised with gain 0.01) starts as the base policy: RL then corrects it in closed loop, on the
states it visits itself, where imitation left an error (the distilled NMPC's hold in heavy
weather). Both act from the observation alone.

``baselines.train --residual-on distilled:PATH --residual-scale K`` trains through
:class:`~baselines.learning.residual_env.ResidualVecEnv` and writes the base policy and K beside
every
model it saves (``residual.json`` and ``residual_base.npz``, no pickle); ``--policy ALGO:MODEL``
then finds them there (:func:`find_residual`) and acts with :class:`ResidualPolicy`.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path
from typing import Any, TypeGuard

import numpy as np

from baselines.common.files import file_beside, read_format_json, write_json
from baselines.controllers.distilled_policy import OutputPolicy, load_distilled
from mooring_gym.thrusters import wrap_azimuth_command

__all__ = [
    "BASE_FILE",
    "FORMAT",
    "RESIDUAL_FILE",
    "ResidualPolicy",
    "ResidualSpec",
    "compose",
    "find_residual",
    "load_residual",
    "write_residual",
]

FORMAT = "mooring-gym residual v1"
RESIDUAL_FILE = "residual.json"
BASE_FILE = "residual_base.npz"
DISTILLED_PREFIX = "distilled:"


def compose(base: np.ndarray, residual: np.ndarray, scale: float) -> np.ndarray:
    """The applied actions (n, 3) of the base's and the agent's (see the module docstring)."""
    a = np.asarray(base, dtype=np.float64) + scale * np.clip(
        np.asarray(residual, dtype=np.float64), -1.0, 1.0
    )
    forces = np.clip(a[..., :2], -1.0, 1.0)
    azimuth = wrap_azimuth_command(a[..., 2:])
    return np.concatenate([forces, azimuth], axis=-1).astype(np.float32)


def _valid_scale(scale: object) -> TypeGuard[float]:
    """Whether ``scale`` is a residual scale k: a finite number in (0, 1]."""
    return isinstance(scale, int | float) and math.isfinite(scale) and 0.0 < scale <= 1.0


class ResidualSpec:
    """A residual run's base policy and scale, checked (ValueError naming the option).

    Args:
        base: ``distilled:PATH``, a policy file of ``baselines.learning.distill``.
        scale: k, the largest change of each normalised action component, in (0, 1] [-].

    Attributes:
        path: The base policy's file; ``policy`` the policy loaded from it.
    """

    def __init__(self, base: str, scale: float) -> None:
        if not base.startswith(DISTILLED_PREFIX):
            raise ValueError(f"--residual-on must be distilled:PATH, got {base!r}")
        self.path = Path(base.removeprefix(DISTILLED_PREFIX))
        if not self.path.is_file():
            raise ValueError(f"--residual-on {base}: no such policy file")
        self.policy = load_distilled(self.path)  # ValueError if not one
        if not _valid_scale(scale):
            raise ValueError(f"--residual-scale must be in (0, 1], got {scale!r}")
        self.base = base
        self.scale = float(scale)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields (a run's ``config.json``)."""
        return {"base": self.base, "scale": self.scale}


def write_residual(spec: ResidualSpec, folder: Path) -> None:
    """Write ``residual.json`` and a copy of the base policy into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    partial = folder / f".{BASE_FILE}.partial"
    shutil.copyfile(spec.path, partial)
    partial.replace(folder / BASE_FILE)
    write_json(
        folder / RESIDUAL_FILE,
        {"format": FORMAT, "base": BASE_FILE, "base_source": spec.base, "scale": spec.scale},
    )


def find_residual(model: Path) -> Path | None:
    """The ``residual.json`` beside a model file (``<stem>_residual.json`` or the folder's)."""
    return file_beside(model, RESIDUAL_FILE)


def load_residual(path: Path) -> tuple[OutputPolicy, float]:
    """The base policy and scale of a ``residual.json`` (ValueError naming what is wrong)."""
    data = read_format_json(path, FORMAT, "residual file")
    scale = data.get("scale")
    if not _valid_scale(scale):
        raise ValueError(f"{path}: scale must be in (0, 1], got {scale!r}")
    base = path.parent / str(data.get("base"))
    return load_distilled(base), float(scale)


class ResidualPolicy:
    """An agent's correction on its base policy, with SB3's ``predict``."""

    def __init__(self, base: OutputPolicy, agent: Any, scale: float) -> None:
        self.base, self.agent, self.scale = base, agent, scale

    def reset(self) -> None:
        """A new episode for the agent (its stacked observations, if it stacks them)."""
        if hasattr(self.agent, "reset"):
            self.agent.reset()

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        """The composed action of a raw observation, batched as SB3's ``predict``."""
        residual, state = self.agent.predict(
            observation, state=state, episode_start=episode_start, deterministic=deterministic
        )
        base, _ = self.base.predict(observation)
        return compose(base, residual, self.scale), state
