"""InlineMooring-v0: approach a quay along a route and hold at the berth (the paper's task)."""

from __future__ import annotations

import importlib.util
import inspect
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from mooring_gym.berth import (
    DEFAULT_PORT,
    MooringCriterion,
    PortLayout,
    hook_positions,
    hull_outline,
    mooring_success,
    quay_contact,
    route_bounds,
)
from mooring_gym.disturbances import (
    MAX_CURRENT_SPEED,
    MAX_WIND_SPEED,
    Disturbance,
    Scenario,
    as_velocity,
    resolve_scenario,
    sample_disturbance,
)
from mooring_gym.dynamics import (
    ModelCoefficients,
    require_stable_integration,
    rk4_step,
    velocity_over_ground,
)
from mooring_gym.governor import SurgeProfile
from mooring_gym.metrics import ApproachStats, cross_track_error, heading_error
from mooring_gym.ops import SCALAR
from mooring_gym.path import Route
from mooring_gym.rewards import (
    REWARD_TERMS,
    RewardWeights,
    resolve_reward_weights,
    saturated_square,
)
from mooring_gym.thrusters import (
    ActuatorLimits,
    rate_limit_azimuth,
    resolve_actuators,
    wrap_angle,
)
from mooring_gym.validation import as_number, require_range, resolve_option
from mooring_gym.vessel import VesselParams, resolve_vessel
from mooring_gym.wind import BLENDERMANN_CARGO_LOADED, WindCoefficients

__all__ = [
    "CONTROL_DT",
    "EPISODE_KPIS_KEY",
    "OBSERVATION_FIELDS",
    "PLANT_DT",
    "InlineMooringEnv",
    "Measurement",
    "StartDistribution",
    "observation_bounds",
]

LOOKAHEAD_DISTANCES = (25.0, 50.0)
"""Arc lengths ahead of the closest point at which the observation reads the route's turn [m]."""

CONTROL_DT = 0.8
"""Control interval T_s^MPC: one env step [s] (the paper's setting)."""
PLANT_DT = 0.4
"""Plant integration step T_s^dyn [s] (the paper's setting): two RK4 steps per env step."""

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
    bounds = {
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


MAX_DURATION = 1.0e5
"""Longest accepted episode [s] (about 28 h)."""

START_DRAWS = 3
"""Standard uniform numbers the start state takes from the generator (after the disturbance's)."""


def start_numbers(uniform: Any) -> Any:
    """U(−1, 1) numbers of :func:`start_state` from standard uniforms (NumPy's own formula)."""
    return -1.0 + 2.0 * uniform


START_STATE_RANGES = (
    ("x", 1.0e4),
    ("y", 1.0e4),
    ("psi", 100.0),
    ("u_r", 20.0),
    ("v_r", 20.0),
    ("r", 1.0),
)
"""Reset option ``state``: bounds of |x − x_berth|, |y − y_berth| [m], |ψ| [rad], |u_r|, |v_r|
[m/s] and |r| [rad/s]: within 10 km of the berth and at most 20 m/s through the water or
1 rad/s of yaw rate (5x and 30x a Kempenaar's top speed and turn rate)."""


def start_state_option(value: Any, berth: tuple[float, float]) -> list[float]:
    """The reset option ``state`` as 6 floats within :data:`START_STATE_RANGES`."""
    what = "reset option 'state'"
    if isinstance(value, str | bytes | Mapping) or not isinstance(value, Sequence | np.ndarray):
        raise ValueError(f"{what} must be 6 numbers [x, y, psi, u_r, v_r, r], got {value!r}")
    items = list(np.asarray(value, dtype=object).ravel())
    if len(items) != 6:
        raise ValueError(f"{what} must be 6 numbers [x, y, psi, u_r, v_r, r], got {len(items)}")
    state = [
        as_number(f"{what} {name}", v)
        for (name, _), v in zip(START_STATE_RANGES, items, strict=True)
    ]
    offsets = [state[0] - berth[0], state[1] - berth[1], *state[2:]]
    for (name, bound), offset in zip(START_STATE_RANGES, offsets, strict=True):
        if abs(offset) > bound:
            where = " from the berth" if name in ("x", "y") else ""
            raise ValueError(f"{what}: |{name}{where}| must be at most {bound:g}, got {offset!r}")
    return state


def start_state(
    env: InlineMooringEnv, along: Any, side: Any, dpsi: Any, current: Sequence[Any], ops: Any
) -> tuple[tuple[Any, ...], Any]:
    """The start state [x, y, ψ, u_r, v_r, r] from three U(−1, 1) numbers (see StartDistribution).

    Along the route from w_0, to the side of it, and heading noise; under way at the given speed
    *over ground* (at rest over ground by default): ν_r = [surge, 0] − R(ψ)ᵀ v_c, so a current
    does not sweep the vessel off at t = 0.

    Returns the state and the route parameter it was placed at. The start lies on the route's
    normal there, so that parameter is where the closest-point search of the first step starts
    (it is the closest point while the offset is below the route's radius of curvature).
    """
    start, route = env.start, env.route
    arc = 0.5 * (along + 1.0) * start.along_track
    s0 = route.parameter_at(route.arc_length - arc if start.from_berth else arc)
    x0, y0, dx, dy, _, _ = route.evaluate(s0) if ops is SCALAR else route.evaluate_batch(s0)
    psi_path = ops.atan2(dy, dx)
    offset = side * start.cross_track
    x0 = x0 - offset * ops.sin(psi_path)
    y0 = y0 + offset * ops.cos(psi_path)
    psi0 = wrap_angle(psi_path + dpsi * start.heading)
    cn, ce = current
    c0, s0_ = ops.cos(psi0), ops.sin(psi0)
    state = (x0, y0, psi0, start.surge - (c0 * cn + s0_ * ce), -(-s0_ * cn + c0 * ce), 0.0 * x0)
    return state, s0


def track_route(
    env: InlineMooringEnv, state: Sequence[Any], current: Sequence[Any], s_prev: Any, ops: Any
) -> tuple[Any, ...]:
    """Over-ground speeds, closest point and reference, CTE, HE, d and u_d of a state.

    Returns (u, v, s*, (x_r, y_r, ψ_r), distance from the route, CTE, HE, d, u_d): eqs. (3),
    (12)–(14), (17)–(19) at the current instant. Floats with ``SCALAR``, arrays with ``ARRAY``.
    """
    x, y, psi, u_r, v_r, _ = state
    route = env.route
    surge, sway = velocity_over_ground(psi, u_r, v_r, current, ops)
    # The local search window exceeds what the vessel can sail in one step.
    window = 5.0 + 2.0 * env.control_dt * ops.hypot(surge, sway)
    if ops is SCALAR:
        s = route.closest_point_local(x, y, s_prev, window)
        xr, yr, dxr, dyr, _, _ = route.evaluate(s)
    else:
        s = route.closest_point_local_batch(x, y, s_prev, window)
        xr, yr, dxr, dyr, _, _ = route.evaluate_batch(s)
    psi_r = ops.atan2(dyr, dxr)
    remaining = route.remaining_distance(s)
    return (
        surge,
        sway,
        s,
        (xr, yr, psi_r),
        ops.hypot(x - xr, y - yr),
        cross_track_error(x, y, xr, yr, psi_r, ops),
        heading_error(psi, psi_r),
        remaining,
        env.surge_profile.desired_surge(remaining, surge, ops),
    )


def observation_terms(
    env: InlineMooringEnv,
    state: Sequence[Any],
    kinematics: Sequence[Any],
    turn_25m: Any,
    turn_50m: Any,
    wind: Sequence[Any],
    current: Sequence[Any],
    prev_action: Sequence[Any],
    azimuth: Any,
    hold: Any,
    hold_elapsed: Any,
    ops: Any,
) -> list[Any]:
    """The observation's elements in the order of ``OBSERVATION_FIELDS`` (floats or arrays).

    ``kinematics`` is (CTE, HE, d, s*, u, v, u_d); the env's constants (berth, bollards, hook
    offsets, hold duration) come from ``env``. Shared by the single and the batched env.
    """
    x, y, psi, u_r, v_r, r = state
    cte, he, remaining, s_star, surge, sway, u_d = kinematics
    c, s = ops.cos(psi), ops.sin(psi)
    bx, by = env._berth_x - x, env._berth_y - y
    cn, ce = current
    # eq. (5) in the body frame: R(ψ)ᵀ (v_a − v_c) − ν_r.
    air_n, air_e = wind[0] - cn, wind[1] - ce
    (ax, ay), (sx, sy) = hook_positions(x, y, psi, env.criterion, ops)
    pa, pb = env.port.bollard_bow, env.port.bollard_stern
    dax, day = pa[0] - ax, pa[1] - ay
    dbx, dby = pb[0] - sx, pb[1] - sy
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
        c * bx + s * by,
        -s * bx + c * by,
        wrap_angle(psi - env._berth_psi),
        c * air_n + s * air_e - u_r,
        -s * air_n + c * air_e - v_r,
        c * cn + s * ce,
        -s * cn + c * ce,
        *prev_action,
        ops.cos(azimuth),
        ops.sin(azimuth),
        c * dax + s * day,
        -s * dax + c * day,
        c * dbx + s * dby,
        -s * dbx + c * dby,
        ops.where(hold, 1.0, 0.0),
        ops.minimum(hold_elapsed / env.criterion.hold_duration, 1.0),
    ]


def dense_reward_terms(
    w: RewardWeights,
    progress: Any,
    cte: Any,
    he: Any,
    surge_error: Any,
    cruise_speed: float,
    action: Sequence[Any],
    prev_action: Sequence[Any],
    berth_distance: Any,
    ops: Any,
) -> dict[str, Any]:
    """The per-step reward terms: progress, four mirroring eq. (7)'s cost, the berth beacon.

    Progress is in metres of d gained; ``berth_distance`` [m] is the CoG's distance from the
    berth point.
    """
    a0, a1, a2 = action
    p0, p1, p2 = prev_action
    return {
        "progress": w.progress * progress,
        "cross_track": -w.cross_track * saturated_square(cte, w.cross_track_scale, ops),
        "heading": -w.heading * saturated_square(he, w.heading_scale, ops),
        "surge_tracking": -w.surge_tracking * saturated_square(surge_error, cruise_speed, ops),
        "input_change": -w.input_change * ((a0 - p0) ** 2 + (a1 - p1) ** 2 + (a2 - p2) ** 2) / 12.0,
        "berth": w.berth * ops.maximum(1.0 - berth_distance / w.berth_radius, 0.0),
    }


def step_info(
    *,
    time: Any,
    phase: Any,
    state: Sequence[Any],
    surge: Any,
    sway: Any,
    reference: Sequence[Any],
    desired_surge: Any,
    path_parameter: Any,
    remaining: Any,
    forces: Sequence[Any],
    azimuth_angle: Any,
    azimuth_command: Any,
    zero: Any,
    disturbance: dict[str, Any],
    reward_terms: dict[str, Any],
    kpis: dict[str, Any],
) -> dict[str, Any]:
    """The layout of a step's ``info`` (floats, or arrays of vessels; see the env's docstring).

    ``reference`` is (x_r, y_r, ψ_r) of eq. (17); ``zero`` fills its v and r. Shared by the
    single and the batched env (which adds Gymnasium's ``_key`` masks).
    """
    x, y, psi, u_r, v_r, r = state
    xr, yr, psi_r = reference
    return {
        "time": time,
        "phase": phase,
        "state": {
            "x": x,
            "y": y,
            "psi": psi,
            "u_r": u_r,
            "v_r": v_r,
            "r": r,
            "u": surge,
            "v": sway,
            "azimuth_angle": azimuth_angle,
        },
        "reference": {
            "x": xr,
            "y": yr,
            "psi": psi_r,
            "u": desired_surge,
            "v": zero,
            "r": zero,
            "s": path_parameter,
            "remaining_distance": remaining,
        },
        "input": {
            "azimuth_force": forces[0],
            "bow_force": forces[1],
            "azimuth_angle": azimuth_angle,
            "azimuth_command": azimuth_command,
        },
        "disturbance": disturbance,
        "reward_terms": reward_terms,
        "kpis": kpis,
    }


@dataclass(frozen=True)
class StartDistribution:
    """The seeded random start state, near the first way-point.

    The vessel starts U(0, along_track) metres of arc length along the route from w_0 (or, with
    ``from_berth``, before the berth), U(−cross_track, cross_track) metres to the side of it, with
    heading along the route ± U(heading), moving *over ground* at ``surge`` ahead with no sway or
    yaw rate (so its velocity through the water already compensates the current). All zero: a
    fixed start at w_0, at rest over ground (the evaluation protocol's start).

    ``from_berth=True`` is the curriculum start for learning: ``along_track`` = 60 starts within
    the last 60 m, ``along_track`` ≥ the route length anywhere on it. Keep ``cross_track`` below
    the hull's clearance from the quay there (3.7 m on the default port), or some episodes start
    in contact with it.

    Attributes:
        along_track: [m].
        cross_track: [m].
        heading: [rad].
        surge: Initial surge speed over ground [m/s].
        from_berth: Measure ``along_track`` back from the end of the route instead of from w_0.
    """

    along_track: float = 10.0
    cross_track: float = 5.0
    heading: float = math.radians(5.0)
    surge: float = 0.0
    from_berth: bool = False

    def __post_init__(self) -> None:
        # Beyond these a start is not a start of this task: 100 km along the route (the route
        # clamps it to its length), 1 km to the side (the corridor is 40 m), a heading error of
        # at most π, and at most 10 m/s over ground (2.5x a Kempenaar's top speed).
        require_range(
            "start",
            self,
            {
                "along_track": (0.0, 1.0e5),
                "cross_track": (0.0, 1.0e3),
                "heading": (0.0, math.pi),
                "surge": (0.0, 10.0),
            },
        )
        if not isinstance(self.from_berth, bool | np.bool_):
            raise ValueError(f"start.from_berth must be True or False, got {self.from_berth!r}")
        object.__setattr__(self, "from_berth", bool(self.from_berth))


@dataclass(frozen=True)
class Measurement:
    """What a model-based controller measures beyond the observation (ideal measurements).

    Attributes:
        state: [x, y, ψ, u_r, v_r, r] with water-relative velocities [m, m, rad, m/s, m/s, rad/s].
        applied_input: The input of the last step (F_T [N], F_B [N], α [rad]); α is the actual
            azimuth angle, from which the next step's rate limit counts.
        path_parameter: s*(k), the closest point of eq. (12) as the env tracks it.
        surge: Surge speed over ground u(k) [m/s].
        disturbance: This episode's wind, current and wind coefficients.
        time: Time since the episode's start [s].
    """

    state: tuple[float, float, float, float, float, float]
    applied_input: tuple[float, float, float]
    path_parameter: float
    surge: float
    disturbance: Disturbance
    time: float


# Rendering needs pygame (the ``render`` extra); without it the env declares no render modes, so
# that Gymnasium's checker, which renders every declared mode, passes on the base install.
RENDER_MODES = ["human", "rgb_array"] if importlib.util.find_spec("pygame") is not None else []


def outer_step_limit(env: gym.Env[Any, Any]) -> int | None:
    """The step limit of a ``TimeLimit`` wrapped around ``env``, if one calls its ``reset``.

    ``gymnasium.make(..., max_episode_steps=K)`` applies K as a ``TimeLimit`` outside the env and
    never passes it in, so an episode it cut would end without ``outcome`` and KPIs. Every
    wrapper's ``reset`` calls the next one's, so the env finds that wrapper among the callers of
    its own ``reset`` and ends such episodes itself, with the same record as its own limit.
    """
    frame = inspect.currentframe()
    limit = None
    depth = 0
    while frame is not None and depth < 64:
        caller = frame.f_locals.get("self")
        if isinstance(caller, gym.wrappers.TimeLimit) and caller.unwrapped is env:
            k = getattr(caller, "_max_episode_steps", None)
            if isinstance(k, int):
                limit = k if limit is None else min(limit, k)
        frame = frame.f_back
        depth += 1
    return limit


NO_HOLD_CHECK = -1
"""``info["kpis"]["hold_check"]``: -1 no check this step (approach or arrival), 0 eq. (21)
failed, 1 passed. An int in every step, so that vector envs batch it with one dtype."""

EPISODE_KPIS_KEY = "episode_kpis"
"""The key of the last ``info`` of an episode that holds its KPIs (:meth:`episode_summary`).

Not ``"episode"``: that key belongs to Gymnasium's ``RecordEpisodeStatistics`` and to SB3's
``Monitor`` / ``VecMonitor``, which write ``{r, l, t}`` there and refuse or overwrite other
content."""

OUTCOMES = ("moored", "mooring_failed", "quay_contact", "left_area", "time_limit")
"""The values of ``info["outcome"]`` at the end of an episode (see :class:`InlineMooringEnv`)."""


class InlineMooringEnv(gym.Env[np.ndarray, np.ndarray]):
    """Moor a CEMT class II inland cargo vessel alongside a quay after a port approach.

    ## Description
    A 55 m "Kempenaar" follows a spline route through way-points into a port and stops alongside
    a straight quay, where it must hold still long enough for mooring arms on its deck to reach
    two bollards (the task of "Adaptive Pure Pursuit NMPC for Autonomous Mooring of Inland Cargo
    Vessels"). The plant is the 3-DOF low-speed model of eqs. (1)–(6): water-relative velocity
    with a constant current, linear damping, wind loads from a coefficient model; a stern azimuth
    thruster and a bow tunnel thruster. Earth frame North-East, heading clockwise from north.

    ## Action Space
    ``Box(-1, 1, (3,), float32)``: ``[a_T, a_B, a_α]`` maps to the azimuth-thruster force
    F_T = a_T · F_T,max [N], the bow-thruster force F_B = a_B · F_B,max [N] (> 0 pushes the bow to
    starboard) and the *commanded* azimuth angle α_cmd = a_α · π [rad] (0 pushes ahead, π/2 pushes
    the stern to starboard). The actual angle turns towards α_cmd the shorter way by no more than
    the rate limit times the step (15 °/s · 0.8 s = 12° per step), the paper's |Δα| constraint.
    Finite actions outside [-1, 1] are clipped; NaN or infinite actions raise ``ValueError``.
    All inputs are held over the 0.8 s step (two RK4 plant steps of 0.4 s).

    ## Observation Space
    ``Box(float32, (28,))``, in physical units (see ``OBSERVATION_FIELDS`` for names, units and
    meanings, and ``observation_bounds`` for the finite bounds it is clipped to; normalise with
    e.g. ``VecNormalize`` for learning). It is Markov for the task: the
    route is fixed, the state enters relative to the path and the berth, and the actual azimuth
    angle, the previous action and the hold-phase clock are included.

    ## Rewards
    The sum of the named terms of ``info["reward_terms"]`` (see ``RewardWeights``): progress along
    the route, saturated-square penalties on cross-track error, heading error, surge-speed tracking
    error and action changes (mirroring the NMPC cost), a bonus per hold check that meets eq. (21),
    a bonus on mooring success and penalties on quay contact or leaving the navigable corridor.

    ## Starting State
    See ``StartDistribution``: near the first way-point with a seeded perturbation. Wind and
    current of the scenario blow in directions drawn uniformly per episode from ``np_random``.

    ## Episode End
    Approach phase until arrival (CoG within ``criterion.arrival_distance`` of the berth and speed
    over ground below ``criterion.arrival_speed``), then the hold phase: eq. (21) is checked every
    step (0.8 s). Terminated with ``outcome="moored"`` after ``criterion.hold_duration`` seconds of
    passed checks, ``"mooring_failed"`` on the first failed check, ``"quay_contact"`` when the hull
    outline touches the quay edge, ``"left_area"`` when the vessel is farther than the corridor
    half-width from the route. Truncated (``"time_limit"``) after ``max_duration`` seconds;
    ``gymnasium.make`` also wraps a ``TimeLimit`` of the same length. The last ``info`` carries
    ``outcome``, ``episode_kpis`` (the KPIs of the paper's §5) and ``is_success`` (mooring success,
    which SB3's callbacks and rl-zoo log as a success rate).

    ## Arguments
    ``scenario`` ("none" | "mild" | "heavy" | Scenario), ``vessel`` ("loaded" | "ballast" |
    VesselParams), ``actuators`` ("paper" | "realistic" | ActuatorLimits), ``port`` (PortLayout),
    ``wind`` / ``current`` (fixed (north, east) velocities in m/s overriding the scenario's draw),
    ``wind_coefficients`` (WindCoefficients), ``randomize_wind_coefficients`` (bool: draw c_x, c_y,
    c_n uniformly from their ranges per episode), ``criterion`` (MooringCriterion),
    ``surge_profile`` (SurgeProfile), ``reward_weights`` (RewardWeights or a dict of overrides),
    ``start`` (StartDistribution), ``max_duration`` (s), ``render_mode``. Every dataclass option
    also takes a mapping of its fields (YAML, JSON, rl-zoo, ``EnvSpec.from_json``); numbers must
    be real, finite and within the physical ranges of ``docs/options.md``, else ``ValueError``
    naming the option. ``reset(options=...)`` accepts ``"disturbance"`` (a Disturbance or a
    mapping: this episode's wind and current) and ``"state"`` ([x, y, ψ, u_r, v_r, r]: the start
    state instead of the random draw; the random numbers are drawn all the same, so the rest of
    the episode is unchanged).

    ## Version History
    * v0: initial release. The episode-end KPIs are under ``info["episode_kpis"]`` (they were
      under ``info["episode"]``, which Gymnasium's and SB3's episode statistics own), beside
      ``is_success``.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": RENDER_MODES, "render_fps": 10}

    ACCEPTED_KWARGS: ClassVar[tuple[str, ...]] = (
        "scenario",
        "vessel",
        "actuators",
        "port",
        "wind",
        "current",
        "wind_coefficients",
        "randomize_wind_coefficients",
        "criterion",
        "surge_profile",
        "reward_weights",
        "start",
        "max_duration",
        "render_mode",
    )
    RESET_OPTIONS: ClassVar[tuple[str, ...]] = ("disturbance", "state")

    def __init__(
        self,
        scenario: str | Scenario = "none",
        vessel: str | VesselParams = "loaded",
        actuators: str | ActuatorLimits = "paper",
        port: PortLayout | None = None,
        wind: Sequence[float] | None = None,
        current: Sequence[float] | None = None,
        wind_coefficients: WindCoefficients = BLENDERMANN_CARGO_LOADED,
        randomize_wind_coefficients: bool = False,
        criterion: MooringCriterion | None = None,
        surge_profile: SurgeProfile | None = None,
        reward_weights: RewardWeights | Mapping[str, float] | None = None,
        start: StartDistribution | None = None,
        max_duration: float = 800.0,
        render_mode: str | None = None,
        **unknown: Any,
    ) -> None:
        if unknown:
            raise ValueError(
                f"InlineMooring-v0: unknown option(s) {sorted(unknown)}; accepted: "
                f"{sorted(self.ACCEPTED_KWARGS)}"
            )
        if render_mode is not None and render_mode not in ("human", "rgb_array"):
            raise ValueError(
                f"render_mode must be one of ['human', 'rgb_array'] or None, got {render_mode!r}"
            )
        if render_mode is not None and not RENDER_MODES:
            raise ValueError(
                f"render_mode={render_mode!r} needs pygame: pip install 'mooring-gym[render]'"
            )
        duration = as_number("max_duration", max_duration)
        if not CONTROL_DT <= duration <= MAX_DURATION:
            raise ValueError(
                f"max_duration must lie in [{CONTROL_DT}, {MAX_DURATION:g}] s, got {max_duration!r}"
            )
        if not isinstance(randomize_wind_coefficients, bool | np.bool_):
            raise ValueError(
                "randomize_wind_coefficients must be True or False, got "
                f"{randomize_wind_coefficients!r}"
            )
        self.scenario = resolve_scenario(scenario)
        self.vessel = resolve_vessel(vessel)
        self.actuators = resolve_actuators(actuators)
        self.port = DEFAULT_PORT if port is None else resolve_option("port", port, PortLayout)
        self.criterion = (
            MooringCriterion()
            if criterion is None
            else resolve_option("criterion", criterion, MooringCriterion)
        )
        self.surge_profile = (
            SurgeProfile()
            if surge_profile is None
            else resolve_option("surge_profile", surge_profile, SurgeProfile)
        )
        self.reward_weights = resolve_reward_weights(reward_weights)
        self.start = (
            StartDistribution()
            if start is None
            else resolve_option("start", start, StartDistribution)
        )
        self.wind_coefficients = resolve_option(
            "wind_coefficients", wind_coefficients, WindCoefficients
        )
        self.randomize_wind_coefficients = bool(randomize_wind_coefficients)
        self.fixed_wind = None if wind is None else as_velocity("wind", wind, MAX_WIND_SPEED)
        self.fixed_current = (
            None if current is None else as_velocity("current", current, MAX_CURRENT_SPEED)
        )
        self.max_duration = duration
        # The env's own limit in whole steps (the step whose end reaches max_duration).
        self._own_step_limit = math.ceil(self.max_duration / CONTROL_DT - 1e-9)
        self._step_limit = self._own_step_limit
        require_stable_integration(self.vessel, PLANT_DT)
        self.render_mode = render_mode

        try:
            self.port.validate_berth(self.criterion, self.vessel.loa, self.vessel.beam)
        except ValueError as exc:
            raise ValueError(f"port, criterion and vessel do not fit together: {exc}") from None
        self.route = Route(self.port.waypoints)
        self.control_dt = CONTROL_DT
        self.plant_dt = PLANT_DT
        self._substeps = round(CONTROL_DT / PLANT_DT)

        self.action_space = spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)
        extent = float(np.linalg.norm(np.ptp(route_bounds(self.port, margin=0.0), axis=0)))
        low, high = observation_bounds(
            extent,
            self.route.length,
            self.port.corridor_half_width,
            self.surge_profile.cruise_speed,
        )
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self._obs_low, self._obs_high = low, high

        self._berth_x, self._berth_y = self.port.berth
        self._berth_psi = self.port.berth_heading
        self._hull_radius = 0.5 * math.hypot(self.vessel.loa, self.vessel.beam)
        self._renderer: Any = None
        self._needs_reset = True
        self._set_disturbance(Disturbance(coefficients=self.wind_coefficients))

    # ------------------------------------------------------------------ public
    @property
    def disturbance(self) -> Disturbance:
        """This episode's wind and current."""
        return self._disturbance

    @property
    def model(self) -> ModelCoefficients:
        """The dynamics coefficients of this episode (vessel + wind coefficients)."""
        return self._coeffs

    @property
    def physical_state(self) -> tuple[float, ...]:
        """[x, y, ψ, u_r, v_r, r] with water-relative velocities (see ``mooring_gym.dynamics``)."""
        return tuple(self._state)

    @property
    def azimuth_angle(self) -> float:
        """The actual (rate-limited) azimuth angle α [rad]."""
        return self._alpha

    def measurement(self) -> Measurement:
        """The full physical state and disturbance, as the paper's NMPC measures them."""
        return Measurement(
            state=tuple(self._state),  # type: ignore[arg-type]
            applied_input=(self._forces[0], self._forces[1], self._alpha),
            path_parameter=self._s,
            surge=self._surge,
            disturbance=self._disturbance,
            time=self._time,
        )

    def observe(self) -> np.ndarray:
        """The observation of the current state (what the last ``reset`` or ``step`` returned)."""
        return self._observation()

    def scale_action(self, action: np.ndarray) -> tuple[float, float, float]:
        """Physical (F_T [N], F_B [N], α_cmd [rad]) of a normalised action (clipped to [-1, 1])."""
        a0, a1, a2 = self._check_action(action)
        return (
            a0 * self.actuators.max_azimuth_force,
            a1 * self.actuators.max_bow_force,
            a2 * math.pi,
        )

    # ------------------------------------------------------------- gym API
    def draw_episode(
        self, rng: np.random.Generator, options: Mapping[str, Any] | None = None
    ) -> tuple[Disturbance, list[float], float | None]:
        """One episode's disturbance, start state [x, y, ψ, u_r, v_r, r] and start parameter.

        The draws from ``rng`` come in a fixed order whatever the options (wind and current
        directions, wind coefficients, then the start perturbation), so one seed gives one
        episode; the batched env makes the same numbers with the same functions. The start
        parameter is the route parameter of a drawn start (see :func:`start_state`), None for a
        start state given in ``options``.
        """
        options = {} if options is None else dict(options)
        unknown = sorted(set(options) - set(self.RESET_OPTIONS))
        if unknown:
            raise ValueError(
                f"reset options: unknown key(s) {unknown}; accepted: {list(self.RESET_OPTIONS)}"
            )
        drawn = sample_disturbance(
            self.scenario, rng, self.randomize_wind_coefficients, self.wind_coefficients
        )
        if "disturbance" in options:
            disturbance = resolve_option(
                "reset option 'disturbance'", options["disturbance"], Disturbance
            )
        else:
            disturbance = Disturbance(
                wind=drawn.wind if self.fixed_wind is None else self.fixed_wind,
                current=drawn.current if self.fixed_current is None else self.fixed_current,
                coefficients=drawn.coefficients,
            )
        along, side, dpsi = (float(v) for v in start_numbers(rng.random(START_DRAWS)))
        drawn_state, s_start = start_state(self, along, side, dpsi, disturbance.current, SCALAR)
        state = list(drawn_state)
        if "state" in options:
            state = start_state_option(options["state"], self.port.berth)
            s_start = None
        return disturbance, state, s_start

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode: draw the disturbance and the start state from ``np_random``."""
        super().reset(seed=seed)
        outer = outer_step_limit(self)
        self._step_limit = (
            self._own_step_limit if outer is None else min(self._own_step_limit, outer)
        )
        disturbance, self._state, s_start = self.draw_episode(self.np_random, options)
        self._set_disturbance(disturbance)
        self._alpha = 0.0
        self._alpha_cmd = 0.0
        self._forces = (0.0, 0.0)
        self._prev_action = (0.0, 0.0, 0.0)
        # A given state is located on the route by the global search; a drawn one knows its
        # route parameter, and the first tracking searches locally from there.
        self._s = (
            self.route.closest_point_global(self._state[0], self._state[1])
            if s_start is None
            else s_start
        )
        self._time = 0.0
        self._steps = 0
        self._phase = "approach"
        self._hold_elapsed = 0.0
        self._hold_checks = 0
        self._stats = ApproachStats()
        self._arrival_time = math.nan
        self._quay_contacts = 0
        self._hold_check = NO_HOLD_CHECK
        self._track = [(self._state[0], self._state[1])]
        self._needs_reset = False
        self._update_kinematics()
        self._last_terms = dict.fromkeys(REWARD_TERMS, 0.0)
        info = self._info()
        if self.render_mode == "human":
            self.render()
        return self._observation(), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Apply the action for one 0.8 s control interval (two RK4 plant steps of 0.4 s)."""
        if self._needs_reset:
            raise RuntimeError("InlineMooring-v0: call reset() before step() after an episode ends")
        a0, a1, a2 = self._check_action(action)
        lim = self.actuators
        f_t = a0 * lim.max_azimuth_force
        f_b = a1 * lim.max_bow_force
        alpha_cmd = a2 * math.pi
        # The azimuth angle is held over the control interval, like the NMPC's inputs, and moves
        # between intervals by at most rate x interval (the paper's |Δα| ≤ 15 °/s · T_s).
        alpha = rate_limit_azimuth(self._alpha, alpha_cmd, lim.max_azimuth_rate * self.control_dt)
        wind, current, coeffs = self._wind, self._current, self._coeffs
        inputs = (f_t, f_b, alpha)
        state = rk4_step(
            self._state, inputs, wind, current, coeffs, self.plant_dt, steps=self._substeps
        )
        self._state = list(state)
        if self.render_mode is not None:
            self._track.append((state[0], state[1]))
        self._alpha = alpha
        self._alpha_cmd = alpha_cmd
        self._forces = (f_t, f_b)
        self._steps += 1
        self._time = self._steps * self.control_dt  # no round-off build-up over an episode
        d_prev = self._remaining
        self._update_kinematics()

        w = self.reward_weights
        x, y, psi = state[0], state[1], state[2]
        berth_distance = SCALAR.hypot(x - self._berth_x, y - self._berth_y)
        speed = SCALAR.hypot(self._surge, self._sway)
        terms = dict.fromkeys(REWARD_TERMS, 0.0)
        terms.update(
            dense_reward_terms(
                w,
                d_prev - self._remaining,
                self._cte,
                self._he,
                self._surge - self._u_d,
                self.surge_profile.cruise_speed,
                (a0, a1, a2),
                self._prev_action,
                berth_distance,
                SCALAR,
            )
        )
        self._prev_action = (a0, a1, a2)

        outcome = None
        self._hold_check = NO_HOLD_CHECK
        if self._phase == "approach":
            self._stats.add(self._cte, self._he)
            crit = self.criterion
            if berth_distance <= crit.arrival_distance and speed <= crit.arrival_speed:
                self._phase = "hold"
                self._arrival_time = self._time
                terms["arrival"] = w.arrival
        else:
            ok, _ = mooring_success(self.port, self.criterion, x, y, psi)
            self._hold_check = int(ok)
            if ok:
                self._hold_checks += 1
                self._hold_elapsed += self.control_dt
                terms["hold"] = w.hold
                if self._hold_elapsed >= self.criterion.hold_duration - 1e-9:
                    outcome = "moored"
                    terms["success"] = w.success
            else:
                outcome = "mooring_failed"
        # The hull lies within its circumscribed circle: test the outline only near the quay.
        near_quay = self.port.quay.distance(x, y) <= self._hull_radius
        if near_quay and quay_contact(
            self.port, hull_outline(x, y, psi, self.vessel.loa, self.vessel.beam)
        ):
            self._quay_contacts += 1
            outcome = "quay_contact"
            terms["quay_contact"] = -w.quay_contact
        elif self._route_distance > self.port.corridor_half_width:
            outcome = "left_area"
            terms["left_area"] = -w.left_area
        terminated = outcome is not None
        truncated = not terminated and self._steps >= self._step_limit
        if truncated:
            outcome = "time_limit"
        self._last_terms = terms
        reward = sum(terms.values())
        info = self._info()
        if outcome is not None:
            info["outcome"] = outcome
            info[EPISODE_KPIS_KEY] = self.episode_summary(outcome)
            info["is_success"] = outcome == "moored"
            self._needs_reset = True
        if self.render_mode == "human":
            self.render()
        return self._observation(), reward, terminated, truncated, info

    def episode_summary(self, outcome: str | None = None) -> dict[str, Any]:
        """The KPIs of the paper's §5 so far: mean/max |CTE| and |HE| over the approach, MS."""
        summary: dict[str, Any] = dict(self._stats.summary())
        summary.update(
            outcome=outcome,
            mooring_success=outcome == "moored",
            approach_steps=self._stats.steps,
            arrival_time_s=self._arrival_time,
            hold_checks_passed=self._hold_checks,
            hold_elapsed_s=self._hold_elapsed,
            quay_contacts=self._quay_contacts,
            duration_s=self._time,
            steps=self._steps,
        )
        return summary

    def render(self) -> np.ndarray | None:
        """Draw the top-down view: an RGB array (``rgb_array``) or a window (``human``)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode= to make()")
            return None
        if self._renderer is None:
            from mooring_gym.render import TopDownRenderer

            self._renderer = TopDownRenderer(
                self.port,
                self.route,
                self.vessel,
                self.criterion,
                human=self.render_mode == "human",
                fps=self.metadata["render_fps"],
            )
        return self._renderer.draw(self._render_frame())

    def close(self) -> None:
        """Close the render window, if any."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict[str, Any]:
        # The renderer holds pygame surfaces (and maybe a window): a copy draws its own.
        state = self.__dict__.copy()
        state["_renderer"] = None
        return state

    # -------------------------------------------------------------- internals
    def _set_disturbance(self, disturbance: Disturbance) -> None:
        self._disturbance = disturbance
        self._wind = disturbance.wind
        self._current = disturbance.current
        self._coeffs = ModelCoefficients.from_params(self.vessel, disturbance.coefficients)
        self._disturbance_info = disturbance.as_dict()

    def _check_action(self, action: Any) -> tuple[float, float, float]:
        arr = np.asarray(action)
        if arr.dtype.kind not in "fiu":  # not real numbers: bools, strings, complex, objects
            if arr.dtype != object or arr.shape != (3,):
                raise ValueError(f"action must be 3 real numbers, got {action!r}")
            arr = np.array([as_number(f"action[{i}]", v) for i, v in enumerate(arr)])
        arr = arr.astype(np.float64, copy=False)
        if arr.shape != (3,):
            raise ValueError(f"action must have shape (3,) [a_T, a_B, a_alpha], got {arr.shape}")
        a0, a1, a2 = arr.tolist()
        if not (math.isfinite(a0) and math.isfinite(a1) and math.isfinite(a2)):
            raise ValueError(f"action must be finite, got {arr.tolist()}")
        return (min(max(a0, -1.0), 1.0), min(max(a1, -1.0), 1.0), min(max(a2, -1.0), 1.0))

    def _update_kinematics(self) -> None:
        """Closest point, reference, errors and over-ground speeds of the current state."""
        (
            self._surge,
            self._sway,
            self._s,
            self._ref,
            self._route_distance,
            self._cte,
            self._he,
            self._remaining,
            self._u_d,
        ) = track_route(self, self._state, self._current, self._s, SCALAR)

    def _observation(self) -> np.ndarray:
        route, psi_r = self.route, self._ref[2]
        terms = observation_terms(
            self,
            self._state,
            (self._cte, self._he, self._remaining, self._s, self._surge, self._sway, self._u_d),
            wrap_angle(route.heading_ahead(self._s, LOOKAHEAD_DISTANCES[0]) - psi_r),
            wrap_angle(route.heading_ahead(self._s, LOOKAHEAD_DISTANCES[1]) - psi_r),
            self._wind,
            self._current,
            self._prev_action,
            self._alpha,
            self._phase == "hold",
            self._hold_elapsed,
            SCALAR,
        )
        obs = np.array(terms, dtype=np.float32)
        # Two in-place ufuncs are cheaper than np.clip on a vector this short.
        np.minimum(obs, self._obs_high, out=obs)
        return np.maximum(obs, self._obs_low, out=obs)

    def _info(self) -> dict[str, Any]:
        stats = self._stats
        n = stats.steps
        return step_info(
            time=self._time,
            phase=self._phase,
            state=self._state,
            surge=self._surge,
            sway=self._sway,
            reference=self._ref,
            desired_surge=self._u_d,
            path_parameter=self._s,
            remaining=self._remaining,
            forces=self._forces,
            azimuth_angle=self._alpha,
            azimuth_command=self._alpha_cmd,
            zero=0.0,
            disturbance=dict(self._disturbance_info),
            reward_terms=self._last_terms,
            kpis={
                "cte_m": self._cte,
                "he_deg": math.degrees(self._he),
                "mean_cte_m": stats.sum_abs_cte / n if n else 0.0,
                "max_cte_m": stats.max_abs_cte,
                "mean_he_deg": math.degrees(stats.sum_abs_he / n) if n else 0.0,
                "max_he_deg": math.degrees(stats.max_abs_he),
                "hold_checks_passed": self._hold_checks,
                "hold_elapsed_s": self._hold_elapsed,
                "hold_check": self._hold_check,
            },
        )

    def _render_frame(self) -> dict[str, Any]:
        return {
            "state": tuple(self._state),
            "track": self._track,
            "azimuth_angle": self._alpha,
            "forces": self._forces,
            "reference": self._ref,
            "wind": self._wind,
            "current": self._current,
            "time": self._time,
            "phase": self._phase,
            "max_azimuth_force": self.actuators.max_azimuth_force,
            "max_bow_force": self.actuators.max_bow_force,
        }
