"""The task of InlineMooring-v0: everything but the physics and the episode's state.

dm_control's split is the model: the physics (``mooring_gym.dynamics`` with the vessel, the
actuators and the disturbance) says how the vessel moves; the task says where it must go and how
an episode is judged: the port and its route, the mooring criterion, the surge profile of the
reference governor, the reward weights, the start distribution, the observation bounds, the berth
pose, the hull geometry the quay test needs and the time steps. A :class:`Task` is built once from
the options and read, never written, by the single env, the batched env and the NMPC.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import numpy as np

from mooring_gym.berth import MooringCriterion, PortLayout, route_bounds
from mooring_gym.governor import SurgeProfile
from mooring_gym.observation import OBSERVATIONS, estimate_bounds, observation_bounds
from mooring_gym.path import Route
from mooring_gym.rewards import RewardWeights
from mooring_gym.start import StartDistribution

__all__ = [
    "CONTROL_DT",
    "DEFAULT_MAX_DURATION",
    "MAX_DURATION",
    "MAX_EPISODE_STEPS",
    "PLANT_DT",
    "EpisodeConstants",
    "Task",
]

CONTROL_DT = 0.8
"""Control interval T_s^MPC: one env step [s] (the paper's setting)."""
PLANT_DT = 0.4
"""Plant integration step T_s^dyn [s] (the paper's setting): two RK4 steps per env step."""
MAX_DURATION = 1.0e5
"""Longest accepted episode [s] (about 28 h)."""
MAX_EPISODE_STEPS = 1000
"""The registration's episode limit: 800 s at 0.8 s per step (the default route takes the NMPC
about 500 s including the hold)."""
DEFAULT_MAX_DURATION = MAX_EPISODE_STEPS * CONTROL_DT
"""The env's own time limit by default [s]: the same episode end as the registration's."""


class EpisodeConstants(NamedTuple):
    """The task's constants of the episode's phase machine (``episode.advance``).

    Attributes:
        arrival_distance: CoG to berth point for arrival [m].
        arrival_speed: Speed over ground below which the vessel has arrived [m/s].
        hold_checks_needed: Passed eq. (21) checks that moor the vessel.
        corridor_half_width: Distance from the route that ends the episode [m].
        control_dt: The control step [s].
        arrival_reward, hold_reward, success_reward: The event rewards.
        contact_penalty, left_area_penalty: The event penalties (negative rewards).
    """

    arrival_distance: float
    arrival_speed: float
    hold_checks_needed: int
    corridor_half_width: float
    control_dt: float
    arrival_reward: float
    hold_reward: float
    success_reward: float
    contact_penalty: float
    left_area_penalty: float


@dataclass(frozen=True, eq=False)
class Task:
    """The task's constants, validated together (see the module docstring).

    Attributes:
        port: The route's way-points, the quay and the bollards.
        criterion: The arrival and hold criterion of eqs. (20)–(21).
        surge_profile: The desired surge speed of eq. (14).
        reward_weights: The reward's terms and weights.
        start: The start distribution.
        loa: Length over all of the hull [m] (its outline is tested against the quay).
        beam: Beam of the hull [m].
        max_duration: The episode's time limit [s].
        control_dt: One env step [s].
        plant_dt: One RK4 plant step [s]; ``control_dt`` is a whole number of them.
        observation: ``"standard"`` (the 28 fields) or ``"estimate"`` (those and the EKF's
            ``ESTIMATE_FIELDS``).
    """

    port: PortLayout
    criterion: MooringCriterion
    surge_profile: SurgeProfile
    reward_weights: RewardWeights
    start: StartDistribution
    loa: float
    beam: float
    max_duration: float = DEFAULT_MAX_DURATION
    control_dt: float = CONTROL_DT
    plant_dt: float = PLANT_DT
    observation: str = "standard"

    def __post_init__(self) -> None:
        if not isinstance(self.observation, str) or self.observation not in OBSERVATIONS:
            raise ValueError(
                f"observation must be one of {list(OBSERVATIONS)}, got {self.observation!r}"
            )
        if not CONTROL_DT <= self.max_duration <= MAX_DURATION:
            raise ValueError(
                f"max_duration must lie in [{CONTROL_DT}, {MAX_DURATION:g}] s, "
                f"got {self.max_duration!r}"
            )
        try:
            self.port.validate_berth(self.criterion, self.loa, self.beam)
        except ValueError as exc:
            raise ValueError(f"port, criterion and vessel do not fit together: {exc}") from None

    @cached_property
    def route(self) -> Route:
        """The spline route through the port's way-points (eqs. 8–11)."""
        return Route(self.port.waypoints)

    @cached_property
    def substeps(self) -> int:
        """RK4 plant steps per env step."""
        return round(self.control_dt / self.plant_dt)

    @cached_property
    def step_limit(self) -> int:
        """The step whose end reaches ``max_duration`` (a whole number of steps)."""
        return math.ceil(self.max_duration / self.control_dt - 1e-9)

    @cached_property
    def hold_checks_needed(self) -> int:
        """Passed eq. (21) checks that make a mooring: the hold duration in whole steps."""
        return math.ceil(self.criterion.hold_duration / self.control_dt - 1e-9)

    @cached_property
    def episode_constants(self) -> EpisodeConstants:
        """The constants ``episode.advance`` reads every step, gathered once."""
        c, w = self.criterion, self.reward_weights
        return EpisodeConstants(
            arrival_distance=c.arrival_distance,
            arrival_speed=c.arrival_speed,
            hold_checks_needed=self.hold_checks_needed,
            corridor_half_width=self.port.corridor_half_width,
            control_dt=self.control_dt,
            arrival_reward=w.arrival,
            hold_reward=w.hold,
            success_reward=w.success,
            contact_penalty=-w.quay_contact,
            left_area_penalty=-w.left_area,
        )

    @cached_property
    def observation_low(self) -> np.ndarray:
        """Lower bounds of the 28 standard fields (float32, clipped to)."""
        return self._bounds[0]

    @cached_property
    def observation_high(self) -> np.ndarray:
        """Upper bounds of the 28 standard fields (float32, clipped to)."""
        return self._bounds[1]

    @cached_property
    def observation_space_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Bounds of the whole observation: the standard fields[, then the estimate's]."""
        if self.observation == "standard":
            return self._bounds
        low, high = estimate_bounds()
        return np.concatenate([self._bounds[0], low]), np.concatenate([self._bounds[1], high])

    @cached_property
    def _bounds(self) -> tuple[np.ndarray, np.ndarray]:
        extent = float(np.linalg.norm(np.ptp(route_bounds(self.port, margin=0.0), axis=0)))
        return observation_bounds(
            extent,
            self.route.length,
            self.port.corridor_half_width,
            self.surge_profile.cruise_speed,
        )

    @cached_property
    def hull_radius(self) -> float:
        """Radius of the hull's circumscribed circle [m]: the quay test is skipped beyond it."""
        return 0.5 * math.hypot(self.loa, self.beam)
