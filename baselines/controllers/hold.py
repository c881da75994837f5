"""The hold reference of the realistic NMPC preset: the hold station and the heading there.

Arrival (eq. 20's phase switch) asks for the CoG within 1 m of the berth point and a speed below
0.1 m/s; the hold asks only for eq. (21): both hooks within the bollards' reach and outside the
safety distance from the quay. At the default berth the hooks abeam the bollards have a window
from s_safety = 6 m to the 15 m reach off the quay, and at the berth point 1 m of it towards the
quay. Once the env reports the hold phase the preset's reference moves

1. **to the hold station**: along the quay's normal to the offset k σ, σ the position
   sensor's (``SensorModel.position_sigma``) and k = ``HOLD_SIGMAS``, kept between the hold
   offset the approach aims at and the offset with the most margin of eq. (21) at the berth
   heading (``mooring_gym.berth.hold_station_offset``: 3.5 m here, 4.5 m of margin either way):
   with DGPS's 0.75 m 2.25 m, the hooks then 3.25 m outside s_safety; with RTK's 0.02 m no move
   (a move takes the bow thruster off the disturbance: in one heavy episode of 30 the full
   3.5 m cost a hold the berth point kept), and
2. **to the hold heading**: the berth heading turned by the δ ∈ [−δ_max, δ_max] (every degree)
   of the smallest |δ| at which holding still at the station takes at most ``HOLD_SHARE`` of the
   thrusters (``mooring_gym.dynamics.station_keeping`` for the disturbance the NMPC predicts
   with), among the headings that keep ``HOLD_MARGIN`` of eq. (21) there; where none does, the
   δ that takes the least. A skipper holds the bow up into a wind or current the bow thruster
   cannot hold beam-on. Only where the thrusters cannot hold the vessel at the sensors' station
   at all (a share above 1 at every heading allowed there) does it move out to the offset with
   the most margin instead, whose room allows the larger yaw (at the default berth 10° against
   1°), if that takes less. (Moving out wherever the share exceeded ``HOLD_SHARE`` cost a heavy
   hold with RTK that the berth point kept: the move and the 11° turn took the bow thruster
   off the disturbance.)

Both are chosen once, at arrival, for the disturbance estimated then (a choice that flipped
with the estimate would move the reference back and forth during the hold), and reached
along a cosine over ``HOLD_STATION_RAMP`` seconds from the arrival.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from mooring_gym.berth import hold_station_offset, mooring_margin
from mooring_gym.dynamics import station_keeping

if TYPE_CHECKING:
    from mooring_gym.dynamics import ModelCoefficients
    from mooring_gym.hydrodynamics import HullForces
    from mooring_gym.task import Task
    from mooring_gym.vessel import VesselParams
    from mooring_gym.world import World

__all__ = [
    "HOLD_MARGIN",
    "HOLD_SHARE",
    "HOLD_SIGMAS",
    "HOLD_STATION_RAMP",
    "MAX_HOLD_YAW",
    "HoldPose",
    "Holding",
    "hold_heading",
    "hold_pose",
    "station_offset",
    "station_ramp",
]

HOLD_STATION_RAMP = 20.0
"""Seconds over which the reference moves to the station and heading after arrival (a cosine)
[A]: a third of the 60 s hold; 3 m beyond the hold offset at the default berth, at 0.24 m/s at
most."""
HOLD_SIGMAS = 3.0
"""k: the hold station's offset in position σ [A]: with 1 m of eq. (21)'s margin at the berth
point, a 3 σ error then still leaves the hooks outside s_safety (DGPS: 4.25 σ)."""
HOLD_SHARE = 0.5
"""The share of the thrusters holding still may take before the heading turns [A] (as the
approach's braking and bends: the rest for the gusts and the sensors' error)."""
HOLD_MARGIN = 1.0
"""Eq. (21)'s least margin [m] a hold heading must keep at the station: what the berth point
itself has at the berth heading (the hooks 1 m outside s_safety), so a yaw never holds with less
room than the paper's reference; at the default station it allows |δ| ≤ 10°."""
MAX_HOLD_YAW = math.radians(12.0)
"""δ_max [rad] searched (HOLD_MARGIN binds first at the default berth)."""


def station_ramp(since_arrival: Any) -> Any:
    """The cosine 0 → 1 over ``HOLD_STATION_RAMP`` seconds since arrival (floats or arrays)."""
    span = np.minimum(np.maximum(np.asarray(since_arrival) / HOLD_STATION_RAMP, 0.0), 1.0)
    return 0.5 * (1.0 - np.cos(np.pi * span))


def station_offset(task: Task, world: World, hold_offset: float) -> float:
    """The hold station's offset off the berth point [m]: k σ within [hold offset, the best]."""
    best = hold_station_offset(task.port, task.criterion)
    return min(best, max(hold_offset, HOLD_SIGMAS * world.sensors.position_sigma))


class HoldPose(NamedTuple):
    """The hold reference chosen at arrival (:func:`hold_pose`).

    Attributes:
        offset: Off the berth point along the quay's water-side normal [m].
        yaw: The turn from the berth heading [rad].
        share: What holding still there takes of the thrusters [-] (> 1: more than they give).
    """

    offset: float
    yaw: float
    share: float


def hold_heading(task: Task, offset: float, hold: Holding) -> tuple[float, float]:
    """(δ [rad], its share): the hold heading's turn at a station ``offset`` (module docstring)."""
    port, criterion = task.port, task.criterion
    quay = port.quay
    x = port.berth[0] + offset * quay.nx
    y = port.berth[1] + offset * quay.ny
    steps = round(math.degrees(MAX_HOLD_YAW))
    best, best_share = 0.0, math.inf
    for delta in sorted(np.radians(np.arange(-steps, steps + 1)), key=abs):
        psi = port.berth_heading + float(delta)
        if mooring_margin(port, criterion, x, y, psi) < HOLD_MARGIN:
            continue
        share = hold.share(psi)
        if share <= HOLD_SHARE:
            return float(delta), share
        if share < best_share:
            best, best_share = float(delta), share
    return best, best_share


def hold_pose(task: Task, world: World, hold_offset: float, hold: Holding) -> HoldPose:
    """The hold station and heading for the disturbance ``hold`` holds against.

    At the sensors' station (:func:`station_offset`) the least yaw within ``HOLD_SHARE``
    (:func:`hold_heading`); where the thrusters cannot hold it there at all (share > 1), the
    offset with the most margin of eq. (21) instead if its room for a yaw takes less: the vessel
    moves out only to turn its bow up, and only as the last resort.
    """
    near = station_offset(task, world, hold_offset)
    pose = HoldPose(near, *hold_heading(task, near, hold))
    if pose.share <= 1.0:
        return pose
    far = hold_station_offset(task.port, task.criterion)
    wide = HoldPose(far, *hold_heading(task, far, hold))
    return wide if wide.share < pose.share else pose


class Holding(NamedTuple):
    """What holding still at a heading takes, for one disturbance and model (:meth:`share`).

    Attributes:
        wind: The wind v_a [north, east] [m/s].
        current: The current v_c [north, east] [m/s].
        coeffs: The model's coefficients.
        vessel: The vessel.
        hull: The model's hull terms (None: the paper's linear damping).
        max_azimuth_force: F_T,max [N].
        max_bow_force: F_B,max [N].
    """

    wind: Sequence[float]
    current: Sequence[float]
    coeffs: ModelCoefficients
    vessel: VesselParams
    hull: HullForces | None
    max_azimuth_force: float
    max_bow_force: float

    def share(self, heading: float) -> float:
        """``station_keeping``'s share of the thrusters at ``heading`` [-]."""
        return station_keeping(
            heading,
            self.wind,
            self.current,
            self.coeffs,
            self.vessel,
            self.hull,
            self.max_azimuth_force,
            self.max_bow_force,
        ).share
