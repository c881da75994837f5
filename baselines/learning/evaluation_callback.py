"""SB3's ``EvalCallback`` that also keeps each evaluation episode's mean |CTE|.

The learning curves of the benchmark plot success *and* tracking against env steps; SB3 keeps
the episodes' rewards, lengths and ``is_success`` in ``evaluations.npz``. This subclass reads
``info["episode_kpis"]["mean_cte_m"]`` (the single env's and the SB3 adapter's last ``info`` of an
episode) in the same per-step hook SB3 reads ``is_success`` in, and adds the array
``mean_cte_m`` (evaluations × episodes, NaN where an episode has none) to the same file.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import EvalCallback

from mooring_gym.info import EPISODE_KPIS_KEY

__all__ = ["TrackingEvalCallback"]


class TrackingEvalCallback(EvalCallback):
    """``EvalCallback`` writing ``mean_cte_m`` beside ``successes`` in ``evaluations.npz``."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._cte_buffer: list[float] = []
        self.evaluations_cte: list[list[float]] = []

    def _log_success_callback(self, locals_: dict[str, Any], globals_: dict[str, Any]) -> None:
        super()._log_success_callback(locals_, globals_)
        if locals_["done"]:
            kpis = locals_["info"].get(EPISODE_KPIS_KEY) or {}
            value = kpis.get("mean_cte_m")
            number = math.nan if value is None else float(value)
            self._cte_buffer.append(number if math.isfinite(number) else math.nan)

    def _on_step(self) -> bool:
        evaluated = len(self.evaluations_timesteps)
        if self.eval_freq > 0 and self.n_calls % self.eval_freq == 0:
            self._cte_buffer = []
        result = super()._on_step()
        if len(self.evaluations_timesteps) > evaluated and self.log_path is not None:
            self.evaluations_cte.append(self._cte_buffer)
            with np.load(self.log_path + ".npz") as data:  # what SB3 has just written
                arrays = {k: data[k] for k in data.files}
            np.savez(self.log_path, **arrays, mean_cte_m=np.array(self.evaluations_cte))
        return result
