"""Vessel parameters: the CEMT class II "Kempenaar" in its loading conditions.

Frame conventions (used throughout the package): the earth frame is North-East (x north, y east,
metres), heading ψ is measured clockwise from north, the body frame has x forward and y to
starboard, and the origin of the body frame is the centre of gravity, taken midship.

Values come from the project's vessel data sheet. Tags in the docstrings: [S] sourced,
[D] derived from sourced inputs, [A] assumed.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from mooring_gym.validation import (
    as_number,
    require_numbers,
    require_range,
    require_text,
    resolve_preset,
)

__all__ = [
    "KEMPENAAR_BALLAST",
    "KEMPENAAR_LOADED",
    "VESSEL_PRESETS",
    "VesselParams",
    "resolve_vessel",
]


PHYSICAL_RANGES: dict[str, tuple[float, float]] = {
    # Surface vessels from a launch to the largest ships afloat (about 460 m, 70 m beam).
    "loa": (5.0, 500.0),
    "lpp": (5.0, 500.0),
    "beam": (1.0, 80.0),
    "draught": (0.1, 30.0),
    "mass": (1.0e3, 1.0e9),
    "area_frontal": (0.0, 1.0e5),
    "area_lateral": (0.0, 1.0e5),
    # ISA sea-level density 1.225 kg/m³; -40 °C to +50 °C at sea level spans about 1.09-1.51.
    "rho_air": (1.0, 1.6),
}
"""Accepted ranges of a vessel's main particulars; beyond them no vessel of this model exists."""
MAX_ADDED_MASS_RATIO = 5.0
"""Largest added mass (inertia) as a multiple of the mass (inertia) [A: a generous bound; the
Kempenaar's largest, the sway added mass of Clarke 1983's regression, is 0.92 m, and shallow water
raises it a few times]."""


@dataclass(frozen=True)
class VesselParams:
    """Rigid-body, added-mass, damping and windage data of the 3-DOF low-speed model (eqs. 1–6).

    Hydrodynamic derivatives keep their usual negative signs (``X_udot`` is X_u̇ < 0); the linear
    damping entries ``d11 … d33`` are the entries of D_L, i.e. the negatives of the derivatives,
    so that −D_L ν_r damps. Damping is frozen at the reference speed U_ref = 2 m/s because the
    paper's model is linear (Clarke's regressions scale with speed and vanish at standstill).

    Attributes:
        name: Preset name.
        loa: Length over all L_OA [m]; used for the wind yaw moment (eq. 4) and the hull outline.
        lpp: Length between perpendiculars [m]; used for hydrodynamics.
        beam: Moulded beam B [m].
        draught: Draught T [m].
        mass: Displacement mass m [kg].
        inertia_z: Yaw moment of inertia about the CoG, I_z [kg·m²].
        X_udot: Surge added-mass derivative [kg].
        Y_vdot: Sway added-mass derivative [kg].
        Y_rdot: Sway-yaw coupling added mass [kg·m].
        N_vdot: Yaw-sway coupling added mass [kg·m].
        N_rdot: Yaw added inertia [kg·m²].
        d11: Surge damping X_u [N·s/m].
        d22: Sway damping Y_v [N·s/m].
        d23: Sway force per yaw rate, Y_r [N·s].
        d32: Yaw moment per sway speed, N_v [N·s].
        d33: Yaw damping N_r [N·m·s].
        l_azimuth: Longitudinal position of the stern azimuth thruster from the CoG, l_T [m]
            (negative: aft).
        l_bow: Longitudinal position of the bow tunnel thruster from the CoG, l_B [m].
        area_frontal: Frontal projected wind area A_x [m²].
        area_lateral: Lateral projected wind area A_y [m²].
        rho_air: Air density ρ_air [kg/m³].
    """

    name: str
    loa: float
    lpp: float
    beam: float
    draught: float
    mass: float
    inertia_z: float
    X_udot: float
    Y_vdot: float
    Y_rdot: float
    N_vdot: float
    N_rdot: float
    d11: float
    d22: float
    d23: float
    d32: float
    d33: float
    l_azimuth: float
    l_bow: float
    area_frontal: float
    area_lateral: float
    rho_air: float = 1.225

    def __post_init__(self) -> None:
        require_text("VesselParams", self, "name")
        for field in dataclasses.fields(self):
            if field.name != "name":
                number = as_number(f"VesselParams.{field.name}", getattr(self, field.name))
                object.__setattr__(self, field.name, number)
        positive = ("loa", "lpp", "beam", "draught", "mass", "inertia_z", "d11", "d22", "d33")
        require_numbers("VesselParams", self, positive)
        require_range("VesselParams", self, PHYSICAL_RANGES)
        if not -self.loa <= self.l_azimuth < 0.0 < self.l_bow <= self.loa:
            raise ValueError(
                "VesselParams.l_azimuth must lie in [-loa, 0) (stern) and l_bow in (0, loa] "
                f"(bow), within the hull, got l_azimuth={self.l_azimuth!r}, "
                f"l_bow={self.l_bow!r} for loa={self.loa!r}"
            )
        # Bounds of the derived quantities, relative to the hull's own size.
        m, length, inertia = self.mass, self.loa, self.inertia_z
        for name, value, high, what in (
            ("inertia_z", inertia, m * (length / 2) ** 2, "m (loa/2)²: a radius of gyration"),
            ("X_udot", -self.X_udot, MAX_ADDED_MASS_RATIO * m, f"{MAX_ADDED_MASS_RATIO:g} m"),
            ("Y_vdot", -self.Y_vdot, MAX_ADDED_MASS_RATIO * m, f"{MAX_ADDED_MASS_RATIO:g} m"),
            (
                "N_rdot",
                -self.N_rdot,
                MAX_ADDED_MASS_RATIO * inertia,
                f"{MAX_ADDED_MASS_RATIO:g} inertia_z",
            ),
        ):
            if not 0.0 <= value <= high:
                raise ValueError(
                    f"VesselParams.{name} must lie within [0, {what}] (its usual sign kept), "
                    f"got {getattr(self, name)!r}"
                )
        for name in ("Y_rdot", "N_vdot"):
            if abs(getattr(self, name)) > m * length:
                raise ValueError(
                    f"VesselParams.{name} must lie within ±m loa = ±{m * length:.4g} kg·m, got "
                    f"{getattr(self, name)!r}"
                )
        if np.any(np.linalg.eigvalsh(_sym(self.mass_matrix)) <= 0.0):
            raise ValueError("VesselParams: the symmetric part of M is not positive definite")
        if np.any(np.linalg.eigvalsh(_sym(self.damping_matrix)) <= 0.0):
            raise ValueError("VesselParams: the symmetric part of D_L is not positive definite")

    @cached_property
    def mass_matrix(self) -> np.ndarray:
        """M = M_RB + M_A of eq. (2) [kg, kg·m, kg·m²] (3×3, order surge, sway, yaw)."""
        return np.array(
            [
                [self.mass - self.X_udot, 0.0, 0.0],
                [0.0, self.mass - self.Y_vdot, -self.Y_rdot],
                [0.0, -self.N_vdot, self.inertia_z - self.N_rdot],
            ]
        )

    @cached_property
    def mass_matrix_inv(self) -> np.ndarray:
        """M⁻¹, derived from :attr:`mass_matrix` so that it can never be stale."""
        return np.linalg.inv(self.mass_matrix)

    @cached_property
    def damping_matrix(self) -> np.ndarray:
        """Linear damping D_L of eq. (2) [N·s/m, N·s, N·m·s] (3×3)."""
        return np.array(
            [[self.d11, 0.0, 0.0], [0.0, self.d22, self.d23], [0.0, self.d32, self.d33]]
        )

    def replace(self, **changes: Any) -> VesselParams:
        """Return a copy with some fields overridden (validated like the original)."""
        return dataclasses.replace(self, **changes)


def _sym(matrix: np.ndarray) -> np.ndarray:
    return 0.5 * (matrix + matrix.T)


KEMPENAAR_LOADED = VesselParams(
    # [S] CEMT class II / RVW 2020 class M2: LOA 55 m, beam 6.6 m, loaded draught 2.6 m.
    # [A] Lpp = LOA - 1 m. [D] m = ρ C_B L B T with C_B = 0.85; I_z = m (0.25 L)².
    # [D] added mass and damping: Clarke, Gedling & Hine (1983) at U_ref = 2 m/s, surge added
    # mass after Söding (1982), surge damping (m - X_u̇)/T_surge with T_surge = L s.
    # [A] thruster positions -25 m / +24 m; [D/A ±25 %] box-model wind areas.
    name="loaded",
    loa=55.0,
    lpp=54.0,
    beam=6.6,
    draught=2.6,
    mass=7.88e5,
    inertia_z=1.435e8,
    X_udot=-6.22e4,
    Y_vdot=-7.28e5,
    Y_rdot=-1.88e6,
    N_vdot=-9.40e5,
    N_rdot=-1.33e8,
    d11=1.57e4,
    d22=3.96e4,
    d23=-4.98e5,
    d32=7.06e5,
    d33=1.74e7,
    l_azimuth=-25.0,
    l_bow=24.0,
    area_frontal=24.0,
    area_lateral=90.0,
)
"""Loaded Kempenaar (T = 2.6 m, 788 t): time constants surge ≈ 54 s, sway ≈ 38 s, yaw ≈ 16 s."""

KEMPENAAR_BALLAST = VesselParams(
    # As the loaded preset with T = 1.4 m and C_B = 0.82 (409 t). Clarke's regression gives
    # -N_v̇ = -5.3e5 kg·m when extrapolated to B/T = 4.7; we symmetrise it to -Y_ṙ = 7.7e4 kg·m.
    name="ballast",
    loa=55.0,
    lpp=54.0,
    beam=6.6,
    draught=1.4,
    mass=4.09e5,
    inertia_z=7.46e7,
    X_udot=-2.09e4,
    Y_vdot=-2.56e5,
    Y_rdot=-7.7e4,
    N_vdot=-7.7e4,
    N_rdot=-5.27e7,
    d11=7.96e3,
    d22=1.57e4,
    d23=-2.02e5,
    d32=1.87e5,
    d33=6.56e6,
    l_azimuth=-25.0,
    l_bow=24.0,
    area_frontal=29.0,
    area_lateral=154.0,
)
"""Ballast Kempenaar (T = 1.4 m, 409 t); B/T = 4.7 extrapolates Clarke's regressions."""

VESSEL_PRESETS: dict[str, VesselParams] = {"loaded": KEMPENAAR_LOADED, "ballast": KEMPENAAR_BALLAST}


def resolve_vessel(vessel: str | VesselParams) -> VesselParams:
    """Return the preset named ``vessel`` or ``vessel`` itself; unknown names raise ValueError."""
    return resolve_preset("vessel", vessel, VESSEL_PRESETS, VesselParams)
