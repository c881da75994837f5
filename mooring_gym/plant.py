"""The plant: which physical effects the simulation switches on beyond the paper's model.

``plant="paper"`` (the default) is the paper's model exactly: linear damping frozen at 2 m/s,
thrust acting at once, deep water. ``plant="realistic"`` switches on the hydrodynamics and
thruster effects the paper names as missing (§5), each sourced in its own module:

======================================  =====================================================
effect                                  where
======================================  =====================================================
surge resistance (ITTC-1957, Holtrop)   :mod:`mooring_gym.hydrodynamics` (``surge_resistance``)
shallow-water resistance (Lackenby)     :class:`~mooring_gym.hydrodynamics.ShallowWaterResistance`
Coriolis and centripetal forces         :class:`~mooring_gym.hydrodynamics.CoriolisTerms`
cross-flow drag (Hoerner strips)        :mod:`mooring_gym.hydrodynamics` (``cross_flow_drag``)
lift damping scaled with speed          :class:`~mooring_gym.hydrodynamics.HullForces`
shallow water (Kijima factors)          :mod:`mooring_gym.hydrodynamics` (``shallow_water_factors``)
bow thruster loss with forward speed    :class:`~mooring_gym.hydrodynamics.HullForces` (``thrust``)
thrust lag, dead time                   :mod:`mooring_gym.thrusters` (``thrust_lag``, ``delayed``)
propeller and engine (actuator preset)  :mod:`mooring_gym.propulsion` (``ActuatorLimits.power``)
loading, coefficients drawn per episode :mod:`mooring_gym.randomisation`
======================================  =====================================================

A :class:`PlantModel` is a frozen dataclass (or a mapping of its fields); every field switches
one effect, so a study can take them one at a time.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from mooring_gym.hydrodynamics import (
    CROSS_FLOW_STRIPS,
    KEMPENAAR_HULL_FORM,
    MIN_DEPTH_RATIO,
    CoriolisTerms,
    HullForces,
    HullForm,
    ResistanceCoefficients,
    ShallowWaterResistance,
    hoerner_drag_coefficient,
    shallow_water_factors,
)
from mooring_gym.randomisation import (
    EpisodeParameters,
    ParameterRandomisation,
    resolve_randomisation,
)
from mooring_gym.thrusters import ActuatorLimits
from mooring_gym.validation import as_count, as_flag, as_number, require_text, resolve_preset
from mooring_gym.vessel import VesselParams

__all__ = [
    "PAPER_PLANT",
    "PLANT_PRESETS",
    "REALISTIC_PLANT",
    "SURGE_RESISTANCE_MODELS",
    "PlantModel",
    "resolve_plant",
]

SURGE_RESISTANCE_MODELS = ("linear", "ittc1957", "holtrop_mennen")
"""``linear``: D_L's d11 u_r (the paper); ``ittc1957``: friction line with Holtrop's form factor
and correlation allowance; ``holtrop_mennen``: that plus Holtrop & Mennen's wave resistance."""

LIFT_REFERENCE_SPEED = 2.0
"""U_ref [m/s] of the data sheet's linear damping (Clarke's derivatives at the cruise speed)."""

MAX_TIME_CONSTANT = 60.0
"""Largest accepted thrust time constant [s] (a minute: far slower than any ship's thruster)."""
MAX_DEAD_TIME_STEPS = 25
"""Largest accepted dead time [control steps] (20 s)."""


@dataclass(frozen=True)
class PlantModel:
    """The switches of the plant's effects (see the module docstring); defaults: the paper.

    Attributes:
        name: Preset name.
        surge_resistance: One of :data:`SURGE_RESISTANCE_MODELS`.
        cross_flow_drag: Add Hoerner's strip-theory cross-flow drag in sway and yaw.
        speed_scaled_lift: Scale D_L's sway/yaw entries with the forward speed |u_r|/U_ref
            (they are lift forces ∝ U; the paper freezes them at U_ref = 2 m/s).
        water_depth: h [m], or None for deep water; shallow-water factors on the sway/yaw
            damping and the cross-flow drag need h/T ≥ 1.2.
        shallow_water_resistance: The surge resistance at h by Lackenby's speed map (needs a
            ``water_depth``).
        coriolis: Add the Coriolis and centripetal forces the linear derivatives do not hold
            (:class:`~mooring_gym.hydrodynamics.CoriolisTerms`).
        thrust_time_constant: τ [s] of a first-order lag of both thrusts on their commands;
            0: thrust acts at once (the paper).
        dead_time_steps: k: each command acts k control steps after it is given (0: at once).
        bow_half_speed: Forward speed [m/s] at which the bow tunnel thruster keeps half its
            thrust, or None for no loss with speed.
        hull_form: Hull-form data of the resistance estimate.
        randomisation: The loading condition and coefficient factors drawn per episode
            ("none" | "standard" | ParameterRandomisation | mapping; stored as None or the
            dataclass), see :mod:`mooring_gym.randomisation`.
    """

    name: str = "custom"
    surge_resistance: str = "linear"
    cross_flow_drag: bool = False
    speed_scaled_lift: bool = False
    water_depth: float | None = None
    shallow_water_resistance: bool = False
    coriolis: bool = False
    thrust_time_constant: float = 0.0
    dead_time_steps: int = 0
    bow_half_speed: float | None = None
    hull_form: HullForm = field(default=KEMPENAAR_HULL_FORM)
    randomisation: ParameterRandomisation | None = None

    def __post_init__(self) -> None:
        require_text("PlantModel", self, "name")
        try:
            drawn = resolve_randomisation(self.randomisation)
        except ValueError as exc:
            raise ValueError(f"PlantModel.{exc}") from None
        object.__setattr__(self, "randomisation", drawn)
        if self.surge_resistance not in SURGE_RESISTANCE_MODELS:
            raise ValueError(
                f"PlantModel.surge_resistance must be one of {list(SURGE_RESISTANCE_MODELS)}, "
                f"got {self.surge_resistance!r}"
            )
        for name in (
            "cross_flow_drag",
            "speed_scaled_lift",
            "shallow_water_resistance",
            "coriolis",
        ):
            object.__setattr__(self, name, as_flag(f"PlantModel.{name}", getattr(self, name)))
        if self.water_depth is not None:
            depth = as_number("PlantModel.water_depth", self.water_depth)
            if not 0.0 < depth <= 1.0e4:
                raise ValueError(
                    f"PlantModel.water_depth must lie in (0, 1e4] m or be None, got {depth!r}"
                )
            object.__setattr__(self, "water_depth", depth)
        elif self.shallow_water_resistance:
            raise ValueError(
                "PlantModel.shallow_water_resistance needs a water_depth [m], got water_depth=None"
            )
        tau = as_number("PlantModel.thrust_time_constant", self.thrust_time_constant)
        if not 0.0 <= tau <= MAX_TIME_CONSTANT:
            raise ValueError(
                f"PlantModel.thrust_time_constant must lie in [0, {MAX_TIME_CONSTANT:g}] s, "
                f"got {tau!r}"
            )
        object.__setattr__(self, "thrust_time_constant", tau)
        k = as_count("PlantModel.dead_time_steps", self.dead_time_steps, 0, MAX_DEAD_TIME_STEPS)
        object.__setattr__(self, "dead_time_steps", k)
        if self.bow_half_speed is not None:
            half = as_number("PlantModel.bow_half_speed", self.bow_half_speed)
            if not 0.1 <= half <= 20.0:
                raise ValueError(
                    f"PlantModel.bow_half_speed must lie in [0.1, 20] m/s or be None, got {half!r}"
                )
            object.__setattr__(self, "bow_half_speed", half)

    @property
    def is_paper(self) -> bool:
        """Whether every effect is off: the paper's model."""
        return (
            self.surge_resistance == "linear"
            and not self.cross_flow_drag
            and not self.speed_scaled_lift
            and self.water_depth is None
            and not self.coriolis
            and self.thrust_time_constant == 0.0
            and self.dead_time_steps == 0
            and self.bow_half_speed is None
            and self.randomisation is None
        )

    def episode_extremes(self, vessel: VesselParams) -> list[EpisodeParameters]:
        """The episode parameters to validate ``vessel`` with: the corners of the draws' ranges.

        Without randomisation the vessel itself; M, D_L, the hull terms and the integration
        step are checked at each (they are affine in every drawn number, so the corners cover
        the box).
        """
        if self.randomisation is None:
            return [EpisodeParameters(vessel, (1.0, 1.0, 1.0, 1.0, 1.0))]
        return self.randomisation.corners(vessel)

    def fit_vessel(self, vessel: VesselParams) -> list[EpisodeParameters]:
        """Check that ``vessel`` fits this plant at every extreme of its draws; return them.

        Raises ValueError for water too shallow at the deepest draught, or a hull the
        resistance regression does not cover.
        """
        extremes = self.episode_extremes(vessel)
        for params in extremes:
            self.check_vessel(params.vessel)
            self.episode_hull(params, None)
        return extremes

    def episode_hull(
        self, parameters: EpisodeParameters, actuators: ActuatorLimits | None
    ) -> HullForces | None:
        """The hull terms of an episode's drawn vessel, with its resistance and drag factors."""
        return self.hull_forces(
            parameters.vessel, actuators, parameters.resistance, parameters.cross_flow_drag
        )

    def check_vessel(self, vessel: VesselParams) -> None:
        """Raise ValueError if the water is too shallow for ``vessel`` (h/T below the table)."""
        depth = self.water_depth
        if depth is not None and depth / vessel.draught < MIN_DEPTH_RATIO:
            raise ValueError(
                f"plant: water_depth {depth:g} m is {depth / vessel.draught:.3g}"
                f" x the draught {vessel.draught:g} m; the shallow-water factors need h/T >= "
                f"{MIN_DEPTH_RATIO}"
            )

    def shallow_water(self, vessel: VesselParams) -> tuple[float, float, float, float]:
        """(Y_v, N_r, N_v, Y_r) factors of this depth for ``vessel`` (all 1 in deep water)."""
        if self.water_depth is None:
            return 1.0, 1.0, 1.0, 1.0
        self.check_vessel(vessel)
        return shallow_water_factors(self.water_depth / vessel.draught)

    def hull_forces(
        self,
        vessel: VesselParams,
        actuators: ActuatorLimits | None,
        resistance_factor: float = 1.0,
        cross_flow_factor: float = 1.0,
    ) -> HullForces | None:
        """The nonlinear hull and thruster terms for ``vessel``; None for the paper's model.

        ``actuators`` with a power model (``ActuatorLimits.power``) add its thrust envelope;
        None: force limits only. The factors (an episode's draws,
        :class:`~mooring_gym.randomisation.EpisodeParameters`) multiply the resistance curve
        and the cross-flow drag coefficient.
        """
        power = None if actuators is None else actuators.power
        if (
            self.surge_resistance == "linear"
            and not self.cross_flow_drag
            and not self.speed_scaled_lift
            and self.bow_half_speed is None
            and not self.shallow_water_resistance
            and not self.coriolis
            and power is None
        ):
            return None  # shallow water alone changes the linear coefficients only
        resistance = None
        if self.surge_resistance != "linear":
            resistance = ResistanceCoefficients.holtrop_mennen(
                vessel.lpp,
                vessel.beam,
                vessel.draught,
                vessel.mass / self.hull_form.rho_water,
                self.hull_form,
                wave=self.surge_resistance == "holtrop_mennen",
            )
            if resistance_factor != 1.0:
                resistance = dataclasses.replace(
                    resistance,
                    half_rho_s=resistance.half_rho_s * resistance_factor,
                    wave_scale=resistance.wave_scale * resistance_factor,
                )
        width = vessel.lpp / CROSS_FLOW_STRIPS
        positions = tuple(-0.5 * vessel.lpp + (i + 0.5) * width for i in range(CROSS_FLOW_STRIPS))
        scale = 0.0
        if self.cross_flow_drag:
            c_d = hoerner_drag_coefficient(vessel.beam, vessel.draught)
            # [A] the shallow-water factor of the sway derivative Y_v on the cross-flow drag too
            # (the data sheet: "twice that in shallow water").
            scale = (
                0.5
                * self.hull_form.rho_water
                * vessel.draught
                * c_d
                * self.shallow_water(vessel)[0]
                * cross_flow_factor
            )
        shallow = None
        if self.shallow_water_resistance and self.water_depth is not None:
            midship = self.hull_form.midship_coefficient * vessel.beam * vessel.draught
            shallow = ShallowWaterResistance.fit(self.water_depth, midship)
        coriolis = None
        if self.coriolis:
            coriolis = CoriolisTerms(
                mass=vessel.mass,
                surge_vr=vessel.mass - vessel.Y_vdot,
                surge_rr=-0.5 * (vessel.Y_rdot + vessel.N_vdot),
            )
        return HullForces(
            resistance=resistance,
            lift_reference_speed=LIFT_REFERENCE_SPEED if self.speed_scaled_lift else None,
            cross_flow=self.cross_flow_drag,
            cross_flow_scale=scale,
            strip_positions=positions,
            strip_width=width,
            bow_half_speed=self.bow_half_speed,
            shallow_resistance=shallow,
            coriolis=coriolis,
            propeller=None if power is None else power.envelope,
        )

    def replace(self, **changes: Any) -> PlantModel:
        """Return a copy with some fields overridden (validated like the original)."""
        return dataclasses.replace(self, **changes)


PAPER_PLANT = PlantModel(name="paper")
"""The paper's model: every effect off."""

REALISTIC_PLANT = PlantModel(
    name="realistic",
    # [S] Holtrop & Mennen (1982) with the ITTC-1957 line: the resistance curve sets the top speed.
    surge_resistance="holtrop_mennen",
    # [S] Hoerner's C_D by strip theory (Fossen 2021, §6.7): ≈ 216 kN in a 2 m/s beam current.
    cross_flow_drag=True,
    speed_scaled_lift=True,
    # [A] a typical inland port: h = 4 m, h/T = 1.54 loaded (the data sheet: "h ≈ 4 m").
    water_depth=4.0,
    # [S] Lackenby (1963) on the resistance curve at that depth.
    shallow_water_resistance=True,
    # [S] Fossen 2021, §6.3-6.4: C_RB(ν_r) and what Clarke's derivatives leave of C_A(ν_r).
    coriolis=True,
    # [A] propeller-speed response "of a few seconds" (data sheet): 2 s; one control step of
    # actuation delay (0.8 s); [A] the tunnel thruster halves at 1.25 m/s (published curves
    # fall to about half at 1-1.5 m/s).
    thrust_time_constant=2.0,
    dead_time_steps=1,
    bow_half_speed=1.25,
)
"""The hydrodynamics and thrusters of a real Kempenaar in port (no gusts, ideal sensors)."""

PLANT_PRESETS: dict[str, PlantModel] = {"paper": PAPER_PLANT, "realistic": REALISTIC_PLANT}


def resolve_plant(plant: str | PlantModel | Any) -> PlantModel:
    """The preset named ``plant``, ``plant`` itself, or a PlantModel from a mapping."""
    return resolve_preset("plant", plant, PLANT_PRESETS, PlantModel)
