"""One control step of InlineMooring-v0 as functions of values: the step's composition, once.

A step is three stages around two searches that only Python (or NumPy) can run:

1. :func:`actuate`: the action scaled to forces and an azimuth command, the azimuth's rate
   limit, and the plant's control interval (eqs. 1–6, with the thrust lag where the plant has
   one) — what the step does to the vessel;
2. the closest point s* of eq. (12) of the new state (a Newton iteration) and the expensive
   geometric tests (eq. 21 in the hold phase, the hull outline near the quay), which the caller
   evaluates only where they can matter;
3. :func:`score`: the reward terms and the episode's phase machine
   (:func:`~mooring_gym.episode.advance`) of the tracked state, and :func:`observe`, the
   observation of a tracked state.

Each stage is written once over an ``ops`` namespace (:data:`~mooring_gym.ops.SCALAR` floats,
:data:`~mooring_gym.ops.ARRAY` arrays of vessels, the kernels' CasADi symbols): the batched env
calls them on arrays; the single env calls them through :mod:`mooring_gym.kernels`, which
compiles these same functions with CasADi. They round alike because they perform the same IEEE
operations in the same order (``tests/test_kernels.py`` and the env equivalence tests check it).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple

from mooring_gym.dynamics import ModelCoefficients, VesselState, control_interval
from mooring_gym.episode import EpisodeRecord, StepEnd, advance
from mooring_gym.observation import observation_terms
from mooring_gym.ops import wrap_angle
from mooring_gym.rewards import REWARD_TERMS, dense_reward_terms
from mooring_gym.thrusters import ActuatorLimits, rate_limit_azimuth, scale_action

if TYPE_CHECKING:
    from mooring_gym.hydrodynamics import HullForces
    from mooring_gym.task import Task
    from mooring_gym.tracking import Kinematics

__all__ = ["Actuation", "Score", "actuate", "observe", "score"]


class Actuation(NamedTuple):
    """What one control interval did (floats, arrays of vessels or symbols).

    Attributes:
        state: The state at the interval's end.
        azimuth_force, bow_force: F_T, F_B acting at the interval's end [N] (the commands,
            unless the plant has a thrust lag).
        azimuth_command: α_cmd [rad].
        azimuth_angle: α applied over the interval (rate-limited) [rad].
    """

    state: VesselState
    azimuth_force: Any
    bow_force: Any
    azimuth_command: Any
    azimuth_angle: Any


def actuate(
    task: Task,
    actuators: ActuatorLimits,
    state: VesselState,
    command: Any,
    azimuth: Any,
    thrust: Any,
    wind: Any,
    current: Any,
    coefficients: ModelCoefficients,
    hull: HullForces | None,
    lag: tuple[Any, Any] | None,
    ops: Any,
) -> Actuation:
    """One control interval of the normalised command [a_T, a_B, a_α] (clipped) from ``state``.

    :func:`scale_action`, then the azimuth's rate limit from its angle ``azimuth`` (the paper's
    |Δα| ≤ 15 °/s · T_s: the angle is held over the interval, like the NMPC's inputs), then
    :func:`control_interval` over the task's plant steps. ``thrust`` is the actual (F_T, F_B) [N]
    (the state of a thrust lag); ``wind`` and ``current`` [m/s] act over the interval;
    ``hull`` and ``lag`` are the plant's terms (None: the paper's).
    """
    f_t, f_b, alpha_cmd = scale_action(command[0], command[1], command[2], actuators)
    max_step = actuators.max_azimuth_rate * task.control_dt
    alpha = rate_limit_azimuth(azimuth, alpha_cmd, max_step, ops)
    x, f_t, f_b = control_interval(
        state,
        (f_t, f_b, alpha),
        thrust,
        wind,
        current,
        coefficients,
        task.plant_dt,
        ops.dynamics,
        task.substeps,
        hull,
        lag,
    )
    return Actuation(x, f_t, f_b, alpha_cmd, alpha)


class Score(NamedTuple):
    """The reward and the episode's bookkeeping of one step.

    Attributes:
        terms: The reward terms, in ``REWARD_TERMS`` order.
        reward: Their sum, in that order.
        end: The phase machine's decision (record, outcome, hold check).
    """

    terms: tuple[Any, ...]
    reward: Any
    end: StepEnd


def score(
    task: Task,
    state: VesselState,
    kinematics: Kinematics,
    previous_remaining: Any,
    action: Any,
    previous_action: Any,
    record: EpisodeRecord,
    *,
    steps: Any,
    time: Any,
    moorable: Any,
    contact: Any,
    step_limit: Any,
    ops: Any,
) -> Score:
    """The reward terms and :func:`advance` of the state a step reached, as its tracking says.

    ``previous_remaining`` is d [m] before the step (the progress term counts what it gained);
    ``action`` and ``previous_action`` the clipped normalised actions of this step and the last.
    ``moorable`` (eq. 21, needed only in the hold phase) and ``contact`` (the hull touches the
    quay) are the caller's geometric tests; ``steps`` and ``time`` [s] count the step taken.
    """
    k = kinematics
    berth_x, berth_y = task.port.berth
    berth_distance = ops.hypot(state.x - berth_x, state.y - berth_y)
    dense = dense_reward_terms(
        task.reward_weights,
        previous_remaining - k.remaining,
        k.cte,
        k.he,
        k.surge - k.desired_surge,
        task.surge_profile.cruise_speed,
        action,
        previous_action,
        berth_distance,
        ops,
    )
    end = advance(
        task,
        record,
        steps=steps,
        time=time,
        cte=k.cte,
        he=k.he,
        berth_distance=berth_distance,
        speed=ops.hypot(k.surge, k.sway),
        route_distance=k.route_distance,
        moorable=moorable,
        contact=contact,
        step_limit=step_limit,
        ops=ops,
    )
    named = {**dense, **end.terms}
    terms = tuple(named[name] for name in REWARD_TERMS)
    reward = terms[0]
    for term in terms[1:]:
        reward = reward + term
    return Score(terms, reward, end)


def observe(
    task: Task,
    state: Any,
    kinematics: Kinematics,
    headings_ahead: Any,
    wind: Any,
    current: Any,
    previous_action: Any,
    azimuth: Any,
    hold: Any,
    hold_elapsed: Any,
    ops: Any,
) -> list[Any]:
    """The observation's terms (unclipped) of a state as its route tracking sees it.

    ``headings_ahead`` are the route's headings 25 m and 50 m ahead of s* (``LOOKAHEAD_DISTANCES``),
    observed as turns from ψ_r; ``previous_action`` is the last step's action, ``azimuth`` the
    actual angle, ``hold`` and ``hold_elapsed`` [s] the hold phase and its clock.
    """
    k = kinematics
    psi_r = k.reference.psi
    return observation_terms(
        task.port,
        task.criterion,
        state,
        (k.cte, k.he, k.remaining, k.path_parameter, k.surge, k.sway, k.desired_surge),
        wrap_angle(headings_ahead[0] - psi_r),
        wrap_angle(headings_ahead[1] - psi_r),
        wind,
        current,
        previous_action,
        azimuth,
        hold,
        hold_elapsed,
        ops,
    )
