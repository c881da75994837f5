"""The reference governor's desired surge profile (eq. 14)."""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["SurgeProfile"]


@dataclass(frozen=True)
class SurgeProfile:
    """The adaptive surge-speed profile of eq. (14).

    Attributes:
        cruise_speed: u_c, the desired surge far from the berth [m/s] (paper: 2 m/s).
        deceleration_length: L_d, the remaining distance over which u_d decays to zero [m]
            (paper: 60 m).
        holding_tolerance: δ, the remaining distance below which u_d = 0 [m] (paper: 0.014 m).
    """

    cruise_speed: float = 2.0
    deceleration_length: float = 60.0
    holding_tolerance: float = 0.014

    def __post_init__(self) -> None:
        for name in ("cruise_speed", "deceleration_length", "holding_tolerance"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"SurgeProfile.{name} must be a finite number > 0, got {value!r}")
        if self.holding_tolerance >= self.deceleration_length:
            raise ValueError("SurgeProfile.holding_tolerance must be < deceleration_length")

    def desired_surge(self, remaining: float, surge: float) -> float:
        """u_d of eq. (14) for remaining distance d [m] and current surge speed u(k) [m/s].

        u_d = u_c for d ≥ L_d; min(u, u_c cos(π/2 · (L_d − d)/L_d)) for δ < d < L_d; 0 for d ≤ δ.
        (The paper prints the middle case as "δ > d > L_d"; it means δ < d < L_d.)
        """
        if remaining >= self.deceleration_length:
            return self.cruise_speed
        if remaining <= self.holding_tolerance:
            return 0.0
        ramp = self.cruise_speed * math.cos(
            0.5 * math.pi * (self.deceleration_length - remaining) / self.deceleration_length
        )
        return min(surge, ramp)
