"""The observation of InlineMooring-v0: its fields, their finite bounds and its terms.

One definition for floats and arrays (``ops``), so the single and the batched env observe alike.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mooring_gym.berth import MooringCriterion, PortLayout, hook_positions
from mooring_gym.ops import to_body, wrap_angle

__all__ = [
    "ESTIMATE_FIELDS",
    "LOOKAHEAD_DISTANCES",
    "OBSERVATIONS",
    "OBSERVATION_FIELDS",
    "OBSERVATION_INDEX",
    "estimate_bounds",
    "estimate_terms",
    "observation_bounds",
    "observation_terms",
]

LOOKAHEAD_DISTANCES = (25.0, 50.0)
"""Arc lengths ahead of the closest point at which the observation reads the route's turn [m]."""

OBSERVATION_FIELDS: tuple[tuple[str, str, str], ...] = (
    ("cross_track_error", "m", "CTE of eq. (18) w.r.t. the closest route point, > 0 to starboard"),
    ("heading_error", "rad", "HE of eq. (19), wrapped to [-π, π)"),
    ("remaining_distance", "m", "d = L (1 - s*) of eq. (13)"),
    ("path_parameter", "-", "s* of eq. (12), in [0, 1]"),
    ("surge", "m/s", "surge speed over ground u"),
    ("sway", "m/s", "sway speed over ground v, > 0 to starboard"),
    ("yaw_rate", "rad/s", "yaw rate r, > 0 turning to starboard"),
    ("desired_surge", "m/s", "u_d of eq. (14)"),
    ("path_turn_25m", "rad", "route heading 25 m ahead minus ψ_r, wrapped"),
    ("path_turn_50m", "rad", "route heading 50 m ahead minus ψ_r, wrapped"),
    ("berth_forward", "m", "berth point relative to the CoG, body x"),
    ("berth_starboard", "m", "berth point relative to the CoG, body y"),
    ("berth_heading_error", "rad", "ψ minus the berth heading, wrapped"),
    ("relative_wind_surge", "m/s", "air velocity relative to the vessel, body x (eq. 5)"),
    ("relative_wind_sway", "m/s", "air velocity relative to the vessel, body y (eq. 5)"),
    ("current_surge", "m/s", "current velocity in the body frame, x"),
    ("current_sway", "m/s", "current velocity in the body frame, y"),
    ("previous_azimuth_force", "-", "previous action[0]"),
    ("previous_bow_force", "-", "previous action[1]"),
    ("previous_azimuth_command", "-", "previous action[2]"),
    ("azimuth_cos", "-", "cos of the actual (rate-limited) azimuth angle α"),
    ("azimuth_sin", "-", "sin of the actual azimuth angle α"),
    ("bow_hook_to_bollard_forward", "m", "bollard A minus hook A, body x"),
    ("bow_hook_to_bollard_starboard", "m", "bollard A minus hook A, body y"),
    ("stern_hook_to_bollard_forward", "m", "bollard B minus hook B, body x"),
    ("stern_hook_to_bollard_starboard", "m", "bollard B minus hook B, body y"),
    ("hold_phase", "-", "1 in the hold phase, else 0"),
    ("hold_progress", "-", "elapsed hold time / hold duration"),
)
"""Observation vector: (name, unit, meaning), in order."""

OBSERVATION_INDEX: dict[str, int] = {name: i for i, (name, _, _) in enumerate(OBSERVATION_FIELDS)}
"""Position of each field in the observation vector, by name."""

OBSERVATIONS = ("standard", "estimate")
"""The env option ``observation``: the 28 fields above, or those and :data:`ESTIMATE_FIELDS`."""

ESTIMATE_FIELDS: tuple[tuple[str, str, str], ...] = (
    ("estimate_forward_offset", "m", "EKF position minus the reported position, body x"),
    ("estimate_starboard_offset", "m", "EKF position minus the reported position, body y"),
    ("estimate_heading_offset", "rad", "EKF heading minus the reported heading, wrapped"),
    ("estimate_surge_water", "m/s", "EKF surge speed through the water u_r"),
    ("estimate_sway_water", "m/s", "EKF sway speed through the water v_r"),
    ("estimate_yaw_rate", "rad/s", "EKF yaw rate r"),
    ("estimate_current_surge", "m/s", "EKF current in the body frame (EKF heading), x"),
    ("estimate_current_sway", "m/s", "EKF current in the body frame, y"),
    ("estimate_force_surge", "-", "EKF lumped force d_X over the azimuth's F_T,max"),
    ("estimate_force_sway", "-", "EKF lumped force d_Y over F_T,max"),
    ("estimate_moment", "-", "EKF lumped moment d_N over F_T,max L_oa / 2"),
    ("estimate_uncertainty", "-", "log10 of the trace of the EKF's vessel-state covariance"),
)
"""The fields ``observation="estimate"`` appends: the EKF of ``mooring_gym.estimation`` on the
sensors' reports (the offset-free NMPC's filter), in the order of :func:`estimate_terms`."""


def observation_bounds(
    route_extent: float, route_length: float, corridor: float, cruise_speed: float
) -> tuple[np.ndarray, np.ndarray]:
    """Finite bounds of the observation [units of OBSERVATION_FIELDS].

    Positions are bounded by the port's size plus a margin beyond the corridor, angles by π,
    speeds by 100 m/s (the "paper" thrusters' terminal surge speed is ≈ 44 m/s) and relative wind
    by 200 m/s. Observations are clipped to these bounds (only an unphysical state reaches them).
    """
    far = route_extent + corridor + 100.0
    speed, wind, current = 100.0, 200.0, 20.0
    bounds: dict[str, float | tuple[float, float]] = {
        "cross_track_error": corridor + 100.0,
        "heading_error": math.pi,
        "remaining_distance": (0.0, route_length),
        "path_parameter": (0.0, 1.0),
        "surge": speed,
        "sway": speed,
        "yaw_rate": math.pi,
        "desired_surge": (0.0, cruise_speed),
        "path_turn_25m": math.pi,
        "path_turn_50m": math.pi,
        "berth_forward": far,
        "berth_starboard": far,
        "berth_heading_error": math.pi,
        "relative_wind_surge": wind,
        "relative_wind_sway": wind,
        "current_surge": current,
        "current_sway": current,
        "previous_azimuth_force": 1.0,
        "previous_bow_force": 1.0,
        "previous_azimuth_command": 1.0,
        "azimuth_cos": 1.0,
        "azimuth_sin": 1.0,
        "bow_hook_to_bollard_forward": far,
        "bow_hook_to_bollard_starboard": far,
        "stern_hook_to_bollard_forward": far,
        "stern_hook_to_bollard_starboard": far,
        "hold_phase": (0.0, 1.0),
        "hold_progress": (0.0, 1.0),
    }
    low, high = [], []
    for name, _, _ in OBSERVATION_FIELDS:
        b = bounds[name]
        lo, hi = b if isinstance(b, tuple) else (-b, b)
        low.append(lo)
        high.append(hi)
    return np.array(low, dtype=np.float32), np.array(high, dtype=np.float32)


def estimate_bounds() -> tuple[np.ndarray, np.ndarray]:
    """Finite bounds of :data:`ESTIMATE_FIELDS` (as :func:`observation_bounds`'s, clipped to).

    Offsets 50 m (the filter restarts from the report long before), angles π, speeds 100 m/s,
    the current 20 m/s, the lumped loads 100 times the azimuth's thrust, the covariance's
    logarithm ±12.
    """
    half = [50.0, 50.0, math.pi, 100.0, 100.0, math.pi, 20.0, 20.0, 100.0, 100.0, 100.0, 12.0]
    high = np.array(half, dtype=np.float32)
    return -high, high


def estimate_terms(
    estimate: Any, reported: Any, max_azimuth_force: float, loa: float
) -> list[float]:
    """The :data:`ESTIMATE_FIELDS` of an EKF ``Estimate`` and the reported state it filtered."""
    x, y, psi, u_r, v_r, r = estimate.state
    c, s = math.cos(reported[2]), math.sin(reported[2])
    ce, se = math.cos(psi), math.sin(psi)
    d_x, d_y, d_n = estimate.force
    return [
        *to_body(c, s, x - reported[0], y - reported[1]),
        float(wrap_angle(psi - reported[2])),
        u_r,
        v_r,
        r,
        *to_body(ce, se, *estimate.current),
        d_x / max_azimuth_force,
        d_y / max_azimuth_force,
        d_n / (0.5 * max_azimuth_force * loa),
        math.log10(max(estimate.covariance_trace, 1e-12)),
    ]


def observation_terms(
    port: PortLayout,
    criterion: MooringCriterion,
    state: Any,
    kinematics: Any,
    turn_25m: Any,
    turn_50m: Any,
    wind: Any,
    current: Any,
    prev_action: Any,
    azimuth: Any,
    hold: Any,
    hold_elapsed: Any,
    ops: Any,
) -> list[Any]:
    """The observation's elements in the order of ``OBSERVATION_FIELDS`` (floats or arrays).

    ``kinematics`` is (CTE, HE, d, s*, u, v, u_d); the constants come from the ``port`` (berth,
    bollards) and the ``criterion`` (hook offsets, hold duration). Shared by the single and the
    batched env.
    """
    x, y, psi, u_r, v_r, r = state
    cte, he, remaining, s_star, surge, sway, u_d = kinematics
    c, s = ops.cos(psi), ops.sin(psi)
    berth_x, berth_y = port.berth
    bx, by = berth_x - x, berth_y - y
    cn, ce = current
    # eq. (5) in the body frame: R(ψ)ᵀ (v_a − v_c) − ν_r.
    air_x, air_y = to_body(c, s, wind[0] - cn, wind[1] - ce)
    (ax, ay), (sx, sy) = hook_positions(x, y, psi, criterion, ops)
    pa, pb = port.bollard_bow, port.bollard_stern
    return [
        cte,
        he,
        remaining,
        s_star,
        surge,
        sway,
        r,
        u_d,
        turn_25m,
        turn_50m,
        *to_body(c, s, bx, by),
        wrap_angle(psi - port.berth_heading),
        air_x - u_r,
        air_y - v_r,
        *to_body(c, s, cn, ce),
        *prev_action,
        ops.cos(azimuth),
        ops.sin(azimuth),
        *to_body(c, s, pa[0] - ax, pa[1] - ay),
        *to_body(c, s, pb[0] - sx, pb[1] - sy),
        ops.where(hold, 1.0, 0.0),
        ops.minimum(hold_elapsed / criterion.hold_duration, 1.0),
    ]
