"""The approach-speed profile the realistic NMPC preset plans for the vessel it has.

Eq. (14)'s profile, u_d = u_c cos(π/2 · (L_d − d)/L_d) within L_d of the berth, with the
paper's u_c = 2 m/s and L_d = 60 m, was sized for the paper's 700 kN and a bow thruster that
keeps its thrust at speed. The realistic preset keeps the paper's shape (so the pure-pursuit
roll-forward of eqs. 15–17 and the creep floor stay as they are) and chooses L_d from two
requirements of the vessel's thrusters, keeping u_c:

1. **Stopping.** The ramp's largest deceleration is u du/dd = u_c² π/(4 L_d) (at d = L_d/2).
   It must stay within a fraction η of what the azimuth thruster can brake, a_brake = T_0/m_11
   (its bollard thrust — the pod turns to brake with its ahead thrust — over the surge mass with
   added mass): L_d ≥ π u_c² / (4 η a_brake).
2. **Bow thrust alongside.** The bow tunnel thruster keeps half its thrust at the plant's
   ``bow_half_speed`` u_½ (and less above it: Brix's loss curve, ``mooring_gym.hydrodynamics``).
   Over the last ship length the vessel must steer sideways onto the berth line, so the ramp
   should be at or below u_½ there: u_c sin(π L_pp/(2 L_d)) ≤ u_½, i.e.
   L_d ≥ π L_pp / (2 asin(u_½/u_c)) for u_½ < u_c.

L_d is the largest of these and the task's own. With the paper's thrusters and plant both are
below 60 m, so the paper's profile results. η = 0.5 [A]: half the braking thrust, so that the
other half stays free for the current and the wind the approach meets (the disturbance enters
the plan through the NMPC's model of it, not through the profile).

Time to the berth: :func:`approach_time` integrates the profile along the route to the
arrival distance; with the hold it is what the episode limit must leave room for (docs/nmpc.md).
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

import numpy as np

from mooring_gym.governor import SurgeProfile

if TYPE_CHECKING:
    from mooring_gym.task import Task
    from mooring_gym.world import World

__all__ = ["BRAKING_SHARE", "approach_time", "planned_profile"]

BRAKING_SHARE = 0.5
"""η: the share of the azimuth thruster's bollard thrust the approach's braking may use [A]."""


def braking_deceleration(world: World) -> float:
    """a_brake = T_0 / m_11: the bollard thrust over the surge mass with added mass [m/s²]."""
    thrust = world.actuators.max_azimuth_force
    plant = world.plant
    hull = plant.hull_forces(world.vessel, world.actuators)
    if hull is not None and hull.propeller is not None:
        thrust = min(thrust, float(hull.propeller.ahead(0.0)))
    return thrust / float(world.vessel.mass_matrix[0][0])


def planned_profile(task: Task, world: World, share: float = BRAKING_SHARE) -> SurgeProfile:
    """Eq. (14)'s profile with L_d from stopping and the bow thrust alongside (module docstring)."""
    profile = task.surge_profile
    u_c = profile.cruise_speed
    lengths = [profile.deceleration_length]
    a_brake = braking_deceleration(world)
    lengths.append(math.pi * u_c**2 / (4.0 * share * a_brake))
    u_half = world.plant.bow_half_speed
    if u_half is not None and u_half < u_c:
        lengths.append(math.pi * task.loa / (2.0 * math.asin(u_half / u_c)))
    return dataclasses.replace(profile, deceleration_length=max(lengths))


def approach_time(task: Task, profile: SurgeProfile, samples: int = 20_000) -> float:
    """Seconds the profile takes from the route's start to the arrival distance of the berth.

    The integral of dd / u_d(d) for a vessel at its desired speed: eq. (14)'s u_d = u_c beyond
    L_d and its ramp within (the creep floor, max(u, u_min) inside min(·, ramp), never lifts
    u_d above the ramp), down to the criterion's arrival distance; in closed form
    (L − L_d)/u_c + (2 L_d/(π u_c)) ln tan(π d_a/(4 L_d))⁻¹ for L > L_d. The acceleration from
    rest and the settling below the arrival speed are not counted.
    """
    length = task.route.length
    arrival = task.criterion.arrival_distance
    # Sample the ramp densely in log(d): its 1/u_d grows like 1/d towards the berth.
    d = np.geomspace(arrival, length, samples)
    ramp = profile.ramp(np.minimum(d, profile.deceleration_length), np)
    speed = np.where(d >= profile.deceleration_length, profile.cruise_speed, ramp)
    return float(np.trapezoid(1.0 / speed, d))
