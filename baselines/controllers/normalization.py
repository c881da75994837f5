"""Observation-normalisation statistics of a trained agent, in a format that cannot run code.

stable-baselines3 saves ``VecNormalize`` with pickle, and unpickling a file runs whatever code it
names. ``baselines.learning.train`` therefore also writes the statistics an agent needs to act as
JSON
(``normalization.json``: mean, variance, clip and epsilon of the observation filter), and
``--policy ALGO:PATH`` loads only that JSON from beside the model. A ``vecnormalize.pkl`` is
unpickled only when the user names it (``ALGO:PATH@STATS.pkl``).
"""

from __future__ import annotations

import math
import pickle
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from baselines.common.files import file_beside, read_format_json, write_json

__all__ = ["FORMAT", "ObservationFilter", "find_statistics", "load_statistics", "save_statistics"]

FORMAT = "mooring-gym observation normalization v1"


@dataclass(frozen=True)
class ObservationFilter:
    """VecNormalize's observation filter: clip((obs − mean) / √(var + ε), ±clip).

    Attributes:
        mean: Running mean of each observation element [its unit].
        var: Running variance [its unit²].
        clip: Clip of the normalised observation [-].
        epsilon: Added to the variance [its unit²].
    """

    mean: np.ndarray
    var: np.ndarray
    clip: float = 10.0
    epsilon: float = 1e-8

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        """The normalised observation (float32), batched or not."""
        obs = np.asarray(observation, dtype=np.float32)
        scaled = (obs - self.mean) / np.sqrt(self.var + self.epsilon)
        return np.clip(scaled, -self.clip, self.clip).astype(np.float32)


def save_statistics(vec_normalize: Any, path: Path) -> None:
    """Write a VecNormalize's observation filter as JSON (atomically)."""
    rms = vec_normalize.obs_rms
    write_json(
        path,
        {
            "format": FORMAT,
            "norm_obs": bool(vec_normalize.norm_obs),
            "mean": np.asarray(rms.mean, dtype=float).tolist(),
            "var": np.asarray(rms.var, dtype=float).tolist(),
            "count": float(rms.count),
            "clip_obs": float(vec_normalize.clip_obs),
            "epsilon": float(vec_normalize.epsilon),
        },
    )


def load_statistics(path: Path, size: int | tuple[int, ...]) -> ObservationFilter | None:
    """The observation filter of a statistics file; None where it does not normalise.

    ``.json`` is read as data. ``.pkl`` is a stable-baselines3 VecNormalize pickle: it is
    unpickled, which can run code, so call this with a ``.pkl`` only for a file the user named.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"normalization statistics: no such file {path}")
    if path.suffix == ".pkl":
        try:
            with open(path, "rb") as fh:
                vec_normalize = pickle.load(fh)  # the user named this file
        except (pickle.UnpicklingError, EOFError, AttributeError, ImportError, IndexError) as exc:
            raise ValueError(f"normalization statistics {path}: not a pickle ({exc})") from None
        rms = getattr(vec_normalize, "obs_rms", None)
        missing = [
            name
            for name in ("clip_obs", "epsilon")
            if not isinstance(getattr(vec_normalize, name, None), int | float)
        ]
        if rms is None or missing or not hasattr(rms, "mean") or not hasattr(rms, "var"):
            raise ValueError(
                f"normalization statistics {path}: holds a {type(vec_normalize).__name__}, not "
                "a stable-baselines3 VecNormalize (saved by VecNormalize.save)"
            )
        if not getattr(vec_normalize, "norm_obs", True):
            return None
        data = {
            "mean": rms.mean,
            "var": rms.var,
            "clip_obs": vec_normalize.clip_obs,
            "epsilon": vec_normalize.epsilon,
        }
    elif path.suffix == ".json":
        data = read_format_json(path, FORMAT, "normalization statistics")
        if not data.get("norm_obs", True):
            return None
    else:
        raise ValueError(
            f"normalization statistics {path}: expected a .json file (written by "
            "baselines.learning.train) or a stable-baselines3 vecnormalize .pkl"
        )
    try:
        mean = np.asarray(data["mean"], dtype=np.float64)
        var = np.asarray(data["var"], dtype=np.float64)
        clip, eps = float(data["clip_obs"]), float(data["epsilon"])
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(
            f"normalization statistics {path}: needs numbers mean, var, clip_obs and epsilon "
            f"({type(exc).__name__}: {exc})"
        ) from None
    sizes = (size,) if isinstance(size, int) else size
    if mean.shape != var.shape or mean.ndim != 1 or mean.shape[0] not in sizes:
        accepted = " or ".join(str(k) for k in sizes)
        raise ValueError(
            f"normalization statistics {path}: mean and var must have {accepted} elements, "
            f"got {mean.shape} and {var.shape}"
        )
    if not (np.all(np.isfinite(mean)) and np.all(np.isfinite(var)) and np.all(var >= 0.0)):
        raise ValueError(f"normalization statistics {path}: mean/var not finite or var < 0")
    if not (math.isfinite(clip) and clip > 0.0 and math.isfinite(eps) and eps >= 0.0):
        raise ValueError(f"normalization statistics {path}: clip_obs or epsilon out of range")
    return ObservationFilter(mean, var, clip, eps)


def find_statistics(model: Path) -> Path | None:
    """The JSON statistics beside a model file; None if there are none.

    ``<stem>_normalization.json``, else the folder's ``normalization.json`` (the layout of
    ``baselines.learning.train``).
    """
    return file_beside(model, "normalization.json")


def announce(message: str) -> None:
    """Tell the user what was loaded from where (on stderr, so stdout stays the result)."""
    print(message, file=sys.stderr, flush=True)
