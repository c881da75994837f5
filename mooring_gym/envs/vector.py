"""The native batched InlineMooring-v0: N vessels stepped with NumPy array operations.

``gymnasium.make_vec("InlineMooring-v0", num_envs=N, vectorization_mode="vector_entry_point",
...)`` builds it. It takes the single env's keyword arguments, resolved into the same ``Task``
and ``World`` values (``mooring_gym.world.resolve_options``), and it runs the single env's
functions throughout: the step's stages of ``mooring_gym.transition`` on arrays, the episode
draw (the disturbance and start-state functions of ``InlineMooringEnv.draw_episode`` and
``world.draw_series``), route tracking. Only the episode's control flow (phases, outcomes,
autoreset) is written here, with masks instead of ``if``s. Env i of a vector reset with seed s
behaves like a single env reset with seed s + i (each vessel has its own random generator), and
the tests pin the two to each other.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from mooring_gym import thrusters
from mooring_gym.berth import hull_outline, mooring_success, quay_contact
from mooring_gym.disturbances import (
    DISTURBANCE_DRAWS,
    MAX_WIND_SPEED,
    Disturbance,
    disturbance_numbers,
    disturbance_summary,
    disturbance_vectors,
)
from mooring_gym.dynamics import ModelCoefficients, VesselState
from mooring_gym.envs.inline_mooring import (
    RENDER_MODES,
    Measurement,
    require_known_options,
    spaces_of,
    with_estimate,
)
from mooring_gym.episode import OUTCOME_CODES, EpisodeRecord, approach_kpis, episode_summary
from mooring_gym.estimation import EstimateObserver
from mooring_gym.governor import NO_FLOOR
from mooring_gym.gusts import gusts_at, wind_speed_at
from mooring_gym.info import EPISODE_KPIS_KEY, INFO_LEVELS, NO_HOLD_CHECK, step_info
from mooring_gym.observation import ESTIMATE_FIELDS, LOOKAHEAD_DISTANCES
from mooring_gym.ops import ARRAY
from mooring_gym.rewards import REWARD_TERMS
from mooring_gym.sensors import reported_state
from mooring_gym.start import START_DRAWS, start_numbers, start_state
from mooring_gym.thrusters import lag_constants
from mooring_gym.tracking import Kinematics, Reference, track_route
from mooring_gym.transition import actuate, observe, score
from mooring_gym.wind import WindCoefficients
from mooring_gym.world import draw_series_batch, resolve_options

__all__ = ["InlineMooringVectorEnv"]

_DISTURBANCE_KEYS = (
    "wind_north",
    "wind_east",
    "wind_speed",
    "wind_towards_rad",
    "current_north",
    "current_east",
    "current_speed",
    "current_towards_rad",
    "c_x",
    "c_y",
    "c_n",
)


_PHASES = np.array(["approach", "hold"], dtype=object)
# The info's outcome of an ended episode, by the index the step computes (0: still running).
# Outcome codes as strings, None for a vessel still under way (Gymnasium's blank).
_OUTCOMES = np.array([None, *OUTCOME_CODES[1:]], dtype=object)
# The episode counters of EpisodeRecord, as this env keeps them (one array per field).
_RECORD_FIELDS = (
    "_hold",
    "_approach_steps",
    "_sum_cte",
    "_max_cte",
    "_sum_he",
    "_max_he",
    "_hold_checks",
    "_hold_elapsed",
    "_arrival_time",
    "_quay_contacts",
)
# Per-vessel arrays that each step makes afresh (and so may hand out in its info uncopied).
_PER_STEP_ARRAYS = (
    "_state",
    "_alpha",
    "_alpha_cmd",
    "_forces",
    "_prev_action",
    "_steps",
    "_hold",
    "_hold_elapsed",
    "_hold_checks",
    "_hold_check",
    "_approach_steps",
    "_sum_cte",
    "_max_cte",
    "_sum_he",
    "_max_he",
    "_arrival_time",
    "_quay_contacts",
)


def _objects(values: Any) -> np.ndarray:
    out = np.empty(len(values), dtype=object)
    out[:] = list(values)
    return out


def _vector_options(
    num_envs: Any, autoreset_mode: Any, max_episode_steps: Any, render_mode: Any
) -> AutoresetMode:
    """The batched env's own options checked (ValueError naming the option); its autoreset mode."""
    if not isinstance(num_envs, int | np.integer) or isinstance(num_envs, bool) or num_envs < 1:
        raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
    supported = (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP)
    names = {m.name.lower(): m for m in supported} | {m.value.lower(): m for m in supported}
    mode = names.get(autoreset_mode.lower()) if isinstance(autoreset_mode, str) else autoreset_mode
    if mode not in supported:
        raise ValueError(f"autoreset_mode must be one of {sorted(names)}, got {autoreset_mode!r}")
    if render_mode not in (None, "rgb_array"):
        raise ValueError(f"render_mode must be 'rgb_array' or None, got {render_mode!r}")
    if render_mode is not None and not RENDER_MODES:
        raise ValueError("render_mode='rgb_array' needs pygame: pip install 'mooring-gym[render]'")
    if max_episode_steps is not None and (
        not isinstance(max_episode_steps, int) or max_episode_steps < 1
    ):
        raise ValueError(f"max_episode_steps must be an integer >= 1, got {max_episode_steps!r}")
    return mode


class InlineMooringVectorEnv(VectorEnv):
    """``num_envs`` InlineMooring-v0 vessels in one batched NumPy simulation.

    Args:
        num_envs: Number of vessels (≥ 1).
        autoreset_mode: ``AutoresetMode.NEXT_STEP`` (default) or ``SAME_STEP`` (or their names).
        max_episode_steps: Truncation after this many steps, as ``gymnasium.make``'s TimeLimit.
        render_mode: None or "rgb_array" (the first vessel, drawn like the single env).
        **kwargs: The single env's options (scenario, vessel, actuators, port, ...).

    Observations (N, 28) float32, rewards (N,) float64, terminations and truncations (N,) bool;
    infos are Gymnasium's dict of arrays with ``_key`` masks, with the keys of the single env.
    """

    metadata: dict[str, Any] = {  # noqa: RUF012  (Gymnasium's convention)
        "render_modes": ["rgb_array"],
        "render_fps": 10,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        **kwargs: Any,
    ) -> None:
        mode = _vector_options(num_envs, autoreset_mode, max_episode_steps, render_mode)
        info = kwargs.pop("info", "full")
        require_known_options(kwargs)
        if not isinstance(info, str) or info not in INFO_LEVELS:
            raise ValueError(f"info must be one of {list(INFO_LEVELS)}, got {info!r}")
        self.info_level = info
        self.task, self.world = resolve_options(**kwargs)
        task = self.task
        self._renderer: Any = None
        self.num_envs = n = int(num_envs)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self.autoreset_mode = mode
        self.max_episode_steps = max_episode_steps
        self.single_observation_space, self.single_action_space = spaces_of(task)
        self.observation_space = batch_space(self.single_observation_space, n)
        self.action_space = batch_space(self.single_action_space, n)
        # observation="estimate": one EKF per vessel (the single env's), on one compiled model.
        self._observers: list[EstimateObserver] = []
        if task.observation == "estimate":
            first = EstimateObserver(self)
            self._observers = [first] + [first.fresh() for _ in range(n - 1)]
        self._allocate(n)

    def _allocate(self, n: int) -> None:
        """Every vessel's arrays (its state, episode counters, draws), zeroed until its reset."""
        world, task = self.world, self.task
        self._rngs = [seeding.np_random(None)[0] for _ in range(n)]
        self._state = np.zeros((6, n))  # the rows of VesselState, one column per vessel
        self._wind = np.zeros((2, n))
        self._current = np.zeros((2, n))
        self._q = np.zeros((3, n))
        self._coefficients = np.zeros((3, n))  # each episode's c_x, c_y, c_n
        # One row per key of info["disturbance"] (the info hands out the rows).
        self._disturbance_rows = np.zeros((len(_DISTURBANCE_KEYS), n))
        self._alpha = np.zeros(n)
        self._alpha_cmd = np.zeros(n)
        self._estimate = np.zeros((n, len(ESTIMATE_FIELDS)))  # the observers' fields
        self._forces = np.zeros((2, n))  # the actual thrusts (F_T, F_B)
        # The plant's dead time: commands not yet acting, oldest first (k, 3, N).
        self._pending = np.zeros((world.plant.dead_time_steps, 3, n))
        self._prev_action = np.zeros((3, n))
        self._s = np.zeros(n)
        self._floor = np.full(n, NO_FLOOR)  # each episode's creep floor of u_d
        self._watch_stalls = task.surge_profile.watches_stalls
        self._steps = np.zeros(n, dtype=np.int64)
        self._hold = np.zeros(n, dtype=bool)
        self._hold_elapsed = np.zeros(n)
        self._hold_checks = np.zeros(n, dtype=np.int64)
        self._hold_check = np.full(n, NO_HOLD_CHECK, dtype=np.int64)
        self._approach_steps = np.zeros(n, dtype=np.int64)
        self._sum_cte = np.zeros(n)
        self._max_cte = np.zeros(n)
        self._sum_he = np.zeros(n)
        self._max_he = np.zeros(n)
        self._arrival_time = np.full(n, math.nan)
        self._quay_contacts = np.zeros(n, dtype=np.int64)
        self._terms = {k: np.zeros(n) for k in REWARD_TERMS}
        self._autoreset = np.zeros(n, dtype=bool)
        self._track0: list[tuple[float, float]] = []
        self._needs_reset = True
        zeros = np.zeros(n)
        self._kin = Kinematics(
            zeros,
            zeros,
            zeros,
            Reference(zeros, zeros, zeros),
            zeros,
            zeros,
            zeros,
            zeros,
            zeros,
            (zeros,) * 6,
        )
        self._lookahead = np.array(LOOKAHEAD_DISTANCES)[:, None]
        self._obs_low_col = self.task.observation_low[:, None]
        self._obs_high_col = self.task.observation_high[:, None]
        # The vessel's coefficients with per-vessel wind constants: rows of _q, which the episode
        # draws update in place, so this one object stays current.
        base = ModelCoefficients.from_params(world.vessel, world.wind_coefficients, world.plant)
        self._model = dataclasses.replace(base, q_x=self._q[0], q_y=self._q[1], q_n=self._q[2])
        self._hull = world.hull
        # plant.randomisation: every vessel's coefficients and hull terms, one array entry per
        # vessel, which its episode draws overwrite in place.
        self._randomised = world.plant.randomisation is not None
        if self._randomised:
            self._model = _per_vessel(base, n)
            self._hull = _per_vessel(world.hull, n)
        tau = world.plant.thrust_time_constant
        self._lag = lag_constants(tau, task.plant_dt) if tau > 0.0 else None
        self._allocate_series(n)

    def _allocate_series(self, n: int) -> None:
        """Every vessel's gust and sensor series and the sensors' delay line, zeroed."""
        world = self.world
        # The episodes' series (see world.draw_series), one row per vessel: the
        # gusts' wind and current (N, steps, 2) and the sensors' noise (N, 6, steps).
        steps = self.task.step_limit + 1
        self._gusty = not world.gusts.is_steady
        self._sensed = not world.sensors.is_ideal
        m = world.gusts.components if self._gusty else 0
        self._gust_amplitudes, self._gust_phases = np.zeros((n, m)), np.zeros((n, m))
        self._gust_mean = np.zeros(n)
        self._gust_direction = np.zeros((n, steps, 2) if self._gusty else (0, 0, 2))
        self._gust_current = np.zeros_like(self._gust_direction)
        # Whose wind gusts this episode (GustSeries.steady_wind is None: not calm, not steady).
        self._gust_varies = np.zeros(n, dtype=bool)
        self._noise = np.zeros((n, 6, steps) if self._sensed else (0, 6, 0))
        # The sensors: the true states of the delay, oldest first (k + 1, 6, N); the reported
        # state (6, N) and its route tracking.
        self._history = np.zeros((world.sensors.delay_steps + 1, 6, n))
        self._meas_state = np.zeros((6, n))
        self._meas_kin = self._kin
        self._all = np.arange(n)

    # ------------------------------------------------------------------ API
    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset all vessels (or ``options["reset_mask"]``); seed s seeds vessel i with s + i."""
        n = self.num_envs
        if seed is None:
            seeds: list[int | None] = [None] * n
        elif isinstance(seed, int | np.integer):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"seed: a list of {n} seeds (one per env), got {len(seeds)}")
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is None:
            mask = np.ones(n, dtype=bool)
        elif not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_ and mask.shape == (n,)):
            raise ValueError(f"options['reset_mask'] must be a bool array of shape ({n},)")
        elif self._needs_reset and not mask.all():
            raise ValueError("a reset with options['reset_mask'] needs a full reset first")
        idx = np.flatnonzero(mask)
        # Earlier infos hold the per-vessel arrays (a step makes them afresh; _reset_envs then
        # writes into them before they are handed out): reset into copies.
        self._kin = Kinematics._make(_copied(v) for v in self._kin)
        self._s = self._kin.path_parameter
        for name in _PER_STEP_ARRAYS:
            setattr(self, name, getattr(self, name).copy())
        self._terms = {k: v.copy() for k, v in self._terms.items()}
        for i in idx:
            if seeds[i] is not None or self._needs_reset:
                self._rngs[i] = seeding.np_random(seeds[i])[0]
        self._reset_envs(idx, options)
        self._autoreset[idx] = False
        self._needs_reset = False
        self._observe_estimates(idx, idx)
        return self._observation(), self._info()

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step every vessel by 0.8 s; vessels that ended last step are reset (NEXT_STEP)."""
        if self._needs_reset:
            raise RuntimeError("InlineMooringVectorEnv: call reset() before step()")
        n, task = self.num_envs, self.task
        a = self._checked_actions(actions)
        restart = self._autoreset.copy() if self.autoreset_mode == AutoresetMode.NEXT_STEP else None
        self._actuate(a)
        d_prev = self._kin.remaining
        restart_idx = np.flatnonzero(restart) if restart is not None else None
        vessels, kin = self._track(restart_idx)
        moorable, contact = self._geometric_tests(vessels)
        scored = score(
            self.task,
            vessels,
            kin,
            d_prev,
            tuple(a.T),
            tuple(self._prev_action),
            self._episode_record(),
            steps=self._steps,
            time=self._steps * task.control_dt,
            moorable=moorable,
            contact=contact,
            step_limit=self.task.step_limit,
            ops=ARRAY,
        )
        self._prev_action = a.T.copy()
        end = scored.end
        for name, value in zip(_RECORD_FIELDS, end.record, strict=True):
            setattr(self, name, value)
        self._hold_check = end.hold_check
        # Outcomes as indices into _OUTCOMES (OUTCOME_CODES); strings are only formed for the
        # vessels that ended.
        outcome = end.outcome
        terminated = (outcome > 0) & (outcome < OUTCOME_CODES.index("time_limit"))
        timed_out = outcome == OUTCOME_CODES.index("time_limit")
        moored = outcome == OUTCOME_CODES.index("moored")
        truncated = timed_out.copy()
        if self.max_episode_steps is not None:
            truncated |= ~terminated & (self._steps >= self.max_episode_steps)
        reward = scored.reward
        self._terms = dict(zip(REWARD_TERMS, scored.terms, strict=True))
        ended = terminated | truncated

        if restart is not None and restart_idx is not None and restart_idx.size:
            ended &= ~restart
            terminated &= ~restart
            truncated &= ~restart
            reward = np.where(restart, 0.0, reward)
            self._clear_episodes(restart_idx)
        info = self._info()
        if ended.any():
            self._add_episode(info, ended, outcome, moored & ended)
        restarted = restart_idx if restart_idx is not None else np.zeros(0, dtype=np.intp)
        self._observe_estimates(np.arange(n), restarted)
        obs = self._observation()
        if self.autoreset_mode == AutoresetMode.SAME_STEP and ended.any():
            final = {
                "final_obs": _objects(list(obs)),
                "_final_obs": ended.copy(),
                "final_info": _mask_info(info, ended),
                "_final_info": ended.copy(),
            }
            for k in np.flatnonzero(~ended):
                final["final_obs"][k] = None
            self._reset_envs(np.flatnonzero(ended), {})
            self._observe_estimates(np.flatnonzero(ended), np.flatnonzero(ended))
            info = self._info()
            info.update(final)
            obs = self._observation()
        self._autoreset = (
            ended.copy()
            if self.autoreset_mode == AutoresetMode.NEXT_STEP
            else (np.zeros(n, dtype=bool))
        )
        return obs, reward, terminated, truncated, info

    def _checked_actions(self, actions: np.ndarray) -> np.ndarray:
        """The (N, 3) actions as float64, clipped to [-1, 1]; ValueError for any other input."""
        n = self.num_envs
        raw = np.asarray(actions)
        if raw.dtype.kind not in "fiu":  # bools, strings, complex numbers, objects
            raise ValueError(f"actions must be real numbers, got an array of {raw.dtype}")
        a = raw.astype(np.float64, copy=False)
        if a.shape != (n, 3):
            raise ValueError(
                f"actions must have shape ({n}, 3) [a_T, a_B, a_alpha] per env, got {a.shape}"
            )
        # One sum is cheaper than the element-wise test; it is only inf or NaN when an action
        # is (or when finite actions overflow it, which the full test then lets pass).
        if not math.isfinite(a.sum()) and not np.isfinite(a).all():
            bad = np.flatnonzero(~np.all(np.isfinite(a), axis=1)).tolist()
            raise ValueError(f"actions must be finite; envs {bad} are not")
        clipped: np.ndarray = ARRAY.clip(a, -1.0, 1.0)
        return clipped

    def _actuate(self, a: np.ndarray) -> None:
        """The control interval of every vessel (``transition.actuate``) on the acting commands.

        The dead time's oldest pending commands act (``a`` joins the line), the gusts' wind and
        current of this interval blow, and vessels stalled within L_d get the creep floor first.
        """
        world, task = self.world, self.task
        acting = a.T
        if len(self._pending):  # the plant's dead time: the oldest pending commands act now
            acting = self._pending[0]
            self._pending = np.concatenate([self._pending[1:], a.T[None]])
        if self._gusty:  # the wind and current of this step's interval
            self._gust_step(self._steps)
        if self._watch_stalls:  # eq. (14) stalled these vessels within L_d: the creep floor on
            profile = task.surge_profile
            kin = self._kin
            stalled = (self._floor == NO_FLOOR) & profile.stalled(kin.remaining, kin.surge, ARRAY)
            if stalled.any():  # (vessels restarting this step draw their own floor below)
                self._floor = np.where(stalled, profile.creep_speed, self._floor)
        act = actuate(
            self.task,
            world.actuators,
            VesselState(*self._state),
            acting,
            self._alpha,
            (self._forces[0], self._forces[1]),
            self._wind,
            self._current,
            self._model,
            self._hull,
            self._lag,
            ARRAY,
        )
        state, f_t, f_b, alpha_cmd, alpha = act
        self._state = np.array(state)
        if self.render_mode is not None:
            self._track0.append((float(self._state[0, 0]), float(self._state[1, 0])))
        self._alpha, self._alpha_cmd = alpha, alpha_cmd
        self._forces = np.stack([f_t, f_b])
        self._steps = self._steps + 1

    def _track(self, restart_idx: np.ndarray | None) -> tuple[VesselState, Kinematics]:
        """Every vessel's route tracking after the interval (and its reported state's).

        ``restart_idx``: the vessels this step only resets (NEXT_STEP), drawn here.
        """
        task = self.task
        s_prev, at_prev = self._s, self._kin.route_point
        if restart_idx is not None and restart_idx.size:
            # NEXT_STEP: these vessels ended last step and this step only resets them. Their new
            # start states join everyone's route tracking (the rest of the step is masked out).
            s_prev = s_prev.copy()  # the previous info holds it
            s_prev[restart_idx] = self._draw_episodes(restart_idx)
            at_prev = tuple(a.copy() for a in at_prev)
            fresh = task.route.evaluate_batch(s_prev[restart_idx])
            for part, value in zip(at_prev, fresh, strict=True):
                part[restart_idx] = value
        vessels = VesselState(*self._state)
        kin = self._kin = track_route(
            self.task, vessels, self._current, s_prev, ARRAY, at_prev, self._floor
        )
        self._s = kin.path_parameter
        if self._sensed:
            self._history = np.concatenate([self._history[1:], self._state[None]])
            s_meas, at_meas, index = (
                self._meas_kin.path_parameter,
                self._meas_kin.route_point,
                self._steps,
            )
            if restart_idx is not None and restart_idx.size:
                s_meas, index = s_meas.copy(), index.copy()
                at_meas = tuple(a.copy() for a in at_meas)
                s_meas[restart_idx], index[restart_idx] = s_prev[restart_idx], 0
                for part, value in zip(at_meas, at_prev, strict=True):
                    part[restart_idx] = value[restart_idx]
            self._sense(self._all, index, s_meas, at_meas)
        return vessels, kin

    def _geometric_tests(self, vessels: VesselState) -> tuple[np.ndarray, np.ndarray]:
        """Eq. (21) of the vessels in the hold phase and the hull's quay contact of every vessel."""
        n, world, task = self.num_envs, self.world, self.task
        x, y, psi = vessels.x, vessels.y, vessels.psi
        # The expensive tests only for the vessels they can matter for: eq. (21) for those in
        # the hold phase, the hull outline for those near the quay (its circumscribed circle).
        moorable = np.zeros(n, dtype=bool)
        holding = np.flatnonzero(self._hold)
        if holding.size:
            moorable[holding] = mooring_success(
                task.port, task.criterion, x[holding], y[holding], psi[holding], ARRAY
            )[0]
        contact = np.zeros(n, dtype=bool)
        near = np.flatnonzero(task.port.quay.distance(x, y, ARRAY) <= self.task.hull_radius)
        if near.size:
            contact[near] = quay_contact(
                task.port,
                hull_outline(x[near], y[near], psi[near], world.vessel.loa, world.vessel.beam, np),
            )
        return moorable, contact

    def measurement(self, index: int) -> Measurement:
        """Vessel ``index``'s measurement, as the single env's ``measurement()`` gives it.

        The state as its sensors report it (the truth with ``sensors="ideal"``), its last input,
        closest point and surge speed, the wind and current of its last step, its clock, actual
        thrusts, creep floor and pending commands: what a model-based controller (the NMPC, the
        EKF) reads, for one vessel of the batch.
        """
        if self._needs_reset:
            raise RuntimeError("InlineMooringVectorEnv: call reset() before measurement()")
        i = int(index)
        if not 0 <= i < self.num_envs:
            raise ValueError(f"index must lie in [0, {self.num_envs}), got {index!r}")
        state, kin = self._state, self._kin
        if self._sensed:
            state, kin = self._meas_state, self._meas_kin
        lim = self.world.actuators
        a_t, a_b, a_alpha = self._prev_action[:, i].tolist()
        f_t, f_b, _ = thrusters.scale_action(a_t, a_b, a_alpha, lim)
        c_x, c_y, c_n = self._coefficients[:, i].tolist()
        disturbance = Disturbance(
            tuple(self._wind[:, i].tolist()),
            tuple(self._current[:, i].tolist()),
            WindCoefficients(c_x, c_y, c_n),
        )
        return Measurement(
            state=VesselState(*state[:, i].tolist()),
            applied_input=(f_t, f_b, float(self._alpha[i])),
            path_parameter=float(kin.path_parameter[i]),
            surge=float(kin.surge[i]),
            disturbance=disturbance,
            time=float(self._steps[i] * self.task.control_dt),
            thrust=(float(self._forces[0, i]), float(self._forces[1, i])),
            surge_floor=float(self._floor[i]),
            pending=tuple(
                thrusters.scale_action(c[0], c[1], c[2], lim)
                for c in (command[:, i].tolist() for command in self._pending)
            ),
            holding=bool(self._hold[i]),
        )

    def scale_action(self, action: np.ndarray) -> tuple[float, float, float]:
        """Physical (F_T [N], F_B [N], α_cmd [rad]) of one vessel's normalised action (clipped)."""
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (3,) or not np.isfinite(a).all():
            raise ValueError(f"action must be 3 finite numbers [a_T, a_B, a_alpha], got {action!r}")
        a0, a1, a2 = np.clip(a, -1.0, 1.0).tolist()
        return thrusters.scale_action(a0, a1, a2, self.world.actuators)

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """The first vessel, drawn like the single env's ``rgb_array``."""
        if self.render_mode is None:
            return None
        from mooring_gym.render import TopDownRenderer, frame

        world, task = self.world, self.task
        if self._renderer is None:
            self._renderer = TopDownRenderer(
                task.port, task.route, world.vessel, task.criterion, fps=self.metadata["render_fps"]
            )
        xr, yr, psi_r = self._kin.reference
        drawn = frame(
            state=VesselState(*self._state[:, 0]),
            track=self._track0,
            azimuth_angle=self._alpha[0],
            forces=(self._forces[0, 0], self._forces[1, 0]),
            reference=(xr[0], yr[0], psi_r[0]),
            wind=(self._wind[0, 0], self._wind[1, 0]),
            current=(self._current[0, 0], self._current[1, 0]),
            time=self._steps[0] * task.control_dt,
            phase="hold" if self._hold[0] else "approach",
            actuators=world.actuators,
        )
        return self._renderer.draw(drawn)

    def close_extras(self, **kwargs: Any) -> None:
        """Close the renderer, if any."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ------------------------------------------------------------- internals
    def _reset_envs(self, idx: np.ndarray, options: dict[str, Any]) -> None:
        """Start new episodes for the vessels ``idx``: draw, clear the counters, track the route."""
        if options:
            raise ValueError(
                f"reset options: unknown key(s) {sorted(options)}; the batched env "
                "accepts ['reset_mask']"
            )
        if idx.size == 0:
            return
        s_start = self._draw_episodes(idx)
        self._clear_episodes(idx)
        # Route tracking of the new start states, searching from their route parameters.
        starts = VesselState(*self._state[:, idx])
        sub = track_route(
            self.task, starts, self._current[:, idx], s_start, ARRAY, None, self._floor[idx]
        )
        if self._sensed:
            self._sense(idx, np.zeros(idx.size, dtype=np.int64), s_start, None)
        # In place: the step made these arrays afresh and has not handed them out yet.
        _assign_rows(self._kin, sub, idx)

    def _gust_step(self, steps: np.ndarray) -> None:
        """Every vessel's wind and current of its step ``steps`` from the gusts' series."""
        world, task = self.world, self.task
        if self._gust_varies.any():
            speed = wind_speed_at(
                world.gusts,
                self._gust_amplitudes,
                self._gust_phases,
                self._gust_mean,
                (steps * task.control_dt)[:, None],
                MAX_WIND_SPEED,
            )
            direction = self._gust_direction[self._all, steps].T
            # A steady wind keeps its mean, as the single env's (gusts_at).
            self._wind = np.where(self._gust_varies, speed * direction, self._wind)
        self._current = self._gust_current[self._all, steps].T.copy()
        if self.info_level == "full":
            rows = self._disturbance_rows
            (wn, we), (cn, ce) = self._wind, self._current
            summary = disturbance_summary(wn, we, cn, ce, rows[-3], rows[-2], rows[-1], ARRAY)
            self._disturbance_rows = np.array([summary[key] for key in _DISTURBANCE_KEYS])

    def _sense(self, idx: np.ndarray, steps: np.ndarray, s_prev: np.ndarray, at_prev: Any) -> None:
        """The reported states of the vessels ``idx`` at their steps, and their route tracking.

        ``s_prev`` and ``at_prev`` (None: evaluated) are where their closest-point searches
        start, as for the truth.
        """
        noise = self._noise[idx, :, steps].T
        measured = np.array(reported_state(self._history[0][:, idx], noise))
        sub = track_route(
            self.task,
            VesselState(*measured),
            self._current[:, idx],
            s_prev,
            ARRAY,
            at_prev,
            self._floor[idx],
        )
        if idx is self._all:
            self._meas_state, self._meas_kin = measured, sub
            return
        self._meas_state[:, idx] = measured
        self._meas_kin = Kinematics._make(_copied(v) for v in self._meas_kin)
        _assign_rows(self._meas_kin, sub, idx)

    def _draw_episodes(self, idx: np.ndarray) -> np.ndarray:
        """Draw the disturbance and start state of the vessels ``idx``; their start parameters.

        Only the draws loop over the vessels (each has its own stream, in the single env's
        order); turning the numbers into disturbances and start states is batched, with the
        single env's own functions.
        """
        world, task = self.world, self.task
        k = idx.size
        # One call per vessel on its own stream; the numbers are made from them in one batch.
        uniform = np.array([self._rngs[i].random(DISTURBANCE_DRAWS + START_DRAWS) for i in idx])
        nums = np.concatenate(
            [
                disturbance_numbers(uniform[:, :DISTURBANCE_DRAWS]),
                start_numbers(uniform[:, DISTURBANCE_DRAWS:]),
            ],
            axis=1,
        )
        wn, we, cn, ce = disturbance_vectors(world.scenario, nums[:, 0], nums[:, 1], np)
        if world.fixed_wind is not None:
            wn, we = np.full(k, world.fixed_wind[0]), np.full(k, world.fixed_wind[1])
        if world.fixed_current is not None:
            cn, ce = np.full(k, world.fixed_current[0]), np.full(k, world.fixed_current[1])
        if world.randomize_wind_coefficients:
            cx, cy, cnn = nums[:, 2], nums[:, 3], nums[:, 4]
        else:
            wc = world.wind_coefficients
            cx, cy, cnn = np.full(k, wc.c_x), np.full(k, wc.c_y), np.full(k, wc.c_n)
        self._coefficients[:, idx] = (cx, cy, cnn)
        if not self._randomised:
            self._q[:, idx] = ModelCoefficients.wind_constants(world.vessel, cx, cy, cnn)
        self._wind[:, idx] = (wn, we)
        self._current[:, idx] = (cn, ce)
        if self._gusty or self._sensed or self._randomised:  # each vessel's own stream, in order
            means = [
                Disturbance((wn[j], we[j]), (cn[j], ce[j]), world.wind_coefficients)
                for j in range(k)
            ]
            drawn = draw_series_batch(world, task, [self._rngs[i] for i in idx], means)
            for j, i in enumerate(idx):
                series = drawn[j]
                if series.parameters is not None:  # the single env's numbers of this vessel
                    wc = WindCoefficients(float(cx[j]), float(cy[j]), float(cnn[j]))
                    vessel = series.parameters.vessel
                    _write_vessel(
                        self._model, ModelCoefficients.from_params(vessel, wc, world.plant), i
                    )
                    _write_vessel(
                        self._hull, world.plant.episode_hull(series.parameters, world.actuators), i
                    )
                g = series.gusts
                if g is not None:
                    self._gust_amplitudes[i], self._gust_phases[i] = g.amplitudes, g.phases
                    self._gust_mean[i], self._gust_direction[i] = g.mean_speed, g.direction
                    self._gust_current[i] = g.current
                    self._gust_varies[i] = g.steady_wind is None
                    wind, current = gusts_at(world.gusts, g, 0, task.control_dt, MAX_WIND_SPEED)
                    self._wind[:, i], self._current[:, i] = wind, current
                if series.sensor_noise is not None:
                    self._noise[i] = series.sensor_noise
            # The values at t = 0: the info reports them and the start moves with the water.
            wn, we = self._wind[0, idx], self._wind[1, idx]
            cn, ce = self._current[0, idx], self._current[1, idx]
        if self.info_level == "full":  # only the full info reports the disturbance
            summary = disturbance_summary(wn, we, cn, ce, cx, cy, cnn, ARRAY)
            # Copy on write: earlier infos hold rows of the previous array.
            self._disturbance_rows = self._disturbance_rows.copy()
            self._disturbance_rows[:, idx] = [summary[key] for key in _DISTURBANCE_KEYS]
        state, s_start = start_state(
            self.task.start, self.task.route, nums[:, 5], nums[:, 6], nums[:, 7], (cn, ce), ARRAY
        )
        self._state[:, idx] = state
        if self._sensed:
            self._history[:, :, idx] = self._state[:, idx]
        remaining = task.route.remaining_distance(s_start)
        self._floor[idx] = task.surge_profile.episode_floor(remaining, ARRAY)
        if 0 in idx and self.render_mode is not None:
            self._track0 = [(float(self._state[0, 0]), float(self._state[1, 0]))]
        return s_start

    def _clear_episodes(self, idx: np.ndarray) -> None:
        """Zero the inputs, phase, counters and reward terms of the vessels ``idx``."""
        for arr in (
            self._alpha,
            self._alpha_cmd,
            self._hold_elapsed,
            self._sum_cte,
            self._max_cte,
            self._sum_he,
            self._max_he,
        ):
            arr[idx] = 0.0
        self._forces[:, idx] = 0.0
        self._pending[:, :, idx] = 0.0
        self._prev_action[:, idx] = 0.0
        for counter in (self._steps, self._hold_checks, self._approach_steps, self._quay_contacts):
            counter[idx] = 0
        self._hold[idx] = False
        self._arrival_time[idx] = math.nan
        self._hold_check[idx] = NO_HOLD_CHECK
        for v in self._terms.values():
            v[idx] = 0.0

    def _observe_estimates(self, idx: np.ndarray, starting: np.ndarray) -> None:
        """The observers of the vessels ``idx`` fed their measurements (``starting``: anew)."""
        if not self._observers:
            return
        new = set(starting.tolist())
        for i in idx.tolist():
            self._estimate[i] = self._observers[i].observe(self.measurement(i), i in new)

    def _observation(self) -> np.ndarray:
        k, state = self._kin, self._state
        if self._sensed:  # the reported states and their tracking
            k, state = self._meas_kin, self._meas_state
        ahead = self.task.route.heading_ahead_batch(k.path_parameter, self._lookahead)
        terms = observe(
            self.task,
            VesselState(*state),
            k,
            ahead,
            tuple(self._wind),
            tuple(self._current),
            tuple(self._prev_action),
            self._alpha,
            self._hold,
            self._hold_elapsed,
            ARRAY,
        )
        # Row by row into (28, N) float32 (contiguous writes, one cast each), clipped in place,
        # then one transposing copy to Gymnasium's (N, 28).
        rows = np.empty((len(terms), self.num_envs), dtype=np.float32)
        for row, term in zip(rows, terms, strict=True):
            row[...] = term
        np.minimum(rows, self._obs_high_col, out=rows)
        np.maximum(rows, self._obs_low_col, out=rows)
        if self._observers:
            return with_estimate(rows.T, self._estimate)
        return np.ascontiguousarray(rows.T)

    def _info(self) -> dict[str, Any]:
        if self.info_level == "lean":
            return {}
        n, k = self.num_envs, self._kin
        info = step_info(
            time=self._steps * self.task.control_dt,
            phase=_PHASES[self._hold.astype(np.intp)],
            state=VesselState(*self._state),
            surge=k.surge,
            sway=k.sway,
            reference=k.reference,
            desired_surge=k.desired_surge,
            path_parameter=k.path_parameter,
            remaining=k.remaining,
            forces=self._forces,
            azimuth_angle=self._alpha,
            azimuth_command=self._alpha_cmd,
            zero=np.zeros(n),
            disturbance=dict(zip(_DISTURBANCE_KEYS, self._disturbance_rows, strict=True)),
            reward_terms=dict(self._terms),
            kpis={
                "cte_m": k.cte,
                "he_deg": np.degrees(k.he),
                **approach_kpis(self._episode_record(), 0.0, ARRAY),
                "hold_checks_passed": self._hold_checks,
                "hold_elapsed_s": self._hold_elapsed,
                "hold_check": self._hold_check,
            },
        )
        # Every vessel has every key.
        return _with_masks(info, np.ones(n, dtype=bool))

    def _episode_record(self) -> EpisodeRecord:
        """The episode counters of every vessel (views of this env's arrays)."""
        return EpisodeRecord(*(getattr(self, name) for name in _RECORD_FIELDS))

    def _add_episode(
        self, info: dict[str, Any], ended: np.ndarray, outcome: np.ndarray, moored: np.ndarray
    ) -> None:
        """The single env's ``outcome``, ``episode_kpis`` (KPIs of §5) and ``is_success``.

        ``outcome`` holds indices into ``_OUTCOMES``; ``moored`` marks the vessels that ended
        moored.
        """
        out = _OUTCOMES[np.where(ended, outcome, 0)]
        summary = episode_summary(
            self._episode_record(), out, self._steps, self._steps * self.task.control_dt, ARRAY
        )
        # Gymnasium's zero (None for the outcome) for the vessels that did not end.
        episode = {key: _blank(value, ended) for key, value in summary.items()}
        info.update(
            _with_masks(
                {"outcome": out, EPISODE_KPIS_KEY: episode, "is_success": moored & ended},
                ended.copy(),
            )
        )


def _assign_rows(kinematics: Kinematics, sub: Kinematics, idx: np.ndarray) -> None:
    """Write the kinematics ``sub`` of the vessels ``idx`` into ``kinematics``, in place."""
    for old, new in zip(kinematics, sub, strict=True):
        for part, value in zip(old, new, strict=True) if isinstance(old, tuple) else ((old, new),):
            part[idx] = value


def _copied(value: Any) -> Any:
    """A copy of an array, or of a (named) tuple of arrays."""
    if not isinstance(value, tuple):
        return value.copy()
    parts = [p.copy() for p in value]
    return value._make(parts) if hasattr(value, "_make") else tuple(parts)


def _with_masks(values: dict[str, Any], mask: np.ndarray) -> dict[str, Any]:
    """``values`` (nested) with Gymnasium's ``_key`` mask beside every key.

    One ``mask`` serves them all; it is made read-only, so no key's mask can change another's.
    """
    mask.flags.writeable = False
    out: dict[str, Any] = {}
    for key, value in values.items():
        out[key] = _with_masks(value, mask) if isinstance(value, dict) else value
        out[f"_{key}"] = mask
    return out


def _blank(values: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Values where ``mask``, the zero of the dtype (None for objects) elsewhere, as Gymnasium."""
    values = np.asarray(values)
    blank: Any = None if values.dtype == object else values.dtype.type(0)
    return np.where(mask, values, blank)


def _mask_info(info: dict[str, Any], mask: np.ndarray) -> dict[str, Any]:
    """A copy of a vector info keeping only the entries of ``mask`` (for ``final_info``)."""
    out: dict[str, Any] = {}
    for key, value in info.items():
        if key.startswith("_"):
            out[key] = value & mask
        elif isinstance(value, dict):
            out[key] = _mask_info(value, mask)
        else:
            out[key] = _blank(value, mask & info.get(f"_{key}", mask))
    return out


def _per_vessel(value: Any, n: int) -> Any:
    """``value`` (a frozen dataclass) with each float an array of ``n`` copies, nested too.

    Tuples (the strip positions: the hull's geometry, which no draw changes) and flags stay.
    """
    if value is None:
        return None
    changes: dict[str, Any] = {}
    for f in dataclasses.fields(value):
        item = getattr(value, f.name)
        if isinstance(item, float):
            changes[f.name] = np.full(n, item)
        elif dataclasses.is_dataclass(item):
            changes[f.name] = _per_vessel(item, n)
    return dataclasses.replace(value, **changes)


def _write_vessel(arrays: Any, value: Any, i: int) -> None:
    """Write the floats of ``value`` into entry ``i`` of :func:`_per_vessel`'s ``arrays``."""
    if value is None:
        return
    for f in dataclasses.fields(value):
        item = getattr(value, f.name)
        if isinstance(item, float):
            getattr(arrays, f.name)[i] = item
        elif dataclasses.is_dataclass(item):
            _write_vessel(getattr(arrays, f.name), item, i)
