"""An extended Kalman filter of the vessel's state, the current and a lumped disturbance force.

What a real vessel has instead of the env's oracle: GNSS position, a dual-antenna heading and a
gyro's yaw rate (the reported state of the env's ``sensors``), the thrust it commanded, and
optionally an anemometer. It cannot measure the current under its hull, nor the forces its
model leaves out. The filter's state is

    ξ = [x, y, ψ, u_r, v_r, r,  v_cN, v_cE,  d_X, d_Y, d_N]

the vessel state of ``mooring_gym.dynamics`` (water-relative velocities), the current in the
earth frame [m/s] and a body force and moment [N, N, N·m] that lumps the wind (without an
anemometer) and whatever the model misses; both as random walks (Fossen 2021, §13.3: the
bias states of an observer). The prediction is the package's ``control_interval`` on CasADi
symbols, the same function the NMPC's stage model and the envs step with, and its Jacobian
comes from CasADi (no second copy of the model); the filter runs once per control interval.

Measurements: y = [x, y, ψ, r] with the sensors' σ (floored, so that ideal sensors keep the
covariance well conditioned). Two properties of the sensors are modelled, as a navigator knows
them from the receiver's data sheet:

- A position error correlated in time (``SensorModel.position_time_constant`` τ > 0, DGPS):
  ξ gains its two components b_N, b_E as first-order Gauss–Markov states, the same process the
  env draws (``gauss_markov_step``), and y = [x + b_N, y + b_E, ψ, r] with the floor's σ as
  the white part: the shaping filter of coloured measurement noise (Brown & Hwang 2012, §8.6).
  Treated as white, a minute-long drift reads as a current, and its innovations fail the
  divergence test (traced: 39 restarts in 360 steps on the paper plant with DGPS, current
  estimates off by up to 21 m/s).
- A delay of d control steps (``SensorModel.delay_steps``): the filter runs on the measurement's
  time, k − d, with the inputs that acted then, and predicts the estimate it reports over the
  d intervals since with the inputs that acted over them (filtering the delayed state, then
  predicting to now: Alexander 1991, "State estimation for distributed systems with sensing
  delay", SPIE 1470). The first d steps of an episode report its first state again; they
  bring no correction.

Divergence: the normalised innovation squared (NIS) of each update is compared with the
χ²(4) 99.9 % quantile; ``divergence_steps`` in a row above it, or a non-finite estimate, count as
a divergence: the filter restarts from the measurement (``resets``), the episode goes on.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import casadi
import numpy as np
from scipy.stats import chi2

from mooring_gym.dynamics import ModelCoefficients, VesselState, control_interval
from mooring_gym.observation import estimate_terms
from mooring_gym.ops import wrap_angle
from mooring_gym.random_processes import gauss_markov_step
from mooring_gym.thrusters import lag_constants
from mooring_gym.validation import as_count, require_numbers

if TYPE_CHECKING:
    from mooring_gym.world import World

# An env's ``measurement()`` (``mooring_gym.envs.inline_mooring.Measurement``, which imports
# this module: named here by its fields only).
Measurement = Any

__all__ = ["DisturbanceEKF", "Estimate", "EstimateObserver", "EstimatorConfig", "feed"]

NX = 11
"""Length of ξ without a sensor bias: vessel state (6), current (2), lumped force and moment (3)."""
NB = 2
"""Length of the position error (b_N, b_E) ξ gains where the sensors' error is correlated."""
NY = 4
"""Measured: x, y, ψ, r."""

MIN_SIGMAS = (0.01, math.radians(0.05), math.radians(0.01))
"""Floors of the measurement σ (position [m], heading [rad], yaw rate [rad/s]) [A]: a filter
with zero measurement noise would have a singular innovation covariance."""


@dataclass(frozen=True)
class EstimatorConfig:
    """The filter's noise model (random-walk intensities per √s) and its divergence test.

    Attributes:
        position_walk: Process noise on x, y [m/√s] (model error of the kinematics) [A].
        heading_walk: On ψ [rad/√s] [A].
        speed_walk: On u_r, v_r [m/s/√s] [A: the model's force error over its mass].
        yaw_rate_walk: On r [rad/s/√s] [A].
        current_walk: On the current [m/s/√s] [A: 0.005, about 0.3 m/s in an hour].
        force_walk: On d_X, d_Y [N/√s] [A: 1 kN, a gust's change on the hull within seconds].
        moment_walk: On d_N [N·m/√s] [A: the force walk times a quarter of L].
        initial_current_sigma: Prior σ of each current component [m/s] [A: the heavy scenario's
            2 m/s].
        initial_force_sigma: Prior σ of d_X, d_Y [N] [A: the heavy wind's beam force, 20 kN].
        initial_moment_sigma: Prior σ of d_N [N·m] [A].
        initial_speed_sigma: Prior σ of u_r, v_r [m/s] [A: unknown, as the current].
        divergence_steps: Consecutive updates with NIS above the χ²(4) 99.9 % quantile that count
            as a divergence.
    """

    position_walk: float = 0.01
    heading_walk: float = math.radians(0.05)
    speed_walk: float = 0.01
    yaw_rate_walk: float = math.radians(0.01)
    current_walk: float = 0.005
    force_walk: float = 1.0e3
    moment_walk: float = 1.35e4
    initial_current_sigma: float = 2.0
    initial_force_sigma: float = 2.0e4
    initial_moment_sigma: float = 2.7e5
    initial_speed_sigma: float = 2.0
    divergence_steps: int = 5

    def __post_init__(self) -> None:
        names = [f.name for f in dataclasses.fields(self) if f.name != "divergence_steps"]
        require_numbers("EstimatorConfig", self, names)
        k = as_count("EstimatorConfig.divergence_steps", self.divergence_steps, 1, 10**6)
        object.__setattr__(self, "divergence_steps", k)


@dataclass(frozen=True)
class Estimate:
    """One update's result.

    Attributes:
        state: x̂ [x, y, ψ, u_r, v_r, r].
        current: v̂_c (north, east) [m/s].
        force: d̂ (X, Y, N) [N, N, N·m].
        covariance_trace: tr P of the vessel-state block (position, heading, speeds; SI units).
        nis: The update's normalised innovation squared (dof 4).
        diverged: Whether this update detected a divergence (and restarted the filter).
    """

    state: tuple[float, ...]
    current: tuple[float, float]
    force: tuple[float, float, float]
    covariance_trace: float
    nis: float
    diverged: bool


class DisturbanceEKF:
    """The filter for one env, predicting with the NMPC's model (see the module docstring).

    Args:
        env: The task and world it filters for: an InlineMooring env (single or batched), or
            anything with their ``task`` and ``world`` (its vessel, thrusters, sensors and wind
            coefficients).
        plant: The prediction model's plant (``PlantModel``), or None for the paper's model.
        anemometer: Whether the measured wind enters the model (else the wind is in d).
        config: Noise model and divergence test.
        substeps: RK4 steps per control interval (the NMPC's ``stage_substeps``).
    """

    def __init__(
        self,
        env: Any,
        plant: Any = None,
        anemometer: bool = True,
        config: EstimatorConfig | None = None,
        substeps: int = 1,
    ) -> None:
        self.task, self.world = env.task, env.world
        self.config = cfg = EstimatorConfig() if config is None else config
        self.anemometer = anemometer
        self._dt = env.task.control_dt
        self._lag = plant is not None and plant.thrust_time_constant > 0.0
        sensors = self.world.sensors
        sigmas = (
            max(sensors.position_sigma, MIN_SIGMAS[0]),
            max(math.radians(sensors.heading_sigma), MIN_SIGMAS[1]),
            max(math.radians(sensors.yaw_rate_sigma), MIN_SIGMAS[2]),
        )
        tau = sensors.position_time_constant
        self._delay = sensors.delay_steps
        self._bias = gauss_markov_step(sensors.position_sigma, tau, self._dt) if tau > 0 else None
        self._nx = NX + (NB if self._bias is not None else 0)
        # With the error's coloured part in ξ, the measurement's own σ is the floor's white part.
        white = MIN_SIGMAS[0] if self._bias is not None else sigmas[0]
        self._r = np.diag([white**2, white**2, sigmas[1] ** 2, sigmas[2] ** 2])
        walks = [
            cfg.position_walk,
            cfg.position_walk,
            cfg.heading_walk,
            cfg.speed_walk,
            cfg.speed_walk,
            cfg.yaw_rate_walk,
            cfg.current_walk,
            cfg.current_walk,
            cfg.force_walk,
            cfg.force_walk,
            cfg.moment_walk,
        ]
        q = list(np.square(walks) * self._dt)
        if self._bias is not None:
            q += [self._bias[1] ** 2] * NB  # the Gauss–Markov step's driving noise
        self._q = np.diag(q)
        self._h = np.zeros((NY, self._nx))
        self._h[0, 0] = self._h[1, 1] = self._h[2, 2] = self._h[3, 5] = 1.0
        if self._bias is not None:
            self._h[0, NX] = self._h[1, NX + 1] = 1.0
        self._nis_limit = float(chi2.ppf(0.999, NY))
        self._step = self._transition(self.world, plant, substeps)
        self._unstarted()

    def _transition(self, world: World, plant: Any, substeps: int) -> casadi.Function:
        """ξ⁺ = f(ξ, u, thrust, wind, q) and ∂ξ⁺/∂ξ, from the package's control_interval."""
        xi = casadi.SX.sym("xi", self._nx)
        u = casadi.SX.sym("u", 3)  # the command acting over the interval (F_T, F_B, α)
        thrust = casadi.SX.sym("thrust", 2)  # the actual thrusts at its start (a lag's state)
        wind = casadi.SX.sym("wind", 2)
        q = casadi.SX.sym("q", 3)
        vessel = world.vessel
        base = ModelCoefficients.from_params(vessel, world.wind_coefficients, plant)
        coeffs = dataclasses.replace(base, q_x=q[0], q_y=q[1], q_n=q[2])  # type: ignore[arg-type]
        h = self._dt / substeps
        hull = None if plant is None else plant.hull_forces(vessel, world.actuators)
        lag = lag_constants(plant.thrust_time_constant, h) if self._lag else None
        state = VesselState(*(xi[i] for i in range(6)))
        current = (xi[6], xi[7])
        extra = (xi[8], xi[9], xi[10])
        nxt, _, _ = control_interval(
            state,
            (u[0], u[1], u[2]),
            (thrust[0], thrust[1]),
            (wind[0], wind[1]),
            current,
            coeffs,
            h,
            casadi,
            substeps,
            hull,
            lag,
            extra,
        )
        held = [xi[6:NX]]  # the random walks
        if self._bias is not None:
            held.append(self._bias[0] * xi[NX:])
        out = casadi.vertcat(*nxt, *held)
        return casadi.Function(
            "ekf_step", [xi, u, thrust, wind, q], [out, casadi.jacobian(out, xi)]
        )

    @property
    def covariance(self) -> np.ndarray:
        """P (11 × 11, or 13 × 13 with the position error) at the measurement's time."""
        return self._p.copy()

    @property
    def estimate(self) -> np.ndarray:
        """ξ̂ (11, or 13 with the position error) at the measurement's time (k − d)."""
        return self._xi.copy()

    def fresh(self) -> DisturbanceEKF:
        """Another filter on the same model and noise, with its own (unstarted) estimate."""
        other = copy.copy(self)
        other._unstarted()  # noqa: SLF001  (a copy of this filter)
        return other

    def _unstarted(self) -> None:
        self.resets = 0
        self._xi = np.zeros(self._nx)
        self._p = np.eye(self._nx)
        self._above = 0
        # The inputs of the intervals since the measurement's time (at most d of them).
        self._since: deque[tuple[Any, ...]] = deque()

    def reset(self, measured: Any) -> None:
        """Start from a reported state [x, y, ψ, u_r, v_r, r]: pose measured, the rest prior.

        With the position error in ξ: b̂ = 0 ± σ and x̂ = y − b̂, so x̂ and b̂ start correlated
        (−σ²). The inputs since the measurement's time are kept (a restart within an episode).
        """
        cfg = self.config
        self._xi = np.zeros(self._nx)
        self._xi[:3] = measured[:3]
        self._xi[5] = measured[5]
        r = self._r
        prior = [
            r[0, 0],
            r[1, 1],
            r[2, 2],
            cfg.initial_speed_sigma**2,
            cfg.initial_speed_sigma**2,
            r[3, 3],
            cfg.initial_current_sigma**2,
            cfg.initial_current_sigma**2,
            cfg.initial_force_sigma**2,
            cfg.initial_force_sigma**2,
            cfg.initial_moment_sigma**2,
        ]
        if self._bias is not None:
            var = self.world.sensors.position_sigma**2
            prior += [var] * NB
        self._p = np.diag(prior)
        if self._bias is not None:
            for i in range(NB):
                self._p[i, i] += var
                self._p[i, NX + i] = self._p[NX + i, i] = -var
        self._above = 0

    def update(
        self,
        measured: Any,
        acting: tuple[float, float, float],
        thrust: tuple[float, float],
        wind: tuple[float, float],
        q: tuple[float, float, float],
        predict: bool = True,
    ) -> Estimate:
        """Predict over the last interval with the input that acted, then correct with ``measured``.

        With a delay of d steps the interval predicted over and corrected at is the one d steps
        back, and the returned estimate is predicted over the d intervals since.

        Args:
            measured: The reported state [x, y, ψ, u_r, v_r, r] at the interval's end (x, y, ψ
                and r are used).
            acting: (F_T [N], F_B [N], α [rad]) that acted over the interval.
            thrust: The actual thrusts at the interval's start (the lag's state) [N].
            wind: The anemometer's wind (north, east) [m/s] (ignored without one).
            q: The wind constants q_x, q_y, q_n of eq. (4).
            predict: False: correct only (the first measurement of an episode).
        """
        if predict:
            w = wind if self.anemometer else (0.0, 0.0)
            self._since.append((acting, thrust, w, q))
            if len(self._since) <= self._delay:  # still the episode's first state: nothing new
                return self._result(0.0, False)
            xi_pred, p_pred = self._predicted(self._xi, self._p, self._since.popleft())
        else:
            self._since.clear()
            xi_pred, p_pred = self._xi, self._p
        y = np.array([measured[0], measured[1], measured[2], measured[5]])
        innovation = y - self._h @ xi_pred
        innovation[2] = wrap_angle(float(innovation[2]))
        s = self._h @ p_pred @ self._h.T + self._r
        s_inv = np.linalg.inv(s)
        gain = p_pred @ self._h.T @ s_inv
        xi = xi_pred + gain @ innovation
        xi[2] = xi_pred[2] + wrap_angle(float(xi[2] - xi_pred[2]))
        joseph = np.eye(self._nx) - gain @ self._h
        p = joseph @ p_pred @ joseph.T + gain @ self._r @ gain.T  # Joseph form: stays symmetric
        nis = float(innovation @ s_inv @ innovation)
        self._above = self._above + 1 if nis > self._nis_limit else 0
        diverged = (
            self._above >= self.config.divergence_steps
            or not np.all(np.isfinite(xi))
            or not np.all(np.isfinite(p))
        )
        if diverged:
            self.resets += 1
            self.reset(measured)
        else:
            self._xi, self._p = xi, 0.5 * (p + p.T)
        return self._result(nis, diverged)

    def _predicted(
        self, xi: np.ndarray, p: np.ndarray, interval: tuple[Any, ...]
    ) -> tuple[np.ndarray, np.ndarray]:
        """ξ and P predicted over one interval (its acting input, thrusts, wind, q)."""
        xi_next, jac = self._step(xi, *interval)
        f = np.asarray(jac)
        return np.asarray(xi_next).ravel(), f @ p @ f.T + self._q

    def force_estimate(self, xi: np.ndarray) -> None:
        """Overwrite ξ̂ (to test the divergence detection); P is kept."""
        self._xi = np.asarray(xi, dtype=float).copy()

    def _result(self, nis: float, diverged: bool) -> Estimate:
        """The estimate now: ξ̂ at the measurement's time predicted over the intervals since."""
        xi, p = self._xi, self._p
        for interval in self._since:
            xi, p = self._predicted(xi, p, interval)
        return Estimate(
            state=tuple(float(v) for v in xi[:6]),
            current=(float(xi[6]), float(xi[7])),
            force=(float(xi[8]), float(xi[9]), float(xi[10])),
            covariance_trace=float(np.trace(p[:6, :6])),
            nis=nis,
            diverged=diverged,
        )


def feed(
    ekf: DisturbanceEKF,
    previous: Measurement | None,
    measurement: Measurement,
    q: tuple[float, float, float],
) -> Estimate:
    """One update of ``ekf`` from an env's consecutive measurements (``env.measurement()``).

    ``previous`` None: a new episode, the filter restarts from ``measurement``. Else the input
    that acted over the interval between them: the oldest pending command of ``previous`` with
    a dead time, else the command last applied, with the actual azimuth angle; the thrust lag
    starts from ``previous``'s actual thrusts. The anemometer's wind is the measurement's.
    """
    m = measurement
    if previous is None:
        ekf.resets = 0
        ekf.reset(m.state)
        acting = (0.0, 0.0, m.applied_input[2])
        return ekf.update(m.state, acting, m.thrust, m.disturbance.wind, q, predict=False)
    forces = previous.pending[0][:2] if previous.pending else m.applied_input[:2]
    acting = (forces[0], forces[1], m.applied_input[2])
    return ekf.update(m.state, acting, previous.thrust, m.disturbance.wind, q)


class EstimateObserver:
    """The env's ``observation="estimate"``: the EKF on one vessel's sensor stream.

    The filter of the realistic NMPC preset (``prediction_model="plant"``, anemometer on,
    one RK4 step per interval, the nominal wind constants), fed by :func:`feed` from the env's
    :meth:`measurement` after every reset and step, so the estimate an agent sees is the one the
    NMPC would decide on at that step.

    Args:
        env: The env (anything with ``task`` and ``world``, as :class:`DisturbanceEKF`).
    """

    def __init__(self, env: Any) -> None:
        world = env.world
        self.ekf = DisturbanceEKF(env, world.plant)
        nominal = ModelCoefficients.from_params(world.vessel, world.wind_coefficients)
        self._q = (nominal.q_x, nominal.q_y, nominal.q_n)
        self._scales = (world.actuators.max_azimuth_force, env.task.loa)
        self._previous: Measurement | None = None
        self.estimate: Estimate | None = None

    def fresh(self) -> EstimateObserver:
        """Another observer on the same compiled model, with its own filter and stream."""
        other = copy.copy(self)
        other.ekf = self.ekf.fresh()
        other._previous, other.estimate = None, None  # noqa: SLF001  (a copy of this one)
        return other

    def observe(self, measurement: Measurement, start: bool) -> list[float]:
        """The estimate's observation fields after ``measurement`` (``start``: a new episode)."""
        previous = None if start else self._previous
        self.estimate = feed(self.ekf, previous, measurement, self._q)
        self._previous = measurement
        return estimate_terms(self.estimate, measurement.state, *self._scales)
