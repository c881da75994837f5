"""Route tracking: where a vessel is on the route and what the reference asks of it (eqs. 12–19)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple

from mooring_gym.dynamics import velocity_over_ground
from mooring_gym.governor import NO_FLOOR
from mooring_gym.metrics import cross_track_error, heading_error
from mooring_gym.ops import SCALAR

if TYPE_CHECKING:
    from mooring_gym.task import Task

__all__ = [
    "Kinematics",
    "Reference",
    "locate",
    "reference_errors",
    "search_window",
    "track_route",
]


class Reference(NamedTuple):
    """The reference point x_r of eq. (17) at the current instant (floats or arrays).

    Attributes:
        x: North [m].
        y: East [m].
        psi: Path heading ψ_r [rad].
    """

    x: Any
    y: Any
    psi: Any


class Kinematics(NamedTuple):
    """What route tracking knows of a vessel at one instant (floats, or arrays of vessels).

    Attributes:
        surge: Surge speed over ground u [m/s] (eq. 3).
        sway: Sway speed over ground v [m/s].
        path_parameter: s*, the closest point of eq. (12) [-].
        reference: (x_r, y_r, ψ_r) of eq. (17) at the current instant [m, m, rad].
        route_distance: Distance of the CoG from the route [m].
        cte: Cross-track error of eq. (18) [m].
        he: Heading error of eq. (19) [rad].
        remaining: Remaining distance d of eq. (13) [m].
        desired_surge: u_d of eq. (14) [m/s].
        route_point: r(s*), r′(s*), r″(s*) as ``Route.evaluate`` gives them: where the next
            step's closest-point search starts.
    """

    surge: Any
    sway: Any
    path_parameter: Any
    reference: Reference
    route_distance: Any
    cte: Any
    he: Any
    remaining: Any
    desired_surge: Any
    route_point: tuple[Any, ...]


def track_route(
    task: Task,
    state: Any,
    current: Any,
    s_prev: Any,
    ops: Any,
    at_prev: Any = None,
    floor: Any = NO_FLOOR,
) -> Kinematics:
    """Over-ground speeds, closest point and reference, CTE, HE, d and u_d of a state.

    Eqs. (3), (12)–(14), (17)–(19) at the current instant; floats with ``SCALAR``, arrays with
    ``ARRAY``. The three parts are :func:`velocity_over_ground`, :func:`locate` and
    :func:`reference_errors`. ``at_prev`` is the route point at ``s_prev`` where the caller has
    it (the previous step's ``route_point``); ``floor`` the episode's creep floor of u_d.
    """
    x, y, psi, u_r, v_r, _ = state
    surge, sway = velocity_over_ground(psi, u_r, v_r, current, ops)
    s = locate(task, x, y, s_prev, search_window(task, surge, sway, ops), ops, at_prev)
    route = task.route
    point = route.evaluate(s) if ops is SCALAR else route.evaluate_batch(s)
    return reference_errors(task, state, surge, sway, s, point, ops, floor)


def search_window(task: Task, surge: Any, sway: Any, ops: Any) -> Any:
    """The half-width [m] of the closest-point search around the previous s*.

    It exceeds what the vessel can sail in one step.
    """
    return 5.0 + 2.0 * task.control_dt * ops.hypot(surge, sway)


def locate(
    task: Task, x: Any, y: Any, s_prev: Any, window: Any, ops: Any, at_prev: Any = None
) -> Any:
    """s* of eq. (12), searched within ``window`` metres of the previous one."""
    route = task.route
    if ops is SCALAR:
        return route.closest_point_local(x, y, s_prev, window, at_prev)
    return route.closest_point_local_batch(x, y, s_prev, window, at_prev)


def reference_errors(
    task: Task,
    state: Any,
    surge: Any,
    sway: Any,
    s: Any,
    point: Any,
    ops: Any,
    floor: Any = NO_FLOOR,
) -> Kinematics:
    """The kinematics of a VesselState at s*, given the route point there (``Route.evaluate``)."""
    x, y, psi = state.x, state.y, state.psi
    xr, yr, dxr, dyr = point[0], point[1], point[2], point[3]
    psi_r = ops.atan2(dyr, dxr)
    remaining = task.route.remaining_distance(s)
    return Kinematics(
        surge,
        sway,
        s,
        Reference(xr, yr, psi_r),
        ops.hypot(x - xr, y - yr),
        cross_track_error(x, y, xr, yr, psi_r, ops),
        heading_error(psi, psi_r),
        remaining,
        task.surge_profile.desired_surge(remaining, surge, ops, floor),
        tuple(point),
    )
