"""Wind force and yaw moment from the coefficient model (eqs. 4–6).

Sign convention (the paper leaves it open). The relative wind v_wr of eq. (5) is the velocity of
the air relative to the vessel, in the body frame: w = R(ψ)ᵀ (v_a − v_n). The angle of attack is
Fossen's (2011) γ_w = −atan2(v_rw, u_rw) of the vessel's velocity relative to the air,
(u_rw, v_rw) = −w, so γ_w = 0 for a wind coming from dead ahead and γ_w = +90° for a wind coming
from port. With eq. (4) this gives a negative surge force in a head wind, a beam force pushing the
vessel downwind and a yaw moment that turns the bow downwind for a wind on the bow quarter.

cos γ_w and sin γ_w are taken as ratios (cos γ_w = −w_x/V, sin γ_w = w_y/V), so that V² cos γ_w
= −V w_x etc.: no angle is formed and the expression stays differentiable at zero relative wind.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import ModuleType
from typing import Any

from mooring_gym.validation import require_range

__all__ = [
    "BLENDERMANN_CARGO_LOADED",
    "COEFFICIENT_RANGES",
    "WIND_SPEED_FLOOR_SQ",
    "WindCoefficients",
    "wind_load",
]

COEFFICIENT_RANGES: dict[str, tuple[float, float]] = {
    # Fossen (2011), wind coefficients of merchant ships.
    "c_x": (0.50, 0.90),
    "c_y": (0.70, 0.95),
    "c_n": (0.05, 0.20),
}

WIND_SPEED_FLOOR_SQ = 1.0e-4
"""Added to V_wr² under the square root [m²/s²], so that d√/dV is finite at V_wr = 0 (a
0.01 m/s floor; the force error is below 1e-6 relative at the scenario wind speeds)."""


@dataclass(frozen=True)
class WindCoefficients:
    """Dimensionless wind coefficients of eq. (4); each must lie in its Fossen (2011) range.

    Attributes:
        c_x: Longitudinal coefficient (head wind).
        c_y: Lateral coefficient (beam wind).
        c_n: Yaw moment coefficient.
    """

    c_x: float = 0.65
    c_y: float = 0.85
    c_n: float = 0.125

    def __post_init__(self) -> None:
        require_range("WindCoefficients", self, COEFFICIENT_RANGES)


BLENDERMANN_CARGO_LOADED = WindCoefficients(c_x=0.65, c_y=0.85, c_n=0.125)
"""Default: Blendermann (1994) "cargo vessel, loaded" longitudinal 0.65 and lateral 0.85; c_n is
not given there, so we take the middle of Fossen's range [A]."""


def wind_load(
    w_x: Any,
    w_y: Any,
    q_x: float,
    q_y: float,
    q_n: float,
    ops: ModuleType = math,
) -> tuple[Any, Any, Any]:
    """Body-frame wind force and moment τ_wind of eq. (4).

    Args:
        w_x: Surge component of the relative wind w = R(ψ)ᵀ (v_a − v_n) (eq. 5) [m/s].
        w_y: Sway component of the relative wind [m/s].
        q_x: ½ ρ_air c_x A_x [kg/m].
        q_y: ½ ρ_air c_y A_y [kg/m].
        q_n: ½ ρ_air c_n A_y L_OA [kg].
        ops: Namespace providing ``sqrt`` (math, numpy or casadi).

    Returns:
        (X, Y, N) [N, N, N·m]. With V = ‖w‖ (eq. 6), cos γ = −w_x/V and sin γ = w_y/V:
        X = −q_x V² cos γ = q_x V w_x, Y = q_y V² sin γ = q_y V w_y,
        N = q_n V² sin 2γ = −2 q_n w_x w_y.
    """
    speed = ops.sqrt(w_x * w_x + w_y * w_y + WIND_SPEED_FLOOR_SQ)
    return q_x * speed * w_x, q_y * speed * w_y, -2.0 * q_n * w_x * w_y
