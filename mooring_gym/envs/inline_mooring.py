"""InlineMooring-v0: approach a quay along a route and hold at the berth (the paper's task)."""

from __future__ import annotations

import importlib.util
import inspect
import math
import numbers
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from mooring_gym.berth import (
    hull_outline,
    mooring_success,
    quay_contact,
)
from mooring_gym.disturbances import (
    MAX_WIND_SPEED,
    Disturbance,
    disturbance_summary,
    sample_disturbance,
)
from mooring_gym.dynamics import (
    ModelCoefficients,
    VesselState,
)
from mooring_gym.episode import (
    APPROACH_KPIS,
    OUTCOME_CODES,
    approach_kpis,
    episode_summary,
    new_record,
)
from mooring_gym.estimation import EstimateObserver
from mooring_gym.governor import NO_FLOOR
from mooring_gym.gusts import gusts_at
from mooring_gym.hydrodynamics import HullForces
from mooring_gym.info import EPISODE_KPIS_KEY, INFO_LEVELS, NO_HOLD_CHECK, OUTCOMES, step_info
from mooring_gym.kernels import (
    StepKernels,
    Surroundings,
)
from mooring_gym.observation import LOOKAHEAD_DISTANCES, OBSERVATION_FIELDS, estimate_bounds
from mooring_gym.ops import SCALAR
from mooring_gym.randomisation import EpisodeParameters
from mooring_gym.rewards import (
    REWARD_TERMS,
)
from mooring_gym.sensors import reported_state
from mooring_gym.start import (
    START_DRAWS,
    StartDistribution,
    start_numbers,
    start_state,
    start_state_option,
)
from mooring_gym.task import CONTROL_DT, PLANT_DT, Task
from mooring_gym.thrusters import (
    scale_action,
)
from mooring_gym.tracking import Kinematics, Reference, track_route
from mooring_gym.validation import as_number, resolve_option
from mooring_gym.vessel import VesselParams
from mooring_gym.world import WORLD_OPTIONS, EpisodeSeries, draw_series, resolve_options

__all__ = [
    "CONTROL_DT",
    "EPISODE_KPIS_KEY",
    "OBSERVATION_FIELDS",
    "OUTCOMES",
    "PLANT_DT",
    "EpisodeSeries",
    "InlineMooringEnv",
    "Measurement",
    "StartDistribution",
]


@dataclass(frozen=True)
class Measurement:
    """What a model-based controller measures beyond the observation (ideal measurements).

    Attributes:
        state: [x, y, ψ, u_r, v_r, r] with water-relative velocities [m, m, rad, m/s, m/s, rad/s].
        applied_input: The input of the last step (F_T [N], F_B [N], α [rad]): the forces as
            commanded, α the actual azimuth angle, from which the next step's rate limit counts.
        thrust: The actual thrusts (F_T, F_B) [N] at the step's end: the commanded ones, unless
            the plant has a thrust lag or dead time.
        surge_floor: The creep floor of u_d [m/s] now (``SurgeProfile.episode_floor``, or
            ``creep_speed`` once a stall within L_d switched it on; −∞: none, the paper's eq. 14).
        pending: The commands given but not acting yet (the plant's dead time), oldest first,
            as (F_T [N], F_B [N], α_cmd [rad]); the newest is the last command.
        path_parameter: s*(k), the closest point of eq. (12) as the env tracks it.
        surge: Surge speed over ground u(k) [m/s].
        disturbance: This episode's wind, current and wind coefficients.
        time: Time since the episode's start [s].
        holding: Whether the episode is in its hold phase (the observation's ``hold_phase``:
            the episode's own bookkeeping, as the crew knows the lines are out).
    """

    state: VesselState
    applied_input: tuple[float, float, float]
    path_parameter: float
    surge: float
    disturbance: Disturbance
    time: float
    thrust: tuple[float, float] = (0.0, 0.0)
    surge_floor: float = NO_FLOOR
    pending: tuple[tuple[float, float, float], ...] = ()
    holding: bool = False


# Rendering needs pygame (the ``render`` extra); without it the env declares no render modes, so
# that Gymnasium's checker, which renders every declared mode, passes on the base install.
class RenderModes(list[str]):
    """The env's render modes: asking whether a non-string is one is a ValueError naming it.

    ``gymnasium.make`` asks ``render_mode not in metadata["render_modes"]`` and then calls
    ``render_mode.endswith``, before the env's own check: ``render_mode=1`` would end in an
    AttributeError from Gymnasium instead of the env's ValueError.
    """

    def __contains__(self, mode: object) -> bool:
        if mode is not None and not isinstance(mode, str):
            raise ValueError(
                f"render_mode must be one of ['human', 'rgb_array'] or None, got {mode!r}"
            )
        return super().__contains__(mode)


RENDER_MODES = RenderModes(["human", "rgb_array"] if importlib.util.find_spec("pygame") else [])


def outer_step_limit(env: gym.Env[Any, Any]) -> int | None:
    """The step limit of a ``TimeLimit`` wrapped around ``env``, if one calls its ``reset``.

    ``gymnasium.make(..., max_episode_steps=K)`` applies K as a ``TimeLimit`` outside the env and
    never passes it in, so an episode it cut would end without ``outcome`` and KPIs. Every
    wrapper's ``reset`` calls the next one's, so the env finds that wrapper among the callers of
    its own ``reset`` and ends such episodes itself, with the same record as its own limit.
    """
    frame = inspect.currentframe()
    limit = None
    depth = 0
    while frame is not None and depth < 64:
        caller = frame.f_locals.get("self")
        if isinstance(caller, gym.wrappers.TimeLimit) and caller.unwrapped is env:
            k = getattr(caller, "_max_episode_steps", None)
            if isinstance(k, int):
                limit = k if limit is None else min(limit, k)
        frame = frame.f_back
        depth += 1
    return limit


def require_known_options(options: Mapping[str, Any]) -> None:
    """Raise ValueError naming the options that are not InlineMooring-v0's."""
    unknown = sorted(set(options) - set(InlineMooringEnv.ACCEPTED_KWARGS))
    if unknown:
        raise ValueError(
            f"InlineMooring-v0: unknown option(s) {unknown}; accepted: "
            f"{sorted(InlineMooringEnv.ACCEPTED_KWARGS)}"
        )


ESTIMATE_LOW, ESTIMATE_HIGH = estimate_bounds()


def with_estimate(standard: np.ndarray, estimate: Sequence[float] | np.ndarray) -> np.ndarray:
    """The ``observation="estimate"`` vector: the 28 fields, then the estimate's (float32).

    The estimate's fields clipped to :func:`~mooring_gym.observation.estimate_bounds`; one
    vessel's (28,) and (12,), or a batch's (n, 28) and (n, 12).
    """
    low, high = ESTIMATE_LOW, ESTIMATE_HIGH
    extra = np.clip(np.asarray(estimate, dtype=np.float64), low, high).astype(np.float32)
    return np.concatenate([np.asarray(standard, dtype=np.float32), extra], axis=-1)


def spaces_of(task: Task) -> tuple[spaces.Box, spaces.Box]:
    """The observation space (the task's bounds) and the action space of one vessel."""
    low, high = task.observation_space_bounds
    observation = spaces.Box(low, high, dtype=np.float32)
    return observation, spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)


def _action_number(index: int, value: Any) -> float:
    """One action component of an object array, as a float.

    An int beyond the floats (``10**400``) becomes one beyond the action box, clipped like any.
    """
    if isinstance(value, numbers.Integral) and not isinstance(value, bool | np.bool_):
        return float(min(max(int(value), -2), 2))
    return as_number(f"action[{index}]", value)


class InlineMooringEnv(gym.Env[np.ndarray, np.ndarray]):
    """Moor a CEMT class II inland cargo vessel alongside a quay after a port approach.

    ## Description
    A 55 m "Kempenaar" follows a spline route through way-points into a port and stops alongside
    a straight quay, where it must hold still long enough for mooring arms on its deck to reach
    two bollards (the task of "Adaptive Pure Pursuit NMPC for Autonomous Mooring of Inland Cargo
    Vessels"). The plant is the 3-DOF low-speed model of eqs. (1)–(6): water-relative velocity
    with a constant current, linear damping, wind loads from a coefficient model; a stern azimuth
    thruster and a bow tunnel thruster. Earth frame North-East, heading clockwise from north.

    ## Action Space
    ``Box(-1, 1, (3,), float32)``: ``[a_T, a_B, a_α]`` maps to the azimuth-thruster force
    F_T = a_T · F_T,max [N], the bow-thruster force F_B = a_B · F_B,max [N] (> 0 pushes the bow to
    starboard) and the *commanded* azimuth angle α_cmd = a_α · π [rad] (0 pushes ahead, π/2 pushes
    the stern to starboard). The actual angle turns towards α_cmd the shorter way by no more than
    the rate limit times the step (15 °/s · 0.8 s = 12° per step), the paper's |Δα| constraint.
    Finite actions outside [-1, 1] are clipped; NaN or infinite actions raise ``ValueError``.
    All inputs are held over the 0.8 s step (two RK4 plant steps of 0.4 s).

    ## Observation Space
    ``Box(float32, (28,))``, in physical units (see ``OBSERVATION_FIELDS`` for names, units and
    meanings, and ``observation_bounds`` for the finite bounds it is clipped to; normalise with
    e.g. ``VecNormalize`` for learning). It is Markov for the task: the
    route is fixed, the state enters relative to the path and the berth, and the actual azimuth
    angle, the previous action and the hold-phase clock are included.

    ## Rewards
    The sum of the named terms of ``info["reward_terms"]`` (see ``RewardWeights``): progress along
    the route, saturated-square penalties on cross-track error, heading error, surge-speed tracking
    error and action changes (mirroring the NMPC cost), a bonus per hold check that meets eq. (21),
    a bonus on mooring success and penalties on quay contact or leaving the navigable corridor.

    ## Starting State
    See ``StartDistribution``: near the first way-point with a seeded perturbation. Wind and
    current of the scenario blow in directions drawn uniformly per episode from ``np_random``.

    ## Episode End
    Approach phase until arrival (CoG within ``criterion.arrival_distance`` of the berth and speed
    over ground below ``criterion.arrival_speed``), then the hold phase: eq. (21) is checked every
    step (0.8 s). Terminated with ``outcome="moored"`` after ``criterion.hold_duration`` seconds of
    passed checks, ``"mooring_failed"`` on the first failed check, ``"quay_contact"`` when the hull
    outline touches the quay edge, ``"left_area"`` when the vessel is farther than the corridor
    half-width from the route. Truncated (``"time_limit"``) after ``max_duration`` seconds;
    ``gymnasium.make`` also wraps a ``TimeLimit`` of the same length. The last ``info`` carries
    ``outcome``, ``episode_kpis`` (the KPIs of the paper's §5) and ``is_success`` (mooring success,
    which SB3's callbacks and rl-zoo log as a success rate).

    ## Arguments
    ``scenario`` ("none" | "mild" | "heavy" | Scenario), ``vessel`` ("loaded" | "ballast" |
    VesselParams), ``actuators`` ("paper" | "realistic" | ActuatorLimits), ``plant`` ("paper" |
    "realistic" | PlantModel: the physical effects beyond the paper's model, see
    ``mooring_gym.plant``), ``port`` (PortLayout),
    ``wind`` / ``current`` (fixed (north, east) velocities in m/s overriding the scenario's draw),
    ``wind_coefficients`` (WindCoefficients), ``randomize_wind_coefficients`` (bool: draw c_x, c_y,
    c_n uniformly from their ranges per episode), ``criterion`` (MooringCriterion),
    ``surge_profile`` (SurgeProfile), ``reward_weights`` (RewardWeights or a dict of overrides),
    ``start`` (StartDistribution), ``max_duration`` (s), ``info`` ("full" | "lean": the step
    ``info`` below, or only its episode-end keys, for training), ``render_mode``. Every dataclass
    option also takes a mapping of its fields (YAML, JSON, rl-zoo, ``EnvSpec.from_json``); numbers
    must be real, finite and within the physical ranges of ``docs/options.md``, else ``ValueError``
    naming the option. ``reset(options=...)`` accepts ``"disturbance"`` (a Disturbance or a mapping:
    this episode's wind and current) and ``"state"`` ([x, y, ψ, u_r, v_r, r]: the start state
    instead of the random draw; the random numbers are drawn all the same, so the rest of the
    episode is unchanged).

    ## Version History
    * v0: initial release. The episode-end KPIs are under ``info["episode_kpis"]`` (they were
      under ``info["episode"]``, which Gymnasium's and SB3's episode statistics own), beside
      ``is_success``. Added the ``plant`` option (default "paper": the model is unchanged) and
      the surge governor's creep floor (``SurgeProfile.creep``, "auto": only in episodes that
      start within L_d of the berth, where eq. 14 taken literally never moves a vessel at rest;
      the paper protocol's episodes are unchanged, curriculum starts near the berth are not).
      The id stays v0 while its default options give the same episodes for the same seed; a
      change of those raises it. Per package release (``CHANGELOG.md``):

      - mooring-gym 0.1.0: the paper's world; the options ``plant``, ``gusts``, ``sensors``,
        ``randomisation``, ``start`` and ``info="lean"`` added over it.
      - 0.2.0: ``plant="realistic"`` gained the Coriolis terms and the shallow-water resistance,
        ``actuators="realistic"`` the propeller's power model; realistic episodes differ, the
        defaults' do not.
      - 0.2.1: ``render_mode`` checked through ``gym.make``, integer actions beyond int64's
        float range clipped like any other, a warning when an outer ``TimeLimit`` exceeds the
        env's own step limit; no episode changed.
      - unreleased: the options resolve into ``env.task`` and ``env.world``
        (:mod:`mooring_gym.world`), which hold what the env's attributes of those names held
        (``env.vessel`` is now ``env.world.vessel``, ``env.route`` is ``env.task.route``); no
        episode changed.
    """

    metadata = {"render_modes": RENDER_MODES, "render_fps": 10}  # noqa: RUF012 (Gymnasium's)

    ACCEPTED_KWARGS: ClassVar[tuple[str, ...]] = (*WORLD_OPTIONS, "info", "render_mode")
    """Every keyword the env takes: ``resolve_options``' options, ``info`` and ``render_mode``."""
    RESET_OPTIONS: ClassVar[tuple[str, ...]] = ("disturbance", "state")

    def __init__(
        self, *, info: str = "full", render_mode: str | None = None, **options: Any
    ) -> None:
        require_known_options(options)
        if render_mode is not None and render_mode not in ("human", "rgb_array"):
            raise ValueError(
                f"render_mode must be one of ['human', 'rgb_array'] or None, got {render_mode!r}"
            )
        if render_mode is not None and not RENDER_MODES:
            raise ValueError(
                f"render_mode={render_mode!r} needs pygame: pip install 'mooring-gym[render]'"
            )
        if not isinstance(info, str) or info not in INFO_LEVELS:
            raise ValueError(f"info must be one of {list(INFO_LEVELS)}, got {info!r}")
        self.task, self.world = task, world = resolve_options(**options)
        self.info_level = info
        self._full_info = info == "full"
        self._step_limit = task.step_limit
        self._warned_limit = False
        # Whether the thrusts act as commanded (no lag, no dead time): the command is then the
        # kernel's thrust.
        self._plain_thrust = (
            world.plant.thrust_time_constant == 0.0 and world.plant.dead_time_steps == 0
        )
        self.render_mode = render_mode

        self.observation_space, self.action_space = spaces_of(task)
        # observation="estimate": the EKF on the sensors' reports, its fields after the 28.
        self._observer = EstimateObserver(self) if task.observation == "estimate" else None
        self._renderer: Any = None
        self._unstarted()

    def _unstarted(self) -> None:
        """The env's state before its first reset (every reset sets it anew)."""
        self._kernels: StepKernels | None = None  # built at the first reset (buffers: per env)
        # Commands not yet acting (the plant's dead time), oldest first, and the last command.
        self._pending: list[tuple[float, float, float]] = []
        self._command = (0.0, 0.0)
        # The route tracking of the current state (see Kinematics), set by every reset and step.
        # (route_point: where the next step's closest-point search starts)
        zero = Reference(0.0, 0.0, 0.0)
        self._kin = Kinematics(0.0, 0.0, 0.0, zero, 0.0, 0.0, 0.0, 0.0, 0.0, (0.0,) * 6)
        self._kpis: tuple[float, ...] = ()  # approach KPIs (APPROACH_KPIS) and HE [deg]
        self._record = new_record()
        self._needs_reset = True
        self._floor = NO_FLOOR  # the episode's creep floor of u_d (SurgeProfile.episode_floor)
        self._watch_stalls = self.task.surge_profile.watches_stalls
        self._series = EpisodeSeries(None, None, None)  # the gusts', sensors' and vessel's draws
        # The episode's vessel and hull terms (plant.randomisation draws them; else the env's).
        self._vessel, self._hull = self.world.vessel, self.world.hull
        # The sensors: the true states of the delay, oldest first, and the reported state with
        # its route tracking (what the observation and measurement() carry).
        self._history: list[VesselState] = []
        self._meas = VesselState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        self._meas_kin: Kinematics | None = None
        self._estimate_fields: list[float] = []  # the observer's, of the last reset or step
        self._set_disturbance(Disturbance(coefficients=self.world.wind_coefficients))

    # ------------------------------------------------------------------ public
    @property
    def disturbance(self) -> Disturbance:
        """This episode's wind and current."""
        return self._disturbance

    @property
    def model(self) -> ModelCoefficients:
        """The dynamics coefficients of this episode (vessel + wind coefficients)."""
        return self._coeffs

    @property
    def episode_vessel(self) -> VesselParams:
        """This episode's vessel: ``vessel``, or the draw of ``plant.randomisation``."""
        return self._vessel

    @property
    def episode_parameters(self) -> EpisodeParameters | None:
        """This episode's draws of ``plant.randomisation`` (None without it)."""
        return self._series.parameters

    @property
    def episode_hull(self) -> HullForces | None:
        """This episode's nonlinear hull terms (None: the paper's linear model)."""
        return self._hull

    @property
    def physical_state(self) -> VesselState:
        """[x, y, ψ, u_r, v_r, r] with water-relative velocities (see ``mooring_gym.dynamics``)."""
        return self._state

    @property
    def azimuth_angle(self) -> float:
        """The actual (rate-limited) azimuth angle α [rad]."""
        return self._alpha

    def measurement(self) -> Measurement:
        """The state as the sensors report it, and the disturbance acting now.

        With ``sensors="ideal"`` the exact state (the paper's NMPC); otherwise the reported
        state with its closest point and surge speed. The disturbance is the wind and current
        of the last step (with ``gusts``, their values then; else the episode's).
        """
        state, s, surge = self._state, self._kin.path_parameter, self._kin.surge
        if self._meas_kin is not None:  # set by every reset with sensors, never without
            state, s, surge = self._meas, self._meas_kin.path_parameter, self._meas_kin.surge
        disturbance = self._disturbance
        if self._series.gusts is not None:
            disturbance = Disturbance(self._wind, self._current, disturbance.coefficients)
        return Measurement(
            state=state,
            applied_input=(self._command[0], self._command[1], self._alpha),
            path_parameter=s,
            surge=surge,
            disturbance=disturbance,
            time=self._time,
            thrust=self._forces,
            surge_floor=self._floor,
            pending=tuple(scale_action(*a, self.world.actuators) for a in self._pending),
            holding=bool(self._record.hold),
        )

    @property
    def phase(self) -> str:
        """``"approach"`` until arrival, then ``"hold"``."""
        return "hold" if self._record.hold else "approach"

    def observe(self) -> np.ndarray:
        """The observation of the current state (what the last ``reset`` or ``step`` returned)."""
        return self._observation()

    def scale_action(self, action: np.ndarray) -> tuple[float, float, float]:
        """Physical (F_T [N], F_B [N], α_cmd [rad]) of a normalised action (clipped to [-1, 1])."""
        return scale_action(*self._check_action(action), self.world.actuators)

    # ------------------------------------------------------------- gym API
    def draw_episode(
        self, rng: np.random.Generator, options: Mapping[str, Any] | None = None
    ) -> tuple[Disturbance, VesselState, float | None, EpisodeSeries]:
        """One episode's disturbance, start state [x, y, ψ, u_r, v_r, r], start parameter, series.

        The draws from ``rng`` come in a fixed order whatever the options (wind and current
        directions, wind coefficients, the start perturbation, then the gusts' and the sensors'
        series and the vessel of ``plant.randomisation`` where those options are on), so one
        seed gives one episode; the batched env makes the same numbers with the same functions.
        The disturbance is the episode's mean; the start parameter is the route parameter of a
        drawn start (see :func:`start_state`), None for a start state given in ``options``.
        """
        options = {} if options is None else dict(options)
        unknown = sorted(set(options) - set(self.RESET_OPTIONS))
        if unknown:
            raise ValueError(
                f"reset options: unknown key(s) {unknown}; accepted: {list(self.RESET_OPTIONS)}"
            )
        world = self.world
        drawn = sample_disturbance(
            world.scenario, rng, world.randomize_wind_coefficients, world.wind_coefficients
        )
        if "disturbance" in options:
            disturbance = resolve_option(
                "reset option 'disturbance'", options["disturbance"], Disturbance
            )
        elif world.fixed_wind is None and world.fixed_current is None:
            disturbance = drawn
        else:
            disturbance = Disturbance(
                wind=drawn.wind if world.fixed_wind is None else world.fixed_wind,
                current=drawn.current if world.fixed_current is None else world.fixed_current,
                coefficients=drawn.coefficients,
            )
        along, side, dpsi = (float(v) for v in start_numbers(rng.random(START_DRAWS)))
        series = self.draw_series(rng, disturbance)
        # The start moves with the water at t = 0 (the gusts' current, else the mean).
        current = disturbance.current if series.gusts is None else tuple(series.gusts.current[0])
        state, s_start = start_state(
            self.task.start, self.task.route, along, side, dpsi, current, SCALAR
        )
        if "state" in options:
            state = start_state_option(options["state"], self.task.port.berth)
            s_start = None
        return disturbance, state, s_start, series

    def draw_series(self, rng: np.random.Generator, disturbance: Disturbance) -> EpisodeSeries:
        """The gusts' wind and current, the sensors' noise and the vessel of an episode.

        :func:`~mooring_gym.world.draw_series` of this env's world and task.
        """
        return draw_series(self.world, self.task, rng, disturbance)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode: draw the disturbance and the start state from ``np_random``."""
        super().reset(seed=seed)
        outer = outer_step_limit(self)
        if outer is not None and outer > self.task.step_limit and not self._warned_limit:
            # gymnasium.make's max_episode_steps cannot lengthen the episode; say so once.
            warnings.warn(
                f"max_episode_steps={outer} exceeds the env's own limit of "
                f"{self.task.step_limit} steps (max_duration {self.task.max_duration:g} s): "
                "episodes still end there; pass max_duration to lengthen them",
                stacklevel=2,
            )
            self._warned_limit = True
        self._step_limit = (
            self.task.step_limit if outer is None else min(self.task.step_limit, outer)
        )
        disturbance, self._state, s_start, self._series = self.draw_episode(self.np_random, options)
        # A given state is located on the route by the global search; a drawn one knows its
        # route parameter, and the first tracking searches locally from there.
        s = self.task.route.closest_point_global(*self._state[:2]) if s_start is None else s_start
        self._floor = self.task.surge_profile.episode_floor(self.task.route.remaining_distance(s))
        if self._series.parameters is not None:
            self._set_vessel(self._series.parameters)
        self._set_disturbance(disturbance)
        self._gust(0)
        self._alpha = 0.0
        self._alpha_cmd = 0.0
        self._forces = self._command = (0.0, 0.0)
        self._pending = [(0.0, 0.0, 0.0)] * self.world.plant.dead_time_steps
        self._prev_action = (0.0, 0.0, 0.0)
        self._time = 0.0
        self._steps = 0
        self._record = new_record()
        self._hold_check = NO_HOLD_CHECK
        self._track = [(self._state.x, self._state.y)]
        self._needs_reset = False
        self._kin = track_route(self.task, self._state, self._current, s, SCALAR, None, self._floor)
        if self._series.sensor_noise is not None:
            self._history = [self._state] * (self.world.sensors.delay_steps + 1)
            self._sense(None)
        self._terms: tuple[float, ...] = (0.0,) * len(REWARD_TERMS)
        kpis = approach_kpis(self._record, 0.0, SCALAR)
        self._kpis = (*kpis.values(), math.degrees(self._kin.he))
        if self._observer is not None:
            self._estimate_fields = self._observer.observe(self.measurement(), start=True)
        info = self._info() if self._full_info else {}
        if self.render_mode == "human":
            self.render()
        return self._observation(), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Apply the action for one 0.8 s control interval (two RK4 plant steps of 0.4 s)."""
        if self._needs_reset:
            raise RuntimeError("InlineMooring-v0: call reset() before step() after an episode ends")
        action_ = self._check_action(action)
        kernels = self._kernels or self._step_kernels()
        kin = self._kin
        acting = self._acting_command(action_, kernels)
        # The control interval (transition.actuate) and the new state's first search move.
        # (Unpacked into locals: a NamedTuple's attribute is a descriptor call each time.)
        plant = kernels.plant(
            state=self._state,
            command=acting,
            azimuth=self._alpha,
            path_parameter=kin.path_parameter,
            route_point=kin.route_point,
            thrust=self._forces,
        )
        state, surge, sway, window, quay_distance, f_t, f_b, alpha_cmd, alpha, search = plant
        x, y, psi = state.x, state.y, state.psi
        if self.render_mode is not None:
            self._track.append((x, y))
        steps = self._steps + 1
        now = steps * self.task.control_dt  # no round-off build-up over an episode
        route = self.task.route
        s = route.closest_point_local(x, y, kin.path_parameter, window, first=search)
        # The expensive tests only where they can matter: eq. (21) in the hold phase, the hull
        # outline near the quay (the hull lies within its circumscribed circle).
        rec = self._record
        moorable = rec.hold and mooring_success(self.task.port, self.task.criterion, x, y, psi)[0]
        contact = quay_distance <= self.task.hull_radius and quay_contact(
            self.task.port, hull_outline(x, y, psi, self.world.vessel.loa, self.world.vessel.beam)
        )
        (kin, terms, reward, record, outcome_code, hold_check, kpis, observation) = kernels.assess(
            state=state,
            surge=surge,
            sway=sway,
            path_parameter=s,
            route_point=route.evaluate(s),
            headings_ahead=route.headings_ahead(s, LOOKAHEAD_DISTANCES),
            previous_remaining=kin.remaining,
            action=action_,
            previous_action=self._prev_action,
            azimuth=alpha,
            record=rec,
            steps=steps,
            time=now,
            moorable=moorable,
            contact=contact,
            step_limit=self._step_limit,
        )
        self._state, self._alpha, self._alpha_cmd = state, alpha, alpha_cmd
        self._forces, self._prev_action = (f_t, f_b), action_
        self._command = (
            (f_t, f_b) if self._plain_thrust else scale_action(*action_, self.world.actuators)[:2]
        )
        self._steps, self._time, self._kin, self._kpis = steps, now, kin, kpis
        self._record, self._hold_check, self._terms = record, hold_check, terms
        if self._series.sensor_noise is not None:
            self._history.append(state)
            del self._history[0]
            self._sense(self._meas_kin)
        if self._observer is not None:
            self._estimate_fields = self._observer.observe(self.measurement(), start=False)
        if self._series.sensor_noise is not None or self._observer is not None:
            observation = self._observation()  # of the reported state[, with the estimate]
        outcome = OUTCOME_CODES[outcome_code] or None
        truncated = outcome == "time_limit"
        terminated = outcome is not None and not truncated
        info = self._info() if self._full_info else {}
        if outcome is not None:
            info["outcome"] = outcome
            info[EPISODE_KPIS_KEY] = self.episode_summary(outcome)
            info["is_success"] = outcome == "moored"
            self._needs_reset = True
        if self.render_mode == "human":
            self.render()
        return observation, reward, terminated, truncated, info

    def _acting_command(
        self, action: tuple[float, float, float], kernels: StepKernels
    ) -> tuple[float, float, float]:
        """The command acting over this step's interval, and the interval's surroundings.

        The gusts' wind and current of the interval blow; a vessel stalled within L_d gets the
        creep floor; with the plant's dead time the oldest pending command acts (``action``
        joins the line).
        """
        kin = self._kin
        if self._series.gusts is not None:
            self._gust(self._steps)  # the wind and current of this step's interval
        if (
            self._floor == NO_FLOOR
            and self._watch_stalls
            and self.task.surge_profile.stalled(kin.remaining, kin.surge)
        ):  # eq. (14) has stalled the vessel within L_d: the creep floor from this step on
            self._floor = self.task.surge_profile.creep_speed
            kernels.set_floor(self._floor)
        acting = action
        if self._pending:  # the plant's dead time: the oldest pending command acts now
            self._pending.append(acting)
            acting = self._pending.pop(0)
        return acting

    def episode_summary(self, outcome: str | None = None) -> dict[str, Any]:
        """The KPIs of the paper's §5 so far: mean/max |CTE| and |HE| over the approach, MS."""
        return episode_summary(self._record, outcome, self._steps, self._time, SCALAR)

    def render(self) -> np.ndarray | None:
        """Draw the top-down view: an RGB array (``rgb_array``) or a window (``human``)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode= to make()")
            return None
        if self._renderer is None:
            from mooring_gym.render import TopDownRenderer

            self._renderer = TopDownRenderer(
                self.task.port,
                self.task.route,
                self.world.vessel,
                self.task.criterion,
                human=self.render_mode == "human",
                fps=self.metadata["render_fps"],
            )
        return self._renderer.draw(self._render_frame())

    def close(self) -> None:
        """Close the render window, if any."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict[str, Any]:
        # The renderer holds pygame surfaces (and maybe a window): a copy draws its own.
        state = self.__dict__.copy()
        state["_renderer"] = None
        state["_kernels"] = None  # CasADi buffers point into this env's arrays: rebuilt on use
        return state

    # -------------------------------------------------------------- internals
    def _set_disturbance(self, disturbance: Disturbance) -> None:
        self._disturbance = disturbance
        self._wind = disturbance.wind
        self._current = disturbance.current
        self._coeffs = ModelCoefficients.from_params(
            self._vessel, disturbance.coefficients, self.world.plant
        )
        self._disturbance_info = disturbance.as_dict()
        if self._kernels is not None:
            self._kernels.set_surroundings(self._surroundings())

    def _surroundings(self) -> Surroundings:
        return Surroundings(self._wind, self._current, self._coeffs, self._floor)

    def _set_vessel(self, parameters: EpisodeParameters) -> None:
        """The episode's drawn vessel and hull terms (``plant.randomisation``)."""
        self._vessel = parameters.vessel
        self._hull = self.world.plant.episode_hull(parameters, self.world.actuators)
        if self._kernels is not None:
            self._kernels.set_hull(self._hull)

    def _gust(self, k: int) -> None:
        """Wind and current of step ``k``'s interval from the gusts' series (if any)."""
        g = self._series.gusts
        if g is None:
            return
        wind, current = gusts_at(self.world.gusts, g, k, self.task.control_dt, MAX_WIND_SPEED)
        self._wind, self._current = wind, current
        if self._kernels is not None:
            self._kernels.set_disturbance(wind, current)
        if self._full_info:
            c = self._disturbance.coefficients
            self._disturbance_info = disturbance_summary(*wind, *current, c.c_x, c.c_y, c.c_n)

    def _sense(self, previous: Kinematics | None) -> None:
        """The reported state of this step and its route tracking (``sensors``).

        The closest point is searched near the previous reported one (at reset: near the true
        one), as the truth's.
        """
        noise = self._series.sensor_noise
        assert noise is not None
        self._meas = VesselState(*reported_state(self._history[0], noise[:, self._steps].tolist()))
        if previous is None:
            s_prev, at_prev = self._kin.path_parameter, None
        else:
            s_prev, at_prev = previous.path_parameter, previous.route_point
        self._meas_kin = track_route(
            self.task, self._meas, self._current, s_prev, SCALAR, at_prev, self._floor
        )

    def _step_kernels(self) -> StepKernels:
        """This env's compiled plant step and observation (see ``mooring_gym.kernels``)."""
        if self._kernels is None:
            # Built for the env's vessel (the kernel's structure); the episode's numbers follow.
            world = self.world
            self._kernels = StepKernels(self.task, world.actuators, world.plant, world.vessel)
            self._kernels.set_hull(self._hull)
            self._kernels.set_surroundings(self._surroundings())
        return self._kernels

    def _check_action(self, action: Any) -> tuple[float, float, float]:
        if type(action) is np.ndarray and action.shape == (3,) and action.dtype.kind == "f":
            a0, a1, a2 = action.tolist()  # what the policies give: the common case, first
            if a0 - a0 == 0.0 and a1 - a1 == 0.0 and a2 - a2 == 0.0:  # finite: inf - inf is NaN
                return (min(max(a0, -1.0), 1.0), min(max(a1, -1.0), 1.0), min(max(a2, -1.0), 1.0))
        arr = np.asarray(action)
        if arr.dtype.kind not in "fiu":  # not real numbers: bools, strings, complex, objects
            if arr.dtype != object or arr.shape != (3,):
                raise ValueError(f"action must be 3 real numbers, got {action!r}")
            arr = np.array([_action_number(i, v) for i, v in enumerate(arr)])
        arr = arr.astype(np.float64, copy=False)
        if arr.shape != (3,):
            raise ValueError(f"action must have shape (3,) [a_T, a_B, a_alpha], got {arr.shape}")
        a0, a1, a2 = arr.tolist()
        if not (math.isfinite(a0) and math.isfinite(a1) and math.isfinite(a2)):
            raise ValueError(f"action must be finite, got {arr.tolist()}")
        return (min(max(a0, -1.0), 1.0), min(max(a1, -1.0), 1.0), min(max(a2, -1.0), 1.0))

    def _observation(self) -> np.ndarray:
        # With sensors, the reported state and its tracking; else the truth's.
        state, kin = self._state, self._kin
        if self._meas_kin is not None:
            state, kin = self._meas, self._meas_kin
        rec, s = self._record, kin.path_parameter
        standard = self._step_kernels().observe(
            state=state,
            kinematics=kin,
            headings_ahead=self.task.route.headings_ahead(s, LOOKAHEAD_DISTANCES),
            previous_action=self._prev_action,
            azimuth=self._alpha,
            hold=rec.hold,
            hold_elapsed=rec.hold_elapsed,
        )
        if self._observer is None:
            return standard
        return with_estimate(standard, self._estimate_fields)

    def _info(self) -> dict[str, Any]:
        rec, kin = self._record, self._kin
        return step_info(
            time=self._time,
            phase=self.phase,
            state=self._state,
            surge=kin.surge,
            sway=kin.sway,
            reference=kin.reference,
            desired_surge=kin.desired_surge,
            path_parameter=kin.path_parameter,
            remaining=kin.remaining,
            forces=self._forces,
            azimuth_angle=self._alpha,
            azimuth_command=self._alpha_cmd,
            zero=0.0,
            disturbance=dict(self._disturbance_info),
            reward_terms=dict(zip(REWARD_TERMS, self._terms, strict=True)),
            kpis={
                "cte_m": kin.cte,
                "he_deg": self._kpis[-1],
                **dict(zip(APPROACH_KPIS, self._kpis, strict=False)),
                "hold_checks_passed": rec.hold_checks,
                "hold_elapsed_s": rec.hold_elapsed,
                "hold_check": self._hold_check,
            },
        )

    def _render_frame(self) -> dict[str, Any]:
        from mooring_gym.render import frame

        return frame(
            state=self._state,
            track=self._track,
            azimuth_angle=self._alpha,
            forces=self._forces,
            reference=self._kin.reference,
            wind=self._wind,
            current=self._current,
            time=self._time,
            phase=self.phase,
            actuators=self.world.actuators,
        )
