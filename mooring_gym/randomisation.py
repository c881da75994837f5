"""Parameter randomisation: the loading condition and the hull's coefficients drawn per episode.

A model is never the ship: its loading changes from voyage to voyage, and its added masses,
damping and resistance are regressions with a spread. ``PlantModel.randomisation`` draws, at
each reset and from the episode's own generator, after every other draw:

- **the loading condition**: the draught T uniform in a range within the data sheet's ballast
  (1.4 m) and loaded (2.6 m) draughts [S: RVW 2020 Table 2]. The vessel's mass, inertia, added
  masses, damping and wind areas follow T along the line between the two presets, as ratios
  applied to the env's vessel (:func:`vessel_at_draught`) [A: linear in T between the data
  sheet's two conditions; the derived values are Clarke's regressions at the two draughts];
- **factors on the coefficients**, each uniform in [1 − w, 1 + w]: the added masses, the
  sway/yaw lift damping, the surge resistance, the cross-flow drag and the wind areas
  (:class:`EpisodeParameters`).

The drawn vessel drives the plant (the dynamics, the shallow-water ratio h/T, the hull terms,
the wind load); the NMPC keeps predicting with the nominal vessel, as a real controller would.
Every corner of the ranges is checked at construction (positive-definite M and D_L, a stable
integration step), which covers the whole box: M and D_L are affine in T and in each factor.
"""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from mooring_gym.validation import as_number, require_text, resolve_preset
from mooring_gym.vessel import KEMPENAAR_BALLAST, KEMPENAAR_LOADED, VesselParams

__all__ = [
    "FACTOR_NAMES",
    "NO_RANDOMISATION",
    "RANDOMISATION_DRAWS",
    "RANDOMISATION_PRESETS",
    "STANDARD_RANDOMISATION",
    "EpisodeParameters",
    "ParameterRandomisation",
    "draw_parameters",
    "episode_vessel",
    "resolve_randomisation",
    "vessel_at_draught",
]

LOADING_FIELDS = (
    "mass",
    "inertia_z",
    "X_udot",
    "Y_vdot",
    "Y_rdot",
    "N_vdot",
    "N_rdot",
    "d11",
    "d22",
    "d23",
    "d32",
    "d33",
    "area_frontal",
    "area_lateral",
)
"""The vessel's fields that follow the loading condition (the rest is the hull's geometry)."""

ADDED_MASS_FIELDS = ("X_udot", "Y_vdot", "Y_rdot", "N_vdot", "N_rdot")
LIFT_DAMPING_FIELDS = ("d22", "d23", "d32", "d33")
WIND_AREA_FIELDS = ("area_frontal", "area_lateral")

MAX_SPREAD = 0.5
"""Largest accepted half-width w of a factor's range [-] (±50 %)."""

RANDOMISATION_DRAWS = 6
"""Uniform numbers per episode: the draught and the five factors, in that order, always all six
(a zero-width range uses its number too), so the stream is the same whatever is switched on."""


@dataclass(frozen=True)
class ParameterRandomisation:
    """The ranges of the per-episode draws (see the module docstring); defaults: "standard".

    Attributes:
        name: Preset name.
        draught: (low, high) draught range [m] within the presets' [1.4, 2.6], or None to keep
            the vessel's own loading.
        added_mass: Half-width w of the factor on the added masses X_u̇, Y_v̇, Y_ṙ, N_v̇, N_ṙ [-].
        lift_damping: Half-width of the factor on D_L's sway/yaw entries d22, d23, d32, d33 [-].
        resistance: Half-width of the factor on the surge resistance (d11, or the resistance
            curve of the plant) [-].
        cross_flow_drag: Half-width of the factor on the cross-flow drag coefficient C_D [-].
        wind_area: Half-width of the factor on the wind areas A_x, A_y [-].
    """

    name: str = "standard"
    # [S] RVW 2020 Table 2: a Kempenaar sails between 1.4 m (ballast) and 2.6 m (loaded).
    draught: tuple[float, float] | None = (KEMPENAAR_BALLAST.draught, KEMPENAAR_LOADED.draught)
    # [A] ±10 %: the added masses are potential-flow quantities, better predicted than damping.
    added_mass: float = 0.1
    # [A] ±20 %: the spread of empirical linear-derivative regressions for one hull (Clarke et
    # al. 1983 fit a scatter of that order; Loaded B/T = 2.54 is at the edge of their range).
    lift_damping: float = 0.2
    # [A] ±10 %: Holtrop & Mennen's estimate for a hull of regression form.
    resistance: float = 0.1
    # [A] ±20 %: Hoerner's 2-D C_D on a 3-D hull near a bottom.
    cross_flow_drag: float = 0.2
    # [S] ±25 %: the data sheet's accuracy of the box-model wind areas.
    wind_area: float = 0.25

    def __post_init__(self) -> None:
        require_text("ParameterRandomisation", self, "name")
        for name in ("added_mass", "lift_damping", "resistance", "cross_flow_drag", "wind_area"):
            spread = as_number(f"ParameterRandomisation.{name}", getattr(self, name))
            if not 0.0 <= spread <= MAX_SPREAD:
                raise ValueError(
                    f"ParameterRandomisation.{name} must lie in [0, {MAX_SPREAD:g}] (the factor's "
                    f"half-width), got {spread!r}"
                )
            object.__setattr__(self, name, spread)
        if self.draught is not None:
            low, high = _draught_range(self.draught)
            object.__setattr__(self, "draught", (low, high))

    @property
    def factor_spreads(self) -> tuple[float, float, float, float, float]:
        """(added mass, lift damping, resistance, cross-flow drag, wind area) half-widths."""
        return (
            self.added_mass,
            self.lift_damping,
            self.resistance,
            self.cross_flow_drag,
            self.wind_area,
        )

    def corners(self, vessel: VesselParams) -> list[EpisodeParameters]:
        """The parameters at every corner of the ranges (the checks at construction)."""
        draughts = (vessel.draught,) if self.draught is None else self.draught
        spans = [(1.0 - w, 1.0 + w) for w in self.factor_spreads]
        corners = []
        for draught in draughts:
            for a, b, c, d, e in itertools.product(*spans):
                factors = (a, b, c, d, e)
                try:
                    corners.append(episode_vessel(vessel, draught, factors))
                except ValueError as exc:
                    if str(exc).startswith("randomisation"):
                        raise
                    raise ValueError(
                        f"randomisation: a draw would give a vessel that is refused (draught "
                        f"{draught:g} m, factors {dict(zip(FACTOR_NAMES, factors, strict=True))}"
                        f"): {exc}"
                    ) from None
        return corners

    def replace(self, **changes: Any) -> ParameterRandomisation:
        """Return a copy with some fields overridden (validated like the original)."""
        return dataclasses.replace(self, **changes)


def _draught_range(value: Any) -> tuple[float, float]:
    low_bound, high_bound = KEMPENAAR_BALLAST.draught, KEMPENAAR_LOADED.draught
    if isinstance(value, str | bytes) or not hasattr(value, "__len__") or len(value) != 2:
        raise ValueError(
            f"ParameterRandomisation.draught must be a (low, high) pair in m or None, got {value!r}"
        )
    low = as_number("ParameterRandomisation.draught[0]", value[0])
    high = as_number("ParameterRandomisation.draught[1]", value[1])
    if not low_bound <= low <= high <= high_bound:
        raise ValueError(
            f"ParameterRandomisation.draught must satisfy {low_bound:g} <= low <= high <= "
            f"{high_bound:g} m (the data sheet's ballast and loaded draughts), got {value!r}"
        )
    return low, high


NO_RANDOMISATION = None
"""``randomisation="none"``: the vessel of the env every episode."""

STANDARD_RANDOMISATION = ParameterRandomisation()
"""Loading between ballast and loaded, coefficient factors of the class's docstring."""

RANDOMISATION_PRESETS: dict[str, ParameterRandomisation | None] = {
    "none": NO_RANDOMISATION,
    "standard": STANDARD_RANDOMISATION,
}


def resolve_randomisation(value: Any) -> ParameterRandomisation | None:
    """None for ``"none"``/None, the preset named ``value``, ``value`` itself, or from a mapping."""
    if value is None or (isinstance(value, str) and value == "none"):
        return None
    presets = {k: v for k, v in RANDOMISATION_PRESETS.items() if v is not None}
    try:
        return resolve_preset("randomisation", value, presets, ParameterRandomisation)
    except ValueError as exc:
        if isinstance(value, str):
            raise ValueError(
                f"randomisation must be 'none', 'standard', a ParameterRandomisation or a "
                f"mapping of its fields, got {value!r}"
            ) from None
        raise exc


FACTOR_NAMES = ("added_mass", "lift_damping", "resistance", "cross_flow_drag", "wind_area")
"""The drawn factors, in the order of the draws."""


class EpisodeParameters(NamedTuple):
    """One episode's drawn vessel and the factors it was drawn with.

    Attributes:
        vessel: The episode's vessel (loading and the vessel's factors applied).
        factors: The factors of :data:`FACTOR_NAMES` [-]; the resistance and cross-flow drag
            factors also scale the plant's hull terms (``PlantModel.episode_hull``).
    """

    vessel: VesselParams
    factors: tuple[float, float, float, float, float]

    @property
    def resistance(self) -> float:
        """The factor on the surge resistance [-]."""
        return self.factors[2]

    @property
    def cross_flow_drag(self) -> float:
        """The factor on the cross-flow drag coefficient [-]."""
        return self.factors[3]

    def as_dict(self) -> dict[str, float]:
        """The draught [m], the displacement mass [kg] and the factors, by name."""
        return {
            "draught": self.vessel.draught,
            "mass": self.vessel.mass,
            **dict(zip(FACTOR_NAMES, self.factors, strict=True)),
        }


def vessel_at_draught(vessel: VesselParams, draught: float) -> VesselParams:
    """``vessel`` at the draught T [m]: the loading fields times the presets' ratio T/T_vessel.

    Each field of :data:`LOADING_FIELDS` is multiplied by p(T)/p(T_v), where p is the line
    through the ballast and loaded presets' values and T_v the vessel's own draught; the
    presets themselves map onto each other. Geometry (lengths, beam, thruster positions) stays.
    """
    t_low, t_high = KEMPENAAR_BALLAST.draught, KEMPENAAR_LOADED.draught
    if not t_low <= vessel.draught <= t_high:
        raise ValueError(
            f"randomisation: the loading draw needs a vessel draught in [{t_low:g}, {t_high:g}] "
            f"m (the data sheet's conditions), got {vessel.draught!r}; set draught=None"
        )
    if draught == vessel.draught:
        return vessel
    w_to = (draught - t_low) / (t_high - t_low)
    w_from = (vessel.draught - t_low) / (t_high - t_low)
    changes: dict[str, Any] = {"draught": draught}
    for name in LOADING_FIELDS:
        low, high = getattr(KEMPENAAR_BALLAST, name), getattr(KEMPENAAR_LOADED, name)
        ratio = (low + w_to * (high - low)) / (low + w_from * (high - low))
        changes[name] = getattr(vessel, name) * ratio
    return vessel.replace(**changes)


def episode_vessel(
    vessel: VesselParams, draught: float, factors: tuple[float, float, float, float, float]
) -> EpisodeParameters:
    """The episode's parameters from a draught [m] and the factors of :data:`FACTOR_NAMES`."""
    added, lift, resistance, _, wind = factors
    loaded = vessel_at_draught(vessel, draught)
    changes = {name: getattr(loaded, name) * added for name in ADDED_MASS_FIELDS}
    changes.update({name: getattr(loaded, name) * lift for name in LIFT_DAMPING_FIELDS})
    changes.update({name: getattr(loaded, name) * wind for name in WIND_AREA_FIELDS})
    changes["d11"] = loaded.d11 * resistance
    return EpisodeParameters(loaded.replace(**changes), factors)


def draw_parameters(
    randomisation: ParameterRandomisation, vessel: VesselParams, rng: np.random.Generator
) -> EpisodeParameters:
    """One episode's parameters from :data:`RANDOMISATION_DRAWS` uniform numbers of ``rng``."""
    u = rng.random(RANDOMISATION_DRAWS).tolist()
    if randomisation.draught is None:
        draught = vessel.draught
    else:
        low, high = randomisation.draught
        draught = low + (high - low) * u[0]
    a, b, c, d, e = (
        1.0 + w * (2.0 * x - 1.0) for w, x in zip(randomisation.factor_spreads, u[1:], strict=True)
    )
    return episode_vessel(vessel, draught, (a, b, c, d, e))
