"""Actuators: thrust allocation of the stern azimuth and bow tunnel thruster, limits, rate limit.

The allocation (the thrust part of eq. 2) is written once, with the transcendental functions taken
from a namespace argument ``ops`` (``math``, ``numpy`` or ``casadi``), so that the env, the batched
env and the NMPC's symbolic model evaluate the same expression.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from types import ModuleType
from typing import Any

from mooring_gym.ops import SCALAR, wrap_angle
from mooring_gym.propulsion import KEMPENAAR_POWER, PowerModel
from mooring_gym.validation import require_numbers, require_range, require_text, resolve_preset

__all__ = [
    "ACTUATOR_PRESETS",
    "PAPER_ACTUATORS",
    "REALISTIC_ACTUATORS",
    "ActuatorLimits",
    "allocate_thrust",
    "body_thrust",
    "lag_constants",
    "rate_limit_azimuth",
    "resolve_actuators",
    "scale_action",
    "thrust_forces",
    "thrust_lag",
    "wrap_azimuth_command",
]


@dataclass(frozen=True)
class ActuatorLimits:
    """Bounds of the inputs u = [F_T, F_B, α] (the paper's Table 1).

    Attributes:
        name: Preset name.
        max_azimuth_force: |F_T| ≤ this [N]; F_T < 0 is reverse thrust along the azimuth angle.
        max_bow_force: |F_B| ≤ this [N]; positive pushes the bow to starboard.
        max_azimuth_rate: |α̇| ≤ this [rad/s]; a commanded angle is reached no faster.
        power: The engines behind the thrusters (:class:`~mooring_gym.propulsion.PowerModel`):
            the azimuth thrust is then held within what the propeller gives at its inflow
            (ahead and astern), the force limits scale the commands; None (the paper's
            preset): fixed force limits, an idealised actuator.
    """

    name: str
    max_azimuth_force: float
    max_bow_force: float
    max_azimuth_rate: float
    power: PowerModel | None = None

    def __post_init__(self) -> None:
        require_text("ActuatorLimits", self, "name")
        if self.power is not None and not isinstance(self.power, PowerModel):
            raise ValueError(
                f"ActuatorLimits.power must be a PowerModel or None, got {self.power!r}"
            )
        require_numbers(
            "ActuatorLimits", self, ("max_azimuth_force", "max_bow_force", "max_azimuth_rate")
        )
        require_range(
            "ActuatorLimits",
            self,
            {
                "max_azimuth_force": (0.0, MAX_THRUST),
                "max_bow_force": (0.0, MAX_THRUST),
                "max_azimuth_rate": (0.0, 2.0 * math.pi),
            },
        )

    def replace(self, **changes: Any) -> ActuatorLimits:
        """Return a copy with some fields overridden (validated like the original)."""
        return dataclasses.replace(self, **changes)


MAX_THRUST = 1.0e7
"""Largest accepted thruster force [N]: 10 MN, about 3x the bollard pull of the strongest
ocean tugs (≈ 300 t); 14x the paper's 700 kN."""

PAPER_ACTUATORS = ActuatorLimits(
    # [S] the paper's Table 1. 6-14x what a Kempenaar's engines deliver; kept as the default so
    # that the paper's results can be reproduced.
    name="paper",
    max_azimuth_force=7.0e5,
    max_bow_force=1.5e5,
    max_azimuth_rate=math.radians(15.0),
)

REALISTIC_ACTUATORS = ActuatorLimits(
    # [D] from installed power (main 300 kW, bow 130 kW; RVW 2020): the propeller's bollard pull
    # under its engine (40.6 kN) and the tunnel thruster's (23.1 kN), see mooring_gym.propulsion;
    # at speed the envelope holds the azimuth thrust below its command.
    name="realistic",
    max_azimuth_force=KEMPENAAR_POWER.bollard_pull,
    max_bow_force=KEMPENAAR_POWER.bow.bollard_thrust,
    max_azimuth_rate=math.radians(15.0),
    power=KEMPENAAR_POWER,
)

ACTUATOR_PRESETS: dict[str, ActuatorLimits] = {
    "paper": PAPER_ACTUATORS,
    "realistic": REALISTIC_ACTUATORS,
}


def scale_action(a_t: Any, a_b: Any, a_alpha: Any, limits: ActuatorLimits) -> tuple[Any, Any, Any]:
    """Physical (F_T [N], F_B [N], α_cmd [rad]) of a normalised action (floats or arrays).

    The env's action space is normalised (SB3's convention): F_T = a_T F_T,max, F_B = a_B F_B,max,
    α_cmd = a_α π.
    """
    return a_t * limits.max_azimuth_force, a_b * limits.max_bow_force, a_alpha * math.pi


def wrap_azimuth_command(a_alpha: Any) -> Any:
    """A normalised azimuth command a_α = α/π (float or array) wrapped to [-1, 1): an angle."""
    return (a_alpha + 1.0) % 2.0 - 1.0


def resolve_actuators(actuators: str | ActuatorLimits) -> ActuatorLimits:
    """Return the preset named ``actuators`` or the object itself; unknown names raise."""
    return resolve_preset("actuators", actuators, ACTUATOR_PRESETS, ActuatorLimits)


def thrust_forces(
    azimuth_force: Any,
    bow_force: Any,
    azimuth_angle: Any,
    l_azimuth: float,
    l_bow: float,
    ops: ModuleType = math,
) -> tuple[Any, Any, Any]:
    """Body-frame thrust τ = [τ_u, τ_v, τ_r] of the two thrusters (the thrust term of eq. 2).

    τ_u = F_T cos α, τ_v = F_B + F_T sin α, τ_r = l_T F_T sin α + l_B F_B.
    """
    along = azimuth_force * ops.cos(azimuth_angle)
    athwart = azimuth_force * ops.sin(azimuth_angle)
    return body_thrust(along, athwart, bow_force, l_azimuth, l_bow)


def body_thrust(
    along: Any, athwart: Any, bow: Any, l_azimuth: float, l_bow: float
) -> tuple[Any, Any, Any]:
    """τ [N, N, N·m] of the azimuth thrust along and across the hull and the bow thrust [N]."""
    return along, bow + athwart, l_azimuth * athwart + l_bow * bow


def thrust_lag(force: Any, command: Any, decay: float, mean_weight: float) -> tuple[Any, Any]:
    """A first-order lag τ Ḟ = F_cmd − F over one step with the command held: (mean, end).

    Exact: F(dt) = e^(−dt/τ) F + (1 − e^(−dt/τ)) F_cmd (``decay`` = e^(−dt/τ)), and its mean over
    the step w F + (1 − w) F_cmd with w = (τ/dt)(1 − e^(−dt/τ)) (``mean_weight``): the thrust the
    hull feels on average while it is integrated over the step. Written as blends, not as
    F_cmd + w (F − F_cmd): CasADi simplifies (a + b) − a to b in a chain of such steps, which
    would round differently from the floats and arrays.
    """
    return mean_weight * force + (1.0 - mean_weight) * command, decay * force + (
        1.0 - decay
    ) * command


def lag_constants(time_constant: float, dt: float) -> tuple[float, float]:
    """(``decay``, ``mean_weight``) of :func:`thrust_lag` for τ [s] and a step dt [s]."""
    decay = math.exp(-dt / time_constant)
    return decay, time_constant / dt * (1.0 - decay)


def allocate_thrust(
    tau_u: Any, tau_v: Any, tau_r: Any, l_azimuth: float, l_bow: float, ops: Any = math
) -> tuple[Any, Any, Any]:
    """Invert :func:`thrust_forces`: the unique (F_T ≥ 0, F_B, α) producing a body force τ.

    Two thrusters give three forces exactly (the sway/yaw pair fixes F_B and F_T sin α, the surge
    component fixes F_T cos α). Limits are not applied here. ``ops``: ``math`` for floats,
    ``numpy`` for arrays (both have ``hypot`` and ``atan2``).
    """
    athwart = (tau_r - l_bow * tau_v) / (l_azimuth - l_bow)
    bow_force = tau_v - athwart
    return ops.hypot(tau_u, athwart), bow_force, ops.atan2(athwart, tau_u)


def rate_limit_azimuth(current: Any, commanded: Any, max_step: float, ops: Any = SCALAR) -> Any:
    """Move the azimuth angle from ``current`` towards ``commanded`` by at most ``max_step`` [rad].

    The thruster is fully rotatable, so it turns the shorter way round; the result is wrapped to
    [-π, π). The env calls it once per control step with ``max_step = max_azimuth_rate · T_s``.
    """
    delta = ops.clip(wrap_angle(commanded - current), -max_step, max_step)
    return wrap_angle(current + delta)
