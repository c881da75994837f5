"""The approach-speed profile the realistic NMPC preset plans for the vessel it has.

Eq. (14)'s profile, u_d = u_c cos(π/2 · (L_d − d)/L_d) within L_d of the berth, with the
paper's u_c = 2 m/s and L_d = 60 m, was sized for the paper's 700 kN and a bow thruster that
keeps its thrust at speed. Alongside the quay in a cross current the realistic plant's bow
tunnel thruster, which keeps half its thrust at ``bow_half_speed`` u_½ = 1.25 m/s and less
above (Brix's loss curve, ``mooring_gym.hydrodynamics``), cannot hold the vessel's line at the
paper's speed; and the cosine ramp reaches any lower speed only far out, at a cost of minutes.
The planned profile asks for four speeds and takes the least (d the remaining distance):

    u_d(d) = min(u_c,  u_bend(d),  u_side(d),  √(2 η a_brake (d − δ)))   for d > δ,   0 for d ≤ δ

1. **Cruise**: u_c, the task's (the paper's 2 m/s).
2. **Bends**: the speed at which the thrusters can still turn the vessel along the route.
   A steady turn in still water at u and radius R = 1/κ takes a share of the thrusters
   (``mooring_gym.dynamics.steady_turn``: the τ that keeps ν̇_r = 0, allocated, over the drift
   the hull takes up); κ_max(u) is the curvature at which that share is η_bend = 0.5 [A: as
   braking, the rest for the disturbance and the tracking], and the route's κ(d) (its heading's
   rate along its arc) asks for u_κ(d) = the fastest u whose κ_max — and every slower speed's —
   is at least κ(d). Braked to within η a_brake, the forward–backward pass of minimum-time
   speed planning over a fixed path [Lipp & Boyd 2014, "Minimum-time speed optimisation over a
   fixed path", Int. J. Control 87(6)]:

       u_bend(d) = min over d' ≤ d of √(u_κ(d')² + 2 η a_brake (d − d')).

   With the paper's 700 kN the cap lies above u_c everywhere (no change); the realistic
   thrusters (40.6 kN, 23.1 kN) turn the route's 90 m bend at 1.7 m/s, its 123 m bend at 1.8.
3. **Alongside**: u_side within L_a of the berth, L_a the distance from the berth to the
   quay's end the vessel comes from plus a ship length (the stretch where the reference
   heading no longer crabs, ``NMPCConfig.crab``), blended up to u_c over L_b before it (a
   cosine in d; L_b the ship length, or longer where the blend would brake harder than the
   braking curve allows: its u du/dd ≤ π u_c (u_c − u_side)/(2 L_b) ≤ η a_brake).
   Alongside, the hull meets the current as it will in the hold, so the bow thruster must
   give what holding at the berth takes of it, F_B,hold (the static balance,
   ``mooring_gym.dynamics.station_keeping``, for the disturbance the NMPC predicts with),
   with a margin k = 2.5 [A] (at speed the yaw moment of the cross current asks more); with
   the loss F_B/(1 + (u/u_½)²) that is

       u_side = clip(u_½ √(1/(k φ) − 1), u_min, u_c),   φ = |F_B,hold| / F_B,max,

   with u_min = 0.5 m/s [A: about a knot, a berthing approach speed] where even at rest it
   would not suffice (slower, the approach would not fit the episode), u_c in still water.
   The NMPC updates it at every decision from its current estimate (:func:`alongside_speed`).
   Without a bow-thruster loss (the paper's plant) there is no cap.
4. **Stopping**: the constant-deceleration braking curve, a share η = 0.5 [A] of what the
   azimuth thruster can brake, a_brake = T_0/m_11 (its bollard thrust — the pod turns to brake
   with its ahead thrust — over the surge mass with added mass); the other half stays free for
   the current and the wind the approach meets.

It is a plan, asked of the vessel whatever its surge (eq. 14's min(u(k), ·), which holds a
vessel slowed within L_d at that speed, is not applied). :func:`approach_time` integrates it to
the arrival distance: with the hold it is what the episode limit must leave room for.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from mooring_gym.dynamics import ModelCoefficients, steady_turn
from mooring_gym.governor import NO_FLOOR
from mooring_gym.ops import SCALAR

if TYPE_CHECKING:
    from mooring_gym.path import Route
    from mooring_gym.task import Task
    from mooring_gym.world import World

__all__ = [
    "ALONGSIDE_FLOOR",
    "BEND_SHARE",
    "BOW_MARGIN",
    "BRAKING_SHARE",
    "PlannedProfile",
    "alongside_speed",
    "approach_time",
    "bend_speeds",
    "planned_profile",
    "route_curvature",
    "turning_curvatures",
    "with_alongside",
]

BRAKING_SHARE = 0.5
"""η: the share of the azimuth thruster's bollard thrust the approach's braking may use [A]."""
BEND_SHARE = 0.5
"""η_bend: the share of the thrusters a steady turn along the route may take [A]."""
BEND_SPEED_STEP = 0.05
"""The speed grid of κ_max(u) [m/s]: u_κ is read down to a grid speed (conservative)."""
ROUTE_STEP = 1.0
"""Arc-length step [m] of the route's curvature and of the u_bend table."""
ALONGSIDE_FLOOR = 0.5
"""u_min: the slowest alongside speed the plan asks for [m/s] [A: about a knot]."""
BOW_MARGIN = 2.5
"""k: the bow thrust alongside must exceed what holding at the berth takes by this factor [A]:
at speed the hull's yaw moment in a cross current (Munk's, growing with the speed) asks more
of the bow than at rest; with k = 1.25, 6 of 30 mild episodes drifted onto the quay's end,
with 2.5 none of those 6 (measured)."""


@dataclass(frozen=True)
class PlannedProfile:
    """The planned approach speed (module docstring); the governor's ``desired_surge`` interface.

    Attributes:
        cruise_speed: u_c [m/s].
        alongside_speed: u_side within ``alongside_length`` [m/s] (``cruise_speed``: no cap).
        alongside_length: L_a [m].
        blend_length: The distance over which u_side rises to u_c beyond L_a [m].
        braking_deceleration: η a_brake [m/s²].
        holding_tolerance: δ [m] (the task's).
        creep_speed: The task's creep speed [m/s] (read by the NMPC's ``creep="on"``; the plan
            itself has no floor).
        bend_distances: The remaining distances d [m] of the u_bend table, ascending (empty:
            the bends never ask for less than u_c).
        bend_speeds_squared: u_bend(d)² [m²/s²] there, interpolated linearly between (so that
            between the table's points too the cap brakes at no more than η a_brake).
    """

    cruise_speed: float
    alongside_speed: float
    alongside_length: float
    blend_length: float
    braking_deceleration: float
    holding_tolerance: float
    creep_speed: float
    bend_distances: tuple[float, ...] = ()
    bend_speeds_squared: tuple[float, ...] = ()

    def desired_surge(
        self, remaining: Any, surge: Any = 0.0, ops: Any = SCALAR, floor: Any = NO_FLOOR
    ) -> Any:
        """u_d at ``remaining`` metres (floats or arrays); ``surge`` and ``floor`` are unused."""
        span = ops.minimum(
            ops.maximum((remaining - self.alongside_length) / self.blend_length, 0.0), 1.0
        )
        blend = 0.5 * (1.0 - ops.cos(math.pi * span))
        side = self.alongside_speed + (self.cruise_speed - self.alongside_speed) * blend
        beyond = ops.maximum(remaining - self.holding_tolerance, 0.0)
        stop = ops.sqrt(2.0 * self.braking_deceleration * beyond)
        speed = ops.minimum(ops.minimum(side, stop), self.cruise_speed)
        if self.bend_distances:
            bend = ops.interp(remaining, self.bend_distances, self.bend_speeds_squared)
            speed = ops.minimum(speed, ops.sqrt(bend))
        return ops.where(remaining <= self.holding_tolerance, 0.0, speed)


def alongside_speed(
    bow_fraction: float,
    half_speed: float,
    cruise: float,
    slowest: float = ALONGSIDE_FLOOR,
    margin: float = BOW_MARGIN,
) -> float:
    """u_side = clip(u_½ √(1/(k φ) − 1), u_min, u_c) for the bow-thrust fraction φ (docstring)."""
    demand = margin * bow_fraction
    if demand >= 1.0:
        return min(slowest, cruise)
    if demand <= 0.0:
        return cruise
    return min(max(half_speed * math.sqrt(1.0 / demand - 1.0), slowest), cruise)


def braking_deceleration(world: World) -> float:
    """a_brake = T_0 / m_11: the bollard thrust over the surge mass with added mass [m/s²]."""
    thrust = world.actuators.max_azimuth_force
    hull = world.plant.hull_forces(world.vessel, world.actuators)
    if hull is not None and hull.propeller is not None:
        thrust = min(thrust, float(hull.propeller.ahead(0.0)))
    return thrust / float(world.vessel.mass_matrix[0][0])


def turning_curvatures(world: World, speeds: np.ndarray, share: float = BEND_SHARE) -> np.ndarray:
    """κ_max(u) [1/m]: the curvature of the steady turn that takes ``share`` of the thrusters.

    Bisection on the yaw rate r of :func:`~mooring_gym.dynamics.steady_turn` with the plant's
    hull terms (the share grows with r at a given u), κ_max = r/u.
    """
    vessel, lim = world.vessel, world.actuators
    hull = world.plant.hull_forces(vessel, lim)
    coeffs = ModelCoefficients.from_params(vessel, world.wind_coefficients, world.plant)
    result = np.empty(len(speeds))
    for i, u in enumerate(speeds):
        low, high = 0.0, 0.5  # rad/s: beyond any turn of a 55 m vessel; 2⁻²⁴ of it at the end
        for _ in range(24):
            mid = 0.5 * (low + high)
            turn = steady_turn(
                float(u), mid, coeffs, vessel, hull, lim.max_azimuth_force, lim.max_bow_force
            )
            low, high = (mid, high) if turn.utilisation <= share else (low, mid)
        result[i] = low / u
    return result


def route_curvature(route: Route, step: float = ROUTE_STEP) -> tuple[np.ndarray, np.ndarray]:
    """The route's |κ| [1/m] against the remaining distance d [m] (ascending), every ``step``.

    κ = dψ/ds along the arc, by central differences of the unwrapped heading.
    """
    arc = np.linspace(0.0, route.length, max(int(route.length / step), 2) + 1)
    heading = np.unwrap([route.heading(float(route.parameter_at(a))) for a in arc])
    kappa = np.abs(np.gradient(heading, arc))
    return (route.length - arc)[::-1], kappa[::-1]


@functools.lru_cache(maxsize=8)
def bend_speeds(
    task: Task, world: World, deceleration: float, share: float = BEND_SHARE
) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The u_bend(d)² table (module docstring), or empty tuples where it never binds.

    ``deceleration``: η a_brake [m/s²], the braking the backward pass allows. Kept per task and
    world (both frozen): a process builds an NMPC per scenario, and each build would otherwise
    repeat the 960 steady-turn solves of :func:`turning_curvatures` (a third of a second).
    """
    u_c = task.surge_profile.cruise_speed
    speeds = np.arange(BEND_SPEED_STEP, u_c + 0.5 * BEND_SPEED_STEP, BEND_SPEED_STEP)
    reach = np.minimum.accumulate(turning_curvatures(world, speeds, share))
    distances, kappa = route_curvature(task.route)
    # u_κ: the fastest grid speed whose (non-increasing) reach still covers κ; the slowest one
    # where none does (the plan then asks for the grid's floor).
    fits = reach[None, :] >= kappa[:, None]
    fastest = np.where(fits.any(axis=1), fits.shape[1] - 1 - np.argmax(fits[:, ::-1], axis=1), 0)
    cap = speeds[fastest]
    cap[fits.all(axis=1)] = math.inf  # no bend here: u_c holds
    for i in range(1, cap.size):  # backward in time: from the berth outwards
        braked = math.sqrt(cap[i - 1] ** 2 + 2.0 * deceleration * (distances[i] - distances[i - 1]))
        cap[i] = min(cap[i], braked)
    if np.all(cap >= u_c):
        return (), ()
    return tuple(float(d) for d in distances), tuple(float(min(c, u_c)) ** 2 for c in cap)


def alongside_length(task: Task) -> float:
    """From the berth to the quay's end the route comes from, plus a ship length [m]."""
    quay, route = task.port.quay, task.route
    berth_along, _ = quay.coordinates(*task.port.berth)
    before = route.point(route.parameter_at(route.length - task.loa))
    from_start = quay.coordinates(*before)[0] < berth_along
    return float(berth_along if from_start else quay.length - berth_along) + task.loa


def with_alongside(profile: PlannedProfile, speed: float, ship_length: float) -> PlannedProfile:
    """The profile with u_side = ``speed``, blended in over the length its braking allows."""
    u_c = profile.cruise_speed
    blend = math.pi * u_c * (u_c - speed) / (2.0 * profile.braking_deceleration)
    return dataclasses.replace(profile, alongside_speed=speed, blend_length=max(ship_length, blend))


def planned_profile(task: Task, world: World, share: float = BRAKING_SHARE) -> PlannedProfile:
    """The planned approach speed for the task's port and the world's thrusters and plant.

    u_side is u_½ here (the NMPC replaces it with the disturbance's, :func:`alongside_speed`).
    """
    profile = task.surge_profile
    u_c = profile.cruise_speed
    u_half = world.plant.bow_half_speed
    deceleration = share * braking_deceleration(world)
    bend_d, bend_u = bend_speeds(task, world, deceleration)
    planned = PlannedProfile(
        cruise_speed=u_c,
        alongside_speed=u_c,
        alongside_length=alongside_length(task),
        blend_length=task.loa,
        braking_deceleration=deceleration,
        holding_tolerance=profile.holding_tolerance,
        creep_speed=profile.creep_speed,
        bend_distances=bend_d,
        bend_speeds_squared=bend_u,
    )
    return with_alongside(planned, u_c if u_half is None else min(u_half, u_c), task.loa)


def approach_time(task: Task, profile: Any, samples: int = 20_000) -> float:
    """Seconds a vessel at the profile's speed takes from the route's start to arrival [s].

    The integral of dd / u_d(d) from the route's length down to the criterion's arrival
    distance (``profile.desired_surge`` for a vessel at that speed); the acceleration from rest
    and the settling below the arrival speed are not counted.
    """
    d = np.geomspace(task.criterion.arrival_distance, task.route.length, samples)
    speed = np.array([profile.desired_surge(x, profile.cruise_speed) for x in d])
    return float(np.trapezoid(1.0 / speed, d))
