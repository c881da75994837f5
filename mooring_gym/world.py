"""The options of InlineMooring-v0 resolved into values: the ``Task`` and the ``World``.

:func:`resolve_options` is the one place an env's keyword options become frozen values: the
:class:`~mooring_gym.task.Task` (port, route, criterion, governor, rewards, start, time limit)
and the :class:`World` (vessel, thrusters, plant, gusts, sensors, the scenario, the wind
coefficients and any fixed wind or current). Both envs are built from these values, the batched
env without a single env, and :func:`draw_series` draws an episode's series from them. Invalid
options raise ``ValueError`` naming the option, in the order of the env's signature.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from mooring_gym.berth import DEFAULT_PORT, MooringCriterion, PortLayout
from mooring_gym.disturbances import (
    MAX_CURRENT_SPEED,
    MAX_WIND_SPEED,
    Disturbance,
    Scenario,
    as_velocity,
    resolve_scenario,
)
from mooring_gym.dynamics import require_stable_integration
from mooring_gym.governor import SurgeProfile
from mooring_gym.gusts import (
    GustModel,
    GustSeries,
    current_processes,
    gust_draws,
    resolve_gusts,
    shape_gusts,
)
from mooring_gym.plant import PlantModel, resolve_plant
from mooring_gym.randomisation import EpisodeParameters, draw_parameters
from mooring_gym.rewards import RewardWeights, resolve_reward_weights
from mooring_gym.sensors import SensorModel, resolve_sensors, shape_sensor_noise
from mooring_gym.start import StartDistribution
from mooring_gym.task import DEFAULT_MAX_DURATION, Task
from mooring_gym.thrusters import ActuatorLimits, resolve_actuators
from mooring_gym.validation import as_number, resolve_option
from mooring_gym.vessel import VesselParams, resolve_vessel
from mooring_gym.wind import BLENDERMANN_CARGO_LOADED, WindCoefficients

if TYPE_CHECKING:
    from mooring_gym.hydrodynamics import HullForces

__all__ = [
    "WORLD_OPTIONS",
    "EpisodeSeries",
    "World",
    "draw_series",
    "draw_series_batch",
    "resolve_options",
]


@dataclass(frozen=True, eq=False)
class World:
    """What an episode of InlineMooring-v0 happens in, beside its task.

    Attributes:
        scenario: The disturbance scenario (wind and current speeds; directions drawn).
        vessel: The vessel.
        actuators: The thrusters' limits (and power model).
        plant: The physical effects beyond the paper's model.
        gusts: The wind's gusts and the current's variation.
        sensors: What the sensors report.
        wind_coefficients: c_x, c_y, c_n of eq. (4).
        randomize_wind_coefficients: Draw them per episode from their ranges.
        fixed_wind, fixed_current: (north, east) [m/s] in place of the scenario's draw, or None.
        hull: The plant's nonlinear hull terms for the vessel and thrusters (None: the paper's
            linear model); :func:`resolve_options` derives them.
    """

    scenario: Scenario
    vessel: VesselParams
    actuators: ActuatorLimits
    plant: PlantModel
    gusts: GustModel
    sensors: SensorModel
    wind_coefficients: WindCoefficients = BLENDERMANN_CARGO_LOADED
    randomize_wind_coefficients: bool = False
    fixed_wind: tuple[float, float] | None = None
    fixed_current: tuple[float, float] | None = None
    hull: HullForces | None = None


def resolve_options(
    *,
    scenario: str | Scenario = "none",
    vessel: str | VesselParams = "loaded",
    actuators: str | ActuatorLimits = "paper",
    plant: str | PlantModel | Mapping[str, Any] = "paper",
    gusts: str | GustModel | Mapping[str, Any] = "none",
    sensors: str | SensorModel | Mapping[str, Any] = "ideal",
    port: PortLayout | None = None,
    wind: Sequence[float] | None = None,
    current: Sequence[float] | None = None,
    wind_coefficients: WindCoefficients = BLENDERMANN_CARGO_LOADED,
    randomize_wind_coefficients: bool = False,
    criterion: MooringCriterion | None = None,
    surge_profile: SurgeProfile | None = None,
    reward_weights: RewardWeights | Mapping[str, float] | None = None,
    start: StartDistribution | None = None,
    max_duration: float = DEFAULT_MAX_DURATION,
    observation: str = "standard",
) -> tuple[Task, World]:
    """The env's task and world options as a :class:`Task` and a :class:`World`.

    This signature is where InlineMooring-v0's options and their defaults are listed (both envs
    take them as keywords, beside ``info`` and ``render_mode``; ``docs/options.md`` describes
    each); every dataclass option also takes a mapping of its fields. Raises ``ValueError``
    naming the first invalid option, and when the vessel (with every corner of its
    randomisation) cannot be integrated stably at the plant's step or does not fit the plant.
    """
    duration = as_number("max_duration", max_duration)  # its range: the Task checks it
    if not isinstance(randomize_wind_coefficients, bool | np.bool_):
        raise ValueError(
            "randomize_wind_coefficients must be True or False, got "
            f"{randomize_wind_coefficients!r}"
        )
    the_scenario = resolve_scenario(scenario)
    the_vessel = resolve_vessel(vessel)
    the_actuators = resolve_actuators(actuators)
    the_plant = resolve_plant(plant)
    # The vessel (and with randomisation every corner of its draws) must fit the plant.
    extremes = the_plant.fit_vessel(the_vessel)
    hull = the_plant.hull_forces(the_vessel, the_actuators)
    the_gusts, the_sensors = resolve_gusts(gusts), resolve_sensors(sensors)
    task = Task(
        port=DEFAULT_PORT if port is None else resolve_option("port", port, PortLayout),
        criterion=_or_default("criterion", criterion, MooringCriterion),
        surge_profile=_or_default("surge_profile", surge_profile, SurgeProfile),
        reward_weights=resolve_reward_weights(reward_weights),
        start=_or_default("start", start, StartDistribution),
        loa=the_vessel.loa,
        beam=the_vessel.beam,
        max_duration=duration,
        observation=observation,
    )
    world = World(
        scenario=the_scenario,
        vessel=the_vessel,
        actuators=the_actuators,
        plant=the_plant,
        gusts=the_gusts,
        sensors=the_sensors,
        wind_coefficients=resolve_option("wind_coefficients", wind_coefficients, WindCoefficients),
        randomize_wind_coefficients=bool(randomize_wind_coefficients),
        fixed_wind=None if wind is None else as_velocity("wind", wind, MAX_WIND_SPEED),
        fixed_current=(
            None if current is None else as_velocity("current", current, MAX_CURRENT_SPEED)
        ),
        hull=hull,
    )
    for params in extremes:
        require_stable_integration(params.vessel, task.plant_dt)
    return task, world


def _or_default(name: str, value: Any, kind: type) -> Any:
    return kind() if value is None else resolve_option(name, value, kind)


class EpisodeSeries(NamedTuple):
    """An episode's draws after its start: time series from t = 0, and the drawn vessel.

    None where the option is off.

    Attributes:
        gusts: The wind's harmonics and direction and the current of the ``gusts`` option.
        sensor_noise: (6, steps) noise of the reported [x, y, ψ, u_r, v_r, r] (``sensors``).
        parameters: The vessel and hull factors of ``plant.randomisation``.
    """

    gusts: GustSeries | None
    sensor_noise: np.ndarray | None
    parameters: EpisodeParameters | None = None


WORLD_OPTIONS: tuple[str, ...] = tuple(inspect.signature(resolve_options).parameters)
"""The options :func:`resolve_options` takes, in its order."""


def draw_series(
    world: World, task: Task, rng: np.random.Generator, disturbance: Disturbance
) -> EpisodeSeries:
    """The gusts' wind and current, the sensors' noise and the vessel of an episode.

    Drawn from ``rng`` in this order, each only where its option is on (the paper's episodes
    draw nothing here), around the episode's mean ``disturbance``; the series for every step of
    the task's time limit. :func:`draw_series_batch` of one vessel.
    """
    return draw_series_batch(world, task, [rng], [disturbance])[0]


def draw_series_batch(
    world: World,
    task: Task,
    rngs: Sequence[np.random.Generator],
    disturbances: Sequence[Disturbance],
) -> list[EpisodeSeries]:
    """:func:`draw_series` of several vessels, each from its own generator.

    Each vessel's numbers are drawn from its generator in the single env's order; the
    Gauss–Markov filters of the sensors and the current then run once over all of them (along
    the time axis: the same bits as one vessel at a time).
    """
    steps, dt = task.step_limit + 1, task.control_dt
    gusty, sensed = not world.gusts.is_steady, not world.sensors.is_ideal
    drawn = world.plant.randomisation
    gust_numbers: list[tuple[np.ndarray, np.ndarray]] = []
    noises: list[np.ndarray] = []
    parameters: list[EpisodeParameters | None] = []
    for rng in rngs:  # each vessel's numbers from its own stream, in the single env's order
        if gusty:
            gust_numbers.append(gust_draws(world.gusts, rng, steps))
        if sensed:
            noises.append(rng.standard_normal((6, steps)))
        parameters.append(None if drawn is None else draw_parameters(drawn, world.vessel, rng))
    sensor = shape_sensor_noise(world.sensors, np.stack(noises), dt) if sensed else None
    processes = None
    if gusty and not world.gusts.steady_current:
        processes = current_processes(world.gusts, np.stack([n for _, n in gust_numbers]), dt)
    series = []
    for j, mean in enumerate(disturbances):
        shaped = None
        if gusty:
            mine = None if processes is None else (processes[0][j], processes[1][j])
            phases, noise = gust_numbers[j]
            shaped = shape_gusts(
                world.gusts, mean.wind, mean.current, phases, noise, dt, MAX_CURRENT_SPEED, mine
            )
        noise_j = None if sensor is None else sensor[j]
        series.append(EpisodeSeries(shaped, noise_j, parameters[j]))
    return series
