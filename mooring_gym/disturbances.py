"""Disturbance scenarios (the paper's Table 2) and their per-episode randomisation."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mooring_gym.validation import (
    as_pair,
    require_range,
    require_text,
    resolve_option,
    resolve_preset,
)
from mooring_gym.wind import BLENDERMANN_CARGO_LOADED, COEFFICIENT_RANGES, WindCoefficients

__all__ = [
    "DISTURBANCE_DRAWS",
    "SCENARIOS",
    "Disturbance",
    "Scenario",
    "disturbance_numbers",
    "disturbance_summary",
    "disturbance_vectors",
    "draw_disturbance_numbers",
    "resolve_scenario",
    "sample_disturbance",
]


MAX_WIND_SPEED = 50.0
"""Largest accepted wind speed [m/s]: well above hurricane force (Beaufort 12 from 32.7 m/s,
WMO), where no port operates; the bound keeps every accepted input physical."""
MAX_CURRENT_SPEED = 5.0
"""Largest accepted current speed [m/s]: above the fastest river currents of navigable inland
waterways (the Rhine's is about 3 m/s at high water) and most tidal streams."""


@dataclass(frozen=True)
class Scenario:
    """A disturbance level: wind and current speeds; their directions are drawn per episode.

    Attributes:
        name: Scenario name.
        wind_speed: True wind speed ‖v_a‖ [m/s].
        current_speed: Current speed ‖v_c‖ [m/s].
    """

    name: str
    wind_speed: float
    current_speed: float

    def __post_init__(self) -> None:
        require_text("Scenario", self, "name")
        require_range(
            "Scenario",
            self,
            {"wind_speed": (0.0, MAX_WIND_SPEED), "current_speed": (0.0, MAX_CURRENT_SPEED)},
        )


SCENARIOS: dict[str, Scenario] = {
    "none": Scenario("none", 0.0, 0.0),
    "mild": Scenario("mild", 10.0, 1.0),
    "heavy": Scenario("heavy", 20.0, 2.0),
}


def as_velocity(name: str, value: Any, limit: float) -> tuple[float, float]:
    """A (north, east) velocity [m/s] of at most ``limit`` m/s; else ValueError naming it."""
    north, east = as_pair(name, value, "m/s")
    # The relative slack admits a vector drawn at exactly the limit speed, whose norm rounds up.
    if math.hypot(north, east) > limit * (1.0 + 1e-12):
        raise ValueError(f"{name}: speed {math.hypot(north, east):g} m/s exceeds {limit:g} m/s")
    return north, east


def resolve_scenario(scenario: str | Scenario) -> Scenario:
    """Return the scenario named ``scenario`` or the object itself; unknown names raise."""
    return resolve_preset("scenario", scenario, SCENARIOS, Scenario)


@dataclass(frozen=True)
class Disturbance:
    """Wind and current of one episode, constant in time, in the earth frame [north, east].

    Attributes:
        wind: Velocity the air moves with, v_a [m/s] (a wind *from* the south is (+V, 0)).
        current: Velocity the water moves with, v_c [m/s].
        coefficients: Wind coefficients of eq. (4).
    """

    wind: tuple[float, float] = (0.0, 0.0)
    current: tuple[float, float] = (0.0, 0.0)
    coefficients: WindCoefficients = field(default=BLENDERMANN_CARGO_LOADED)

    def __post_init__(self) -> None:
        for name, limit in (("wind", MAX_WIND_SPEED), ("current", MAX_CURRENT_SPEED)):
            value = as_velocity(f"Disturbance.{name}", getattr(self, name), limit)
            object.__setattr__(self, name, value)
        coefficients = resolve_option(
            "Disturbance.coefficients", self.coefficients, WindCoefficients
        )
        object.__setattr__(self, "coefficients", coefficients)

    @property
    def wind_speed(self) -> float:
        """‖v_a‖ [m/s]."""
        return math.hypot(*self.wind)

    @property
    def current_speed(self) -> float:
        """‖v_c‖ [m/s]."""
        return math.hypot(*self.current)

    def as_dict(self) -> dict[str, float]:
        """Flat, JSON-friendly view (velocities and directions the air and water move towards)."""
        c = self.coefficients
        return disturbance_summary(*self.wind, *self.current, c.c_x, c.c_y, c.c_n)


_DRAW_LOW = np.array([0.0, 0.0, *(COEFFICIENT_RANGES[k][0] for k in ("c_x", "c_y", "c_n"))])
_DRAW_RANGE = np.array(
    [
        2.0 * math.pi,
        2.0 * math.pi,
        *(np.diff(COEFFICIENT_RANGES[k])[0] for k in ("c_x", "c_y", "c_n")),
    ]
)
DISTURBANCE_DRAWS = 5
"""Standard uniform numbers one episode's disturbance takes from the generator."""


def disturbance_numbers(uniform: np.ndarray) -> np.ndarray:
    """The disturbance numbers of :func:`draw_disturbance_numbers` from standard uniforms.

    ``uniform`` has shape (..., 5). ``low + (high − low) · u`` is NumPy's own ``uniform``
    formula, so a batch gives the same bits as one ``rng.uniform`` call per number.
    """
    return _DRAW_LOW + _DRAW_RANGE * uniform


def draw_disturbance_numbers(rng: np.random.Generator) -> tuple[float, ...]:
    """The random numbers of one episode's disturbance, in their fixed order.

    Wind and current directions [rad], independent and uniform on [0, 2π) (the paper: "random
    directions"), then c_x, c_y, c_n uniform on their Fossen (2011) ranges. They are drawn even for
    zero speeds or fixed coefficients, so the stream of random numbers (and the start state drawn
    after it) does not depend on the scenario.
    """
    return tuple(float(v) for v in disturbance_numbers(rng.random(DISTURBANCE_DRAWS)))


def disturbance_vectors(
    scenario: Scenario, wind_dir: Any, current_dir: Any, ops: Any = math
) -> tuple[Any, Any, Any, Any]:
    """Wind and current velocities (north, east) [m/s] of the scenario's speeds and directions."""
    return (
        scenario.wind_speed * ops.cos(wind_dir),
        scenario.wind_speed * ops.sin(wind_dir),
        scenario.current_speed * ops.cos(current_dir),
        scenario.current_speed * ops.sin(current_dir),
    )


def disturbance_summary(
    wind_n: Any,
    wind_e: Any,
    current_n: Any,
    current_e: Any,
    c_x: Any,
    c_y: Any,
    c_n: Any,
    ops: Any = math,
) -> dict[str, Any]:
    """The flat view of ``Disturbance.as_dict`` (floats, or arrays of episodes)."""
    return {
        "wind_north": wind_n,
        "wind_east": wind_e,
        "wind_speed": ops.hypot(wind_n, wind_e),
        "wind_towards_rad": ops.atan2(wind_e, wind_n),
        "current_north": current_n,
        "current_east": current_e,
        "current_speed": ops.hypot(current_n, current_e),
        "current_towards_rad": ops.atan2(current_e, current_n),
        "c_x": c_x,
        "c_y": c_y,
        "c_n": c_n,
    }


def sample_disturbance(
    scenario: Scenario,
    rng: np.random.Generator,
    randomize_coefficients: bool = False,
    coefficients: WindCoefficients = BLENDERMANN_CARGO_LOADED,
) -> Disturbance:
    """Draw one episode's disturbance of ``scenario`` from ``rng``.

    The numbers are those of :func:`draw_disturbance_numbers`; the wind coefficients are the drawn
    ones with ``randomize_coefficients``, otherwise ``coefficients``.
    """
    wind_dir, current_dir, *drawn = draw_disturbance_numbers(rng)
    if randomize_coefficients:
        coefficients = WindCoefficients(*drawn)
    wn, we, cn, ce = disturbance_vectors(scenario, wind_dir, current_dir)
    return Disturbance(wind=(wn, we), current=(cn, ce), coefficients=coefficients)
