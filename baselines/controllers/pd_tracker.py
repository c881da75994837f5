"""A computed-torque PD path tracker: a simple, fast, observation-only baseline.

It is not the paper's controller (that is the NMPC); it shows that the task is solvable from the
observation alone and gives a yardstick between a random policy and the NMPC. Far from the berth
it tracks the route with the desired surge of eq. (14), the cross-track error and the heading
error; near the berth it holds the berth point and heading. The desired accelerations are turned
into a body force with the model (τ = M a + D_L ν_r − τ_wind, wind known from the observation's
relative wind, as the NMPC knows it) and allocated to the two thrusters exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from baselines.common.batching import act_on_each
from mooring_gym.dynamics import ModelCoefficients
from mooring_gym.observation import OBSERVATION_INDEX
from mooring_gym.ops import to_body, to_earth, wrap_angle
from mooring_gym.thrusters import ActuatorLimits, allocate_thrust
from mooring_gym.vessel import VesselParams
from mooring_gym.wind import WindCoefficients, wind_load

__all__ = ["PDGains", "PDPathTracker", "build_policy", "check_policy"]


@dataclass(frozen=True)
class PDGains:
    """Gains of the tracker (second-order error dynamics, ω_n in rad/s, ζ = 0.7 by default).

    Attributes:
        surge: Surge-speed gain [1/s].
        cross_track_wn: ω_n of the cross-track (and berth position) loop [rad/s].
        heading_wn: ω_n of the heading loop [rad/s].
        damping_ratio: ζ of both loops.
        berth_distance: Below this remaining distance the tracker holds the berth point [m].
    """

    surge: float = 0.1
    cross_track_wn: float = 0.1
    heading_wn: float = 0.2
    damping_ratio: float = 0.9
    berth_distance: float = 5.0


class PDPathTracker:
    """Observation → action policy with stable-baselines3's ``predict`` signature.

    Args:
        vessel: The vessel the env simulates (mass, damping, thruster positions, wind areas).
        actuators: The env's actuator limits (for the action scaling).
        wind_coefficients: Wind coefficients of eq. (4) the env uses.
        gains: Controller gains.
    """

    def __init__(
        self,
        vessel: VesselParams,
        actuators: ActuatorLimits,
        wind_coefficients: WindCoefficients,
        gains: PDGains | None = None,
    ) -> None:
        self.vessel, self.actuators = vessel, actuators
        self.gains = PDGains() if gains is None else gains
        c = wind_coefficients
        self._q = ModelCoefficients.wind_constants(vessel, c.c_x, c.c_y, c.c_n)
        self._m = vessel.mass_matrix
        self._d = vessel.damping_matrix

    @classmethod
    def from_env(cls, env: Any, gains: PDGains | None = None) -> PDPathTracker:
        """Build the tracker for a (possibly wrapped) InlineMooring env."""
        base = env.unwrapped
        return cls(base.world.vessel, base.world.actuators, base.disturbance.coefficients, gains)

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, None]:
        """Action(s) for one observation (28,) or a batch (n, 28); the policy is stateless."""
        return act_on_each(observation, self._act, "PDPathTracker"), None

    def _act(self, o: np.ndarray) -> np.ndarray:
        g = self.gains
        i = OBSERVATION_INDEX
        he, cte = o[i["heading_error"]], o[i["cross_track_error"]]
        u, v, r = o[i["surge"]], o[i["sway"]], o[i["yaw_rate"]]
        kp = g.cross_track_wn**2
        kd = 2.0 * g.damping_ratio * g.cross_track_wn
        kpsi = g.heading_wn**2
        kr = 2.0 * g.damping_ratio * g.heading_wn
        if o[i["remaining_distance"]] > g.berth_distance:
            # The path frame is the body frame turned by −HE.
            c, s = math.cos(he), math.sin(he)
            v_t, v_n = to_earth(c, s, u, v)
            a_t = g.surge * (o[i["desired_surge"]] - v_t)
            a_n = -kp * cte - kd * v_n
            a_x, a_y = to_body(c, s, a_t, a_n)
            # Yaw-rate feed-forward from the route's curvature 25 m ahead.
            r_ff = v_t * o[i["path_turn_25m"]] / 25.0
            a_r = -kpsi * he - kr * (r - r_ff)
        else:
            a_x = kp * o[i["berth_forward"]] - kd * u
            a_y = kp * o[i["berth_starboard"]] - kd * v
            a_r = -kpsi * o[i["berth_heading_error"]] - kr * r
        u_r = u - o[i["current_surge"]]
        v_r = v - o[i["current_sway"]]
        wind = wind_load(o[i["relative_wind_surge"]], o[i["relative_wind_sway"]], *self._q)
        tau = self._m @ np.array([a_x, a_y, a_r]) + self._d @ np.array([u_r, v_r, r])
        tau -= np.array(wind)
        tau_u, tau_v, tau_r = tau
        f_t, f_b, alpha = allocate_thrust(
            tau_u, tau_v, tau_r, self.vessel.l_azimuth, self.vessel.l_bow
        )
        # Reverse the thrust rather than swing the azimuth through more than 90°.
        current_alpha = math.atan2(o[i["azimuth_sin"]], o[i["azimuth_cos"]])
        if abs(wrap_angle(alpha - current_alpha)) > 0.5 * math.pi:
            f_t, alpha = -f_t, wrap_angle(alpha + math.pi)
        lim = self.actuators
        return np.clip(
            [f_t / lim.max_azimuth_force, f_b / lim.max_bow_force, alpha / math.pi], -1.0, 1.0
        )


def check_policy(kind: str, argument: str, nmpc_options: dict[str, Any]) -> None:
    """``--policy pd`` takes nothing to check (see :mod:`baselines.controllers.policies`)."""


def build_policy(kind: str, argument: str, env: Any, seed: int | None, nmpc_options: Any) -> Any:
    """``--policy pd``: the tracker of ``env``'s vessel and thrusters."""
    return PDPathTracker.from_env(env)
