"""Propulsion: the azimuth thruster's propeller under its engine, and the bow thruster's power.

An actuator preset with a :class:`PowerModel` (``ActuatorLimits.power``) delivers no more thrust
than its engines can at the inflow speed; without one (the paper's preset) the force limits are
fixed, an idealised actuator.

- **Propeller**: the Wageningen B-series open-water curves K_T(J), K_Q(J) as the polynomials of
  Oosterveld & van Oossanen (1975), in the notation of Bernitsas, Ray & Kinley (1981), at
  Rn = 2·10⁶ (:data:`WAGENINGEN_KT`, :data:`WAGENINGEN_KQ`): T = ρ n² D⁴ K_T(J),
  Q = ρ n² D⁵ K_Q(J), J = V_A/(n D), V_A = (1 − w) V. The hull takes (1 − t) T.
- **Engine**: shaft speed n ≤ n_rated and torque Q ≤ Q_rated = η P_rated / (2π n_rated), the
  constant-torque limit of a diesel's operating envelope (Woud & Stapersma 2002, *Design of
  Propulsion and Electric Power Generation Systems*), so the power 2π n Q / η never
  exceeds P_rated. At a given inflow the thrust grows with n, so the largest thrust is at the
  first limit reached: n_rated, or the n at which Q = Q_rated.
- **Astern**: the same envelope times :attr:`Propeller.astern_factor`, with the inflow the
  reversed propeller sees (−V).
- **Bow tunnel thruster**: the bollard thrust of its power by the data sheet's rule,
  F = 0.9 (D P)^(2/3) kN with D [m] and P [kW] (Wärtsilä's encyclopedia of ship technology,
  "bollard pull"; k₂ = 1, no nozzle); its loss with forward speed stays the plant's
  (``PlantModel.bow_half_speed``).

The envelope solves for n at each inflow, so the dynamics take it as a polynomial in the axial
inflow V fitted at construction (:class:`ThrustEnvelope`; its largest error against the solved
envelope is part of the object and documented in ``docs/plant.md``).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import brentq

from mooring_gym.ops import arithmetic_max, arithmetic_min, horner, smooth_max
from mooring_gym.validation import require_range

__all__ = [
    "KEMPENAAR_POWER",
    "WAGENINGEN_KQ",
    "WAGENINGEN_KT",
    "Engine",
    "OperatingPoint",
    "PowerModel",
    "Propeller",
    "ThrustEnvelope",
    "TunnelThruster",
    "open_water",
]

RHO_WATER = 1000.0
"""ρ [kg/m³]: fresh water, the data sheet's convention."""

# (C, s, t, u, v): K = Σ C J^s (P/D)^t (A_E/A_0)^u Z^v [S: Oosterveld & van Oossanen 1975,
# Table 1, as tabulated by Bernitsas, Ray & Kinley 1981, Rn = 2e6].
WAGENINGEN_KT = (
    (0.00880496, 0, 0, 0, 0),
    (-0.204554, 1, 0, 0, 0),
    (0.166351, 0, 1, 0, 0),
    (0.158114, 0, 2, 0, 0),
    (-0.147581, 2, 0, 1, 0),
    (-0.481497, 1, 1, 1, 0),
    (0.415437, 0, 2, 1, 0),
    (0.0144043, 0, 0, 0, 1),
    (-0.0530054, 2, 0, 0, 1),
    (0.0143481, 0, 1, 0, 1),
    (0.0606826, 1, 1, 0, 1),
    (-0.0125894, 0, 0, 1, 1),
    (0.0109689, 1, 0, 1, 1),
    (-0.133698, 0, 3, 0, 0),
    (0.00638407, 0, 6, 0, 0),
    (-0.00132718, 2, 6, 0, 0),
    (0.168496, 3, 0, 1, 0),
    (-0.0507214, 0, 0, 2, 0),
    (0.0854559, 2, 0, 2, 0),
    (-0.0504475, 3, 0, 2, 0),
    (0.010465, 1, 6, 2, 0),
    (-0.00648272, 2, 6, 2, 0),
    (-0.00841728, 0, 3, 0, 1),
    (0.0168424, 1, 3, 0, 1),
    (-0.00102296, 3, 3, 0, 1),
    (-0.0317791, 0, 3, 1, 1),
    (0.018604, 1, 0, 2, 1),
    (-0.00410798, 0, 2, 2, 1),
    (-0.000606848, 0, 0, 0, 2),
    (-0.0049819, 1, 0, 0, 2),
    (0.0025983, 2, 0, 0, 2),
    (-0.000560528, 3, 0, 0, 2),
    (-0.00163652, 1, 2, 0, 2),
    (-0.000328787, 1, 6, 0, 2),
    (0.000116502, 2, 6, 0, 2),
    (0.000690904, 0, 0, 1, 2),
    (0.00421749, 0, 3, 1, 2),
    (0.0000565229, 3, 6, 1, 2),
    (-0.00146564, 0, 3, 2, 2),
)
"""The 39 terms of the B-series thrust coefficient K_T."""

WAGENINGEN_KQ = (
    (0.00379368, 0, 0, 0, 0),
    (0.00886523, 2, 0, 0, 0),
    (-0.032241, 1, 1, 0, 0),
    (0.00344778, 0, 2, 0, 0),
    (-0.0408811, 0, 1, 1, 0),
    (-0.108009, 1, 1, 1, 0),
    (-0.0885381, 2, 1, 1, 0),
    (0.188561, 0, 2, 1, 0),
    (-0.00370871, 1, 0, 0, 1),
    (0.00513696, 0, 1, 0, 1),
    (0.0209449, 1, 1, 0, 1),
    (0.00474319, 2, 1, 0, 1),
    (-0.00723408, 2, 0, 1, 1),
    (0.00438388, 1, 1, 1, 1),
    (-0.0269403, 0, 2, 1, 1),
    (0.0558082, 3, 0, 1, 0),
    (0.0161886, 0, 3, 1, 0),
    (0.00318086, 1, 3, 1, 0),
    (0.015896, 0, 0, 2, 0),
    (0.0471729, 1, 0, 2, 0),
    (0.0196283, 3, 0, 2, 0),
    (-0.0502782, 0, 1, 2, 0),
    (-0.030055, 3, 1, 2, 0),
    (0.0417122, 2, 2, 2, 0),
    (-0.0397722, 0, 3, 2, 0),
    (-0.00350024, 0, 6, 2, 0),
    (-0.0106854, 3, 0, 0, 1),
    (0.00110903, 3, 3, 0, 1),
    (-0.000313912, 0, 6, 0, 1),
    (0.0035985, 3, 0, 1, 1),
    (-0.00142121, 0, 6, 1, 1),
    (-0.00383637, 1, 0, 2, 1),
    (0.0126803, 0, 2, 2, 1),
    (-0.00318278, 2, 3, 2, 1),
    (0.00334268, 0, 6, 2, 1),
    (-0.00183491, 1, 1, 0, 2),
    (0.000112451, 3, 2, 0, 2),
    (-0.0000297228, 3, 6, 0, 2),
    (0.000269551, 1, 0, 1, 2),
    (0.00083265, 2, 0, 1, 2),
    (0.00155334, 0, 2, 1, 2),
    (0.000302683, 0, 6, 1, 2),
    (-0.0001843, 0, 0, 2, 2),
    (-0.000425399, 0, 3, 2, 2),
    (0.0000869243, 3, 3, 2, 2),
    (-0.0004659, 0, 6, 2, 2),
    (0.0000554194, 1, 6, 2, 2),
)
"""The 47 terms of the B-series torque coefficient K_Q."""


@dataclass(frozen=True)
class Propeller:
    """A Wageningen B-series propeller behind the hull.

    Attributes:
        diameter: D [m] [A: 1.6 m, 0.62 T loaded: an inland cargo vessel's tunnel stern takes a
            propeller of about 0.6-0.7 T].
        pitch_ratio: P/D [-] [A: 0.7, a propeller loaded for low speed (J ≈ 0.35 at full
            speed); the series covers 0.5-1.4].
        area_ratio: A_E/A_0 [-] [A: 0.70; the series covers 0.30-1.05].
        blades: Z [-] [A: 4; the series covers 2-7].
        wake_fraction: w [-] [S: Taylor's w = 0.5 C_B − 0.05 for a single screw, at the loaded
            C_B 0.85 (Harvald 1983, *Resistance and Propulsion of Ships*): 0.375].
        thrust_deduction: t [-] [S: Holtrop 1984's single-screw formula for the loaded hull,
            D 1.6 m, C_P 0.86: 0.18].
        astern_factor: Astern thrust as a fraction of ahead thrust at the same inflow [-] [A:
            0.65; a fixed-pitch propeller run astern gives well below its ahead thrust].
    """

    diameter: float = 1.6
    pitch_ratio: float = 0.7
    area_ratio: float = 0.70
    blades: float = 4.0
    wake_fraction: float = 0.375
    thrust_deduction: float = 0.18
    astern_factor: float = 0.65

    def __post_init__(self) -> None:
        require_range(
            "Propeller",
            self,
            {
                "diameter": (0.2, 12.0),
                # The ranges of the series' regression (Oosterveld & van Oossanen 1975).
                "pitch_ratio": (0.5, 1.4),
                "area_ratio": (0.30, 1.05),
                "blades": (2.0, 7.0),
                "wake_fraction": (0.0, 0.6),
                "thrust_deduction": (0.0, 0.5),
                "astern_factor": (0.1, 1.0),
            },
        )
        if self.blades != round(self.blades):
            raise ValueError(f"Propeller.blades must be a whole number, got {self.blades!r}")

    def coefficients(self, advance: Any) -> tuple[Any, Any]:
        """(K_T, K_Q) at advance coefficients J (float or array; the series' 0 ≤ J ≤ 1.5)."""
        j = np.asarray(advance, dtype=float)
        terms = ((WAGENINGEN_KT, 0), (WAGENINGEN_KQ, 1))
        out = [np.zeros_like(j), np.zeros_like(j)]
        for table, k in terms:
            for c, s, t, u, v in table:
                out[k] = out[k] + (
                    c * j**s * self.pitch_ratio**t * self.area_ratio**u * self.blades**v
                )
        return out[0], out[1]

    @functools.cached_property
    def zero_thrust_advance(self) -> float:
        """J at which K_T falls to zero (the polynomials hold for 0 ≤ J up to about there)."""
        return float(brentq(lambda j: float(self.coefficients(j)[0]), 0.05, 2.0))

    def replace(self, **changes: Any) -> Propeller:
        """Return a copy with some fields overridden (validated like the original)."""
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True)
class Engine:
    """The main engine driving the azimuth thruster.

    Attributes:
        rated_power: P_rated [W] [S: RVW 2020, main engine 240-300 kW; the upper end].
        rated_shaft_speed: Propeller shaft speed at rated power [1/s] [A: 5.0 rps (300 rpm)
            after the reduction gear; with the Kempenaar's propeller the shaft reaches it before
            the torque limit at every inflow, at the bollard with 289 kW].
        transmission_efficiency: η of gearbox, shaft and the Z-drive's bevel gears [-] [A: 0.95].
    """

    rated_power: float = 3.0e5
    rated_shaft_speed: float = 5.0
    transmission_efficiency: float = 0.95

    def __post_init__(self) -> None:
        require_range(
            "Engine",
            self,
            {
                "rated_power": (1.0e3, 1.0e8),
                "rated_shaft_speed": (0.5, 100.0),
                "transmission_efficiency": (0.5, 1.0),
            },
        )

    @property
    def rated_torque(self) -> float:
        """Q_rated [N·m] at the propeller: η P_rated / (2π n_rated)."""
        return (
            self.transmission_efficiency
            * self.rated_power
            / (2.0 * math.pi * self.rated_shaft_speed)
        )

    def replace(self, **changes: Any) -> Engine:
        """Return a copy with some fields overridden (validated like the original)."""
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True)
class TunnelThruster:
    """The bow tunnel thruster, from its power.

    Attributes:
        power: P [W] [S: RVW 2020, bow thruster ≈ 130 kW].
        diameter: Tunnel diameter D [m] [A: 1.0 m].
    """

    power: float = 1.3e5
    diameter: float = 1.0

    def __post_init__(self) -> None:
        require_range("TunnelThruster", self, {"power": (1.0e2, 1.0e7), "diameter": (0.1, 5.0)})

    @property
    def bollard_thrust(self) -> float:
        """F [N] = 0.9 (D P)^(2/3) kN, D [m], P [kW] (the data sheet's bollard-pull rule)."""
        return 0.9e3 * (self.diameter * self.power / 1.0e3) ** (2.0 / 3.0)


@dataclass(frozen=True)
class OperatingPoint:
    """The propeller's state at one inflow: shaft speed, thrust, torque and engine power.

    Attributes:
        shaft_speed: n [1/s].
        advance: J [-].
        thrust: Propeller thrust T [N] (the hull feels (1 − t) T).
        torque: Propeller torque Q [N·m].
        power: Engine (brake) power 2π n Q / η [W].
    """

    shaft_speed: float
    advance: float
    thrust: float
    torque: float
    power: float


def open_water(propeller: Propeller, shaft_speed: float, inflow: float) -> OperatingPoint:
    """The operating point at shaft speed n [1/s] and ship-axis inflow V [m/s] (η = 1)."""
    d = propeller.diameter
    j = (1.0 - propeller.wake_fraction) * inflow / (shaft_speed * d)
    kt, kq = propeller.coefficients(j)
    n2 = shaft_speed * shaft_speed
    thrust = RHO_WATER * n2 * d**4 * float(kt)
    torque = RHO_WATER * n2 * d**5 * float(kq)
    return OperatingPoint(shaft_speed, j, thrust, torque, 2.0 * math.pi * shaft_speed * torque)


INFLOW_SMOOTHING = 0.05
"""ε [m/s] of the envelope's smooth positive inflow in an NLP (``ThrustEnvelope.smooth_bounds``)."""


def axial_inflow(
    u_r: Any, v_r: Any, r: Any, cos_alpha: Any, sin_alpha: Any, l_azimuth: float
) -> Any:
    """V = u_r cos α + (v_r + l_T r) sin α [m/s]: the water's velocity at the azimuth, axially.

    The inflow the thrust envelope is read at (floats, arrays or symbols; l_T [m] the thruster's
    lever, negative aft), for the plant's clamp and the NLPs' envelope constraints alike.
    """
    return u_r * cos_alpha + (v_r + l_azimuth * r) * sin_alpha


@dataclass(frozen=True)
class ThrustEnvelope:
    """The largest ahead thrust on the hull against the axial inflow V [m/s], as a polynomial.

    T_max(V) = c₀ + c₁ V + c₂ V² + c₃ V³ + c₄ V⁴ on 0 ≤ V ≤ ``inflow_limit``, constant beyond
    (V clamped; a ship does not reach the limit under its own power) and at V < 0 (a propeller
    pushing against a vessel that moves the other way: the bollard value, [A]). Astern:
    ``astern_factor`` T_max(−V).

    Attributes:
        c0, c1, c2, c3, c4: The coefficients [N, N·s/m, N·s²/m², …].
        inflow_limit: V [m/s] where the fit ends.
        astern_factor: Astern thrust over ahead thrust [-].
        fit_error: Largest |fit − solved envelope| over the fit range [N].
    """

    c0: float
    c1: float
    c2: float
    c3: float
    c4: float
    inflow_limit: float
    astern_factor: float
    fit_error: float

    def ahead(self, inflow: Any) -> Any:
        """T_max at axial inflows V (floats, arrays or CasADi symbols), arithmetic only."""
        v = arithmetic_min(arithmetic_max(inflow, 0.0), self.inflow_limit)
        return horner(v, (self.c0, self.c1, self.c2, self.c3, self.c4))

    def smooth_bounds(
        self, inflow: Any, sqrt: Any, epsilon: float = INFLOW_SMOOTHING
    ) -> tuple[Any, Any]:
        """T_max(V⁺) and a T_max((−V)⁺) at a smooth positive part V⁺ = ½ (V + √(V² + ε²)).

        For an NLP: :meth:`ahead` holds its bollard value at V ≤ 0, a kink at V = 0 where a vessel
        holding in a current or crabbing has its inflow, and Newton steps across a kink stall. The
        envelope falls with V, so the smooth bounds sit at most T_max(0) − T_max(ε/2) below the
        true ones near V = 0 (0.2 % at ε = 0.05 m/s for the realistic azimuth); the plant's
        :meth:`limit` stays the truth. ``sqrt`` of the namespace (``casadi.sqrt`` on symbols).
        """
        ahead = self.ahead(smooth_max(inflow, 0.0, epsilon, sqrt))
        astern = self.astern_factor * self.ahead(smooth_max(-inflow, 0.0, epsilon, sqrt))
        return ahead, astern

    def limit(self, force: Any, inflow: Any) -> Any:
        """A commanded thrust F [N] within [−astern T_max(−V), T_max(V)]."""
        high = self.ahead(inflow)
        low = -self.astern_factor * self.ahead(-inflow)
        return arithmetic_max(arithmetic_min(force, high), low)


FIT_POINTS = 61
"""Inflow speeds at which the envelope is solved for its polynomial."""
FIT_INFLOW_LIMIT = 7.0
"""The envelope's fit range [m/s]: beyond any inland vessel's speed under its own power."""


@dataclass(frozen=True)
class PowerModel:
    """The power behind an actuator preset: propeller and engine (azimuth), tunnel thruster (bow).

    Attributes:
        propeller: The azimuth thruster's propeller.
        engine: Its engine.
        bow: The bow tunnel thruster.
    """

    propeller: Propeller = dataclasses.field(default_factory=Propeller)
    engine: Engine = dataclasses.field(default_factory=Engine)
    bow: TunnelThruster = dataclasses.field(default_factory=TunnelThruster)

    def __post_init__(self) -> None:
        for name, cls in (("propeller", Propeller), ("engine", Engine), ("bow", TunnelThruster)):
            if not isinstance(getattr(self, name), cls):
                raise ValueError(
                    f"PowerModel.{name} must be a {cls.__name__}, got {getattr(self, name)!r}"
                )
        if self.maximum(0.0).thrust <= 0.0:
            raise ValueError("PowerModel: the propeller gives no thrust at the bollard")

    def maximum(self, inflow: float) -> OperatingPoint:
        """The operating point of the largest thrust at inflow V ≥ 0 [m/s] (engine limits)."""
        prop, eng = self.propeller, self.engine
        q_rated = eng.rated_torque
        n_max = eng.rated_shaft_speed
        idle = self.idle_shaft_speed(inflow)
        if open_water(prop, n_max, inflow).torque > q_rated:
            # Q(n) rises with n at a fixed inflow: the root is unique between the shaft speed
            # of zero thrust (below which the polynomials do not hold) and n_rated.
            if open_water(prop, idle, inflow).torque >= q_rated:
                n_max = idle  # the engine cannot even turn the propeller to zero thrust
            else:
                n_max = brentq(lambda n: open_water(prop, n, inflow).torque - q_rated, idle, n_max)
        point = open_water(prop, n_max, inflow)
        return dataclasses.replace(point, power=point.power / eng.transmission_efficiency)

    def idle_shaft_speed(self, inflow: float) -> float:
        """The shaft speed [1/s] of zero thrust at inflow V (J = J₀); 1e-3 at V = 0."""
        prop = self.propeller
        zero = (1.0 - prop.wake_fraction) * inflow / (prop.zero_thrust_advance * prop.diameter)
        return max(zero, 1e-3)

    @property
    def bollard_pull(self) -> float:
        """The hull's pull at V = 0 at full power: (1 − t) T_max(0) [N]."""
        return (1.0 - self.propeller.thrust_deduction) * self.maximum(0.0).thrust

    def required(self, hull_thrust: float, inflow: float) -> OperatingPoint:
        """The operating point that gives the hull ``hull_thrust`` [N] at inflow V [m/s].

        Raises ValueError above the engine's envelope.
        """
        prop = self.propeller
        target = hull_thrust / (1.0 - prop.thrust_deduction)
        top = self.maximum(inflow)
        if target > top.thrust * (1.0 + 1e-9):
            raise ValueError(
                f"PowerModel: {hull_thrust:.4g} N at {inflow:g} m/s exceeds the engine's "
                f"{(1.0 - prop.thrust_deduction) * top.thrust:.4g} N"
            )
        if target <= 0.0:
            return OperatingPoint(0.0, 0.0, 0.0, 0.0, 0.0)
        if target >= top.thrust:  # at the envelope (within its fit's rounding)
            return top
        # From the shaft speed of zero thrust (J = J₀), where the polynomials end, up.
        low = self.idle_shaft_speed(inflow)
        n = brentq(lambda n: open_water(prop, n, inflow).thrust - target, low, top.shaft_speed)
        point = open_water(prop, n, inflow)
        return dataclasses.replace(point, power=point.power / self.engine.transmission_efficiency)

    @functools.cached_property
    def envelope(self) -> ThrustEnvelope:
        """The hull's largest thrust against inflow, fitted (see :class:`ThrustEnvelope`)."""
        speeds = np.linspace(0.0, FIT_INFLOW_LIMIT, FIT_POINTS)
        keep = 1.0 - self.propeller.thrust_deduction
        solved = np.array([keep * self.maximum(float(v)).thrust for v in speeds])
        coeffs = np.polynomial.polynomial.polyfit(speeds, solved, 4)
        fitted = np.polynomial.polynomial.polyval(speeds, coeffs)
        c0, c1, c2, c3, c4 = (float(c) for c in coeffs)
        return ThrustEnvelope(
            c0=c0,
            c1=c1,
            c2=c2,
            c3=c3,
            c4=c4,
            inflow_limit=FIT_INFLOW_LIMIT,
            astern_factor=self.propeller.astern_factor,
            fit_error=float(np.max(np.abs(fitted - solved))),
        )

    def replace(self, **changes: Any) -> PowerModel:
        """Return a copy with some fields overridden (validated like the original)."""
        return dataclasses.replace(self, **changes)


KEMPENAAR_POWER = PowerModel()
"""The Kempenaar's propulsion (see each class for its values' tags)."""
