"""The one definition of the vessel dynamics (eqs. 1–6) and its RK4 discretisation.

State x = [x, y, ψ, u_r, v_r, r]: CoG position north and east [m], heading [rad] (eq. 1's η), and
the velocity *relative to the water* in the body frame, ν_r = [u_r, v_r, r] [m/s, m/s, rad/s]
(eq. 3).
Input u = [F_T, F_B, α] [N, N, rad]. Disturbance: wind velocity v_a and current velocity v_c in the
earth frame (the velocities the air and the water move with) [m/s], constant within a step.

We integrate ν_r, the paper's eq. (2), and the kinematics over ground η̇ = R(ψ) ν_r + v_c, which
is eq. (1) with the current added back (ν = ν_r + R(ψ)ᵀ v_c, eq. 3). Taken literally, η̇ = R(ψ) ν_r
would let the current have no effect on the position. With a constant, irrotational current this
relative-velocity form is exact for a model without Coriolis terms.

Everything is written with arithmetic operators and ``ops.sin/cos/sqrt`` only, with the 3×3
products expanded by hand, so that the same function runs on Python floats (``math``), on NumPy
arrays of a batch (``numpy``) and on CasADi symbols (``casadi``) for the NMPC.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from types import ModuleType
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from mooring_gym.ops import to_body
from mooring_gym.thrusters import allocate_thrust, thrust_forces, thrust_lag
from mooring_gym.vessel import VesselParams
from mooring_gym.wind import WindCoefficients, wind_load

if TYPE_CHECKING:
    from mooring_gym.hydrodynamics import HullForces
    from mooring_gym.plant import PlantModel

__all__ = [
    "DRIFT_RATIOS",
    "ModelCoefficients",
    "StationKeeping",
    "SteadyTurn",
    "VesselState",
    "available_thrusts",
    "control_interval",
    "require_stable_integration",
    "rk4_step",
    "state_derivative",
    "station_keeping",
    "station_keeping_force",
    "steady_turn",
    "thruster_share",
    "velocity_over_ground",
]


class VesselState(NamedTuple):
    """The plant state x of eqs. (1)–(3), one field order for every module (floats or arrays).

    Attributes:
        x: CoG position north [m].
        y: CoG position east [m].
        psi: Heading ψ [rad], unwrapped.
        u_r: Surge velocity relative to the water [m/s].
        v_r: Sway velocity relative to the water [m/s].
        r: Yaw rate [rad/s].
    """

    x: Any
    y: Any
    psi: Any
    u_r: Any
    v_r: Any
    r: Any


@dataclass(frozen=True, slots=True)
class ModelCoefficients:
    """The flat numbers the dynamics need, derived once from a vessel and its wind coefficients.

    Attributes:
        minv11, minv22, minv23, minv32, minv33: Non-zero entries of M⁻¹ [1/kg, 1/(kg·m), 1/(kg·m²)].
        d11, d22, d23, d32, d33: Entries of D_L [N·s/m, N·s, N·m·s].
        l_azimuth, l_bow: Thruster positions from the CoG [m].
        q_x, q_y, q_n: Wind constants ½ρ c_x A_x [kg/m], ½ρ c_y A_y [kg/m], ½ρ c_n A_y L_OA [kg].
    """

    minv11: float
    minv22: float
    minv23: float
    minv32: float
    minv33: float
    d11: float
    d22: float
    d23: float
    d32: float
    d33: float
    l_azimuth: float
    l_bow: float
    q_x: float
    q_y: float
    q_n: float

    @classmethod
    def from_params(
        cls, vessel: VesselParams, wind: WindCoefficients, plant: PlantModel | None = None
    ) -> ModelCoefficients:
        """Derive the coefficients of ``vessel`` with the wind coefficients ``wind``.

        A ``plant`` in shallow water multiplies D_L's sway/yaw entries by its factors
        (``PlantModel.shallow_water``); deep water and ``None`` leave them as the vessel's.
        """
        q_x, q_y, q_n = cls.wind_constants(vessel, wind.c_x, wind.c_y, wind.c_n)
        if plant is not None and plant.water_depth is not None:
            vessel = _in_shallow_water(vessel, plant)
        minv = vessel.mass_matrix_inv
        return cls(
            minv11=float(minv[0, 0]),
            minv22=float(minv[1, 1]),
            minv23=float(minv[1, 2]),
            minv32=float(minv[2, 1]),
            minv33=float(minv[2, 2]),
            d11=vessel.d11,
            d22=vessel.d22,
            d23=vessel.d23,
            d32=vessel.d32,
            d33=vessel.d33,
            l_azimuth=vessel.l_azimuth,
            l_bow=vessel.l_bow,
            q_x=q_x,
            q_y=q_y,
            q_n=q_n,
        )

    @staticmethod
    def wind_constants(vessel: VesselParams, c_x: Any, c_y: Any, c_n: Any) -> tuple[Any, Any, Any]:
        """(q_x, q_y, q_n) of eq. (4) for wind coefficients (floats, or arrays of vessels)."""
        half_rho = 0.5 * vessel.rho_air
        return (
            half_rho * c_x * vessel.area_frontal,
            half_rho * c_y * vessel.area_lateral,
            half_rho * c_n * vessel.area_lateral * vessel.loa,
        )


@functools.lru_cache(maxsize=16)
def _in_shallow_water(vessel: VesselParams, plant: PlantModel) -> VesselParams:
    """``vessel`` with D_L's sway/yaw entries times the plant's shallow-water factors.

    Once per vessel and plant: the episodes' draws rebuild the coefficients at every reset.
    """
    f_yv, f_nr, f_nv, f_yr = plant.shallow_water(vessel)
    return vessel.replace(
        d22=vessel.d22 * f_yv,
        d23=vessel.d23 * f_yr,
        d32=vessel.d32 * f_nv,
        d33=vessel.d33 * f_nr,
    )


def state_derivative(
    state: Any,
    inputs: Any,
    wind: Any,
    current: Any,
    coeffs: ModelCoefficients,
    ops: ModuleType = math,
    hull: HullForces | None = None,
) -> tuple[Any, Any, Any, Any, Any, Any]:
    """ẋ = f(x, u, v_a, v_c) of eqs. (1)–(6).

    Args:
        state: [x, y, ψ, u_r, v_r, r] (see the module docstring).
        inputs: [F_T, F_B, α] [N, N, rad].
        wind: Wind velocity v_a in the earth frame [north, east] [m/s].
        current: Current velocity v_c in the earth frame [north, east] [m/s].
        coeffs: Model coefficients.
        ops: ``math``, ``numpy`` or ``casadi``; elements may be scalars, arrays or symbols.
        hull: The plant's nonlinear hull and thruster terms (``PlantModel.hull_forces``), or
            None for the paper's linear damping.
    """
    tau = _thrust(inputs, coeffs, ops, hull)
    air = (wind[0] - current[0], wind[1] - current[1])
    return _derivative(state, tau, air, current, coeffs, ops, hull)


def _thrust(inputs: Any, coeffs: ModelCoefficients, ops: ModuleType, hull: Any) -> Any:
    """τ of the inputs (paper), or (F_T, cos α, sin α, F_B), which the hull terms turn into τ."""
    if hull is None:
        return thrust_forces(inputs[0], inputs[1], inputs[2], coeffs.l_azimuth, coeffs.l_bow, ops)
    return inputs[0], ops.cos(inputs[2]), ops.sin(inputs[2]), inputs[1]


def _derivative(
    state: Any,
    tau: Any,
    air: Any,
    current: Any,
    coeffs: ModelCoefficients,
    ops: ModuleType,
    hull: HullForces | None = None,
    extra: Any = None,
) -> tuple[Any, Any, Any, Any, Any, Any]:
    """:func:`state_derivative` with τ = [τ_u, τ_v, τ_r] and ``air`` = v_a − v_c already formed.

    Both are constant over a step: the thrust [N, N, N·m] and the air's velocity relative to the
    water in the earth frame [m/s]. With ``hull``, ``tau`` holds (F_T, cos α, sin α, F_B)
    instead, and the hull terms replace D_L ν_r (with the Coriolis terms if the plant has them).
    ``extra`` is a body force and moment (X, Y, N) [N, N, N·m] added to eq. (2): an estimator's
    lumped disturbance (the envs never pass one).
    """
    _, _, psi, u_r, v_r, r = state
    c = ops.cos(psi)
    s = ops.sin(psi)
    # The two rotations are ops.to_earth and ops.to_body written out: this function runs eight
    # times a step, and the two calls would cost the single env 6 % of its step.
    # eq. (1) with eq. (3): η̇ = R(ψ) ν_r + v_c.
    x_dot = c * u_r - s * v_r
    y_dot = s * u_r + c * v_r
    # eq. (5): relative wind R(ψ)ᵀ (v_a − v_n) with v_n = R(ψ) ν_r + v_c.
    air_n, air_e = air
    w_x = c * air_n + s * air_e - u_r
    w_y = -s * air_n + c * air_e - v_r
    x_wind, y_wind, n_wind = wind_load(w_x, w_y, coeffs.q_x, coeffs.q_y, coeffs.q_n, ops)
    if hull is None:
        # eq. (2): ν̇_r = M⁻¹ (τ + τ_wind − D_L ν_r), surge decoupled from sway-yaw.
        f_u = tau[0] + x_wind - coeffs.d11 * u_r
        f_v = tau[1] + y_wind - coeffs.d22 * v_r - coeffs.d23 * r
        f_r = tau[2] + n_wind - coeffs.d32 * v_r - coeffs.d33 * r
    else:
        # eq. (2) with the plant's hull forces in place of −D_L ν_r.
        t_u, t_v, t_r = hull.thrust(tau, u_r, v_r, r, coeffs.l_azimuth, coeffs.l_bow)
        h_u, h_v, h_r = hull.damping(u_r, v_r, r, coeffs, ops)
        f_u = t_u + x_wind + h_u
        f_v = t_v + y_wind + h_v
        f_r = t_r + n_wind + h_r
    if extra is not None:
        f_u, f_v, f_r = f_u + extra[0], f_v + extra[1], f_r + extra[2]
    return (
        x_dot + current[0],
        y_dot + current[1],
        r,
        coeffs.minv11 * f_u,
        coeffs.minv22 * f_v + coeffs.minv23 * f_r,
        coeffs.minv32 * f_v + coeffs.minv33 * f_r,
    )


def rk4_step(
    state: Any,
    inputs: Any,
    wind: Any,
    current: Any,
    coeffs: ModelCoefficients,
    dt: float,
    ops: ModuleType = math,
    steps: int = 1,
    hull: HullForces | None = None,
    extra: Any = None,
) -> VesselState:
    """``steps`` classical Runge–Kutta steps of ``dt`` [s] of :func:`state_derivative`.

    The inputs and the disturbance are held over all of them, so the thrust and v_a − v_c are
    formed once. ``extra``: a body force (X, Y, N) held over the steps (see :func:`_derivative`).
    """
    tau = _thrust(inputs, coeffs, ops, hull)
    air = (wind[0] - current[0], wind[1] - current[1])
    for _ in range(steps):
        state = _rk4(state, tau, air, current, coeffs, dt, ops, hull, extra)
    return VesselState(*state)


def control_interval(
    state: Any,
    inputs: Any,
    thrust: Any,
    wind: Any,
    current: Any,
    coeffs: ModelCoefficients,
    dt: float,
    ops: ModuleType = math,
    steps: int = 1,
    hull: HullForces | None = None,
    lag: tuple[float, float] | None = None,
    extra: Any = None,
) -> tuple[VesselState, Any, Any]:
    """One control interval of ``steps`` plant steps: (state, F_T, F_B) at its end.

    Without ``lag`` the commanded thrusts act at once (the paper) and this is :func:`rk4_step`.
    With ``lag`` (``thrusters.lag_constants`` of τ and ``dt``) the actual thrusts ``thrust``
    (F_T, F_B) [N] follow the commands of ``inputs`` by :func:`~mooring_gym.thrusters.thrust_lag`;
    each plant step integrates the hull under their mean over the step. ``extra``: a body force
    (X, Y, N) held over the interval (an estimator's lumped disturbance; see :func:`_derivative`).
    """
    if lag is None:
        return (
            rk4_step(state, inputs, wind, current, coeffs, dt, ops, steps, hull, extra),
            inputs[0],
            inputs[1],
        )
    f_t, f_b = thrust
    decay, weight = lag
    for _ in range(steps):
        mean_t, f_t = thrust_lag(f_t, inputs[0], decay, weight)
        mean_b, f_b = thrust_lag(f_b, inputs[1], decay, weight)
        state = rk4_step(
            state, (mean_t, mean_b, inputs[2]), wind, current, coeffs, dt, ops, 1, hull, extra
        )
    return VesselState(*state), f_t, f_b


def require_stable_integration(vessel: VesselParams, dt: float) -> None:
    """Raise ValueError unless RK4 with step ``dt`` is stable on the vessel's linear dynamics.

    The free motion ν̇_r = −M⁻¹ D_L ν_r has eigenvalues λ; one RK4 step multiplies each mode by
    R(λ dt) = 1 + z + z²/2 + z³/6 + z⁴/24. A vessel whose |R| ≥ 1 would make any step diverge,
    so it is refused at construction (the presets have |λ| dt ≈ 0.03).
    """
    z = -np.linalg.eigvals(vessel.mass_matrix_inv @ vessel.damping_matrix) * dt
    growth = np.abs(1.0 + z + z**2 / 2.0 + z**3 / 6.0 + z**4 / 24.0)
    if np.any(growth >= 1.0) or not np.all(np.isfinite(growth)):
        fastest = 1.0 / float(np.max(np.abs(z / dt)))
        raise ValueError(
            f"vessel: its fastest damping time constant M/D_L is {fastest:.3g} s, too short for "
            f"the plant step of {dt} s (RK4 diverges); make the mass larger or the damping smaller"
        )


def _rk4(
    state: Any,
    tau: Any,
    air: Any,
    current: Any,
    coeffs: ModelCoefficients,
    dt: float,
    ops: ModuleType,
    hull: HullForces | None = None,
    extra: Any = None,
) -> tuple[Any, Any, Any, Any, Any, Any]:
    """One RK4 step of :func:`_derivative`."""
    # Unrolled over the six states: this is the env's hot path, and it stays backend-agnostic.
    x0, x1, x2, x3, x4, x5 = state
    h = 0.5 * dt
    a0, a1, a2, a3, a4, a5 = _derivative(state, tau, air, current, coeffs, ops, hull, extra)
    b0, b1, b2, b3, b4, b5 = _derivative(
        (x0 + h * a0, x1 + h * a1, x2 + h * a2, x3 + h * a3, x4 + h * a4, x5 + h * a5),
        tau,
        air,
        current,
        coeffs,
        ops,
        hull,
        extra,
    )
    c0, c1, c2, c3, c4, c5 = _derivative(
        (x0 + h * b0, x1 + h * b1, x2 + h * b2, x3 + h * b3, x4 + h * b4, x5 + h * b5),
        tau,
        air,
        current,
        coeffs,
        ops,
        hull,
        extra,
    )
    d0, d1, d2, d3, d4, d5 = _derivative(
        (x0 + dt * c0, x1 + dt * c1, x2 + dt * c2, x3 + dt * c3, x4 + dt * c4, x5 + dt * c5),
        tau,
        air,
        current,
        coeffs,
        ops,
        hull,
        extra,
    )
    k = dt / 6.0
    return (
        x0 + k * (a0 + 2.0 * (b0 + c0) + d0),
        x1 + k * (a1 + 2.0 * (b1 + c1) + d1),
        x2 + k * (a2 + 2.0 * (b2 + c2) + d2),
        x3 + k * (a3 + 2.0 * (b3 + c3) + d3),
        x4 + k * (a4 + 2.0 * (b4 + c4) + d4),
        x5 + k * (a5 + 2.0 * (b5 + c5) + d5),
    )


def velocity_over_ground(
    psi: Any, u_r: Any, v_r: Any, current: Any, ops: ModuleType = math
) -> tuple[Any, Any]:
    """Body-frame velocity over ground (u, v) = ν_r + R(ψ)ᵀ v_c (eq. 3) [m/s].

    Summed left to right (u_r + c v_cN + s v_cE), not as u_r + :func:`~mooring_gym.ops.to_body`:
    the other rounding would move the published results in their last digits.
    """
    c = ops.cos(psi)
    s = ops.sin(psi)
    return u_r + c * current[0] + s * current[1], v_r - s * current[0] + c * current[1]


def station_keeping_force(
    heading: float,
    wind: Sequence[float],
    current: Sequence[float],
    coeffs: ModelCoefficients,
    vessel_mass_matrix: Any,
    hull: HullForces | None = None,
) -> tuple[float, float, float]:
    """Body force τ [N, N, N·m] that holds the vessel at rest over ground with a heading.

    At rest over ground ν_r = −R(ψ)ᵀ v_c; the force is the one that makes ν̇_r = 0 in eq. (2),
    τ = −M ν̇_r(τ = 0), evaluated with :func:`state_derivative` (no second copy of the model),
    with the plant's hull terms ``hull`` if given.
    """
    current_x, current_y = to_body(math.cos(heading), math.sin(heading), current[0], current[1])
    at_rest = VesselState(0.0, 0.0, heading, -current_x, -current_y, 0.0)
    d = state_derivative(at_rest, (0.0, 0.0, 0.0), wind, current, coeffs, math, hull)
    m = vessel_mass_matrix
    acc = (d[3], d[4], d[5])
    x, y, n = (-float(sum(m[i][j] * acc[j] for j in range(3))) for i in range(3))
    return x, y, n


class StationKeeping(NamedTuple):
    """What holding still at a heading takes of the thrusters (:func:`station_keeping`).

    Attributes:
        azimuth_force: F_T [N] (≥ 0, along ``azimuth_angle``).
        bow_force: F_B [N].
        azimuth_angle: α [rad].
        azimuth_available: The azimuth thrust the thruster gives there [N]: its limit, within
            the power model's envelope at the inflow of the current.
        bow_available: The bow thrust it gives [N]: its limit, less its loss with the flow.
        feasible: Whether both suffice.
    """

    azimuth_force: float
    bow_force: float
    azimuth_angle: float
    azimuth_available: float
    bow_available: float
    feasible: bool

    @property
    def share(self) -> float:
        """What holding takes of the thrusters [-] (:func:`thruster_share`; > 1: not given)."""
        return float(
            thruster_share(
                self.azimuth_force, self.bow_force, self.azimuth_available, self.bow_available
            )
        )


def thruster_share(
    azimuth_force: Any, bow_force: Any, azimuth_available: Any, bow_available: Any
) -> Any:
    """max(F_T / F_T,available, |F_B| / F_B,available) [-]: the busier thruster's share.

    Floats or arrays (NumPy's element-wise maximum).
    """
    return np.maximum(azimuth_force / azimuth_available, np.abs(bow_force) / bow_available)


def station_keeping(
    heading: float,
    wind: Sequence[float],
    current: Sequence[float],
    coeffs: ModelCoefficients,
    vessel: VesselParams,
    hull: HullForces | None,
    max_azimuth_force: float,
    max_bow_force: float,
) -> StationKeeping:
    """The thrusts that hold the vessel at rest over ground, and whether the thrusters give them.

    The force of :func:`station_keeping_force`, allocated to the two thrusters
    (:func:`~mooring_gym.thrusters.allocate_thrust`); what they give at rest in the current is
    what the hull terms make of full commands (the envelope at the azimuth's inflow, the bow
    thruster's loss), so no effect is written twice.
    """
    tau = station_keeping_force(heading, wind, current, coeffs, vessel.mass_matrix, hull)
    f_t, f_b, alpha = allocate_thrust(*tau, vessel.l_azimuth, vessel.l_bow)
    c, s = math.cos(heading), math.sin(heading)
    u_r, v_r = (-x for x in to_body(c, s, current[0], current[1]))
    azimuth, bow = available_thrusts(
        (u_r, v_r, 0.0), alpha, vessel, hull, max_azimuth_force, max_bow_force
    )
    return StationKeeping(f_t, f_b, alpha, azimuth, bow, f_t <= azimuth and abs(f_b) <= bow)


def available_thrusts(
    velocity: tuple[Any, Any, Any],
    azimuth_angle: Any,
    vessel: VesselParams,
    hull: HullForces | None,
    max_azimuth_force: float,
    max_bow_force: float,
    ops: Any = math,
) -> tuple[Any, Any]:
    """What full commands give at ν_r = (u_r, v_r, r) and α [N, N]: the hull terms' view.

    The azimuth's thrust within the power model's envelope at its inflow, the bow thruster's
    less its loss with the flow (``HullForces.thrust``, so no effect is written twice); the
    limits themselves with the paper's terms. Floats (``math``) or arrays (``numpy``).
    """
    if hull is None:
        return max_azimuth_force, max_bow_force
    u_r, v_r, r = velocity
    levers = (vessel.l_azimuth, vessel.l_bow)
    full = (max_azimuth_force, ops.cos(azimuth_angle), ops.sin(azimuth_angle), 0.0)
    along, athwart, _ = hull.thrust(full, u_r, v_r, r, *levers)
    bow = hull.thrust((0.0, 1.0, 0.0, max_bow_force), u_r, v_r, r, *levers)[1]
    return ops.hypot(along, athwart), bow


DRIFT_RATIOS = tuple(float(b) for b in np.linspace(-0.8, 0.8, 81))
"""β = v_r/u_r [-] searched by :func:`steady_turn` (drift angles to ±39°, steps of 0.02)."""


class SteadyTurn(NamedTuple):
    """What a steady turn in still water takes of the thrusters (:func:`steady_turn`).

    Attributes:
        utilisation: max(F_T / F_T,available, |F_B| / F_B,available) [-] at the best drift.
        sway: v_r [m/s] of that drift.
        azimuth_force: F_T [N] (the command; within the envelope it is the thrust).
        bow_force: F_B [N], the command: the loss with the flow inverted, so the thrust the
            turn takes is F_B · F_B,available / F_B,max.
        azimuth_angle: α [rad].
    """

    utilisation: float
    sway: float
    azimuth_force: float
    bow_force: float
    azimuth_angle: float


def steady_turn(
    surge: float,
    yaw_rate: float,
    coeffs: ModelCoefficients,
    vessel: VesselParams,
    hull: HullForces | None,
    max_azimuth_force: float,
    max_bow_force: float,
    drifts: Sequence[float] = DRIFT_RATIOS,
) -> SteadyTurn:
    """The least share of the thrusters that holds a steady turn at u_r [m/s] and r [rad/s].

    In a steady turn in still water ν̇_r = 0, so the thrusters must give τ = −M ν̇_r(τ = 0) at
    ν_r = (u_r, v_r, r) (:func:`state_derivative`, as :func:`station_keeping_force` does at
    rest). Two thrusters give any τ exactly (:func:`~mooring_gym.thrusters.allocate_thrust`),
    and the sway v_r = β u_r the hull takes up in the turn is free: the turn takes the least of
    max(F_T / F_T,avail, |F_B| / F_B,avail) over β in ``drifts``. The turning radius is u_r / r.
    """
    beta = np.asarray(drifts, dtype=float)
    v_r = beta * surge
    zero = np.zeros_like(v_r)
    u_r, r = zero + surge, zero + yaw_rate
    state = VesselState(zero, zero, zero, u_r, v_r, r)
    d = state_derivative(state, (zero, zero, zero), (0.0, 0.0), (0.0, 0.0), coeffs, np, hull)
    m = vessel.mass_matrix
    tau_u, tau_v, tau_r = (-sum(m[i][j] * d[3 + j] for j in range(3)) for i in range(3))
    f_t, f_b, alpha = allocate_thrust(tau_u, tau_v, tau_r, vessel.l_azimuth, vessel.l_bow, np)
    azimuth, bow = available_thrusts(
        (u_r, v_r, r), alpha, vessel, hull, max_azimuth_force, max_bow_force, np
    )
    azimuth, bow = np.broadcast_to(azimuth, v_r.shape), np.broadcast_to(bow, v_r.shape)
    share = thruster_share(f_t, f_b, azimuth, bow)
    best = int(np.argmin(share))
    command = f_b[best] * max_bow_force / bow[best]
    return SteadyTurn(
        float(share[best]), float(v_r[best]), float(f_t[best]), float(command), float(alpha[best])
    )
