"""The start of an episode: the seeded start distribution and a start state given by the user."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mooring_gym.dynamics import VesselState
from mooring_gym.ops import SCALAR, to_body, wrap_angle
from mooring_gym.path import Route
from mooring_gym.validation import as_number, require_range

__all__ = [
    "START_DRAWS",
    "START_STATE_RANGES",
    "StartDistribution",
    "start_numbers",
    "start_state",
    "start_state_option",
]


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


def start_state_option(value: Any, berth: tuple[float, float]) -> VesselState:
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
    return VesselState(*state)


def start_state(
    start: StartDistribution,
    route: Route,
    along: Any,
    side: Any,
    dpsi: Any,
    current: Any,
    ops: Any,
) -> tuple[VesselState, Any]:
    """The start state [x, y, ψ, u_r, v_r, r] from three U(−1, 1) numbers (see StartDistribution).

    Along the route from w_0, to the side of it, and heading noise; under way at the given speed
    *over ground* (at rest over ground by default): ν_r = [surge, 0] − R(ψ)ᵀ v_c, so a current
    does not sweep the vessel off at t = 0.

    Returns the state and the route parameter it was placed at. The start lies on the route's
    normal there, so that parameter is where the closest-point search of the first step starts
    (it is the closest point while the offset is below the route's radius of curvature).
    """
    arc = 0.5 * (along + 1.0) * start.along_track
    s0 = route.parameter_at(route.arc_length - arc if start.from_berth else arc)
    x0, y0, dx, dy, _, _ = route.evaluate(s0) if ops is SCALAR else route.evaluate_batch(s0)
    psi_path = ops.atan2(dy, dx)
    offset = side * start.cross_track
    x0 = x0 - offset * ops.sin(psi_path)
    y0 = y0 + offset * ops.cos(psi_path)
    psi0 = wrap_angle(psi_path + dpsi * start.heading)
    cn, ce = current
    # ν_r = ν − R(ψ)ᵀ v_c (eq. 3) for a start at surge speed over ground, no sway, no yaw.
    current_x, current_y = to_body(ops.cos(psi0), ops.sin(psi0), cn, ce)
    state = VesselState(x0, y0, psi0, start.surge - current_x, -current_y, 0.0 * x0)
    return state, s0
