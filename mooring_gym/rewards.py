"""Reward terms of InlineMooring: dense terms mirroring the NMPC cost, plus progress and events."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from mooring_gym.ops import SCALAR
from mooring_gym.validation import require_numbers, require_range, resolve_option

__all__ = ["REWARD_TERMS", "RewardWeights", "dense_reward_terms", "resolve_reward_weights"]

REWARD_TERMS = (
    "progress",
    "cross_track",
    "heading",
    "surge_tracking",
    "input_change",
    "berth",
    "arrival",
    "hold",
    "success",
    "quay_contact",
    "left_area",
)
"""Names of the reward terms in ``info["reward_terms"]``; they sum to the reward."""


SCALES = ("cross_track_scale", "heading_scale", "berth_radius")
"""The fields of RewardWeights that scale an error rather than weight a term."""
MAX_WEIGHT = 1.0e6
"""Largest accepted reward weight or scale."""


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms (each term's sign is fixed; weights are ≥ 0).

    The dense terms mirror the NMPC cost of eq. (7): position (the cross-track error, eq. 18, is
    the position error with respect to the reference point at the current instant), heading
    (eq. 19), surge-speed tracking of eq. (14) and input changes Δu; each is a saturated square so
    that one bad step cannot dominate an episode.

    Attributes:
        progress: Per metre of remaining distance d (eq. 13) gained in the step [1/m].
        cross_track: −weight · min((CTE / cross_track_scale)², 1) per step.
        cross_track_scale: [m].
        heading: −weight · min((HE / heading_scale)², 1) per step.
        heading_scale: [rad].
        surge_tracking: −weight · min(((u − u_d) / u_c)², 1) per step, u over ground.
        input_change: −weight · mean((a_k − a_{k−1})²)/4 per step, a the normalised action.
        berth: +weight · max(1 − ρ/berth_radius, 0) per step, ρ the CoG's distance from the
            berth point: a cone-shaped beacon that pulls towards the berth with the same force at
            every distance inside its radius (the along-route terms say nothing about stopping).
        berth_radius: [m].
        arrival: Once, when the hold phase starts (arrival at the berth).
        hold: Per hold-phase check that meets eq. (21).
        success: Once, when mooring succeeds (the hold phase completes).
        quay_contact: Once (subtracted), when the hull touches the quay.
        left_area: Once (subtracted), when the vessel leaves the navigable corridor.
    """

    progress: float = 0.05
    cross_track: float = 0.05
    cross_track_scale: float = 10.0
    heading: float = 0.05
    heading_scale: float = math.radians(30.0)
    surge_tracking: float = 0.02
    input_change: float = 0.01
    berth: float = 0.1
    berth_radius: float = 100.0
    arrival: float = 10.0
    hold: float = 0.1
    success: float = 100.0
    quay_contact: float = 100.0
    left_area: float = 100.0

    def __post_init__(self) -> None:
        names = [f.name for f in dataclasses.fields(self)]
        require_numbers("reward_weights", self, names, strict=False)
        # Bounded so that no term can overflow a float: weights up to 1e6, and scales of at
        # least a millimetre (or milliradian), which (error / scale)² divides by.
        ranges = dict.fromkeys(names, (0.0, MAX_WEIGHT))
        ranges.update(dict.fromkeys(SCALES, (1e-3, MAX_WEIGHT)))
        require_range("reward_weights", self, ranges)


def resolve_reward_weights(weights: RewardWeights | Mapping[str, Any] | None) -> RewardWeights:
    """Accept a RewardWeights, a mapping of overrides (keys checked) or None (defaults)."""
    if weights is None:
        return RewardWeights()
    return resolve_option("reward_weights", weights, RewardWeights)


def saturated_square(error: Any, scale: float, ops: Any = SCALAR) -> Any:
    """min((error/scale)², 1).

    Squares are products (x · x), not powers: NumPy and CasADi square that way, while Python's
    ``x ** 2`` calls the C library's pow, which differs from x · x in the last bit for about one
    argument in 1500; as products, floats, arrays and the CasADi kernels round alike.
    """
    q = error / scale
    return ops.minimum(q * q, 1.0)


def dense_reward_terms(
    w: RewardWeights,
    progress: Any,
    cte: Any,
    he: Any,
    surge_error: Any,
    cruise_speed: float,
    action: Any,
    prev_action: Any,
    berth_distance: Any,
    ops: Any,
) -> dict[str, Any]:
    """The per-step reward terms: progress, four mirroring eq. (7)'s cost, the berth beacon.

    Progress is in metres of d gained; ``berth_distance`` [m] is the CoG's distance from the
    berth point.
    """
    a0, a1, a2 = action
    p0, p1, p2 = prev_action
    d0, d1, d2 = a0 - p0, a1 - p1, a2 - p2  # squared as products (see saturated_square)
    return {
        "progress": w.progress * progress,
        "cross_track": -w.cross_track * saturated_square(cte, w.cross_track_scale, ops),
        "heading": -w.heading * saturated_square(he, w.heading_scale, ops),
        "surge_tracking": -w.surge_tracking * saturated_square(surge_error, cruise_speed, ops),
        "input_change": -w.input_change * (d0 * d0 + d1 * d1 + d2 * d2) / 12.0,
        "berth": w.berth * ops.maximum(1.0 - berth_distance / w.berth_radius, 0.0),
    }
