"""Key performance indicators of the paper (eqs. 18–21) and their episode aggregation."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from mooring_gym.thrusters import wrap_angle

__all__ = ["ApproachStats", "cross_track_error", "heading_error"]


def cross_track_error(x: Any, y: Any, x_r: Any, y_r: Any, psi_r: Any, ops: Any = math) -> Any:
    """CTE = −(x − x_r) sin ψ_r + (y − y_r) cos ψ_r of eq. (18) [m] (> 0: starboard of the path)."""
    return -(x - x_r) * ops.sin(psi_r) + (y - y_r) * ops.cos(psi_r)


def heading_error(psi: Any, psi_r: Any) -> Any:
    """HE = ψ − ψ_r of eq. (19), wrapped to [−π, π) [rad]."""
    return wrap_angle(psi - psi_r)


@dataclass
class ApproachStats:
    """Running mean and max of |CTE| [m] and |HE| [rad] over the steps of the approach phase."""

    steps: int = 0
    sum_abs_cte: float = 0.0
    max_abs_cte: float = 0.0
    sum_abs_he: float = 0.0
    max_abs_he: float = 0.0

    def add(self, cte: float, he: float) -> None:
        """Add one control step's errors."""
        a, b = abs(cte), abs(he)
        self.steps += 1
        self.sum_abs_cte += a
        self.sum_abs_he += b
        if a > self.max_abs_cte:
            self.max_abs_cte = a
        if b > self.max_abs_he:
            self.max_abs_he = b

    def summary(self) -> dict[str, float]:
        """Mean and max |CTE| [m] and |HE| [deg]; NaN means before the first step."""
        n = self.steps
        return {
            "mean_cte_m": self.sum_abs_cte / n if n else math.nan,
            "max_cte_m": self.max_abs_cte if n else math.nan,
            "mean_he_deg": math.degrees(self.sum_abs_he / n) if n else math.nan,
            "max_he_deg": math.degrees(self.max_abs_he) if n else math.nan,
        }

    @classmethod
    def from_arrays(cls, cte: np.ndarray, he: np.ndarray) -> ApproachStats:
        """Aggregate whole trajectories of CTE [m] and HE [rad]."""
        stats = cls()
        for a, b in zip(np.asarray(cte, float), np.asarray(he, float), strict=True):
            stats.add(float(a), float(b))
        return stats
