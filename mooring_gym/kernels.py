"""The single env's arithmetic hot path, run by CasADi's virtual machine.

A step of the single env is Python control flow (the closest-point Newton iteration, the table
look-ups, the expensive geometric tests where they can matter, the ``info`` dicts) around two
kernels: the plant step (:func:`~mooring_gym.dynamics.rk4_step`, eqs. 1–6, with the over-ground
speeds of the new state) and the assessment of the new state (the reference errors of
:func:`~mooring_gym.tracking.reference_errors`, the reward terms, the episode bookkeeping of
:func:`~mooring_gym.episode.advance` and the observation of
:func:`~mooring_gym.observation.observation_terms`). Each kernel is the package's one definition
of its parts, evaluated once on CasADi symbols, the way the NMPC evaluates the dynamics.

The kernels are called through CasADi's buffer interface, which reads and writes NumPy arrays in
place: 1–2 µs a call, against 10–20 µs for the same arithmetic on Python floats. They perform the
same IEEE operations in the same order (CasADi records the expression as Python builds it), so
they round alike: the single env stays bit-identical to the batched env, which runs the same
functions on NumPy arrays (the equivalence tests and ``tests/test_kernels.py`` check it).

The Functions are built once per process and task (wind, current and the vessel's coefficients
are inputs, so the episodes' draws reuse them); each env holds its own buffers.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import struct
from collections.abc import Callable
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any, NamedTuple

import casadi
import numpy as np

from mooring_gym.dynamics import (
    ModelCoefficients,
    VesselState,
    control_interval,
    velocity_over_ground,
)
from mooring_gym.episode import APPROACH_KPIS, EpisodeRecord, advance, approach_kpis
from mooring_gym.observation import OBSERVATION_FIELDS, observation_terms
from mooring_gym.ops import wrap_angle
from mooring_gym.path import newton_terms, newton_update, search_bounds
from mooring_gym.rewards import REWARD_TERMS, dense_reward_terms
from mooring_gym.thrusters import ActuatorLimits, lag_constants, rate_limit_azimuth, scale_action
from mooring_gym.tracking import reference_errors, search_window

if TYPE_CHECKING:
    from mooring_gym.hydrodynamics import HullForces
    from mooring_gym.plant import PlantModel
    from mooring_gym.task import Task
    from mooring_gym.vessel import VesselParams

__all__ = ["CASADI", "Assessment", "PlantStep", "StepKernels", "as_record", "plant_constants"]

_COEFFICIENTS = tuple(f.name for f in dataclasses.fields(ModelCoefficients))
# state, action, azimuth angle, s* and the route point there, the actual thrusts; then the
# episode's wind, current and coefficients
_PLANT_STEP = 6 + 3 + 1 + 1 + 6 + 2  # the inputs written every step
_PLANT_INPUTS = _PLANT_STEP + 2 + 2 + len(_COEFFICIENTS)  # then the plant's constants
_PLANT_OUTPUTS = 6 + 8 + 4
_OBSERVATION_INPUTS = 6 + 7 + 2 + 2 + 2 + 3 + 3  # state, kinematics, turns, wind, current, ...
_RECORD = len(EpisodeRecord._fields)
# state, speeds, s*, route point, headings ahead, d before, action, previous action, azimuth,
# record, steps, time, moorable, contact, step limit; then the episode's wind and current and
# the creep floor of u_d
_ASSESS_STEP = 6 + 2 + 1 + 4 + 2 + 1 + 3 + 3 + 1 + _RECORD + 2 + 2 + 1
_ASSESS_INPUTS = _ASSESS_STEP + 4 + 1
# struct writes the per-step inputs into the buffers a little faster than NumPy's slice assignment
_PLANT_PACK, _ASSESS_PACK = struct.Struct(f"{_PLANT_STEP}d"), struct.Struct(f"{_ASSESS_STEP}d")
_OBS = len(OBSERVATION_FIELDS)
_KPIS = len(APPROACH_KPIS) + 1  # and HE [deg]


def _clip(x: Any, low: Any, high: Any) -> Any:
    return casadi.fmin(casadi.fmax(x, low), high)


CASADI = SimpleNamespace(
    sin=casadi.sin,
    cos=casadi.cos,
    sqrt=casadi.sqrt,
    atan2=casadi.atan2,
    hypot=lambda a, b: casadi.sqrt(a * a + b * b),
    minimum=casadi.fmin,
    maximum=casadi.fmax,
    where=casadi.if_else,
    clip=_clip,
    abs=casadi.fabs,
    logical_not=casadi.logic_not,
    logical_and=casadi.logic_and,
    logical_or=casadi.logic_or,
    degrees=lambda x: x * (180.0 / math.pi),  # math.degrees' own product
)
"""CasADi symbols: the ``ops`` namespace of :mod:`mooring_gym.ops` for the kernels."""


def plant_constants(
    plant: PlantModel, actuators: ActuatorLimits, vessel: VesselParams, dt: float
) -> tuple[Any, list[float]]:
    """The plant's hull terms (with the actuators' envelope) and lag constants, and their numbers.

    The kernel takes these numbers as inputs, not as constants of its expression: CasADi folds
    a product of constants into one (c₁ (c₂ x) → (c₁ c₂) x), which rounds differently from the
    floats and arrays that compute c₂ x first.
    """
    tau = plant.thrust_time_constant
    parts = (plant.hull_forces(vessel, actuators), lag_constants(tau, dt) if tau > 0.0 else None)
    return parts, _numbers(parts)


def _numbers(value: Any) -> list[float]:
    """The floats of a (nested) frozen dataclass or tuple, in field order; flags are not."""
    if isinstance(value, bool) or value is None:
        return []
    if isinstance(value, float):
        return [value]
    if isinstance(value, tuple):
        return [n for v in value for n in _numbers(v)]
    return [n for f in dataclasses.fields(value) for n in _numbers(getattr(value, f.name))]


def _symbolic(value: Any, take: Callable[[int], tuple[Any, ...]]) -> Any:
    """``value`` with each float of :func:`_numbers` replaced by the next input symbol."""
    if isinstance(value, bool) or value is None:
        return value
    if isinstance(value, float):
        return take(1)[0]
    if isinstance(value, tuple):
        return tuple(_symbolic(v, take) for v in value)
    changes = {f.name: _symbolic(getattr(value, f.name), take) for f in dataclasses.fields(value)}
    return dataclasses.replace(value, **changes)


def _inputs(n: int) -> tuple[casadi.SX, Callable[[int], tuple[Any, ...]]]:
    """A kernel's flat input of ``n`` symbols, and a reader that takes them k at a time."""
    z = casadi.SX.sym("z", n)
    values = iter([z[i] for i in range(n)])

    def take(k: int) -> tuple[Any, ...]:
        return tuple(next(values) for _ in range(k))

    return z, take


@functools.lru_cache(maxsize=8)
def _plant(
    task: Task, actuators: ActuatorLimits, plant: PlantModel, vessel: VesselParams
) -> casadi.Function:
    """One control interval: [x⁺, u, v, window, d_quay, F_T, F_B, α_cmd, α, low, high, g′, s₁].

    The normalised action a (clipped to [-1, 1]) is scaled to forces and an azimuth command
    (:func:`scale_action`), the azimuth angle α moves towards it at its rate limit
    (:func:`rate_limit_azimuth`), and :func:`control_interval` integrates the interval. The
    over-ground speeds of the new state (eq. 3) and the closest-point search window they give
    (:func:`~mooring_gym.tracking.search_window`) come with it: they are what the Newton
    iteration between the two kernels needs, with its bounds and first update; the CoG's
    distance from the quay edge is the prefilter of the hull's contact test. Inputs: the state,
    the clipped action a, the azimuth angle α, s* and the route point there, the actual thrusts
    (F_T, F_B) (the state of a thrust lag), then the episode's v_a, v_c and model coefficients.
    The plant's effects (``plant``, for ``vessel``) are built into the Function; F_T and F_B out
    are the actual thrusts at the interval's end.
    """
    parts, numbers = plant_constants(plant, actuators, vessel, task.plant_dt)
    z, take = _inputs(_PLANT_INPUTS + len(numbers))
    state, (a_t, a_b, a_alpha), (azimuth,) = VesselState(*take(6)), take(3), take(1)
    (s_prev,), at_prev, thrust = take(1), take(6), take(2)
    wind, current = take(2), take(2)
    coeffs = ModelCoefficients(*take(len(_COEFFICIENTS)))
    hull, lag = _symbolic(parts, take)
    f_t, f_b, alpha_cmd = scale_action(a_t, a_b, a_alpha, actuators)
    max_step = actuators.max_azimuth_rate * task.control_dt
    alpha = rate_limit_azimuth(azimuth, alpha_cmd, max_step, CASADI)
    x, f_t, f_b = control_interval(
        state,
        (f_t, f_b, alpha),
        thrust,
        wind,
        current,
        coeffs,
        task.plant_dt,
        casadi,
        task.substeps,
        hull,
        lag,
    )
    surge, sway = velocity_over_ground(x.psi, x.u_r, x.v_r, current, casadi)
    window = search_window(task, surge, sway, CASADI)
    quay = task.port.quay.distance(x.x, x.y, CASADI)
    # The closest-point search's bounds and its first Newton update, from the route point at
    # the previous s* (Route.closest_point_local goes on from there in Python).
    low, high = search_bounds(s_prev, window, at_prev, CASADI)
    g, dg = newton_terms(at_prev, x.x, x.y)
    s_first = newton_update(s_prev, g, dg, low, high, CASADI)
    outputs = casadi.vertcat(
        *x, surge, sway, window, quay, f_t, f_b, alpha_cmd, alpha, low, high, dg, s_first
    )
    return casadi.Function("plant", [z], [outputs])


@functools.lru_cache(maxsize=8)
def _observation(task: Task) -> casadi.Function:
    """The clipped observation (float64) of :func:`observation_terms` for the task's constants."""
    z = casadi.SX.sym("z", _OBSERVATION_INPUTS)
    v = [z[i] for i in range(_OBSERVATION_INPUTS)]
    terms = observation_terms(
        task.port,
        task.criterion,
        VesselState(*v[0:6]),
        tuple(v[6:13]),
        v[13],
        v[14],
        (v[15], v[16]),
        (v[17], v[18]),
        tuple(v[19:22]),
        v[22],
        v[23],
        v[24],
        CASADI,
    )
    return casadi.Function("observation", [z], [casadi.vertcat(*_clipped(task, terms))])


def _clipped(task: Task, terms: list[Any]) -> list[Any]:
    """The observation terms clipped to the observation bounds, in float64.

    Casting the result to float32 gives the bits of casting first and clipping in float32, as
    rounding to float32 is monotonic and the bounds are float32 numbers.
    """
    low = task.observation_low.astype(float).tolist()
    high = task.observation_high.astype(float).tolist()
    return [
        casadi.fmax(casadi.fmin(term, hi), lo)
        for term, lo, hi in zip(terms, low, high, strict=True)
    ]


@functools.lru_cache(maxsize=8)
def _assess(task: Task) -> casadi.Function:
    """The step after the plant and the closest point: errors, reward, bookkeeping, observation.

    The order of the batched env's step, on one vessel: :func:`reference_errors`, the dense
    reward terms, :func:`advance`, the reward as the sum of the terms in ``REWARD_TERMS`` order,
    and the observation of the state after the step.
    """
    z, take = _inputs(_ASSESS_INPUTS)
    state = VesselState(*take(6))
    surge, sway, s = take(3)
    point, ahead, (d_prev,) = take(4), take(2), take(1)
    action, prev_action, (azimuth,) = take(3), take(3), take(1)
    record = EpisodeRecord(*take(_RECORD))
    steps, time, moorable, contact, step_limit = take(5)
    wind, current, (floor,) = take(2), take(2), take(1)

    kin = reference_errors(task, state, surge, sway, s, point, CASADI, floor)
    berth_x, berth_y = task.port.berth
    berth_distance = CASADI.hypot(state.x - berth_x, state.y - berth_y)
    dense = dense_reward_terms(
        task.reward_weights,
        d_prev - kin.remaining,
        kin.cte,
        kin.he,
        surge - kin.desired_surge,
        task.surge_profile.cruise_speed,
        action,
        prev_action,
        berth_distance,
        CASADI,
    )
    end = advance(
        task,
        record,
        steps=steps,
        time=time,
        cte=kin.cte,
        he=kin.he,
        berth_distance=berth_distance,
        speed=CASADI.hypot(surge, sway),
        route_distance=kin.route_distance,
        moorable=moorable,
        contact=contact,
        step_limit=step_limit,
        ops=CASADI,
    )
    terms = {**dense, **end.terms}
    reward = terms[REWARD_TERMS[0]]
    for name in REWARD_TERMS[1:]:
        reward = reward + terms[name]
    psi_r = kin.reference.psi
    observation = observation_terms(
        task.port,
        task.criterion,
        state,
        (kin.cte, kin.he, kin.remaining, s, surge, sway, kin.desired_surge),
        wrap_angle(ahead[0] - psi_r),
        wrap_angle(ahead[1] - psi_r),
        wind,
        current,
        action,
        azimuth,
        end.record.hold,
        end.record.hold_elapsed,
        CASADI,
    )
    kpis = approach_kpis(end.record, 0.0, CASADI)
    outputs = [
        *(kpis[name] for name in APPROACH_KPIS),
        CASADI.degrees(kin.he),
        psi_r,
        kin.route_distance,
        kin.cte,
        kin.he,
        kin.remaining,
        kin.desired_surge,
        *(terms[name] for name in REWARD_TERMS),
        reward,
        *end.record,
        end.outcome,
        end.hold_check,
        *_clipped(task, observation),
    ]
    return casadi.Function("assess", [z], [casadi.vertcat(*outputs)])


class PlantStep(NamedTuple):
    """What the plant kernel gives for one step (see :func:`_plant`).

    Attributes:
        state: The state after the control interval.
        surge, sway: Its velocity over ground u, v [m/s].
        window: The closest-point search window [m].
        quay_distance: The CoG's distance from the quay edge [m].
        azimuth_force, bow_force: F_T, F_B acting at the interval's end [N] (the commands, unless
            the plant has a thrust lag).
        azimuth_command: α_cmd [rad].
        azimuth_angle: α applied (rate-limited) [rad].
        search: (low, high, g′, s₁): the closest-point search's bounds and first Newton update
            (see ``Route.closest_point_local``).
    """

    state: VesselState
    surge: float
    sway: float
    window: float
    quay_distance: float
    azimuth_force: float
    bow_force: float
    azimuth_command: float
    azimuth_angle: float
    search: tuple[float, float, float, float]


class Assessment(NamedTuple):
    """What the assessment kernel gives for one step (see :func:`_assess`).

    Attributes:
        psi_r, route_distance, cte, he, remaining, desired_surge: As in ``Kinematics``.
        terms: The reward terms, in ``REWARD_TERMS`` order.
        reward: Their sum.
        record: The episode counters after the step, as floats (:func:`as_record` types them).
        outcome: Index into ``OUTCOME_CODES``.
        hold_check: ``NO_HOLD_CHECK``, 0 or 1.
        kpis: The approach KPIs of the record (``APPROACH_KPIS``; 0 before the first approach
            step) and HE [deg].
        observation: The observation after the step (float32).
    """

    psi_r: float
    route_distance: float
    cte: float
    he: float
    remaining: float
    desired_surge: float
    terms: list[float]
    reward: float
    record: list[float]
    outcome: int
    hold_check: int
    kpis: list[float]
    observation: np.ndarray


def as_record(values: Any) -> EpisodeRecord:
    """The episode counters of :attr:`Assessment.record` with their types: a bool and ints."""
    v = values
    return EpisodeRecord(
        v[0] != 0.0, int(v[1]), v[2], v[3], v[4], v[5], int(v[6]), v[7], v[8], int(v[9])
    )


class StepKernels:
    """One env's buffers for the plant, assessment and observation kernels.

    Args:
        task: The env's task (route, berth, bounds, weights, time steps).
        actuators: The thrusters' limits.
        plant: The plant's effects.
        vessel: The vessel (the hull terms' constants).
    """

    def __init__(
        self, task: Task, actuators: ActuatorLimits, plant: PlantModel, vessel: VesselParams
    ) -> None:
        (_, self._lag), numbers = plant_constants(plant, actuators, vessel, task.plant_dt)
        self._plant_in = np.zeros(_PLANT_INPUTS + len(numbers))
        self._plant_in[_PLANT_INPUTS:] = numbers  # the plant's constants, after the episode's
        self._plant_out = np.zeros(_PLANT_OUTPUTS)
        self._assess_in = np.zeros(_ASSESS_INPUTS)
        self._assess_out = np.zeros(_KPIS + 6 + len(REWARD_TERMS) + 1 + _RECORD + 2 + _OBS)
        self._obs_in, self._obs_out = np.zeros(_OBSERVATION_INPUTS), np.zeros(_OBS)
        # The buffers must live as long as their calls.
        self._buffers = [
            _bind(_plant(task, actuators, plant, vessel), self._plant_in, self._plant_out),
            _bind(_assess(task), self._assess_in, self._assess_out),
            _bind(_observation(task), self._obs_in, self._obs_out),
        ]
        (_, self._plant_call), (_, self._assess_call), (_, self._obs_call) = self._buffers

    def set_episode(self, wind: Any, current: Any, coeffs: ModelCoefficients, floor: float) -> None:
        """The episode's constants: wind and current [m/s], model coefficients, creep floor."""
        values = [getattr(coeffs, name) for name in _COEFFICIENTS]  # astuple deep-copies: slow
        self._plant_in[_PLANT_STEP:_PLANT_INPUTS] = (*wind, *current, *values)
        self._assess_in[_ASSESS_STEP:] = (*wind, *current, floor)

    def set_floor(self, floor: float) -> None:
        """The creep floor of u_d from now on (a stall switched it on)."""
        self._assess_in[-1] = floor

    def set_hull(self, hull: HullForces | None) -> None:
        """The hull terms' numbers of this episode's vessel (the structure is the kernel's)."""
        self._plant_in[_PLANT_INPUTS:] = _numbers((hull, self._lag))

    def set_disturbance(self, wind: Any, current: Any) -> None:
        """This step's wind and current [m/s] (gusts), in place of the episode's."""
        i, j = _PLANT_STEP, _ASSESS_STEP
        self._plant_in[i : i + 4] = (*wind, *current)
        self._assess_in[j : j + 4] = (*wind, *current)

    def plant(
        self, state: Any, action: Any, azimuth: float, s_prev: float, at_prev: Any, thrust: Any
    ) -> PlantStep:
        """The :class:`PlantStep` of a clipped normalised action from a state and azimuth angle.

        ``s_prev`` is s* of ``state``, ``at_prev`` the route point there (Route.evaluate) and
        ``thrust`` the actual (F_T, F_B) [N].
        """
        _PLANT_PACK.pack_into(
            self._plant_in.data, 0, *state, *action, azimuth, s_prev, *at_prev, *thrust
        )
        self._plant_call()
        out = self._plant_out.tolist()
        # _make: tuple.__new__, cheaper than the keyword __new__
        return PlantStep._make((VesselState._make(out[:6]), *out[6:14], tuple(out[14:])))

    def assess(self, values: Any) -> Assessment:
        """The :class:`Assessment` of the per-step inputs of :func:`_assess` (in its order)."""
        _ASSESS_PACK.pack_into(self._assess_in.data, 0, *values)
        self._assess_call()
        out = self._assess_out
        v = out[:-_OBS].tolist()
        k = _KPIS + 6 + len(REWARD_TERMS)
        return Assessment._make(
            (
                *v[_KPIS : _KPIS + 6],  # ψ_r, route distance, CTE, HE, d, u_d
                v[_KPIS + 6 : k],
                v[k],
                v[k + 1 : k + 1 + _RECORD],
                int(v[-2]),
                int(v[-1]),
                v[:_KPIS],
                out[-_OBS:].astype(np.float32),
            )
        )

    def observe(self, values: Any) -> np.ndarray:
        """The float32 observation of the 25 inputs of :func:`observation_terms` (in its order)."""
        self._obs_in[:] = values
        self._obs_call()
        return self._obs_out.astype(np.float32)


def _bind(function: casadi.Function, arg: np.ndarray, res: np.ndarray) -> tuple[Any, Any]:
    """A buffer of ``function`` reading ``arg`` and writing ``res`` in place, and its call."""
    buffer, call = function.buffer()
    # CasADi's type stub lists a size argument that its binding does not take.
    buffer.set_arg(0, arg.data)  # type: ignore[call-arg]
    buffer.set_res(0, res.data)  # type: ignore[call-arg]
    return buffer, call
