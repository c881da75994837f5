"""Disturbance scenarios (the paper's Table 2) and their per-episode randomisation."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mooring_gym.validation import require_numbers, resolve_preset
from mooring_gym.wind import BLENDERMANN_CARGO_LOADED, COEFFICIENT_RANGES, WindCoefficients

__all__ = ["SCENARIOS", "Disturbance", "Scenario", "resolve_scenario", "sample_disturbance"]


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
        require_numbers("Scenario", self, ("wind_speed", "current_speed"), strict=False)


SCENARIOS: dict[str, Scenario] = {
    "none": Scenario("none", 0.0, 0.0),
    "mild": Scenario("mild", 10.0, 1.0),
    "heavy": Scenario("heavy", 20.0, 2.0),
}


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
        for name in ("wind", "current"):
            value = tuple(float(c) for c in getattr(self, name))
            if len(value) != 2 or not all(math.isfinite(c) for c in value):
                raise ValueError(
                    f"Disturbance.{name} must be a finite (north, east) velocity "
                    f"in m/s, got {getattr(self, name)!r}"
                )
            object.__setattr__(self, name, value)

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
        return {
            "wind_north": self.wind[0],
            "wind_east": self.wind[1],
            "wind_speed": self.wind_speed,
            "wind_towards_rad": math.atan2(self.wind[1], self.wind[0]),
            "current_north": self.current[0],
            "current_east": self.current[1],
            "current_speed": self.current_speed,
            "current_towards_rad": math.atan2(self.current[1], self.current[0]),
            "c_x": self.coefficients.c_x,
            "c_y": self.coefficients.c_y,
            "c_n": self.coefficients.c_n,
        }


def sample_disturbance(
    scenario: Scenario,
    rng: np.random.Generator,
    randomize_coefficients: bool = False,
    coefficients: WindCoefficients = BLENDERMANN_CARGO_LOADED,
) -> Disturbance:
    """Draw one episode's disturbance of ``scenario`` from ``rng``.

    Wind and current directions are independent and uniform on [0, 2π) (the paper: "random
    directions"); with ``randomize_coefficients`` c_x, c_y and c_n are drawn uniformly from their
    Fossen (2011) ranges, otherwise ``coefficients`` is used. The draws happen in a fixed order and
    even for zero speeds, so that a seed gives the same start state in every scenario.
    """
    wind_dir, current_dir = rng.uniform(0.0, 2.0 * math.pi, size=2)
    # Always draw the coefficients: the stream of random numbers then does not depend on the flag.
    drawn = [rng.uniform(*COEFFICIENT_RANGES[k]) for k in ("c_x", "c_y", "c_n")]
    if randomize_coefficients:
        coefficients = WindCoefficients(*(float(c) for c in drawn))
    return Disturbance(
        wind=(scenario.wind_speed * math.cos(wind_dir), scenario.wind_speed * math.sin(wind_dir)),
        current=(
            scenario.current_speed * math.cos(current_dir),
            scenario.current_speed * math.sin(current_dir),
        ),
        coefficients=coefficients,
    )
