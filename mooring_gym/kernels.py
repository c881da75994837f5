"""The single env's arithmetic hot path: the step's stages, compiled with CasADi.

A step of the single env is Python control flow (the closest-point Newton iteration, the table
look-ups, the expensive geometric tests where they can matter, the ``info`` dicts) around two
kernels: :func:`plant_step` (the control interval of :func:`~mooring_gym.transition.actuate`,
with the over-ground speeds of the new state and the first move of its closest-point search) and
:func:`assess` (the reference errors of :func:`~mooring_gym.tracking.reference_errors`, then
:func:`~mooring_gym.transition.score` and :func:`~mooring_gym.transition.observe`), with
:func:`observation` for a reset. Each is a function of values over an ``ops`` namespace, written
once: the kernels evaluate it once on CasADi symbols, the tests on floats, and the batched env
runs the same stages on NumPy arrays.

A kernel's inputs and outputs are NamedTuples (and frozen dataclasses) of numbers, and
:func:`compile_kernel` builds its CasADi Function generically, by flattening them by field: the
input buffers are packed and the outputs rebuilt by code generated from the field names, so
nothing counts offsets by hand. The kernels are called through CasADi's buffer interface, which
reads and writes NumPy arrays in place: 1–2 µs a call, against 10–20 µs for the same arithmetic
on Python floats. They perform the same IEEE operations in the same order (CasADi records the
expression as Python builds it), so they round alike: the single env stays bit-identical to the
batched env (the equivalence tests and ``tests/test_kernels.py`` check it).

The Functions are built once per process and task (wind, current and the vessel's coefficients
are inputs, so the episodes' draws reuse them); each env holds its own buffers.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import struct
from collections.abc import Callable, Sequence
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any, NamedTuple

import casadi
import numpy as np

from mooring_gym.dynamics import ModelCoefficients, VesselState, velocity_over_ground
from mooring_gym.episode import EpisodeRecord, approach_kpis, new_record
from mooring_gym.observation import OBSERVATION_FIELDS
from mooring_gym.path import newton_terms, newton_update, search_bounds
from mooring_gym.rewards import REWARD_TERMS
from mooring_gym.thrusters import ActuatorLimits, lag_constants
from mooring_gym.tracking import Kinematics, Reference, reference_errors, search_window
from mooring_gym.transition import actuate, observe, score

if TYPE_CHECKING:
    from mooring_gym.hydrodynamics import HullForces
    from mooring_gym.plant import PlantModel
    from mooring_gym.task import Task
    from mooring_gym.vessel import VesselParams

__all__ = [
    "CASADI",
    "AssessInputs",
    "Assessment",
    "Kernel",
    "ObservationInputs",
    "PlantInputs",
    "PlantStep",
    "StepKernels",
    "Surroundings",
    "assess",
    "compile_kernel",
    "observation",
    "plant_constants",
    "plant_step",
]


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
    dynamics=casadi,
)
"""CasADi symbols: the ``ops`` namespace of :mod:`mooring_gym.ops` for the kernels."""


# ---------------------------------------------------------------- the stages, as values
class Surroundings(NamedTuple):
    """What acts on the vessel besides its commands: the episode's, or this step's with gusts.

    Attributes:
        wind: v_a (north, east) [m/s].
        current: v_c (north, east) [m/s].
        coefficients: The episode's model coefficients.
        floor: The creep floor of u_d [m/s] (``NO_FLOOR``: none).
    """

    wind: tuple[Any, Any]
    current: tuple[Any, Any]
    coefficients: ModelCoefficients
    floor: Any


class PlantInputs(NamedTuple):
    """The plant kernel's inputs of one step.

    Attributes:
        state: The state at the step's start.
        command: The clipped normalised command acting now [a_T, a_B, a_α].
        azimuth: The azimuth angle α [rad].
        path_parameter: s* of ``state``.
        route_point: The route point there (``Route.evaluate``).
        thrust: The actual (F_T, F_B) [N] (the state of a thrust lag).
    """

    state: VesselState
    command: tuple[Any, Any, Any]
    azimuth: Any
    path_parameter: Any
    route_point: tuple[Any, ...]
    thrust: tuple[Any, Any]


class PlantStep(NamedTuple):
    """What :func:`plant_step` gives for one step.

    Attributes:
        state: The state after the control interval.
        surge, sway: Its velocity over ground u, v [m/s].
        window: The closest-point search window [m].
        quay_distance: The CoG's distance from the quay edge [m] (the prefilter of the hull's
            contact test).
        azimuth_force, bow_force: F_T, F_B acting at the interval's end [N].
        azimuth_command: α_cmd [rad].
        azimuth_angle: α applied (rate-limited) [rad].
        search: (low, high, g′, s₁): the closest-point search's bounds and first Newton update
            (see ``Route.closest_point_local``, which goes on from there).
    """

    state: VesselState
    surge: Any
    sway: Any
    window: Any
    quay_distance: Any
    azimuth_force: Any
    bow_force: Any
    azimuth_command: Any
    azimuth_angle: Any
    search: tuple[Any, Any, Any, Any]


def plant_step(
    task: Task,
    actuators: ActuatorLimits,
    inputs: PlantInputs,
    surroundings: Surroundings,
    constants: tuple[HullForces | None, tuple[Any, Any] | None],
    ops: Any,
) -> PlantStep:
    """:func:`actuate` one interval, then what the closest-point search of the new state needs.

    ``constants`` are the plant's hull terms and lag constants (:func:`plant_constants`).
    """
    i, world = inputs, surroundings
    hull, lag = constants
    act = actuate(
        task,
        actuators,
        i.state,
        i.command,
        i.azimuth,
        i.thrust,
        world.wind,
        world.current,
        world.coefficients,
        hull,
        lag,
        ops,
    )
    x = act.state
    surge, sway = velocity_over_ground(x.psi, x.u_r, x.v_r, world.current, ops.dynamics)
    window = search_window(task, surge, sway, ops)
    quay = task.port.quay.distance(x.x, x.y, ops)
    # The search's bounds and its first Newton update, from the route point at the previous s*.
    low, high = search_bounds(i.path_parameter, window, i.route_point, ops)
    g, dg = newton_terms(i.route_point, x.x, x.y)
    first = newton_update(i.path_parameter, g, dg, low, high, ops)
    return PlantStep(
        x, surge, sway, window, quay, act.azimuth_force, act.bow_force, act.azimuth_command,
        act.azimuth_angle, (low, high, dg, first),
    )  # fmt: skip


class AssessInputs(NamedTuple):
    """The assessment kernel's inputs of one step.

    Attributes:
        state: The state after the step.
        surge, sway: Its velocity over ground [m/s].
        path_parameter: Its s*.
        route_point: The route point there (``Route.evaluate``).
        headings_ahead: The route's headings 25 m and 50 m ahead of s* [rad].
        previous_remaining: d before the step [m].
        action: This step's clipped normalised action.
        previous_action: The last step's.
        azimuth: The azimuth angle α applied [rad].
        record: The episode's counters before the step.
        steps, time: The steps taken and the time [s], this one counted.
        moorable: Eq. (21) at the state (needed in the hold phase only).
        contact: Whether the hull touches the quay.
        step_limit: The step that truncates.
    """

    state: VesselState
    surge: Any
    sway: Any
    path_parameter: Any
    route_point: tuple[Any, ...]
    headings_ahead: Sequence[Any]
    previous_remaining: Any
    action: tuple[Any, Any, Any]
    previous_action: tuple[Any, Any, Any]
    azimuth: Any
    record: EpisodeRecord
    steps: Any
    time: Any
    moorable: Any
    contact: Any
    step_limit: Any


class Assessment(NamedTuple):
    """What :func:`assess` gives for one step.

    Attributes:
        kinematics: The route tracking of the state (``route_point`` as given).
        terms: The reward terms, in ``REWARD_TERMS`` order.
        reward: Their sum.
        record: The episode's counters after the step.
        outcome: Index into ``OUTCOME_CODES`` (0: the episode goes on).
        hold_check: ``NO_HOLD_CHECK``, 0 or 1.
        kpis: The approach KPIs of the record (``APPROACH_KPIS``; 0 before the first approach
            step) and HE [deg].
        observation: The observation after the step, clipped to its bounds.
    """

    kinematics: Kinematics
    terms: tuple[Any, ...]
    reward: Any
    record: EpisodeRecord
    outcome: Any
    hold_check: Any
    kpis: tuple[Any, ...]
    observation: Any


def assess(task: Task, inputs: AssessInputs, surroundings: Surroundings, ops: Any) -> Assessment:
    """Reference errors, :func:`score` and :func:`observe` of the state a step reached."""
    i = inputs
    kin = reference_errors(
        task, i.state, i.surge, i.sway, i.path_parameter, i.route_point, ops, surroundings.floor
    )
    scored = score(
        task,
        i.state,
        kin,
        i.previous_remaining,
        i.action,
        i.previous_action,
        i.record,
        steps=i.steps,
        time=i.time,
        moorable=i.moorable,
        contact=i.contact,
        step_limit=i.step_limit,
        ops=ops,
    )
    end = scored.end
    rec = end.record
    terms = observe(
        task, i.state, kin, i.headings_ahead, surroundings.wind, surroundings.current, i.action,
        i.azimuth, rec.hold, rec.hold_elapsed, ops,
    )  # fmt: skip
    kpis = (*approach_kpis(rec, 0.0, ops).values(), ops.degrees(kin.he))
    return Assessment(
        kin, scored.terms, scored.reward, rec, end.outcome, end.hold_check, kpis,
        clipped(task, terms, ops),
    )  # fmt: skip


class ObservationInputs(NamedTuple):
    """The observation kernel's inputs (the arguments of :func:`observe` but the surroundings)."""

    state: VesselState
    kinematics: Kinematics
    headings_ahead: Sequence[Any]
    previous_action: tuple[Any, Any, Any]
    azimuth: Any
    hold: Any
    hold_elapsed: Any


def observation(
    task: Task, inputs: ObservationInputs, surroundings: Surroundings, ops: Any
) -> list[Any]:
    """The clipped observation of :func:`observe`."""
    i = inputs
    terms = observe(
        task, i.state, i.kinematics, i.headings_ahead, surroundings.wind, surroundings.current,
        i.previous_action, i.azimuth, i.hold, i.hold_elapsed, ops,
    )  # fmt: skip
    return clipped(task, terms, ops)


def clipped(task: Task, terms: list[Any], ops: Any) -> list[Any]:
    """The observation terms clipped to the observation bounds, in float64.

    Casting the result to float32 gives the bits of casting first and clipping in float32, as
    rounding to float32 is monotonic and the bounds are float32 numbers.
    """
    low = task.observation_low.astype(float).tolist()
    high = task.observation_high.astype(float).tolist()
    return [
        ops.maximum(ops.minimum(term, hi), lo)
        for term, lo, hi in zip(terms, low, high, strict=True)
    ]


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


# ------------------------------------------------- values <-> flat vectors, by field
def _numbers(value: Any) -> list[float]:
    """The floats of (nested) NamedTuples, tuples and frozen dataclasses, in field order.

    Flags (bools) and None are structure, not numbers.
    """
    if isinstance(value, bool) or value is None:
        return []
    if isinstance(value, float):
        return [value]
    if isinstance(value, tuple):
        return [n for v in value for n in _numbers(v)]
    return [n for f in dataclasses.fields(value) for n in _numbers(getattr(value, f.name))]


def _symbolic(value: Any, take: Callable[[], Any]) -> Any:
    """``value`` with each float of :func:`_numbers` replaced by the next input symbol."""
    if isinstance(value, bool) or value is None:
        return value
    if isinstance(value, float):
        return take()
    if isinstance(value, tuple):
        items = [_symbolic(v, take) for v in value]
        return value._make(items) if hasattr(value, "_make") else tuple(items)
    changes = {f.name: _symbolic(getattr(value, f.name), take) for f in dataclasses.fields(value)}
    return dataclasses.replace(value, **changes)


def _leaves(value: Any) -> list[Any]:
    """The numbers or symbols of a kernel's result, in field order (tuples, lists, dicts)."""
    if isinstance(value, tuple | list):
        return [leaf for v in value for leaf in _leaves(v)]
    if isinstance(value, dict):
        return [leaf for v in value.values() for leaf in _leaves(v)]
    return [value]


def _paths(value: Any, path: str) -> list[str]:
    """Python expressions reading the floats of :func:`_numbers` from a value named ``path``."""
    if isinstance(value, bool) or value is None:
        return []
    if isinstance(value, float):
        return [path]
    if isinstance(value, tuple):
        if value and all(type(v) is float for v in value):
            return [f"*{path}"]  # unpacked at once: the common case, and the fastest
        return [p for k, v in enumerate(value) for p in _paths(v, f"{path}[{k}]")]
    fields = dataclasses.fields(value)
    return [p for f in fields for p in _paths(getattr(value, f.name), f"{path}.{f.name}")]


def _rebuild(template: Any, start: int, names: dict[str, Any]) -> tuple[str, int]:
    """Python rebuilding ``template``'s structure from index ``start`` on, and the index after.

    The expression reads the flat outputs as a list ``o`` (and array leaves from the output
    array ``buf``).

    Leaves take their template's type: a float, an int, a bool (non-zero) or a float32 array.
    """
    if isinstance(template, np.ndarray):
        end = start + template.size
        return f"buf[{start}:{end}].astype(_f32)", end
    if isinstance(template, bool):
        return f"o[{start}] != 0.0", start + 1
    if isinstance(template, int):
        return f"int(o[{start}])", start + 1
    if isinstance(template, float):
        return f"o[{start}]", start + 1
    named = hasattr(template, "_make")
    kind = f"_T{len(names)}"
    if named:
        names[kind] = type(template)
    if all(type(v) is float for v in template):  # a flat run of floats: one slice
        end = start + len(template)
        return (f"_new({kind}, o[{start}:{end}])" if named else f"tuple(o[{start}:{end}])"), end
    parts = []
    for item in template:
        part, start = _rebuild(item, start, names)
        parts.append(part)
    joined = ", ".join(parts)
    return (f"_new({kind}, ({joined},))" if named else f"({joined},)"), start


def packer(template: Any) -> Callable[[Any, Any], None]:
    """``pack(buffer, value)``: the floats of a value shaped like ``template`` into a buffer.

    Generated from the template's fields (:func:`_paths`); ``struct`` writes them a little
    faster than NumPy's slice assignment.
    """
    paths = ", ".join(["0", *_paths(template, "v")])
    names = {"_pack": struct.Struct(f"{len(_numbers(template))}d").pack_into}
    exec(f"def pack(buffer, v):\n    _pack(buffer, {paths})\n", names)  # code from our own fields
    pack: Callable[[Any, Any], None] = names["pack"]
    return pack


def caller(
    template: Any, run: Callable[[], Any], data: Any, rebuild: Callable[[], Any]
) -> Callable[..., Any]:
    """A function of the fields of ``template`` (a NamedTuple) that runs a bound kernel.

    It packs its arguments into ``data`` (the kernel's first input buffer), calls ``run`` and
    returns ``rebuild()``. Generated from the template's field names, so that the hot path
    builds no input NamedTuple: ``kernels.plant(state=..., command=..., ...)``.
    """
    fields = template._fields
    paths = [p for f in fields for p in _paths(getattr(template, f), f)]
    names = {
        "_pack": struct.Struct(f"{len(_numbers(template))}d").pack_into,
        "_data": data,
        "_run": run,
        "_rebuild": rebuild,
    }
    code = (
        f"def call({', '.join(fields)}):\n"
        f"    _pack(_data, {', '.join(['0', *paths])})\n"
        "    _run()\n"
        "    return _rebuild()\n"
    )
    exec(code, names)  # code from our own fields
    function: Callable[..., Any] = names["call"]
    return function


def offsets(template: Any) -> dict[str, slice]:
    """Where each field of a NamedTuple template lies in its flat vector."""
    out, start = {}, 0
    for name, value in zip(template._fields, template, strict=True):
        end = start + len(_numbers(value))
        out[name] = slice(start, end)
        start = end
    return out


class Kernel(NamedTuple):
    """A function of values compiled with CasADi, with its generated packers and rebuilder.

    Attributes:
        function: The CasADi Function: one flat input per value, one flat output.
        template: The first input's template (its fields name a :func:`caller`'s arguments).
        sizes: The flat inputs' lengths.
        outputs: The flat output's length.
        pack: One :func:`packer` per input.
        rebuild: ``rebuild(output)``: the result, typed like the output template, of the flat
            output array.
    """

    function: casadi.Function
    template: Any
    sizes: tuple[int, ...]
    outputs: int
    pack: tuple[Callable[[Any, Any], None], ...]
    rebuild: Callable[[np.ndarray], Any]


def compile_kernel(
    name: str, function: Callable[..., Any], inputs: tuple[Any, ...], output: Any
) -> Kernel:
    """Compile ``function(*values)`` for values shaped like the templates ``inputs``.

    Each input template's floats become one flat CasADi input (in field order, by
    :func:`_numbers`; flags and None stay structure), the result's leaves one flat output;
    ``output`` is a template of the result, whose leaves' types (float, int, bool, float32
    array) the rebuilt result takes.
    """
    symbols, values = [], []
    for k, template in enumerate(inputs):
        z = casadi.SX.sym(f"z{k}", len(_numbers(template)))
        items = iter([z[j] for j in range(z.shape[0])])
        symbols.append(z)
        values.append(_symbolic(template, functools.partial(next, items)))
    result = _leaves(function(*values))
    # tuple.__new__ makes a NamedTuple without _make's length check: the lengths are the
    # template's by construction.
    names: dict[str, Any] = {"_f32": np.float32, "_new": tuple.__new__}
    expression, length = _rebuild(output, 0, names)
    if length != len(result):
        raise ValueError(f"kernel {name}: its template has {length} outputs, not {len(result)}")
    lines = ["def rebuild(buf):", "    o = buf.tolist()" if "o[" in expression else "    pass"]
    exec("\n".join([*lines, f"    return {expression}"]), names)  # code from our own fields
    return Kernel(
        casadi.Function(name, symbols, [casadi.vertcat(*result)]),
        inputs[0],
        tuple(int(z.shape[0]) for z in symbols),
        len(result),
        tuple(packer(template) for template in inputs),
        names["rebuild"],
    )


# ------------------------------------------------------------------ the templates
_STATE = VesselState(*(0.0,) * len(VesselState._fields))
_ROUTE_POINT = (0.0,) * 6  # r(s), r'(s), r''(s): Route.evaluate
_ACTION = (0.0, 0.0, 0.0)
_KINEMATICS = Kinematics(
    surge=0.0, sway=0.0, path_parameter=0.0, reference=Reference(0.0, 0.0, 0.0),
    route_distance=0.0, cte=0.0, he=0.0, remaining=0.0, desired_surge=0.0,
    route_point=_ROUTE_POINT,
)  # fmt: skip
SURROUNDINGS = Surroundings(
    wind=(0.0, 0.0),
    current=(0.0, 0.0),
    coefficients=ModelCoefficients(*(0.0,) * len(dataclasses.fields(ModelCoefficients))),
    floor=0.0,
)
"""The template of :class:`Surroundings` (its shape; the numbers are zeros)."""
_PLANT_INPUTS = PlantInputs(
    state=_STATE, command=_ACTION, azimuth=0.0, path_parameter=0.0, route_point=_ROUTE_POINT,
    thrust=(0.0, 0.0),
)  # fmt: skip
_PLANT_STEP = PlantStep(_STATE, *(0.0,) * 8, search=(0.0,) * 4)
_ASSESS_INPUTS = AssessInputs(
    state=_STATE, surge=0.0, sway=0.0, path_parameter=0.0, route_point=_ROUTE_POINT,
    headings_ahead=(0.0, 0.0), previous_remaining=0.0, action=_ACTION, previous_action=_ACTION,
    azimuth=0.0, record=EpisodeRecord(*(0.0,) * len(EpisodeRecord._fields)), steps=0.0,
    time=0.0, moorable=0.0, contact=0.0, step_limit=0.0,
)  # fmt: skip
_OBSERVATION = np.zeros(len(OBSERVATION_FIELDS), dtype=np.float32)
_ASSESSMENT = Assessment(
    kinematics=_KINEMATICS, terms=(0.0,) * len(REWARD_TERMS), reward=0.0, record=new_record(),
    outcome=0, hold_check=0, kpis=(0.0,) * 5, observation=_OBSERVATION,
)  # fmt: skip
_OBSERVATION_INPUTS = ObservationInputs(
    state=_STATE, kinematics=_KINEMATICS, headings_ahead=(0.0, 0.0), previous_action=_ACTION,
    azimuth=0.0, hold=0.0, hold_elapsed=0.0,
)  # fmt: skip


@functools.lru_cache(maxsize=8)
def _plant_kernel(
    task: Task, actuators: ActuatorLimits, plant: PlantModel, vessel: VesselParams
) -> Kernel:
    """:func:`plant_step` for the task and plant (the hull's structure is the kernel's)."""
    constants, _ = plant_constants(plant, actuators, vessel, task.plant_dt)
    return compile_kernel(
        "plant",
        lambda i, world, c: plant_step(task, actuators, i, world, c, CASADI),
        (_PLANT_INPUTS, SURROUNDINGS, constants),
        _PLANT_STEP,
    )


@functools.lru_cache(maxsize=8)
def _assess_kernel(task: Task) -> Kernel:
    """:func:`assess` for the task."""
    return compile_kernel(
        "assess",
        lambda i, world: assess(task, i, world, CASADI),
        (_ASSESS_INPUTS, SURROUNDINGS),
        _ASSESSMENT,
    )


@functools.lru_cache(maxsize=8)
def _observation_kernel(task: Task) -> Kernel:
    """:func:`observation` for the task."""
    return compile_kernel(
        "observation",
        lambda i, world: observation(task, i, world, CASADI),
        (_OBSERVATION_INPUTS, SURROUNDINGS),
        _OBSERVATION,
    )


_WHERE = offsets(SURROUNDINGS)


class StepKernels:
    """One env's buffers for the plant, assessment and observation kernels.

    The three share one buffer of :class:`Surroundings` (the episode's, or this step's wind and
    current with gusts), which the env sets when they change. ``plant``, ``assess`` and
    ``observe`` run them on their inputs' fields, given as keywords (see :func:`caller`).

    Args:
        task: The env's task (route, berth, bounds, weights, time steps).
        actuators: The thrusters' limits.
        plant: The plant's effects.
        vessel: The vessel (the hull terms' structure and constants).
    """

    def __init__(
        self, task: Task, actuators: ActuatorLimits, plant: PlantModel, vessel: VesselParams
    ) -> None:
        (_, self._lag), numbers = plant_constants(plant, actuators, vessel, task.plant_dt)
        kernels = (
            _plant_kernel(task, actuators, plant, vessel),
            _assess_kernel(task),
            _observation_kernel(task),
        )
        self._world = np.zeros(kernels[0].sizes[1])
        self._constants = np.array([*numbers, 0.0])  # (a buffer is never empty)
        self._inputs = [np.zeros(k.sizes[0]) for k in kernels]
        self._outputs = [np.zeros(k.outputs) for k in kernels]
        self._pack_world = kernels[0].pack[1]
        # The buffers must live as long as their calls.
        self._buffers, calls = [], []
        for kernel, arg, res in zip(kernels, self._inputs, self._outputs, strict=True):
            extra = [self._world] + ([self._constants] if len(kernel.sizes) > 2 else [])
            buffer, run = _bind(kernel.function, [arg, *extra], res)
            self._buffers.append(buffer)
            calls.append(
                caller(kernel.template, run, arg.data, functools.partial(kernel.rebuild, res))
            )
        self.plant: Callable[..., PlantStep] = calls[0]
        """:func:`plant_step` of the fields of :class:`PlantInputs` (keywords)."""
        self.assess: Callable[..., Assessment] = calls[1]
        """:func:`assess` of the fields of :class:`AssessInputs`; its observation is float32."""
        self.observe: Callable[..., np.ndarray] = calls[2]
        """The float32 :func:`observation` of the fields of :class:`ObservationInputs`."""

    def set_surroundings(self, surroundings: Surroundings) -> None:
        """The wind, current, model coefficients and creep floor from now on."""
        self._pack_world(self._world.data, surroundings)

    def set_floor(self, floor: float) -> None:
        """The creep floor of u_d from now on (a stall switched it on)."""
        self._world[_WHERE["floor"]] = floor

    def set_disturbance(self, wind: Any, current: Any) -> None:
        """This step's wind and current [m/s] (gusts), in place of the episode's."""
        self._world[_WHERE["wind"]] = wind
        self._world[_WHERE["current"]] = current

    def set_hull(self, hull: HullForces | None) -> None:
        """The hull terms' numbers of this episode's vessel (the structure is the kernel's)."""
        self._constants[:-1] = _numbers((hull, self._lag))


def _bind(function: casadi.Function, args: list[np.ndarray], res: np.ndarray) -> tuple[Any, Any]:
    """A buffer of ``function`` reading ``args`` and writing ``res`` in place, and its call."""
    buffer, call = function.buffer()
    for k, arg in enumerate(args):
        # CasADi's type stub lists a size argument that its binding does not take.
        buffer.set_arg(k, arg.data)  # type: ignore[call-arg]
    buffer.set_res(0, res.data)  # type: ignore[call-arg]
    return buffer, call
