"""One episode's bookkeeping, written once for floats and arrays: phases, hold checks, KPIs, ends.

An episode is in its approach phase until arrival (the CoG within ``arrival_distance`` of the
berth and slower than ``arrival_speed`` over ground), then in its hold phase, where eq. (21) is
checked every step: ``Task.hold_checks_needed`` passed checks moor the vessel, the first failed
check ends the episode. Quay contact and leaving the corridor end it at any time; the time limit
truncates it. :func:`advance` is that machine for one step, over the ``ops`` namespaces: the
single env calls it on floats, the batched env on arrays of vessels, with the same lines.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, NamedTuple

from mooring_gym.info import NO_HOLD_CHECK, OUTCOMES

if TYPE_CHECKING:
    from mooring_gym.task import Task

__all__ = [
    "APPROACH_KPIS",
    "OUTCOME_CODES",
    "EpisodeRecord",
    "StepEnd",
    "advance",
    "approach_kpis",
    "episode_summary",
    "new_record",
]

APPROACH_KPIS = ("mean_cte_m", "max_cte_m", "mean_he_deg", "max_he_deg")
"""The keys of :func:`approach_kpis`, in its order."""

OUTCOME_CODES = ("", *OUTCOMES)
"""Outcome codes of :attr:`StepEnd.outcome`: 0 running, then the index + 1 of ``OUTCOMES``."""


class EpisodeRecord(NamedTuple):
    """The counters of one episode (floats, or arrays of vessels).

    Attributes:
        hold: In the hold phase (bool).
        approach_steps: Steps of the approach phase so far.
        sum_cte: Σ |CTE| over the approach [m].
        max_cte: max |CTE| over the approach [m].
        sum_he: Σ |HE| over the approach [rad].
        max_he: max |HE| over the approach [rad].
        hold_checks: Passed eq. (21) checks.
        hold_elapsed: Time of passed checks [s].
        arrival_time: Time of arrival [s] (NaN before).
        quay_contacts: Steps in contact with the quay.
    """

    hold: Any
    approach_steps: Any
    sum_cte: Any
    max_cte: Any
    sum_he: Any
    max_he: Any
    hold_checks: Any
    hold_elapsed: Any
    arrival_time: Any
    quay_contacts: Any


def new_record() -> EpisodeRecord:
    """The record of an episode that has not started its first step (floats)."""
    return EpisodeRecord(False, 0, 0.0, 0.0, 0.0, 0.0, 0, 0.0, math.nan, 0)


class StepEnd(NamedTuple):
    """What :func:`advance` decides for one step.

    Attributes:
        record: The counters after the step.
        outcome: Index into :data:`OUTCOME_CODES` (0: the episode goes on).
        hold_check: ``NO_HOLD_CHECK`` (no check this step), 0 (eq. 21 failed) or 1 (passed).
        terms: The event reward terms: arrival, hold, success, quay_contact, left_area.
    """

    record: EpisodeRecord
    outcome: Any
    hold_check: Any
    terms: dict[str, Any]


def advance(
    task: Task,
    record: EpisodeRecord,
    *,
    steps: Any,
    time: Any,
    cte: Any,
    he: Any,
    berth_distance: Any,
    speed: Any,
    route_distance: Any,
    moorable: Any,
    contact: Any,
    step_limit: int,
    ops: Any,
) -> StepEnd:
    """One step of the episode's phase machine (see the module docstring).

    ``steps`` and ``time`` [s] count the step just taken; ``cte`` [m], ``he`` [rad],
    ``berth_distance`` [m] (CoG to berth point), ``speed`` [m/s] (over ground) and
    ``route_distance`` [m] describe the state after it. ``moorable`` is eq. (21) at that state,
    needed only where ``record.hold`` (the caller may leave it False elsewhere); ``contact``
    says whether the hull touches the quay. The expensive tests stay with the caller, so that
    the batched env evaluates them on the vessels that need them only. ``step_limit``
    truncates.
    """
    k = task.episode_constants
    not_, and_, or_, maximum = ops.logical_not, ops.logical_and, ops.logical_or, ops.maximum
    was_holding = record.hold
    approach = not_(was_holding)
    # Booleans multiply as 0 / 1 (Python bools and NumPy bool arrays alike): a counter grows by
    # the mask, a sum by the masked value, and a maximum of non-negative values by
    # max(m, a · mask), which is m where the mask is off. The same bits as the conditionals.
    abs_cte, abs_he = ops.abs(cte) * approach, ops.abs(he) * approach
    arrive = and_(and_(approach, berth_distance <= k.arrival_distance), speed <= k.arrival_speed)
    check = and_(was_holding, moorable)
    hold_checks = record.hold_checks + check
    moored = and_(check, hold_checks >= k.hold_checks_needed)
    failed = and_(was_holding, not_(moorable))
    left = and_(not_(contact), route_distance > k.corridor_half_width)
    timed_out = and_(not_(or_(or_(moored, failed), or_(contact, left))), steps >= step_limit)
    # Codes grow with precedence (a contact ends a mooring that the same step completed), so
    # the outcome is the largest code whose mask is on.
    outcome = maximum(
        maximum(moored * 1, failed * 2), maximum(contact * 3, maximum(left * 4, timed_out * 5))
    )
    new = EpisodeRecord(
        or_(was_holding, arrive),
        record.approach_steps + approach,
        record.sum_cte + abs_cte,
        maximum(record.max_cte, abs_cte),
        record.sum_he + abs_he,
        maximum(record.max_he, abs_he),
        hold_checks,
        record.hold_elapsed + k.control_dt * check,
        ops.where(arrive, time, record.arrival_time),
        record.quay_contacts + contact,
    )
    terms = {
        "arrival": k.arrival_reward * arrive,
        "hold": k.hold_reward * check,
        "success": k.success_reward * moored,
        # where, not a product: a product would give −0.0 for no contact.
        "quay_contact": ops.where(contact, k.contact_penalty, 0.0),
        "left_area": ops.where(left, k.left_area_penalty, 0.0),
    }
    hold_check = ops.where(was_holding, moorable * 1, NO_HOLD_CHECK)
    return StepEnd(new, outcome, hold_check, terms)


def approach_kpis(record: EpisodeRecord, empty: float, ops: Any) -> dict[str, Any]:
    """Mean and max |CTE| [m] and |HE| [deg] over the approach (eqs. 18–19 of §5).

    ``empty`` stands where no approach step was counted yet (0 in a running step's info, NaN in
    an episode's KPIs).
    """
    n = record.approach_steps
    has = n > 0
    safe = ops.maximum(n, 1)
    values = (
        ops.where(has, record.sum_cte / safe, empty),
        ops.where(has, record.max_cte, empty),
        ops.where(has, ops.degrees(record.sum_he / safe), empty),
        ops.where(has, ops.degrees(record.max_he), empty),
    )
    return dict(zip(APPROACH_KPIS, values, strict=True))


def episode_summary(
    record: EpisodeRecord, outcome: Any, steps: Any, duration: Any, ops: Any
) -> dict[str, Any]:
    """An episode's KPIs of the paper's §5 and its counters (the ``episode_kpis`` of its end).

    Mean/max |CTE| and |HE| over the approach (NaN without approach steps), the ``outcome``
    (an ``OUTCOMES`` string, None while it runs; arrays of them for the batched env) and mooring
    success, then the record's counters, the ``duration`` [s] and the ``steps``.
    """
    summary: dict[str, Any] = approach_kpis(record, math.nan, ops)
    summary.update(
        outcome=outcome,
        mooring_success=outcome == "moored",
        approach_steps=record.approach_steps,
        arrival_time_s=record.arrival_time,
        hold_checks_passed=record.hold_checks,
        hold_elapsed_s=record.hold_elapsed,
        quay_contacts=record.quay_contacts,
        duration_s=duration,
        steps=steps,
    )
    return summary
