"""The hold bound: can the thrusters keep an episode's vessel moored at all (eq. 21 for 60 s)?

A ceiling for every controller's mooring success, per episode. The static balance
(:func:`~mooring_gym.dynamics.station_keeping`) asks whether the thrusters can hold the vessel
at rest at the berth pose; it is neither necessary nor sufficient for the task's criterion: a
vessel that cannot stand still may drift through the bollards' reach slowly enough to pass the
60 s hold (an episode moored although its berth pose was unholdable was measured), and one that
can may still fail at the heading the hooks need. The hold bound asks the criterion itself,
as the least violation t [m] of eq. (21) over a hold that starts with an arrival:

    min   t  (+ a small cost that keeps the witness central and its inputs calm)
    over  x_0 … x_K, F_0 … F_K, u_0 … u_{K−1}, t ≥ 0      (K = the hold's checks, 75 at 0.8 s)
    s.t.  x_{k+1}, F_{k+1} = the plant's control interval (x_k, F_k, u_k; wind, current)
          ‖p_0 − p_berth‖ ≤ d_arrival − m,  ‖v_0 over ground‖ ≤ 0.9 u_arrival  (an arrival)
          ‖A_k − A_bollard‖², ‖B_k − B_bollard‖² ≤ (r_reach − m)² + 2 r_reach t,
          offset(A_k), offset(B_k) ≥ s_safety + m − t,  offset(hull corners) ≥ m − t
                                                                            (k = 1 … K)
          |F_T| ≤ F_T,max and within 98 % of the propeller's envelope, |F_B| ≤ F_B,max,
          |α_k − α_{k−1}| ≤ α̇_max T_s

on the episode's plant (its vessel draw, hull terms, thrust lag) under the episode's mean wind
and current, with the arrival's heading, yaw rate, thrusts and azimuth angle free (what the
approach may have prepared), offsets measured from the quay's line (at most the distance to
its segment, so clearing them clears the quay) and a margin m of 5 cm. The dead time only
delays the commands, so with free pending commands it does not change what the hold can do.
The NLP integrates one RK4 step per 0.8 s interval; whatever it finds is *replayed* on the
env's own control interval (the plant's substeps and its envelope clamp) and checked with the
env's own eq. (21) and quay-contact tests at every check, so a witness is the plant's.

It is solved in two steps. Where the static balance holds the vessel at rest at the berth pose,
that equilibrium is replayed first (status "static": no NLP). Otherwise IPOPT solves the NLP
from the berth heading (and ±5° where a start does not converge or its witness fails the
replay): t = 0 with a passing replay is a witness, t > 0 the least violation found.

What it proves and what it does not:

- ``holdable`` true is a proof by witness: the replayed inputs keep the episode's vessel within
  eq. (21) for the whole hold under its mean disturbance, from an arrival state. It assumes
  the approach delivers that state, and with gusts the wind and current vary around that mean,
  so the real hold may be harder (or, in a lull, easier).
- ``holdable`` false is the local solver's finding, with its violation t: strong evidence, not
  a proof of impossibility (the NLP is not convex). An episode a controller moors although the
  bound calls it unholdable is such a counterexample; the reports count them.
- The bound does not cover the approach (reaching the berth through the route's bends): the
  reference controller's runs are the witness there.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

import casadi
import numpy as np

from mooring_gym.berth import hook_positions, hull_outline, mooring_success, quay_contact
from mooring_gym.dynamics import (
    ModelCoefficients,
    VesselState,
    control_interval,
    station_keeping,
    velocity_over_ground,
)
from mooring_gym.ops import to_body, wrap_angle
from mooring_gym.propulsion import axial_inflow
from mooring_gym.thrusters import lag_constants

if TYPE_CHECKING:
    from mooring_gym.disturbances import Disturbance
    from mooring_gym.hydrodynamics import HullForces
    from mooring_gym.task import Task
    from mooring_gym.vessel import VesselParams
    from mooring_gym.world import World

__all__ = ["HOLD_MARGIN", "HoldBound", "HoldProblem", "hold_bound"]

HOLD_MARGIN = 0.05
"""m [m]: the witness keeps this much inside every limit of eq. (21) and off the quay, so that
its replay on the plant (which the solve's tolerances and the envelope's clamp move slightly)
passes the env's own tests."""
FORCE_UNIT = 1.0e5
"""Scale of the force variables [N] (as the NMPC's)."""
START_HEADINGS = (0.0, math.radians(5.0), math.radians(-5.0))
"""Offsets from the berth heading of the solver's starting points [rad]: the next one is tried
where a start does not converge or its witness fails the replay."""
MAX_ITER = 200
"""IPOPT's iteration limit per start (converged starts took 40–190 on the realistic plant)."""
MAX_VIOLATION = 50.0
"""Upper bound of the slack t [m]."""
START_VIOLATION = 5.0
"""The slack's starting value [m]. (The starting point, at rest at the berth pose, meets eq. (21)
with t = 0 but not the dynamics; a t inside its bounds lets the interior point start there.)"""
WITNESS_TOLERANCE = 1e-6
"""t [m] below which a solution is a witness (then replayed)."""


class HoldBound(NamedTuple):
    """The hold bound of one episode (:func:`hold_bound`).

    Attributes:
        holdable: A witness was found and its replay on the plant passes the hold.
        status: "static" (the static balance holds the vessel at rest at the berth pose,
            replayed on the plant), "witness" (the NLP's solution, replayed), or why not:
            "violates eq. (21)" (the least violation found is t > 0), the solver's status, or
            "replay failed at check k" (the solve's witness did not survive the plant's step).
        violation_m: The least t found [m]: 0 for a witness; how far beyond eq. (21)'s limits
            the best hold found goes (NaN if no start converged).
        heading_deg: The witness's heading at the hold's start [deg] (NaN without one).
        drift_m: How far the witness's CoG moves over the hold [m] (NaN without one): 0 for
            a vessel held at rest, more where it passes the hold drifting.
        static_feasible: The static balance at the berth pose (``station_keeping``).
        solve_time_s: Wall time of the solves and the replay [s].
    """

    holdable: bool
    status: str
    violation_m: float
    heading_deg: float
    drift_m: float
    static_feasible: bool
    solve_time_s: float

    def as_dict(self) -> dict[str, Any]:
        """The record's form: JSON values (NaN as None)."""
        out = self._asdict()
        for key in ("violation_m", "heading_deg", "drift_m"):
            if math.isnan(out[key]):
                out[key] = None
        return out


@dataclass(frozen=True)
class _Layout:
    """Where each variable sits in the decision vector: the stages, then the slack t."""

    nx: int  # state per stage: 6, + 2 actual thrusts with a lag
    checks: int

    @property
    def stage(self) -> int:
        return self.nx + 3

    def state(self, k: int) -> slice:
        return slice(k * self.stage, k * self.stage + self.nx)

    def inputs(self, k: int) -> slice:
        return slice(k * self.stage + self.nx, (k + 1) * self.stage)

    @property
    def slack(self) -> int:
        return self.checks * self.stage + self.nx

    @property
    def size(self) -> int:
        return self.slack + 1


class HoldProblem:
    """The hold's feasibility problem for one task, world and episode vessel (see the module).

    Built once per vessel and hull (the wind constants and the disturbance are parameters), so a
    run of episodes without vessel draws builds it once.
    """

    def __init__(
        self, task: Task, world: World, vessel: VesselParams, hull: HullForces | None
    ) -> None:
        self.task, self.world, self.vessel, self.hull = task, world, vessel, hull
        plant = world.plant
        self.lag = (
            None
            if plant.thrust_time_constant <= 0.0
            else lag_constants(plant.thrust_time_constant, task.control_dt)
        )
        self.layout = _Layout(6 + (2 if self.lag else 0), task.hold_checks_needed)
        self.envelope = None if hull is None else hull.propeller
        # The prediction's hull has no clamp (no gradient beyond it); constraints hold the
        # thrust within the envelope instead, and the replay clamps as the plant does.
        self.model_hull = None if hull is None else dataclasses.replace(hull, propeller=None)
        self.base = ModelCoefficients.from_params(vessel, world.wind_coefficients, plant)
        self._solver: Any = None  # built at the first episode the static balance cannot hold

    @property
    def solver(self) -> Any:
        """The NLP's IPOPT solver (built on first use: a few seconds on the realistic plant)."""
        if self._solver is None:
            self._build()
        return self._solver

    def _interval(self, x: Any, f: Any, u: Any, p: Any) -> tuple[Any, Any]:
        """One control interval on symbols: (state, actual thrusts) at its end."""
        coeffs = dataclasses.replace(self.base, q_x=p[4], q_y=p[5], q_n=p[6])
        inputs = (u[0] * FORCE_UNIT, u[1] * FORCE_UNIT, u[2])
        thrust = (f[0] * FORCE_UNIT, f[1] * FORCE_UNIT) if self.lag else (0.0, 0.0)
        nxt, f_t, f_b = control_interval(
            VesselState(*(x[i] for i in range(6))),
            inputs,
            thrust,
            (p[0], p[1]),
            (p[2], p[3]),
            coeffs,
            self.task.control_dt,  # one RK4 step per interval: the replay is the truth
            casadi,
            1,
            self.model_hull,
            self.lag,
        )
        return casadi.vertcat(*nxt), casadi.vertcat(f_t / FORCE_UNIT, f_b / FORCE_UNIT)

    def _build(self) -> None:
        task, lim, lay = self.task, self.world.actuators, self.layout
        crit, port = task.criterion, task.port
        w = casadi.SX.sym("w", lay.size)
        p = casadi.SX.sym("p", 7)  # wind (2), current (2), q_x, q_y, q_n
        z = casadi.SX.sym("z", lay.nx)
        v = casadi.SX.sym("v", 3)
        nxt, f_next = self._interval(z[:6], z[6:] if self.lag else None, v, p)
        stage = casadi.Function(
            "stage", [z, v, p], [casadi.vertcat(nxt, f_next) if self.lag else nxt]
        )
        g: list[Any] = []
        lbg: list[float] = []
        ubg: list[float] = []
        cost: Any = 0
        margin = HOLD_MARGIN
        quay = port.quay
        x0 = w[lay.state(0)]
        bx, by = port.berth
        g.append((x0[0] - bx) ** 2 + (x0[1] - by) ** 2)
        lbg.append(-math.inf)
        ubg.append((crit.arrival_distance - margin) ** 2)
        u_g, v_g = velocity_over_ground(x0[2], x0[3], x0[4], (p[2], p[3]), casadi)
        g.append(u_g**2 + v_g**2)
        lbg.append(-math.inf)
        ubg.append((crit.arrival_speed * 0.9) ** 2)
        max_turn = lim.max_azimuth_rate * task.control_dt * (1.0 - 1e-6)
        reach = (crit.reach - margin) ** 2
        t = w[lay.slack]  # the largest violation of eq. (21) over the hold [m]
        for k in range(lay.checks):
            xk, uk = w[lay.state(k)], w[lay.inputs(k)]
            g.append(w[lay.state(k + 1)] - stage(xk, uk, p))
            lbg += [0.0] * lay.nx
            ubg += [0.0] * lay.nx
            if k:
                g.append(uk[2] - w[lay.inputs(k - 1)][2])
                lbg.append(-max_turn)
                ubg.append(max_turn)
            if self.envelope is not None:
                inflow = axial_inflow(
                    xk[3], xk[4], xk[5], casadi.cos(uk[2]), casadi.sin(uk[2]), self.vessel.l_azimuth
                )
                ahead, astern = self.envelope.smooth_bounds(inflow, casadi.sqrt)
                g += [uk[0] - 0.98 * ahead / FORCE_UNIT, -0.98 * astern / FORCE_UNIT - uk[0]]
                lbg += [-math.inf, -math.inf]
                ubg += [0.0, 0.0]
            x1 = w[lay.state(k + 1)]
            (ax, ay), (sx, sy) = hook_positions(x1[0], x1[1], x1[2], crit, casadi)
            ra = (ax - port.bollard_bow[0]) ** 2 + (ay - port.bollard_bow[1]) ** 2
            rb = (sx - port.bollard_stern[0]) ** 2 + (sy - port.bollard_stern[1]) ** 2
            # ‖A − A_bollard‖² ≤ (r − m)² + 2 r t: t metres beyond the reach, to first order.
            g += [ra - 2.0 * crit.reach * t, rb - 2.0 * crit.reach * t]
            lbg += [-math.inf, -math.inf]
            ubg += [reach, reach]
            # The offset from the quay's line: at most the distance to the segment, so a
            # witness with both offsets clear also clears the segment.
            offsets = [quay.coordinates(ax, ay)[1] + t, quay.coordinates(sx, sy)[1] + t]
            g += offsets
            lbg += [crit.safety_distance + margin] * 2
            ubg += [math.inf] * 2
            corners = hull_outline(x1[0], x1[1], x1[2], task.loa, task.beam, casadi)
            g += [quay.coordinates(cx, cy)[1] + t for cx, cy in corners]
            lbg += [margin] * len(corners)
            ubg += [math.inf] * len(corners)
            # Beside t, a small cost keeps the witness central and its inputs calm.
            cost += 1e-3 * ((ra + rb) / crit.reach**2 + casadi.sumsqr(uk[:2]))
            if k:
                cost += 1e-2 * casadi.sumsqr(uk - w[lay.inputs(k - 1)])
        low = np.full(lay.size, -np.inf)
        high = np.full(lay.size, np.inf)
        f_max = (lim.max_azimuth_force / FORCE_UNIT, lim.max_bow_force / FORCE_UNIT)
        for k in range(lay.checks + 1):
            if self.lag:
                s = lay.state(k)
                low[s.start + 6 : s.stop] = (-f_max[0], -f_max[1])
                high[s.start + 6 : s.stop] = f_max
            if k < lay.checks:
                i = lay.inputs(k)
                low[i] = (-f_max[0], -f_max[1], -np.inf)
                high[i] = (f_max[0], f_max[1], np.inf)
        cost += 10.0 * t
        low[lay.slack], high[lay.slack] = 0.0, MAX_VIOLATION
        self.bounds = (low, high, np.array(lbg), np.array(ubg))
        opts: dict[str, Any] = {
            "expand": True,
            "print_time": False,
            "error_on_fail": False,
            "ipopt": {
                "print_level": 0,
                "sb": "yes",
                "max_iter": MAX_ITER,
                "tol": 1e-7,
                "mu_strategy": "adaptive",
            },
        }
        nlp = {"x": w, "p": p, "f": cost, "g": casadi.vertcat(*g)}
        self._solver = casadi.nlpsol("hold", "ipopt", nlp, opts)

    # ------------------------------------------------------------------ solve
    def solve(self, disturbance: Disturbance) -> HoldBound:
        """The bound under an episode's mean wind and current (see the module docstring)."""
        t0 = time.perf_counter()
        q = ModelCoefficients.wind_constants(self.vessel, *_coefficients(disturbance))
        p = np.array([*disturbance.wind, *disturbance.current, *q])
        psi_b = self.task.port.berth_heading
        static = self._static(psi_b, disturbance)
        lay = self.layout
        if static.feasible:
            # Held at rest at the berth pose by the static thrusts: replayed, this is a witness
            # without a solve (the equilibrium of the plant, where its inputs are the thrusts).
            w = self._guess(psi_b, disturbance)
            if self._replay(w, disturbance) is None:
                return self._witness(w, "static", static.feasible, t0)
        best, status = math.nan, "no start"
        for offset in START_HEADINGS:
            sol = self.solver(
                x0=self._guess(psi_b + offset, disturbance),
                p=p,
                lbx=self.bounds[0],
                ubx=self.bounds[1],
                lbg=self.bounds[2],
                ubg=self.bounds[3],
            )
            stats = self.solver.stats()
            if not stats.get("success", False):
                status = str(stats.get("return_status", "unknown"))
                continue
            w = np.array(sol["x"]).ravel()
            violation = max(float(w[lay.slack]), 0.0)
            if violation > WITNESS_TOLERANCE:
                # Converged starts agree on t to a few centimetres (measured on the realistic
                # plant's heavy episodes), so one converged violation ends the search.
                best, status = violation, "violates eq. (21)"
                break
            failed = self._replay(w, disturbance)
            if failed is not None:
                status = f"replay failed at check {failed}"
                continue
            return self._witness(w, "witness", static.feasible, t0)
        return HoldBound(
            False,
            status,
            best,
            math.nan,
            math.nan,
            static.feasible,
            time.perf_counter() - t0,
        )

    def _witness(self, w: np.ndarray, status: str, static: bool, t0: float) -> HoldBound:
        lay = self.layout
        start, end = w[lay.state(0)], w[lay.state(lay.checks)]
        return HoldBound(
            True,
            status,
            0.0,
            math.degrees(wrap_angle(start[2])),
            math.hypot(end[0] - start[0], end[1] - start[1]),
            static,
            time.perf_counter() - t0,
        )

    def _static(self, heading: float, d: Disturbance) -> Any:
        lim = self.world.actuators
        coeffs = ModelCoefficients.from_params(self.vessel, d.coefficients, self.world.plant)
        return station_keeping(
            heading, d.wind, d.current, coeffs, self.vessel, self.hull,
            lim.max_azimuth_force, lim.max_bow_force,
        )  # fmt: skip

    def _guess(self, heading: float, d: Disturbance) -> np.ndarray:
        """At rest over ground at the berth with ``heading``, the static thrusts (clipped)."""
        lay, lim = self.layout, self.world.actuators
        c, s = math.cos(heading), math.sin(heading)
        cx, cy = to_body(c, s, *d.current)
        tau = self._static(heading, d)
        f_t = min(tau.azimuth_force, lim.max_azimuth_force)
        # The balance is of effective thrusts; the tunnel thruster's command is larger by its
        # loss in the current (what it gives of a full command, ``bow_available``).
        loss = tau.bow_available / lim.max_bow_force if lim.max_bow_force > 0.0 else 1.0
        wanted = tau.bow_force / loss if loss > 0.0 else tau.bow_force
        f_b = max(-lim.max_bow_force, min(lim.max_bow_force, wanted))
        x = [*self.task.port.berth, heading, -cx, -cy, 0.0]
        if self.lag:
            x += [f_t / FORCE_UNIT, f_b / FORCE_UNIT]
        w = np.zeros(lay.size)
        for k in range(lay.checks + 1):
            w[lay.state(k)] = x
            if k < lay.checks:
                w[lay.inputs(k)] = (f_t / FORCE_UNIT, f_b / FORCE_UNIT, tau.azimuth_angle)
        w[lay.slack] = START_VIOLATION
        return w

    def _replay(self, w: np.ndarray, d: Disturbance) -> int | None:
        """The witness's inputs on the env's control interval: the first failed check or None.

        The plant's own functions (the hull with its envelope clamp, the lag), then eq. (21) and
        the quay-contact test as the env runs them.
        """
        lay, task = self.layout, self.task
        coeffs = ModelCoefficients.from_params(self.vessel, d.coefficients, self.world.plant)
        plant = self.world.plant
        lag = None if self.lag is None else lag_constants(plant.thrust_time_constant, task.plant_dt)
        x0 = w[lay.state(0)]
        state = VesselState(*(float(v) for v in x0[:6]))
        thrust = (x0[6] * FORCE_UNIT, x0[7] * FORCE_UNIT) if self.lag else (0.0, 0.0)
        for k in range(lay.checks):
            f_t, f_b, alpha = w[lay.inputs(k)]
            state, *rest = control_interval(
                state,
                (float(f_t) * FORCE_UNIT, float(f_b) * FORCE_UNIT, float(alpha)),
                thrust,
                d.wind,
                d.current,
                coeffs,
                task.plant_dt,
                math,
                task.substeps,
                self.hull,
                lag,
            )
            thrust = (float(rest[0]), float(rest[1]))
            ok, _ = mooring_success(task.port, task.criterion, state.x, state.y, state.psi)
            outline = hull_outline(state.x, state.y, state.psi, task.loa, task.beam)
            if not ok or quay_contact(task.port, outline):
                return k + 1
        return None


def _coefficients(d: Disturbance) -> tuple[float, float, float]:
    c = d.coefficients
    return c.c_x, c.c_y, c.c_n


_PROBLEMS: dict[tuple[int, int, VesselParams, HullForces | None], HoldProblem] = {}


def hold_bound(
    task: Task,
    world: World,
    disturbance: Disturbance,
    vessel: VesselParams,
    hull: HullForces | None,
) -> HoldBound:
    """The hold bound of an episode: its task, world, mean disturbance and vessel.

    ``vessel`` and ``hull`` are the episode's (``env.unwrapped.episode_vessel`` and
    ``episode_hull``: the world's, or the draw of ``plant.randomisation``). The problem is built
    once per task, world and vessel in a process, where the first episode needs it (a few
    seconds on the realistic plant), and kept.
    """
    key = (id(task), id(world), vessel, hull)
    problem = _PROBLEMS.get(key)
    if problem is None or problem.task is not task or problem.world is not world:
        if len(_PROBLEMS) >= 8:
            _PROBLEMS.pop(next(iter(_PROBLEMS)))
        problem = _PROBLEMS[key] = HoldProblem(task, world, vessel, hull)
    return problem.solve(disturbance)
