"""The reference governor: desired surge (eq. 14) and the rolled-forward reference (eqs. 15–17).

Shared by the env (observation, reward) and the NMPC (its horizon reference).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from mooring_gym.ops import SCALAR, wrap_angle
from mooring_gym.path import Route
from mooring_gym.validation import require_numbers, require_range

__all__ = ["CREEP_MODES", "NO_FLOOR", "SpeedProfile", "SurgeProfile", "reference_horizon"]

CREEP_MODES = ("auto", "on", "off")
"""``SurgeProfile.creep``: "auto" floors u_d where eq. (14) taken literally cannot start a
vessel at rest: in episodes that start within L_d of the berth, and from the step a vessel has
stalled within L_d (its surge below ``stall_speed`` while the ramp still asks for more than the
creep speed: min(u, …) then follows it down to rest and holds it there); "on" in every episode;
"off" never (the paper's rule as printed)."""

NO_FLOOR = -math.inf
"""The floor of an episode without creep: max(u, −∞) = u, so eq. (14) is the paper's exactly."""


class SpeedProfile(Protocol):
    """What :func:`reference_horizon` asks of a desired-speed profile (eq. 14 or a planned one)."""

    @property
    def cruise_speed(self) -> float:
        """u_c, the speed far from the berth [m/s]."""

    @property
    def creep_speed(self) -> float:
        """The creep floor [m/s]."""

    def desired_surge(self, remaining: Any, surge: Any, ops: Any = ..., floor: Any = ...) -> Any:
        """u_d at ``remaining`` metres from the berth, for the measured ``surge`` [m/s]."""


@dataclass(frozen=True)
class SurgeProfile:
    """The adaptive surge-speed profile of eq. (14).

    Attributes:
        cruise_speed: u_c, the desired surge far from the berth [m/s] (paper: 2 m/s).
        deceleration_length: L_d, the remaining distance over which u_d decays to zero [m]
            (paper: 60 m).
        holding_tolerance: δ, the remaining distance below which u_d = 0 [m] (paper: 0.014 m).
        creep_speed: The creep floor u_min [m/s]: within L_d, u_d = min(max(u, u_min), ramp)
            where the floor applies [A: 0.25 m/s, half a knot, a berthing approach speed].
        creep: Where the floor applies, one of :data:`CREEP_MODES` (default "auto": only in
            episodes starting within L_d of the berth and from a stall within L_d, so the paper
            protocol is unchanged).
        stall_speed: The surge over ground [m/s] below which "auto" counts a vessel within L_d
            as stalled [A: 0.05 m/s, a tenth of a knot: at rest for a berthing approach; the
            paper protocol's vessel stays above the creep speed there].
    """

    cruise_speed: float = 2.0
    deceleration_length: float = 60.0
    holding_tolerance: float = 0.014
    creep_speed: float = 0.25
    creep: str = "auto"
    stall_speed: float = 0.05

    def __post_init__(self) -> None:
        require_numbers(
            "SurgeProfile", self, ("cruise_speed", "deceleration_length", "holding_tolerance")
        )
        # The cruise speed is a speed through port waters: at most 10 m/s (36 km/h); the
        # deceleration length from a decimetre to 10 km (eq. 14 divides by it).
        require_range(
            "SurgeProfile", self, {"cruise_speed": (0.0, 10.0), "deceleration_length": (0.1, 1.0e4)}
        )
        if self.holding_tolerance >= self.deceleration_length:
            raise ValueError("SurgeProfile.holding_tolerance must be < deceleration_length")
        require_numbers("SurgeProfile", self, ("creep_speed",), strict=False)
        if not 0.0 <= self.creep_speed <= self.cruise_speed:
            raise ValueError(
                f"SurgeProfile.creep_speed must lie in [0, cruise_speed], got {self.creep_speed!r}"
            )
        require_numbers("SurgeProfile", self, ("stall_speed",), strict=False)
        if not self.stall_speed <= self.creep_speed:
            raise ValueError(
                f"SurgeProfile.stall_speed must lie in [0, creep_speed], got {self.stall_speed!r}"
            )
        if self.creep not in CREEP_MODES:
            raise ValueError(
                f"SurgeProfile.creep must be one of {list(CREEP_MODES)}, got {self.creep!r}"
            )

    def episode_floor(self, start_remaining: Any, ops: Any = SCALAR) -> Any:
        """The creep floor of an episode starting ``start_remaining`` metres before the berth.

        ``creep_speed`` where :attr:`creep` applies it, else NO_FLOOR (floats or arrays).
        """
        # The floor applies to starts nearer than this: never, always, or within L_d.
        reach = {"off": -math.inf, "on": math.inf, "auto": self.deceleration_length}[self.creep]
        if self.creep_speed == 0.0:
            reach = -math.inf
        return ops.where(start_remaining < reach, self.creep_speed, NO_FLOOR)

    @property
    def watches_stalls(self) -> bool:
        """Whether a stall within L_d switches the floor on (``creep="auto"``, a floor > 0)."""
        return self.creep == "auto" and self.creep_speed > 0.0 and self.stall_speed > 0.0

    def stalled(self, remaining: Any, surge: Any, ops: Any = SCALAR) -> Any:
        """Whether a vessel ``remaining`` metres out with surge ``surge`` [m/s] has stalled.

        Within L_d (and beyond δ), slower than ``stall_speed`` while eq. (14)'s ramp asks for
        more than the creep speed: the literal min(u, ramp) would hold it there at rest.
        """
        return (
            (surge < self.stall_speed)
            & (remaining < self.deceleration_length)
            & (remaining > self.holding_tolerance)
            & (self.ramp(remaining, ops) > self.creep_speed)
        )

    def ramp(self, remaining: Any, ops: Any = SCALAR) -> Any:
        """u_c cos(π/2 · (L_d − d)/L_d): eq. (14)'s deceleration ramp at d = ``remaining`` [m]."""
        return self.cruise_speed * ops.cos(
            0.5 * math.pi * (self.deceleration_length - remaining) / self.deceleration_length
        )

    def desired_surge(
        self, remaining: Any, surge: Any, ops: Any = SCALAR, floor: Any = NO_FLOOR
    ) -> Any:
        """u_d of eq. (14) for remaining distance d [m] and current surge speed u(k) [m/s].

        u_d = u_c for d ≥ L_d; min(max(u, u_min), u_c cos(π/2 · (L_d − d)/L_d)) for δ < d < L_d;
        0 for d ≤ δ, with the episode's creep floor u_min (:meth:`episode_floor`; NO_FLOOR gives
        the paper's min(u, …) exactly). (The paper prints the middle case as "δ > d > L_d"; it
        means δ < d < L_d.)
        """
        ramp = self.ramp(remaining, ops)
        return ops.where(
            remaining >= self.deceleration_length,
            self.cruise_speed,
            ops.where(
                remaining <= self.holding_tolerance,
                0.0,
                ops.minimum(ops.maximum(surge, floor), ramp),
            ),
        )


def reference_horizon(
    route: Route,
    s_now: float,
    surge: float,
    heading: float,
    profile: SpeedProfile,
    dt: float,
    steps: int,
    floor: float = NO_FLOOR,
) -> np.ndarray:
    """The reference x_r(k+j), j = 0 … N, of eqs. (15)–(17) rolled forward along the route.

    s_0 = s*(k); s_j = min(s_{j−1} + u_d(k+j−1) T_s / v_c(s_{j−1}), 1) (eq. 16) with the path
    speed v_c(s) = ‖r′(s)‖ (eq. 15); u_d(k+j) is eq. (14) at the rolled-forward remaining distance
    d(k+j) = L (1 − s_j) and the measured surge u(k).

    Args:
        route: The spline route.
        s_now: s*(k), the closest-point parameter of the current position.
        surge: Measured surge speed over ground u(k) [m/s].
        heading: Measured heading ψ(k) [rad]; the reference heading is unwrapped around it, so
            the cost stays smooth across ±π.
        profile: The surge profile of eq. (14) (or another :class:`SpeedProfile`).
        dt: T_s, the roll-forward step [s].
        steps: N.
        floor: The episode's creep floor (``SurgeProfile.episode_floor``).

    Returns:
        (N+1, 5) array of [x_r, y_r, ψ_r, u_d, s] per step [m, m, rad, m/s, -]; v_r = r_r = 0.
    """
    out = np.empty((steps + 1, 5))
    s = s_now
    psi_prev = heading
    u_d = 0.0
    for j in range(steps + 1):
        if j:
            s = min(s + u_d * dt / route.path_speed(s), 1.0)  # eq. (16), u_d of step j-1
        x, y, dx, dy, _, _ = route.evaluate(s)
        psi = psi_prev + wrap_angle(math.atan2(dy, dx) - psi_prev)  # eq. (17), unwrapped
        u_d = profile.desired_surge(route.remaining_distance(s), surge, SCALAR, floor)
        out[j] = (x, y, psi, u_d, s)
        psi_prev = psi
    return out
