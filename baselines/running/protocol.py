"""The evaluation protocol: what a run evaluates (:class:`EvalConfig`) and one episode of it.

Every command that runs episodes (evaluate, compare, sweeps, benchmarks, distillation's
collection) runs them through :func:`run_episode` on the env :meth:`EvalConfig.env_kwargs`
describes; the episode engine (:mod:`baselines.running.engine`) schedules them and the run folders
(:mod:`baselines.running.evaluate`) keep what they return.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from baselines.common.batching import Policy
from mooring_gym import StartDistribution
from mooring_gym.dynamics import station_keeping
from mooring_gym.envs.inline_mooring import InlineMooringEnv
from mooring_gym.feasibility import hold_bound
from mooring_gym.governor import SurgeProfile
from mooring_gym.info import TRAJECTORY_COLUMNS as STEP_COLUMNS
from mooring_gym.info import trajectory_row
from mooring_gym.plant import PlantModel, resolve_plant

__all__ = [
    "APPROACH_START",
    "START_CHOICES",
    "TRAJECTORY_COLUMNS",
    "WORLD_OPTIONS",
    "EvalConfig",
    "plant_model",
    "run_episode",
    "start_distribution",
    "world_kwargs",
]

ESTIMATE_COLUMNS = (
    "estimate_current_north_mps",
    "estimate_current_east_mps",
    "estimate_force_x_N",
    "estimate_force_y_N",
    "estimate_moment_N_m",
    "estimate_covariance_trace",
    "estimator_resets",
)
"""The NMPC's estimator per step (``NMPCConfig(estimator="ekf")``; empty without one)."""
TRAJECTORY_COLUMNS = (
    *STEP_COLUMNS,
    "decision_time_ms",
    "solver_status",
    "solver_iterations",
    *ESTIMATE_COLUMNS,
)
"""Columns of a trajectory file: the env's trajectory row (``mooring_gym.info.trajectory_row``),
then the policy's decision time and, for the NMPC, its solver's status and iterations."""

APPROACH_START = StartDistribution(
    along_track=200.0,
    cross_track=1.0,
    heading=math.radians(3.0),
    surge=SurgeProfile().cruise_speed,
    from_berth=True,
)
"""The arrivals alone: anywhere in the last 200 m of the route (the final leg along the quay and
the end of the turn onto it), at the governor's cruise speed over ground, ±1 m and ±3° off the
route. A start within the deceleration length L_d = 60 m is faster than the governor asks: the
states of an arrival too fast. An episode is about half the protocol's, so a run of the same
labelled states sees about twice as many disturbance draws near the berth."""
START_CHOICES = ("paper", "random", "approach")
WORLD_OPTIONS = (
    "actuators",
    "vessel",
    "plant",
    "gusts",
    "sensors",
    "randomisation",
    "start",
    "observation",
)
"""The world's options of the commands (``--actuators`` …, :func:`world_kwargs`)."""


@dataclass(frozen=True)
class EvalConfig:
    """One evaluation run.

    Attributes:
        policy: Policy spec (see ``baselines.controllers.policies``).
        scenarios: Scenario names.
        episodes: Episodes per scenario.
        seed: Base seed; episode i uses seed + i.
        actuators: Actuator preset.
        vessel: Vessel preset.
        plant: Plant preset ("paper" | "realistic") or a mapping of PlantModel fields (see
            ``mooring_gym.plant``).
        gusts: Gust preset ("none" | "standard") or a mapping of GustModel fields.
        sensors: Sensor preset ("ideal" | "rtk" | "dgps") or a mapping of SensorModel fields.
        randomisation: The plant's per-episode vessel draws ("none" | "standard" | a mapping of
            ParameterRandomisation fields), in place of the plant's own.
        start: "paper" (start on the route at w_0, at rest: runs differ only in the disturbance),
            "random" (the env's default start perturbation) or "approach" (``APPROACH_START``:
            the last 200 m at cruise speed).
        observation: The env's ``observation``: "standard" (the 28 fields) or "estimate"
            (and the EKF's).
        nmpc: NMPCConfig overrides (for ``--policy nmpc``).
    """

    policy: str = "nmpc"
    scenarios: tuple[str, ...] = ("none", "mild", "heavy")
    episodes: int = 30
    seed: int = 0
    actuators: str = "paper"
    vessel: str = "loaded"
    plant: str | dict[str, Any] = "paper"
    gusts: str | dict[str, Any] = "none"
    sensors: str | dict[str, Any] = "ideal"
    randomisation: str | dict[str, Any] = "none"
    start: str = "paper"
    observation: str = "standard"
    nmpc: dict[str, Any] = field(default_factory=dict)

    def plant_model(self) -> str | dict[str, Any] | PlantModel:
        """The env's ``plant``: :attr:`plant`, with :attr:`randomisation` unless "none"."""
        return plant_model(self.plant, self.randomisation)

    def env_kwargs(self, scenario: str) -> dict[str, Any]:
        """The kwargs of ``gymnasium.make`` for one scenario."""
        world = world_kwargs(**{name: getattr(self, name) for name in WORLD_OPTIONS})
        return {"scenario": scenario, **world}


def plant_model(
    plant: str | dict[str, Any], randomisation: str | dict[str, Any]
) -> str | dict[str, Any] | PlantModel:
    """The env's ``plant``: ``plant``, with ``randomisation`` unless "none"."""
    if randomisation == "none":
        return plant
    return resolve_plant(plant).replace(randomisation=randomisation)


def start_distribution(start: str) -> StartDistribution | None:
    """The env's ``start`` of a :data:`START_CHOICES` name (None: "random", the env's default)."""
    if start not in START_CHOICES:
        raise ValueError(f"start must be one of {list(START_CHOICES)}, got {start!r}")
    if start == "paper":
        return StartDistribution(0.0, 0.0, 0.0, 0.0)
    return APPROACH_START if start == "approach" else None


def world_kwargs(**world: Any) -> dict[str, Any]:
    """The env's options of the world options given (the names of the commands' world flags).

    ``actuators``, ``vessel``, ``plant``, ``gusts``, ``sensors`` and ``observation`` are the
    env's own;
    ``randomisation`` goes into the plant (the paper's where no plant is given) and ``start``
    names a :data:`START_CHOICES` start. Options left out (or None) are left to the env.
    """
    given = {k: v for k, v in world.items() if v is not None}
    unknown = set(given) - set(WORLD_OPTIONS)
    if unknown:
        raise ValueError(
            f"world options must be among {list(WORLD_OPTIONS)}, got {sorted(unknown)}"
        )
    own = ("actuators", "vessel", "plant", "gusts", "sensors", "observation")
    kwargs: dict[str, Any] = {k: given[k] for k in own if k in given}
    if given.get("randomisation", "none") != "none":
        kwargs["plant"] = plant_model(given.get("plant", "paper"), given["randomisation"])
    if "start" in given:
        start = start_distribution(given["start"])
        if start is not None:
            kwargs["start"] = start
    return kwargs


def _estimator_record(info: dict[str, Any]) -> dict[str, Any]:
    """The estimator's restarts in the episode (NMPC with ``estimator="ekf"`` only)."""
    return {"estimator_resets": info["estimator_resets"]} if "estimator_resets" in info else {}


def _estimate_cells(info: dict[str, Any]) -> list[Any]:
    """The :data:`ESTIMATE_COLUMNS` of a policy's ``last_info`` (blanks without an estimator)."""
    if "estimate_current" not in info:
        return [""] * len(ESTIMATE_COLUMNS)
    return [
        *info["estimate_current"],
        *info["estimate_force"],
        info["covariance_trace"],
        info["estimator_resets"],
    ]


def run_episode(env: gym.Env, policy: Policy, seed: int) -> tuple[dict[str, Any], list[list[Any]]]:
    """Run one episode; returns the episode record and its trajectory rows."""
    obs, info = env.reset(seed=seed)
    if hasattr(policy, "reset"):
        policy.reset()
    if hasattr(policy, "seed"):  # a stochastic policy: its actions follow the episode's seed
        policy.seed(seed)
    rows: list[list[Any]] = []
    times: list[float] = []
    episode_start = np.ones(1, dtype=bool)
    state = None
    while True:
        t0 = time.perf_counter()
        action, state = policy.predict(
            obs, state=state, episode_start=episode_start, deterministic=True
        )
        elapsed = (time.perf_counter() - t0) * 1e3
        episode_start = np.zeros(1, dtype=bool)
        times.append(elapsed)
        obs, reward, terminated, truncated, info = env.step(action)
        solver = getattr(policy, "last_info", {}) or {}
        rows.append(
            [
                *trajectory_row(info, reward).values(),
                elapsed,
                solver.get("solver_status", ""),
                solver.get("solver_iterations", ""),
                *_estimate_cells(solver),
            ]
        )
        if terminated or truncated:
            break
    base: InlineMooringEnv = env.unwrapped  # type: ignore[assignment]
    dist, parameters = base.disturbance, base.episode_parameters
    hold = station_keeping(
        base.task.port.berth_heading,
        dist.wind,
        dist.current,
        base.model,
        base.episode_vessel,
        base.episode_hull,
        base.world.actuators.max_azimuth_force,
        base.world.actuators.max_bow_force,
    )
    episode = dict(info["episode_kpis"])
    if episode.get("outcome") is None:  # truncated by an outer TimeLimit only
        episode["outcome"] = "time_limit"
    record = {
        "seed": seed,
        **{k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in episode.items()},
        "disturbance": dist.as_dict(),  # the episode's mean (with gusts: around which it varied)
        **({} if parameters is None else {"vessel": parameters.as_dict()}),
        "decision_time_ms": _stats(times),
        "solver_failures": int((getattr(policy, "last_info", {}) or {}).get("solver_failures", 0)),
        **_estimator_record(getattr(policy, "last_info", {}) or {}),
        # Static force balance at the berth: can the thrusters hold this wind and current at all
        # (within the power model's envelope at the current's inflow, where there is one)?
        "station_keeping": {
            "azimuth_force_N": hold.azimuth_force,
            "bow_force_N": hold.bow_force,
            "feasible": bool(hold.feasible),
        },
        # The hold bound: can eq. (21) be kept for the whole hold at all, under the episode's
        # mean disturbance (a witness replayed on the plant; mooring_gym.feasibility)?
        "hold_bound": hold_bound(
            base.task, base.world, dist, base.episode_vessel, base.episode_hull
        ).as_dict(),
    }
    return record, rows


def _stats(values: list[float]) -> dict[str, float]:
    a = np.asarray(values, dtype=float)
    return {
        "median": float(np.median(a)),
        "p95": float(np.percentile(a, 95)),
        "max": float(a.max()),
        "mean": float(a.mean()),
    }
