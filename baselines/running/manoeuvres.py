"""The standard manoeuvres of a plant and vessel: speed–power, turning, zig-zag, stopping, drift.

    python -m baselines.manoeuvres --plant realistic --out results/manoeuvres
                                   [--actuators realistic] [--vessels loaded ballast]
                                   [--overwrite] [--no-figures]

The trials of IMO MSC.137(76) (2002, *Standards for ship manoeuvrability*, with its explanatory
notes MSC/Circ.1053), run open loop on the package's dynamics (``dynamics.control_interval``
with the plant's hull terms, thrust lag and dead time, the azimuth's slew limit), the azimuth
angle playing the rudder's part:

* **speed–power**: the steady speed ahead at each command (a fraction of the azimuth force
  limit), in deep water and at the plant's depth, with the engine's brake power where the
  actuators have a power model; the top speed and its depth Froude number u/√(g h);
* **turning circle**: azimuth to 35° from a steady approach at the test speed (90 % of the speed
  at 85 % of the engine's power, MSC.137 §4.2.1; 85 % of the force limit without a power
  model); advance and transfer at 90° of heading change, tactical diameter at 180°;
* **initial turning**: the track travelled until a 10° azimuth angle has changed the heading by
  10° (MSC.137 §5.2.2);
* **zig-zag** 10°/10° and 20°/20°: first and second overshoot angles;
* **crash stop** from the test speed: full astern (the propeller reversed; the azimuth kept
  ahead), and the azimuth turned 180° at full thrust; track reach, head reach, lateral deviation
  and time until dead in the water;
* **drift**: the vessel without thrust in a beam wind (10 and 20 m/s), and the strongest beam
  current and beam wind its thrusters hold at rest (the static balance of the evaluation's
  *holdable*).

Each trial's numbers go to ``manoeuvres.json`` with the IMO criteria beside them and the
ES-TRIN stopping test's start speed, 13 km/h; with figures, one PNG per trial with a legend and
a caption.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import brentq

from baselines.common import cli
from baselines.common.files import plain, provenance, write_json
from mooring_gym.dynamics import (
    ModelCoefficients,
    VesselState,
    control_interval,
    state_derivative,
    station_keeping,
)
from mooring_gym.hydrodynamics import GRAVITY, HullForces
from mooring_gym.ops import SCALAR
from mooring_gym.plant import PlantModel, resolve_plant
from mooring_gym.task import CONTROL_DT, PLANT_DT
from mooring_gym.thrusters import (
    ActuatorLimits,
    lag_constants,
    rate_limit_azimuth,
    resolve_actuators,
)
from mooring_gym.vessel import VesselParams, resolve_vessel
from mooring_gym.wind import BLENDERMANN_CARGO_LOADED, WindCoefficients

__all__ = ["TrialWorld", "main", "run_trials"]

TURNING_ANGLE = math.radians(35.0)
"""The turning circle's helm: the largest rudder angle of MSC.137 §4.2.4, here the azimuth's."""
IMO_TRACK_REACH = 15.0
"""Stopping: track reach ≤ 15 L (MSC.137 §5.4; an Administration may allow up to 20 L)."""
IMO_ADVANCE, IMO_TACTICAL = 4.5, 5.0
"""Turning: advance ≤ 4.5 L, tactical diameter ≤ 5 L (MSC.137 §5.3.1)."""
IMO_INITIAL_TURNING = 2.5
"""Initial turning: ≤ 2.5 L of track to 10° of heading change at 10° helm (MSC.137 §5.3.2)."""
ES_TRIN_STOP_SPEED = 13.0 / 3.6
"""The ES-TRIN stopping test starts at 13 km/h relative to the water (ES-TRIN chapter 5)."""
TEST_POWER = 0.85
"""The test speed is 90 % of the speed at 85 % of the maximum engine output (MSC.137 §4.2.1)."""


def imo_overshoot_limits(length_over_speed: float) -> dict[str, float]:
    """The zig-zag criteria [deg] at L/V [s] (MSC.137 §5.3.3): 10/10 first, second; 20/20 first."""
    lv = length_over_speed
    first = 10.0 if lv < 10.0 else (20.0 if lv >= 30.0 else 5.0 + 0.5 * lv)
    second = 25.0 if lv < 10.0 else (40.0 if lv >= 30.0 else 17.5 + 0.75 * lv)
    return {
        "zigzag_10_first_deg": first,
        "zigzag_10_second_deg": second,
        "zigzag_20_first_deg": 25.0,
    }


@dataclass(frozen=True)
class TrialWorld:
    """A vessel on a plant with its thrusters, in calm water (no current), the trials' world.

    Attributes:
        vessel: The vessel.
        plant: The plant's effects.
        actuators: The thrusters.
        wind_coefficients: Of the drift trial (the default: Blendermann's loaded cargo vessel).
    """

    vessel: VesselParams
    plant: PlantModel
    actuators: ActuatorLimits
    wind_coefficients: WindCoefficients = field(default=BLENDERMANN_CARGO_LOADED)

    @cached_property
    def coeffs(self) -> ModelCoefficients:
        """The dynamics' coefficients (shallow-water factors applied)."""
        return ModelCoefficients.from_params(self.vessel, self.wind_coefficients, self.plant)

    @cached_property
    def hull(self) -> HullForces | None:
        """The plant's hull terms with the actuators' envelope."""
        return self.plant.hull_forces(self.vessel, self.actuators)

    def surge_acceleration(self, speed: float, force: float) -> float:
        """u̇_r [m/s²] straight ahead at u_r = ``speed`` under an azimuth command ``force`` [N]."""
        state = VesselState(0.0, 0.0, 0.0, speed, 0.0, 0.0)
        d = state_derivative(
            state, (force, 0.0, 0.0), (0.0, 0.0), (0.0, 0.0), self.coeffs, math, self.hull
        )
        return float(d[3])

    def steady_speed(self, force: float) -> float:
        """The steady speed ahead [m/s] under a constant azimuth command ``force`` > 0 [N]."""
        return float(brentq(lambda u: self.surge_acceleration(u, force), 1e-4, 60.0, xtol=1e-10))

    def hull_thrust(self, force: float, speed: float) -> float:
        """The thrust the hull feels [N] for a command at a speed ahead (the envelope's cap)."""
        if self.hull is None or self.hull.propeller is None:
            return force
        return float(self.hull.propeller.limit(force, speed))

    def brake_power(self, force: float, speed: float) -> float | None:
        """The engine's brake power [W] giving the hull thrust of ``force`` at ``speed``."""
        power = self.actuators.power
        if power is None:
            return None
        return power.required(self.hull_thrust(force, speed), speed).power

    def simulate(
        self,
        speed: float,
        helm: Callable[[float, float], tuple[float, float]],
        duration: float,
        wind: tuple[float, float] = (0.0, 0.0),
    ) -> dict[str, np.ndarray]:
        """An open-loop run from a steady approach at ``speed`` [m/s], heading north.

        ``helm(t, heading_change)`` gives the commanded (F_T [N], α [rad]) each control step;
        the azimuth slews at its rate limit, the thrusts follow the plant's lag and dead time.
        Returns the time series t, x, y, ψ, u_r, v_r, r, α [s, m, m, rad, m/s, m/s, rad/s, rad].
        """
        plant, act = self.plant, self.actuators
        approach = self.approach_force(speed)
        state = VesselState(0.0, 0.0, 0.0, speed, 0.0, 0.0)
        thrust = (approach, 0.0)  # the lag at its steady state
        lag = (
            lag_constants(plant.thrust_time_constant, PLANT_DT)
            if plant.thrust_time_constant > 0.0
            else None
        )
        pending = [(approach, 0.0, 0.0)] * plant.dead_time_steps
        alpha = 0.0
        substeps = round(CONTROL_DT / PLANT_DT)
        rows = []
        for k in range(math.ceil(duration / CONTROL_DT) + 1):
            t = k * CONTROL_DT
            rows.append((t, *state, alpha))
            force, alpha_cmd = helm(t, state.psi)
            acting = (force, 0.0, alpha_cmd)
            if pending:
                pending.append(acting)
                acting = pending.pop(0)
            alpha = rate_limit_azimuth(alpha, acting[2], act.max_azimuth_rate * CONTROL_DT, SCALAR)
            state, f_t, f_b = control_interval(
                state,
                (acting[0], acting[1], alpha),
                thrust,
                wind,
                (0.0, 0.0),
                self.coeffs,
                PLANT_DT,
                math,
                substeps,
                self.hull,
                lag,
            )
            thrust = (f_t, f_b)
        columns = np.array(rows)
        names = ("t", "x", "y", "psi", "u_r", "v_r", "r", "alpha")
        return {name: columns[:, i] for i, name in enumerate(names)}

    def approach_force(self, speed: float) -> float:
        """The azimuth command [N] that holds ``speed`` [m/s] straight ahead."""
        top = self.actuators.max_azimuth_force
        if speed <= 0.0:
            return 0.0
        if self.surge_acceleration(speed, top) <= 0.0:  # the top speed itself (within rounding)
            return top
        return float(brentq(lambda f: self.surge_acceleration(speed, f), 0.0, top, xtol=1e-6))

    def test_speed(self) -> float:
        """MSC.137's test speed: 90 % of the speed at 85 % of the engine's power [m/s].

        Without a power model, 90 % of the speed at 85 % of the force limit.
        """
        top = self.actuators.max_azimuth_force
        if self.actuators.power is None:
            return 0.9 * self.steady_speed(TEST_POWER * top)
        rated = self.actuators.power.engine.rated_power

        def excess(fraction: float) -> float:
            force = fraction * top
            power = self.brake_power(force, self.steady_speed(force))
            assert power is not None
            return power - TEST_POWER * rated

        full = self.brake_power(top, self.steady_speed(top))
        assert full is not None
        if full <= TEST_POWER * rated:  # the propeller never loads the engine to 85 %
            return 0.9 * self.steady_speed(top)
        fraction = brentq(excess, 1e-3, 1.0, xtol=1e-8)
        return 0.9 * self.steady_speed(fraction * top)


def speed_power(world: TrialWorld, fractions: np.ndarray) -> dict[str, Any]:
    """The steady speeds and brake powers at azimuth commands of ``fractions`` of the limit."""
    top = world.actuators.max_azimuth_force
    rows: list[dict[str, Any]] = []
    speed = math.nan
    for f in fractions:
        force = float(f) * top
        speed = world.steady_speed(force)
        power = world.brake_power(force, speed)
        rows.append(
            {
                "command": float(f),
                "speed_m_s": speed,
                "hull_thrust_kN": world.hull_thrust(force, speed) / 1e3,
                "brake_power_kW": None if power is None else power / 1e3,
            }
        )
    depth = world.plant.water_depth
    top_speed = speed  # the last command's: the full one
    return {
        "water_depth_m": depth,
        "points": rows,
        "top_speed_m_s": top_speed,
        "top_speed_km_h": 3.6 * top_speed,
        "depth_froude_number": None if depth is None else top_speed / math.sqrt(GRAVITY * depth),
    }


def _at_heading(run: dict[str, np.ndarray], change: float) -> float:
    """The time [s] at which |ψ − ψ₀| first reaches ``change`` [rad] (NaN if never)."""
    psi = np.abs(run["psi"])
    hit = np.flatnonzero(psi >= change)
    if not hit.size:
        return math.nan
    k = int(hit[0])
    if k == 0:
        return float(run["t"][0])
    return float(np.interp(change, psi[k - 1 : k + 1], run["t"][k - 1 : k + 1]))


def _interp(run: dict[str, np.ndarray], key: str, t: float) -> float:
    return math.nan if math.isnan(t) else float(np.interp(t, run["t"], run[key]))


def turning_circle(world: TrialWorld, speed: float) -> dict[str, Any]:
    """Azimuth to 35° (a starboard turn: α < 0 with the thruster aft) held for 400° of turn."""
    force = world.approach_force(speed)
    length = world.vessel.lpp
    run = world.simulate(speed, lambda t, psi: (force, -TURNING_ANGLE), 1500.0)
    t90, t180 = _at_heading(run, math.pi / 2.0), _at_heading(run, math.pi)
    advance, transfer = _interp(run, "x", t90), _interp(run, "y", t90)
    tactical = _interp(run, "y", t180)
    t360 = _at_heading(run, 2.0 * math.pi)
    # The steady diameter: the lateral extent of the last full turn.
    last = run["t"] >= (t360 if not math.isnan(t360) else run["t"][-1])
    steady = float(np.ptp(run["y"][last])) if last.sum() > 10 else math.nan
    speed_end = float(math.hypot(run["u_r"][-1], run["v_r"][-1]))
    return {
        "approach_speed_m_s": speed,
        "helm_deg": -math.degrees(TURNING_ANGLE),
        "advance_m": advance,
        "transfer_m": transfer,
        "tactical_diameter_m": tactical,
        "steady_diameter_m": steady,
        "advance_L": advance / length,
        "tactical_diameter_L": tactical / length,
        "time_to_90_s": t90,
        "time_to_180_s": t180,
        "steady_speed_m_s": speed_end,
        "speed_loss": 1.0 - speed_end / speed,
        "run": run,
    }


def initial_turning(world: TrialWorld, speed: float) -> dict[str, Any]:
    """Track [m] (and in L) until 10° of helm has turned the heading 10° (MSC.137 §5.3.2)."""
    force = world.approach_force(speed)
    ten = math.radians(10.0)
    run = world.simulate(speed, lambda t, psi: (force, -ten), 300.0)
    t10 = _at_heading(run, ten)
    track = _path_length(run, t10)
    return {"track_m": track, "track_L": track / world.vessel.lpp, "time_s": t10}


def _path_length(run: dict[str, np.ndarray], until: float) -> float:
    if math.isnan(until):
        return math.nan
    keep = run["t"] <= until
    x, y = run["x"][keep], run["y"][keep]
    xe, ye = _interp(run, "x", until), _interp(run, "y", until)
    x, y = np.append(x, xe), np.append(y, ye)
    return float(np.sum(np.hypot(np.diff(x), np.diff(y))))


def zigzag(world: TrialWorld, speed: float, angle_deg: float) -> dict[str, Any]:
    """The δ/δ zig-zag: helm δ to starboard, reversed each time the heading passes ±δ."""
    force = world.approach_force(speed)
    delta = math.radians(angle_deg)
    side = [1.0]  # +1: helm to starboard (α = −δ)
    reversals: list[float] = []

    def helm(t: float, psi: float) -> tuple[float, float]:
        if side[0] > 0 and psi >= delta:
            side[0] = -1.0
            reversals.append(t)
        elif side[0] < 0 and psi <= -delta:
            side[0] = 1.0
            reversals.append(t)
        return force, -side[0] * delta

    run = world.simulate(speed, helm, 600.0)
    psi, t = run["psi"], run["t"]
    overshoots = []
    for k, start in enumerate(reversals[:3]):
        end = reversals[k + 1] if k + 1 < len(reversals) else t[-1]
        swing = psi[(t >= start) & (t <= end)]
        sign = 1.0 if k % 2 == 0 else -1.0  # the first reversal follows a starboard swing
        overshoots.append(math.degrees(float(np.max(sign * swing))) - angle_deg)
    return {
        "angle_deg": angle_deg,
        "first_overshoot_deg": overshoots[0] if overshoots else math.nan,
        "second_overshoot_deg": overshoots[1] if len(overshoots) > 1 else math.nan,
        "time_to_first_reversal_s": reversals[0] if reversals else math.nan,
        "run": run,
    }


def crash_stop(world: TrialWorld, speed: float, mode: str) -> dict[str, Any]:
    """Full astern from ``speed``: ``"reverse"`` the propeller, or ``"azimuth"`` turned 180°.

    Ends when the vessel is dead in the water: its surge through the water has come to zero
    (interpolated between control steps); track reach is the path length to there.
    """
    top = world.actuators.max_azimuth_force

    def helm(t: float, psi: float) -> tuple[float, float]:
        return (-top, 0.0) if mode == "reverse" else (top, math.pi)

    run = world.simulate(speed, helm, 900.0)
    u = run["u_r"]
    stopped = np.flatnonzero(u <= 0.0)
    t_stop = math.nan
    if stopped.size:
        k = int(stopped[0])
        t_stop = float(np.interp(0.0, [-u[k - 1], -u[k]], run["t"][k - 1 : k + 1]))
    track = _path_length(run, t_stop)
    length = world.vessel.lpp
    return {
        "mode": mode,
        "approach_speed_m_s": speed,
        "track_reach_m": track,
        "track_reach_L": track / length,
        "head_reach_m": _interp(run, "x", t_stop),
        "lateral_deviation_m": _interp(run, "y", t_stop),
        "time_to_stop_s": t_stop,
        "run": run,
    }


def drift(world: TrialWorld, wind_speed: float) -> dict[str, Any]:
    """The vessel at rest, no thrust, in a beam wind from port (blowing east) of ``wind_speed``."""
    run = world.simulate(0.0, lambda t, psi: (0.0, 0.0), 900.0, wind=(0.0, wind_speed))
    tail = run["t"] >= run["t"][-1] - 60.0
    # The wind's yaw moment turns the vessel while it drifts: the speed, not its sway part.
    return {
        "wind_speed_m_s": wind_speed,
        "drift_speed_m_s": float(np.mean(np.hypot(run["u_r"][tail], run["v_r"][tail]))),
        "sway_speed_m_s": float(np.mean(run["v_r"][tail])),
        "yaw_rate_deg_s": math.degrees(float(np.mean(run["r"][tail]))),
        "heading_change_deg": math.degrees(float(run["psi"][-1])),
        "lateral_drift_m": float(run["y"][-1]),
    }


def trials_at(world: TrialWorld) -> dict[str, Any]:
    """The trials of one water depth: test speed, turning, zig-zag, stopping, drift."""
    speed = world.test_speed()
    length = world.vessel.lpp
    top = world.steady_speed(world.actuators.max_azimuth_force)
    es_trin = crash_stop(world, min(ES_TRIN_STOP_SPEED, top), "reverse")
    return {
        "water_depth_m": world.plant.water_depth,
        "test_speed_m_s": speed,
        "length_over_speed_s": length / speed,
        "turning_circle": turning_circle(world, speed),
        "initial_turning": initial_turning(world, speed),
        "zigzag_10": zigzag(world, speed, 10.0),
        "zigzag_20": zigzag(world, speed, 20.0),
        "crash_stop": {m: crash_stop(world, speed, m) for m in ("reverse", "azimuth")},
        "es_trin_stop": {k: v for k, v in es_trin.items() if k != "run"},
        "drift": [drift(world, w) for w in (10.0, 20.0)],
        "holding": holding_limits(world),
        "imo_criteria": imo_criteria(length / speed),
    }


def imo_criteria(length_over_speed: float) -> dict[str, float]:
    """MSC.137(76)'s criteria, in ship lengths and degrees, at L/V [s]."""
    return {
        "advance_L": IMO_ADVANCE,
        "tactical_diameter_L": IMO_TACTICAL,
        "initial_turning_L": IMO_INITIAL_TURNING,
        "track_reach_L": IMO_TRACK_REACH,
        **imo_overshoot_limits(length_over_speed),
    }


def holding_limits(world: TrialWorld) -> dict[str, float]:
    """The strongest beam current (calm air) and beam wind (still water) held at rest [m/s].

    The static balance of :func:`~mooring_gym.dynamics.station_keeping` (the thrusters within
    their limits, the envelope at the current's inflow, the bow thruster's loss), bisected.
    """

    def holds(current: float, wind: float) -> bool:
        return station_keeping(
            0.0, (0.0, wind), (0.0, current), world.coeffs, world.vessel, world.hull,
            world.actuators.max_azimuth_force, world.actuators.max_bow_force,
        ).feasible  # fmt: skip

    def largest(test: Callable[[float], bool], top: float) -> float:
        if test(top):
            return top
        low, high = 0.0, top
        for _ in range(40):
            mid = 0.5 * (low + high)
            low, high = (mid, high) if test(mid) else (low, mid)
        return low

    return {
        "beam_current_m_s": largest(lambda c: holds(c, 0.0), 5.0),
        "beam_wind_m_s": largest(lambda w: holds(0.0, w), 60.0),
    }


def run_trials(world: TrialWorld) -> dict[str, Any]:
    """Every trial in deep water (MSC.137's condition) and at the plant's depth, if it has one.

    The runs (time series) are under ``"run"`` keys.
    """
    fractions = np.linspace(0.1, 1.0, 10)
    deep_plant = world.plant.replace(water_depth=None, shallow_water_resistance=False)
    deep = TrialWorld(world.vessel, deep_plant, world.actuators, world.wind_coefficients)
    curves = {"deep": speed_power(deep, fractions)}
    trials = {"deep": trials_at(deep)}
    if world.plant.water_depth is not None:
        curves["port"] = speed_power(world, fractions)
        trials["port"] = trials_at(world)
    return {
        "vessel": world.vessel.name,
        "plant": world.plant.name,
        "actuators": world.actuators.name,
        "length_m": world.vessel.lpp,
        "speed_power": curves,
        "trials": trials,
    }


def _without_runs(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _without_runs(v) for k, v in value.items() if k != "run"}
    if isinstance(value, list):
        return [_without_runs(v) for v in value]
    return value


def plot_trials(results: dict[str, dict[str, Any]], out: Path) -> list[Path]:
    """One PNG per trial over the vessels of ``results`` (each with a legend and a caption)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = ("turning_circle", "zigzag_10", "zigzag_20", "crash_stop")
    runs = {key: _trial_runs(results, key) for key in keys}
    return [
        _speed_power_figure(plt, results, out),
        _turning_figure(plt, runs["turning_circle"], out),
        _zigzag_figure(plt, runs, out),
        _crash_stop_figure(plt, runs["crash_stop"], out),
    ]


def _trial_runs(results: dict[str, dict[str, Any]], key: str) -> list[tuple[str, dict[str, Any]]]:
    """(label, trial ``key``) of each vessel and depth."""
    found = []
    for name in results:
        for where, trials in results[name]["trials"].items():
            depth = "deep" if where == "deep" else f"h = {trials['water_depth_m']:g} m"
            found.append((f"{name}, {depth}", trials[key]))
    return found


def _speed_power_figure(plt: Any, results: dict[str, dict[str, Any]], out: Path) -> Path:
    """The speed–power curves of each vessel, deep and at the plant's depth."""
    from baselines.running.plots import caption, save_figure

    names = list(results)
    plant = results[names[0]]["plant"]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for name in names:
        for where, curve in results[name]["speed_power"].items():
            pts = curve["points"]
            power = [p["brake_power_kW"] for p in pts]
            xs = power if power[0] is not None else [p["hull_thrust_kN"] for p in pts]
            style = "-" if where == "deep" else "--"
            depth = "deep water" if where == "deep" else f"h = {curve['water_depth_m']:g} m"
            ax.plot(
                [p["speed_m_s"] for p in pts], xs, style, marker="o", ms=3, label=f"{name}, {depth}"
            )
    ax.set_xlabel("speed through the water [m/s]")
    has_power = results[names[0]]["speed_power"]["deep"]["points"][0]["brake_power_kW"] is not None
    ax.set_ylabel("brake power [kW]" if has_power else "thrust on the hull [kN]")
    ax.grid(alpha=0.3)
    ax.legend()
    caption(
        fig,
        f"Speed–power, plant '{plant}': steady speed at each azimuth command "
        "(10 %–100 % of its limit), deep water and the plant's depth.",
    )
    return save_figure(fig, out / "speed_power.png")


def _turning_figure(plt: Any, runs: list[tuple[str, dict[str, Any]]], out: Path) -> Path:
    """The turning circles' tracks."""
    from baselines.running.plots import caption, save_figure

    fig, ax = plt.subplots(figsize=(6.5, 6.5))
    for label, trial in runs:
        run = trial["run"]
        ax.plot(
            run["y"],
            run["x"],
            label=f"{label}: tactical diameter {trial['tactical_diameter_L']:.2f} L",
        )
    ax.set_aspect("equal")
    ax.set_xlabel("transfer (east) [m]")
    ax.set_ylabel("advance (north) [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    caption(
        fig, "Turning circle: azimuth to 35° from the test speed (MSC.137 §4.2); the CoG's track."
    )
    return save_figure(fig, out / "turning_circle.png")


def _zigzag_figure(plt: Any, runs: dict[str, list[tuple[str, dict[str, Any]]]], out: Path) -> Path:
    """The 10°/10° and 20°/20° zig-zags' headings."""
    from baselines.running.plots import caption, save_figure

    fig, axes = plt.subplots(2, 1, figsize=(7.5, 7), sharex=True)
    for ax, key in zip(axes, ("zigzag_10", "zigzag_20"), strict=True):
        for label, trial in runs[key]:
            run = trial["run"]
            ax.plot(
                run["t"],
                np.degrees(run["psi"]),
                label=f"{label}: overshoots "
                f"{trial['first_overshoot_deg']:.1f}° / {trial['second_overshoot_deg']:.1f}°",
            )
        ax.set_ylabel("heading change [deg]")
        ax.set_title(f"{trial['angle_deg']:g}°/{trial['angle_deg']:g}° zig-zag", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[-1].set_xlabel("time [s]")
    axes[-1].set_xlim(0, 400)
    caption(fig, "Zig-zag: heading from the test speed, the helm reversed at ±δ (MSC.137 §4.2).")
    return save_figure(fig, out / "zigzag.png")


def _crash_stop_figure(plt: Any, runs: list[tuple[str, dict[str, Any]]], out: Path) -> Path:
    """The crash stops' surge speed over time, both ways of stopping."""
    from baselines.running.plots import caption, save_figure

    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for label, stops in runs:
        for mode, trial in stops.items():
            run = trial["run"]
            keep = run["t"] <= trial["time_to_stop_s"] + 20.0
            ax.plot(
                run["t"][keep],
                run["u_r"][keep],
                label=f"{label}, {mode}: track reach "
                f"{trial['track_reach_L']:.2f} L in {trial['time_to_stop_s']:.0f} s",
            )
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("surge speed u_r [m/s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    caption(
        fig,
        "Crash stop from the test speed: propeller reversed (full astern) or "
        "azimuth turned 180° at full thrust.",
    )
    return save_figure(fig, out / "crash_stop.png")


PROG = "python -m baselines.manoeuvres"


@cli.command(PROG)
def main(argv: list[str] | None = None) -> dict[str, Any]:
    """The command line: the trials of each vessel, JSON and figures into ``--out``."""
    prog = PROG
    parser = cli.parser(prog, "mooring-gym-manoeuvres", __doc__.splitlines()[0])
    parser.add_argument("--plant", default="realistic", help="a plant preset (paper, realistic)")
    parser.add_argument(
        "--actuators", default="realistic", help="an actuator preset (paper, realistic)"
    )
    parser.add_argument(
        "--vessels", nargs="+", default=["loaded", "ballast"], help="vessel presets"
    )
    parser.add_argument("--out", type=Path, required=True, help="folder for the results")
    parser.add_argument("--overwrite", action="store_true", help="replace a run in --out")
    parser.add_argument("--no-figures", action="store_true")
    args = parser.parse_args(argv)

    def plan() -> tuple[list[TrialWorld], str]:
        try:
            plant = resolve_plant(args.plant)
            actuators = resolve_actuators(args.actuators)
            vessels = [resolve_vessel(v) for v in dict.fromkeys(args.vessels)]
            for v in vessels:
                plant.fit_vessel(v)
        except ValueError as exc:
            raise cli.UsageError(str(exc)) from None
        if not args.no_figures:
            cli.require_extra("matplotlib", "the figures", "pass --no-figures")
        mode = cli.prepare_out(args.out, overwrite=args.overwrite)
        return [TrialWorld(v, plant, actuators) for v in vessels], mode

    worlds, mode = cli.run(prog, plan)
    with cli.writing(args.out, mode, overwrite=args.overwrite):
        results = {}
        for world in worlds:
            print(f"{prog}: trials of the {world.vessel.name} vessel", file=sys.stderr, flush=True)
            results[world.vessel.name] = run_trials(world)
        summary = {
            "command": " ".join(["python -m baselines.manoeuvres", *(argv or sys.argv[1:])]),
            "provenance": provenance(),
            "vessels": _without_runs(results),
        }
        write_json(args.out / "manoeuvres.json", plain(summary))
        if not args.no_figures:
            plot_trials(results, args.out)
    print(f"wrote {args.out}/manoeuvres.json", file=sys.stderr)
    return summary


if __name__ == "__main__":
    main()
