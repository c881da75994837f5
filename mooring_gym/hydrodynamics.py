"""Hull forces beyond the paper's linear damping: resistance, cross-flow drag, shallow water.

Each effect is one sourced function, written with arithmetic operators, the built-in ``abs`` and
the namespace ``ops`` (``math``, ``numpy`` or ``casadi``: ``sqrt``, ``exp``, ``log``, ``cos``,
``sin``), so the single env, the batched env and the NMPC's model evaluate the same expressions:

- **Surge resistance** (replaces D_L's d11 u_r): the ITTC-1957 friction line with Holtrop &
  Mennen's (1982) form factor and correlation allowance, optionally with their wave-making
  resistance: R(u) = ½ρ S [(1+k₁) C_F(Re) + C_A] u² + R_W(Fn).
- **Cross-flow drag** in sway and yaw by strip theory with Hoerner's 2-D drag coefficient
  (Fossen 2021, §6.7; the coefficient as digitised by Leite et al. 1998 in Fossen's MSS):
  Y = −½ρ T C_D ∫ |v + x r| (v + x r) dx, N = −½ρ T C_D ∫ x |v + x r| (v + x r) dx over L_pp.
- **Speed-scaled lift damping**: Clarke's linear sway/yaw derivatives are lift forces of the hull
  proportional to the forward speed; the paper freezes them at U_ref = 2 m/s. Scaled with |u_r|,
  they vanish at rest, where the cross-flow drag takes over.
- **Shallow water**: factors on the sway/yaw damping as functions of h/T (Kijima et al. 1990,
  tabulated for the loaded Kempenaar in the vessel data sheet; Kijima's functional form through
  the table), 1 in deep water; and the surge resistance at the deep-water speed of equal
  resistance, Lackenby's (1963) form of Schlichting's (1934) method
  (:class:`ShallowWaterResistance`).
- **Coriolis and centripetal forces** of the rigid body and the part of the added mass's that
  linear captive-model derivatives do not hold (:class:`CoriolisTerms`; Fossen 2021, §6.3-6.4).

:class:`HullForces` gathers the constants of one vessel and plant; ``dynamics`` calls its
:meth:`~HullForces.damping` and :meth:`~HullForces.thrust` in the derivative.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.optimize import minimize_scalar

from mooring_gym.ops import arithmetic_min, horner
from mooring_gym.propulsion import axial_inflow
from mooring_gym.thrusters import body_thrust
from mooring_gym.validation import require_range

if TYPE_CHECKING:
    from mooring_gym.propulsion import ThrustEnvelope

__all__ = [
    "CROSS_FLOW_STRIPS",
    "HOERNER_2D",
    "KEMPENAAR_HULL_FORM",
    "SHALLOW_WATER_TABLE",
    "CoriolisTerms",
    "HullForces",
    "HullForm",
    "ResistanceCoefficients",
    "ShallowWaterResistance",
    "cross_flow_drag",
    "hoerner_drag_coefficient",
    "ittc1957_friction",
    "lackenby_speed",
    "shallow_water_factors",
    "surge_resistance",
]

GRAVITY = 9.81
"""g [m/s²]."""

SPEED_FLOOR = 0.01
"""Speeds enter the resistance and the lift scaling as √(u² + u₀²) with u₀ = 0.01 m/s [A]: the
curves stay smooth (the NMPC differentiates them) and finite at rest (Re, Fn > 0); the force error
is below 1e-4 relative above 1 m/s."""

HOERNER_2D = np.array(
    [
        [0.0108623, 1.96608],
        [0.176606, 1.96573],
        [0.353025, 1.89756],
        [0.451863, 1.78718],
        [0.472838, 1.58374],
        [0.492877, 1.27862],
        [0.493252, 1.21082],
        [0.558473, 1.08356],
        [0.646401, 0.998631],
        [0.833589, 0.87959],
        [0.988002, 0.828415],
        [1.30807, 0.759941],
        [1.63918, 0.691442],
        [1.85998, 0.657076],
        [2.31288, 0.630693],
        [2.59998, 0.596186],
        [3.00877, 0.586846],
        [3.45075, 0.585909],
        [3.7379, 0.559877],
        [4.00309, 0.559315],
    ]
)
"""Hoerner's 2-D cross-flow drag coefficient C_D against B/(2T) [S]: Hoerner (1965) as digitised
by Leite, Aranha, Umeda & de Conti (1998), the table of Fossen's MSS ``Hoerner.m``."""

CROSS_FLOW_STRIPS = 20
"""Strips of the cross-flow integral (midpoint rule over L_pp), as in Fossen's MSS
``crossFlowDrag``."""

SHALLOW_WATER_TABLE = {
    # h/T: (Y_v, N_r, N_v, Y_r) factors on the deep-water derivatives [S: Kijima et al. 1990,
    # evaluated for the loaded Kempenaar in the vessel data sheet].
    2.0: (1.32, 1.26, 1.31, 1.04),
    1.5: (1.91, 1.77, 1.93, 1.15),
    1.2: (3.86, 3.45, 3.90, 1.23),
}
"""Shallow-water factors on the sway/yaw damping at three depths."""

MIN_DEPTH_RATIO = min(SHALLOW_WATER_TABLE)
"""The smallest h/T accepted: the table's last entry (below it the hull nearly touches bottom)."""


@dataclass(frozen=True)
class HullForm:
    """Hull-form data the resistance estimate needs beyond ``VesselParams``.

    Attributes:
        midship_coefficient: C_M [-] [A: 0.99, the near-rectangular midship section of an inland
            cargo hull].
        waterplane_coefficient: C_WP [-] [A: 0.90, full waterlines of a C_B 0.85 hull].
        lcb: Longitudinal centre of buoyancy, % of L forward of midship [A: 0, the CoG midship].
        stern_shape: Holtrop's c_stern [-]: −10 V-shaped, 0 normal, 10 U-shaped [A: 0].
        rho_water: Water density ρ [kg/m³] [S: fresh water, the data sheet's 1000].
        kinematic_viscosity: ν [m²/s] [S: fresh water at 15 °C, 1.1386e-6 (ITTC 2011)].
    """

    midship_coefficient: float = 0.99
    waterplane_coefficient: float = 0.90
    lcb: float = 0.0
    stern_shape: float = 0.0
    rho_water: float = 1000.0
    kinematic_viscosity: float = 1.1386e-6

    def __post_init__(self) -> None:
        require_range(
            "HullForm",
            self,
            {
                "midship_coefficient": (0.5, 1.0),
                # Below 1: Holtrop's half-angle of entrance i_E needs (1 − C_WP) > 0.
                "waterplane_coefficient": (0.5, 0.98),
                "lcb": (-10.0, 10.0),
                "stern_shape": (-10.0, 10.0),
                "rho_water": (990.0, 1030.0),  # fresh to sea water
                "kinematic_viscosity": (0.8e-6, 1.8e-6),  # 0-30 °C
            },
        )


KEMPENAAR_HULL_FORM = HullForm()
"""The Kempenaar's hull form (see :class:`HullForm` for each value's tag)."""


INV_LN10 = 1.0 / math.log(10.0)
"""1 / ln 10: log₁₀ x is taken as ln x · (1/ln 10), the form CasADi evaluates its own log10 in,
so that the floats, the arrays and the kernels perform the same operations."""


def ittc1957_friction(reynolds: Any, ops: Any = math) -> Any:
    """C_F = 0.075 / (log₁₀ Re − 2)², the ITTC-1957 model-ship correlation line [S]."""
    root = ops.log(reynolds) * INV_LN10 - 2.0
    return 0.075 / (root * root)


FULL_FORM_FROUDE_LIMIT = 0.24
"""Holtrop & Mennen's (1982) regression covers full-form ships (tankers, bulk carriers; C_P
0.73-0.85) to Fn = 0.24 [S]; beyond it the Kempenaar's R_W has humps and hollows, and for the
ballast hull falls with speed, which no resistance curve does. Above the hull's limit R_W
continues along its tangent (value and slope at the limit, C¹), so R keeps rising [A]."""
FINE_FORM_FROUDE_LIMIT = 0.40
"""The limit for finer hulls (C_P < 0.73): the range of the R_W formula used (Fn < 0.4) [S]."""


@dataclass(frozen=True)
class ResistanceCoefficients:
    """The constants of R(u) = ½ρ S [(1+k₁) C_F(Re) + C_A] u² + R_W(Fn) for one hull.

    Holtrop & Mennen (1982), "An approximate power prediction method", Int. Shipbuilding
    Progress 29: wetted surface S, form factor 1+k₁, correlation allowance C_A and the wave
    resistance R_W = c₁ c₂ c₅ ∇ρg exp(m₁ Fn^d + m₂ cos(λ Fn⁻²)), m₂ = c₁₅ C_P² exp(−0.1 Fn⁻²),
    d = −0.9 (valid to Fn ≈ 0.4). No appendages, bulb or transom for the Kempenaar (c₂ = c₅ = 1
    unless given).

    Attributes:
        wetted_surface: S [m²].
        half_rho_s: ½ ρ S [kg/m].
        form_factor: 1 + k₁ [-].
        correlation: C_A [-].
        reynolds_per_speed: L / ν [s/m].
        froude_per_speed: 1/√(gL) [s/m].
        wave_scale: c₁ c₂ c₅ ∇ ρ g [N].
        m1, m2_scale, lam: m₁, c₁₅ C_P², λ [-].
        froude_limit: Fn above which R_W continues along its tangent: 0.24 for full forms
            (C_P ≥ 0.73), 0.40 otherwise (see :data:`FULL_FORM_FROUDE_LIMIT`).
        wave: Whether R_W is added (False: friction line, form factor and C_A only).
    """

    wetted_surface: float
    half_rho_s: float
    form_factor: float
    correlation: float
    reynolds_per_speed: float
    froude_per_speed: float
    wave_scale: float
    m1: float
    m2_scale: float
    lam: float
    froude_limit: float
    wave: bool = True

    @classmethod
    def holtrop_mennen(
        cls,
        length: float,
        beam: float,
        draught: float,
        volume: float,
        form: HullForm,
        *,
        wave: bool = True,
        bulb_area: float = 0.0,
        bulb_height: float = 0.0,
        transom_area: float = 0.0,
    ) -> ResistanceCoefficients:
        """The coefficients of a hull of waterline length L, beam B, draught T, volume ∇ [m, m³].

        ``wave=False`` keeps the friction line with form factor and C_A only (the
        "ittc1957" curve).
        """
        L, B, T = length, beam, draught
        c_m, c_wp, lcb = form.midship_coefficient, form.waterplane_coefficient, form.lcb
        c_b = volume / (L * B * T)
        c_p = c_b / c_m
        # The regression's hull forms (Holtrop & Mennen 1982 cover C_P 0.55-0.85); beyond
        # 0.95 the form factor's (0.95 - C_P) term has no real value.
        if not 0.4 <= c_p < 0.95:
            raise ValueError(
                f"plant: the resistance estimate needs a prismatic coefficient C_P = C_B / C_M "
                f"in [0.4, 0.95); this vessel's block coefficient C_B = m / (ρ L B T) = "
                f"{c_b:.3g} (vessel mass, lpp, beam, draught; hull_form.rho_water) and "
                f"hull_form.midship_coefficient {c_m:.3g} give {c_p:.3g}"
            )
        # Length of run L_R and the wetted surface S.
        l_r = L * (1.0 - c_p + 0.06 * c_p * lcb / (4.0 * c_p - 1.0))
        # The regression's fractional powers of (1 − C_P ± 0.0225 lcb) and L_R need positive
        # bases: the LCB of a full hull lies close to midship (Holtrop & Mennen: about ±5 % L).
        if l_r <= 0.0 or 1.0 - c_p - 0.0225 * abs(lcb) <= 0.0:
            bound = (1.0 - c_p) / 0.0225
            raise ValueError(
                f"plant: hull_form.lcb {lcb:g} % L is too far from midship for a hull of C_P "
                f"{c_p:.3g}: Holtrop & Mennen's regression needs |lcb| < {bound:.3g} % L"
            )
        wetted = (
            L
            * (2.0 * T + B)
            * math.sqrt(c_m)
            * (0.453 + 0.4425 * c_b - 0.2862 * c_m - 0.003467 * B / T + 0.3696 * c_wp)
            + 2.38 * bulb_area / c_b
        )
        form_factor = _form_factor(L, B, T, c_p, lcb, l_r, form.stern_shape)
        correlation, c2 = _correlation(L, B, T, c_b, bulb_area, bulb_height)
        c1, c5, m1, c15, lam = _wave_terms(L, B, T, volume, c_p, c_m, c_wp, lcb, l_r, transom_area)
        if wave and m1 >= 0.0:  # R_W would grow without bound at low speed: not a ship hull
            raise ValueError(
                f"plant: Holtrop-Mennen's wave resistance does not apply to this vessel (m1 = "
                f"{m1:.3g} >= 0; L/T = {L / T:.3g}); use surge_resistance='ittc1957'"
            )
        rho = form.rho_water
        return cls(
            wetted_surface=wetted,
            half_rho_s=0.5 * rho * wetted,
            form_factor=form_factor,
            correlation=correlation,
            reynolds_per_speed=L / form.kinematic_viscosity,
            froude_per_speed=1.0 / math.sqrt(GRAVITY * L),
            wave_scale=c1 * c2 * c5 * volume * rho * GRAVITY,
            m1=m1,
            m2_scale=c15 * c_p * c_p,
            lam=lam,
            froude_limit=FULL_FORM_FROUDE_LIMIT if c_p >= 0.73 else FINE_FORM_FROUDE_LIMIT,
            wave=wave,
        )


def _form_factor(
    L: float, B: float, T: float, c_p: float, lcb: float, l_r: float, stern_shape: float
) -> float:
    """Holtrop & Mennen's form factor 1 + k1 (with the stern-shape term c13)."""
    t_l = T / L
    if t_l > 0.05:
        c12 = t_l**0.2228446
    elif t_l > 0.02:
        c12 = 48.20 * (t_l - 0.02) ** 2.078 + 0.479948
    else:
        c12 = 0.479948
    c13 = 1.0 + 0.003 * stern_shape
    return c13 * (
        0.93
        + c12
        * (B / l_r) ** 0.92497
        * (0.95 - c_p) ** -0.521448
        * (1.0 - c_p + 0.0225 * lcb) ** 0.6906
    )


def _correlation(
    L: float, B: float, T: float, c_b: float, bulb_area: float, bulb_height: float
) -> tuple[float, float]:
    """The correlation allowance C_A (T_F = T: even keel) and the bulb's factor c2."""
    c3 = (
        0.56 * bulb_area**1.5 / (B * T * (0.31 * math.sqrt(bulb_area) + T - bulb_height))
        if bulb_area > 0.0
        else 0.0
    )
    c2 = math.exp(-1.89 * math.sqrt(c3))
    c4 = min(T / L, 0.04)
    correlation = (
        0.006 * (L + 100.0) ** -0.16
        - 0.00205
        + 0.003 * math.sqrt(L / 7.5) * c_b**4 * c2 * (0.04 - c4)
    )
    return correlation, c2


def _wave_terms(
    L: float,
    B: float,
    T: float,
    volume: float,
    c_p: float,
    c_m: float,
    c_wp: float,
    lcb: float,
    l_r: float,
    transom_area: float,
) -> tuple[float, float, float, float, float]:
    """The wave-making resistance's c1, c5, m1, c15 and λ (Fn < 0.4)."""
    b_l = B / L
    if b_l < 0.11:
        c7 = 0.229577 * b_l ** (1.0 / 3.0)
    else:
        c7 = b_l if b_l < 0.25 else 0.5 - 0.0625 / b_l
    i_e = 1.0 + 89.0 * math.exp(
        -((L / B) ** 0.80856)
        * (1.0 - c_wp) ** 0.30484
        * (1.0 - c_p - 0.0225 * lcb) ** 0.6367
        * (l_r / B) ** 0.34574
        * (100.0 * volume / L**3) ** 0.16302
    )
    c1 = 2223105.0 * c7**3.78613 * (T / B) ** 1.07961 * (90.0 - i_e) ** -1.37565
    c5 = 1.0 - 0.8 * transom_area / (B * T * c_m)
    if c_p < 0.8:
        c16 = 8.07981 * c_p - 13.8673 * c_p**2 + 6.984388 * c_p**3
    else:
        c16 = 1.73014 - 0.7067 * c_p
    m1 = 0.0140407 * L / T - 1.75254 * volume ** (1.0 / 3.0) / L - 4.79323 * B / L - c16
    slenderness = L**3 / volume
    if slenderness < 512.0:
        c15 = -1.69385
    elif slenderness < 1727.0:
        c15 = -1.69385 + (L / volume ** (1.0 / 3.0) - 8.0) / 2.36
    else:
        c15 = 0.0
    lam = 1.446 * c_p - (0.03 * L / B if L / B < 12.0 else 0.36)
    return c1, c5, m1, c15, lam


def surge_resistance(speed: Any, coeffs: ResistanceCoefficients, ops: Any = math) -> Any:
    """R(U) [N] of :class:`ResistanceCoefficients` at a speed U > 0 through the water [m/s].

    R = ½ρ S [(1+k₁) C_F(Re) + C_A] U² + R_W(Fn), with R_W continued along its tangent above
    the hull's ``froude_limit``.
    """
    c_f = ittc1957_friction(coeffs.reynolds_per_speed * speed, ops)
    total = coeffs.half_rho_s * (coeffs.form_factor * c_f + coeffs.correlation) * speed * speed
    if not coeffs.wave:
        return total
    fn = coeffs.froude_per_speed * speed
    # min(Fn, limit) with arithmetic only (the dynamics' namespaces have no ``where``).
    limit = coeffs.froude_limit
    fn_w = arithmetic_min(fn, limit)
    fn2 = fn_w * fn_w
    fn3 = fn2 * fn_w
    # Divisions, not products with 1/Fn²: CasADi rewrites c (1/x) as c/x. Fn^d = exp(d ln Fn).
    m2 = coeffs.m2_scale * ops.exp(-0.1 / fn2)
    power = ops.exp(-0.9 * ops.log(fn_w))  # Fn^-0.9
    phase = coeffs.lam / fn2
    cos, sin = ops.cos(phase), ops.sin(phase)
    wave = coeffs.wave_scale * ops.exp(coeffs.m1 * power + m2 * cos)
    # dR_W/dFn = R_W (-0.9 m1 Fn^-1.9 + 0.2 m2 cos / Fn³ + 2 λ m2 sin / Fn³); zero below the limit
    # (fn - fn_w = 0 there).
    slope = wave * (
        -0.9 * coeffs.m1 * power / fn_w + (0.2 * m2 * cos + 2.0 * coeffs.lam * m2 * sin) / fn3
    )
    return total + wave + slope * (fn - fn_w)


def hoerner_drag_coefficient(beam: float, draught: float) -> float:
    """Hoerner's 2-D cross-flow C_D at B/(2T), interpolated in :data:`HOERNER_2D`."""
    ratio = beam / (2.0 * draught)
    return float(np.interp(ratio, HOERNER_2D[:, 0], HOERNER_2D[:, 1]))


def cross_flow_drag(
    v: Any, r: Any, scale: float, positions: tuple[float, ...], width: float, ops: Any = math
) -> tuple[Any, Any]:
    """Sway force and yaw moment of the cross flow (Y [N], N [N·m]) by strip theory.

    Y = −k Σᵢ |v + xᵢ r| (v + xᵢ r) Δx, N = −k Σᵢ xᵢ |v + xᵢ r| (v + xᵢ r) Δx with k = ½ρ T C_D
    (``scale``), strips at ``positions`` [m] of width ``width`` [m] (the midpoint rule).
    """
    k = scale * width
    if ops is np:
        # The same sums on a (strips, vessels) array: NumPy reduces over the first axis row by
        # row, in order, from the initial 0.0, as the loop below does, so it rounds alike. In
        # place, with the operands swapped where IEEE arithmetic is commutative (exact), and
        # np.abs, which is vectorised where np.fabs is not (|x| is exact in both): a third of
        # the time of the plain expressions at 1024 vessels.
        xs = _strip_grid(positions, np.shape(r))
        flow = xs * r
        flow += v
        drag = np.abs(flow)
        drag *= flow
        total = np.add.reduce(drag, axis=0, initial=0.0)
        drag *= xs
        return -k * total, -k * np.add.reduce(drag, axis=0, initial=0.0)
    y = 0.0
    n = 0.0
    for x in positions:
        flow = v + x * r
        drag = abs(flow) * flow
        y = y + drag
        n = n + x * drag
    return -k * y, -k * n


@functools.lru_cache(maxsize=8)
def _strip_grid(positions: tuple[float, ...], shape: tuple[int, ...]) -> np.ndarray:
    """The strip positions repeated over ``shape`` vessels, (strips, *shape), read-only.

    A full array rather than a (strips, 1) column: NumPy multiplies two equal shapes faster
    than it broadcasts a column.
    """
    grid = np.empty((len(positions), *shape))
    grid[...] = np.reshape(positions, (-1,) + (1,) * len(shape))
    grid.flags.writeable = False
    return grid


@functools.cache
def _shallow_water_exponents() -> tuple[float, float, float]:
    """Exponents n of (1 − t)^(−n) − t fitted to the table's Y_v, N_r, N_v (least squares)."""
    ts = np.array([1.0 / k for k in SHALLOW_WATER_TABLE])
    values = np.array(list(SHALLOW_WATER_TABLE.values()))
    exponents = []
    for j in range(3):
        target = values[:, j]

        def misfit(n: float, target: np.ndarray = target) -> float:
            return float(np.sum(((1.0 - ts) ** -n - ts - target) ** 2 / target**2))

        exponents.append(float(minimize_scalar(misfit, bounds=(0.01, 3.0), method="bounded").x))
    y_v, n_r, n_v = exponents
    return y_v, n_r, n_v


def shallow_water_factors(depth_ratio: float) -> tuple[float, float, float, float]:
    """(Y_v, N_r, N_v, Y_r) factors at h/T = ``depth_ratio`` (∞: deep water, all 1).

    With t = T/h: Y_v, N_r and N_v take Kijima et al.'s (1990) form for Y_v, (1 − t)^(−n) − t,
    with n fitted to the table's three depths (:data:`SHALLOW_WATER_TABLE`; within 1 % of each
    value; for Y_v, n = 0.863 ≈ Kijima's 0.4 C_B B/T = 0.863); Y_r, which that form does not fit,
    is interpolated linearly in t through the table. All are 1 in deep water (t = 0). Depths
    below the table's (h/T < 1.2) raise ValueError.
    """
    if not depth_ratio >= MIN_DEPTH_RATIO:
        raise ValueError(
            f"water depth: h/T must be >= {MIN_DEPTH_RATIO} (the shallow-water table's range), "
            f"got {depth_ratio!r}"
        )
    t = 1.0 / depth_ratio
    y_v, n_r, n_v = ((1.0 - t) ** -n - t for n in _shallow_water_exponents())
    ts = [0.0, *sorted(1.0 / k for k in SHALLOW_WATER_TABLE)]
    y_r = float(np.interp(t, ts, [1.0, *(SHALLOW_WATER_TABLE[1.0 / x][3] for x in ts[1:])]))
    return y_v, n_r, n_v, y_r


LACKENBY_SLOPE = 0.1242
"""Lackenby's (1963) coefficient of the blockage term 0.1242 (A_M/h² − 0.05) [S]."""
LACKENBY_MIN_BLOCKAGE = 0.05
"""A_M/h² below which the blockage term vanishes (the formula's lower limit, ITTC 2014) [S]."""
SHALLOW_DEPTH_FROUDE_LIMIT = 0.7
"""Depth Froude number u/√(g h) where the fitted speed map ends [A]: Schlichting's method is a
subcritical one, and the issue's acceptance bound for the port's top speed."""
SHALLOW_FIT_POINTS = 81
"""Deep-water speeds at which the speed map is sampled for its fit."""


def lackenby_speed(deep_speed: Any, depth: float, midship_area: float) -> Any:
    """Shallow-water speed V_h of equal resistance to the deep-water speed V_∞ [m/s].

    Lackenby (1963), the closed form of Schlichting's (1934) chart: ΔV/V_∞ = 0.1242 (A_M/h² −
    0.05) + 1 − √tanh(g h / V_∞²), so V_h = V_∞ (√tanh(g h/V_∞²) − 0.1242 (A_M/h² − 0.05)).
    The ITTC (2014, 7.5-04-01-01.2) gives it for A_M/h² ≥ 0.05; below, the blockage term is
    taken as 0. NumPy arrays or floats (V_∞ > 0).
    """
    v = np.asarray(deep_speed, dtype=float)
    blockage = LACKENBY_SLOPE * max(midship_area / depth**2 - LACKENBY_MIN_BLOCKAGE, 0.0)
    return v * (np.sqrt(np.tanh(GRAVITY * depth / (v * v))) - blockage)


@dataclass(frozen=True)
class ShallowWaterResistance:
    """R_h(V) = R_∞(V_∞(V)): the deep-water curve at the speed of equal resistance.

    V_∞(V) = V (b₀ + b₁ V + b₂ V² + b₃ V³ + b₄ V⁴), the inverse of :func:`lackenby_speed`
    fitted at construction on 0 ≤ V ≤ ``speed_limit``, and along its tangent beyond (value and
    slope at the limit, so R keeps rising, smoothly) [A: the method has no value there].

    Attributes:
        b0, b1, b2, b3, b4: The coefficients of V_∞/V [-, s/m, …].
        speed_limit: V [m/s] where the fit ends: u/√(g h) = 0.7, or 90 % of the method's
            limiting speed (the largest V_h it gives) where that is lower.
        fit_error: Largest relative error of V_∞ over the fit range [-].
    """

    b0: float
    b1: float
    b2: float
    b3: float
    b4: float
    speed_limit: float
    fit_error: float

    @classmethod
    def fit(cls, depth: float, midship_area: float) -> ShallowWaterResistance:
        """The map for water depth h [m] and a midship section A_M = C_M B T [m²]."""
        deep = np.linspace(1e-3, 12.0 * math.sqrt(GRAVITY * depth), 4001)
        shallow = lackenby_speed(deep, depth, midship_area)
        top = int(np.argmax(shallow))  # the method's limiting speed: V_h falls beyond
        limit = min(
            SHALLOW_DEPTH_FROUDE_LIMIT * math.sqrt(GRAVITY * depth), 0.9 * float(shallow[top])
        )
        end = float(np.interp(limit, shallow[: top + 1], deep[: top + 1]))
        deep = np.linspace(1e-3, end, SHALLOW_FIT_POINTS)
        shallow = lackenby_speed(deep, depth, midship_area)
        coeffs = np.polynomial.polynomial.polyfit(shallow, deep / shallow, 4)
        ratio = np.polynomial.polynomial.polyval(shallow, coeffs)
        b0, b1, b2, b3, b4 = (float(c) for c in coeffs)
        return cls(
            b0=b0,
            b1=b1,
            b2=b2,
            b3=b3,
            b4=b4,
            speed_limit=limit,
            fit_error=float(np.max(np.abs(ratio * shallow / deep - 1.0))),
        )

    def deep_speed(self, speed: Any) -> Any:
        """V_∞ of shallow-water speeds V > 0 (floats, arrays or symbols), arithmetic only."""
        v = arithmetic_min(speed, self.speed_limit)
        ratio = horner(v, (self.b0, self.b1, self.b2, self.b3, self.b4))
        # d(V P(V))/dV = P + V P'(V); zero weight below the limit (speed - v = 0 there).
        slope = ratio + v * horner(v, (self.b1, 2.0 * self.b2, 3.0 * self.b3, 4.0 * self.b4))
        return v * ratio + slope * (speed - v)


@dataclass(frozen=True)
class CoriolisTerms:
    """The Coriolis and centripetal forces −C(ν_r) ν_r that the linear derivatives do not hold.

    Fossen 2021 (§6.3, §6.4, for an irrotational constant current, where the rigid body's
    C_RB(ν) ν equals C_RB(ν_r) ν_r): with the CoG at the origin, −C_RB(ν_r) ν_r =
    [m v r, −m u r, 0]; −C_A(ν_r) ν_r = [−Y_v̇ v r − Ȳ_ṙ r², X_u̇ u r, (Y_v̇ − X_u̇) u v + Ȳ_ṙ u r]
    with Ȳ_ṙ = ½ (Y_ṙ + N_v̇) (the Kirchhoff form needs a symmetric M_A). Clarke et al.'s (1983)
    Y_v, Y_r, N_v, N_r are captive-model derivatives of the total hydrodynamic force, linear in
    (v, r) at the test speed, so they already hold C_A's terms linear in (v, r): X_u̇ u r in
    sway and the Munk moment in yaw (MSS ``clarke83`` accordingly adds only m U to the sway–yaw
    entry). What remains, added here: C_RB's sway term and both surge terms (second order in
    (v, r), absent from any linear model).

    Attributes:
        mass: m [kg] (the rigid body's −m u r in sway).
        surge_vr: m − Y_v̇ [kg] (surge force per v r).
        surge_rr: −Ȳ_ṙ [kg·m] (surge force per r²).
    """

    mass: float
    surge_vr: float
    surge_rr: float

    def forces(self, u_r: Any, v_r: Any, r: Any) -> tuple[Any, Any]:
        """(X, Y) [N] of the terms; the yaw moment has none (see the class docstring)."""
        return (self.surge_vr * v_r + self.surge_rr * r) * r, -self.mass * u_r * r


@dataclass(frozen=True)
class HullForces:
    """The constants of the nonlinear hull and thruster terms of one vessel and plant.

    Built by ``PlantModel.hull_forces``; ``None`` there means the paper's linear model.

    Attributes:
        resistance: Surge resistance constants, or None for D_L's linear d11 u_r.
        lift_reference_speed: U_ref [m/s] at which D_L's sway/yaw entries hold; they are scaled
            by √(u_r² + u₀²)/U_ref. None keeps them frozen (the paper).
        cross_flow: Whether the cross-flow drag is added.
        cross_flow_scale: ½ρ T C_D × the shallow-water factor of Y_v [kg/m²].
        strip_positions: Strip centres of the cross-flow integral [m].
        strip_width: Their width [m].
        bow_half_speed: Forward speed at which the bow thruster keeps half its thrust [m/s], or
            None for no loss.
        shallow_resistance: The surge resistance's shallow-water speed map, or None (deep water).
        coriolis: The Coriolis and centripetal terms, or None (the paper's model drops them).
        propeller: The azimuth thruster's thrust envelope (an actuator preset's power model), or
            None for fixed force limits.
    """

    resistance: ResistanceCoefficients | None
    lift_reference_speed: float | None
    cross_flow: bool
    cross_flow_scale: float
    strip_positions: tuple[float, ...]
    strip_width: float
    bow_half_speed: float | None
    shallow_resistance: ShallowWaterResistance | None = None
    coriolis: CoriolisTerms | None = None
    propeller: ThrustEnvelope | None = None

    def damping(self, u_r: Any, v_r: Any, r: Any, coeffs: Any, ops: Any) -> tuple[Any, Any, Any]:
        """The hydrodynamic force and moment on the hull (X, Y, N) [N, N, N·m] (negative: resists).

        ``coeffs`` are the ``ModelCoefficients`` (D_L's entries, shallow-water factors applied).
        """
        speed = ops.sqrt(u_r * u_r + SPEED_FLOOR * SPEED_FLOOR)
        if self.shallow_resistance is not None:
            # R_h(V) = R_∞(V_∞): the deep-water force at the speed of equal resistance.
            deep = self.shallow_resistance.deep_speed(speed)
            drag = (
                coeffs.d11 * deep
                if self.resistance is None
                else surge_resistance(deep, self.resistance, ops)
            )
            x = -drag * u_r / speed
        elif self.resistance is None:
            x = -coeffs.d11 * u_r
        else:
            x = -surge_resistance(speed, self.resistance, ops) * u_r / speed
        y = -coeffs.d22 * v_r - coeffs.d23 * r
        n = -coeffs.d32 * v_r - coeffs.d33 * r
        if self.lift_reference_speed is not None:
            scale = speed / self.lift_reference_speed
            y = y * scale
            n = n * scale
        if self.cross_flow:
            y_cf, n_cf = cross_flow_drag(
                v_r, r, self.cross_flow_scale, self.strip_positions, self.strip_width, ops
            )
            y = y + y_cf
            n = n + n_cf
        if self.coriolis is not None:
            x_c, y_c = self.coriolis.forces(u_r, v_r, r)
            x = x + x_c
            y = y + y_c
        return x, y, n

    def thrust(
        self, inputs: Any, u_r: Any, v_r: Any, r: Any, l_azimuth: float, l_bow: float
    ) -> tuple[Any, Any, Any]:
        """τ of the thrusts (F_T, cos α, sin α, F_B), with the envelope and the bow's loss.

        With a thrust envelope the azimuth thrust is held within what the engine gives at the
        propeller's axial inflow V = u_r cos α + (v_r + l_T r) sin α (the water's velocity at
        the thruster along its axis). The tunnel thruster's effective thrust falls with forward
        speed as F_B / (1 + (u_r/u_½)²) [A: the shape; u_½ from published curves that halve at
        1–1.5 m/s, see ``PlantModel.bow_half_speed``].
        """
        f_t, c, s, bow = inputs
        if self.propeller is not None:
            f_t = self.propeller.limit(f_t, axial_inflow(u_r, v_r, r, c, s, l_azimuth))
        if self.bow_half_speed is not None:
            ratio = u_r / self.bow_half_speed
            bow = bow / (1.0 + ratio * ratio)
        return body_thrust(f_t * c, f_t * s, bow, l_azimuth, l_bow)
