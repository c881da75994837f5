"""Key performance indicators of the paper (eqs. 18–19); ``episode`` aggregates them."""

from __future__ import annotations

import math
from typing import Any

from mooring_gym.ops import wrap_angle

__all__ = ["cross_track_error", "heading_error"]


def cross_track_error(x: Any, y: Any, x_r: Any, y_r: Any, psi_r: Any, ops: Any = math) -> Any:
    """CTE = −(x − x_r) sin ψ_r + (y − y_r) cos ψ_r of eq. (18) [m] (> 0: starboard of the path)."""
    return -(x - x_r) * ops.sin(psi_r) + (y - y_r) * ops.cos(psi_r)


def heading_error(psi: Any, psi_r: Any) -> Any:
    """HE = ψ − ψ_r of eq. (19), wrapped to [−π, π) [rad]."""
    return wrap_angle(psi - psi_r)
