"""Gusts: wind speed from the Harris spectrum, direction wander and a slowly varying current.

``gusts="none"`` (the default) keeps the paper's wind and current, constant per episode.
``gusts="standard"`` lets them vary in time around the episode's drawn (or given) mean, which
stays the scenario's:

- **wind speed** V(t) = V̄ + u′(t), u′ Gaussian with the Harris (1971) spectrum (as in Fossen
  2011, §8.1, and DNV-RP-C205, §2.3) of standard deviation σ_u = I_u V̄, realised by harmonic
  superposition (Shinozuka & Deodatis 1991: :func:`wind_speed_at`);
- **wind direction** θ̄ + θ′(t), θ′ a first-order Gauss–Markov process;
- **current** speed V̄_c (1 + ε(t)) and direction β̄ + β′(t), ε and β′ first-order Gauss–Markov
  processes (Fossen 2021, §10.3, the current model).

Why Harris: its spectral density is finite at zero frequency, so the wind has a finite integral
time scale (0.084 L/V̄: 15 s at 10 m/s), the slow gusts that push a vessel off its line; the
Davenport spectrum vanishes at zero frequency (an integral time scale of zero), and the NPD
spectrum is calibrated for one-hour means at sea. Its one length scale, L = 1800 m, needs no
height or fetch.

The series of an episode are drawn at reset from the vessel's own generator (after the
disturbance and the start) and computed for every step of the episode; step k acts with entry k.
The state keeps its water-relative velocity ν_r when the current changes: a floating hull
displaces its own mass, so the pressure gradient that accelerates the water accelerates the hull
alike (the Froude–Krylov and added-mass forces (m + m_A) v̇_c of a uniform current), and the
equations in ν_r are unchanged.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from mooring_gym.random_processes import gauss_markov
from mooring_gym.validation import as_count, as_number, require_range, require_text, resolve_preset

__all__ = [
    "GUST_PRESETS",
    "HARRIS_SHAPE_INTEGRAL",
    "NO_GUSTS",
    "STANDARD_GUSTS",
    "GustModel",
    "GustSeries",
    "current_processes",
    "gust_draws",
    "gust_series",
    "gusts_at",
    "harris_integral_time_scale",
    "harris_spectrum",
    "resolve_gusts",
    "shape_gusts",
    "wind_series",
    "wind_speed_at",
]

HARRIS_SHAPE_INTEGRAL = (
    2.0 ** (-1.0 / 3.0) * math.sqrt(math.pi) * math.gamma(1.0 / 3.0) / (2.0 * math.gamma(5.0 / 6.0))
)
"""∫₀^∞ (2 + x²)^(−5/6) dx (= 1.6695), which normalises Harris's shape to the variance σ²."""


def harris_spectrum(frequency: Any, sigma: float, mean_speed: float, length_scale: float) -> Any:
    """Harris's one-sided spectrum S(f) [(m/s)²/Hz] of the wind speed, of variance σ².

    S(f) = σ² (L/V̄) (2 + (f L/V̄)²)^(−5/6) / 1.6695: Harris's (1971) shape, 4κV̄L(2 + f̃²)^(−5/6),
    whose variance 6.68 κ V̄² is here set by the turbulence intensity instead of κ.
    """
    scale = length_scale / mean_speed
    f = np.asarray(frequency) * scale
    return sigma * sigma * scale * (2.0 + f * f) ** (-5.0 / 6.0) / HARRIS_SHAPE_INTEGRAL


def harris_integral_time_scale(mean_speed: float, length_scale: float) -> float:
    """T_u = S(0) / (4σ²) [s], the integral of the autocorrelation of Harris's wind speed."""
    return (length_scale / mean_speed) * 2.0 ** (-5.0 / 6.0) / (4.0 * HARRIS_SHAPE_INTEGRAL)


@dataclass(frozen=True)
class GustModel:
    """The time variation of wind and current (see the module docstring); defaults: standard.

    Attributes:
        name: Preset name.
        turbulence_intensity: I_u = σ_u / V̄ of the wind speed (0: a steady wind speed).
        length_scale: L of the Harris spectrum [m].
        components: Number of harmonics of the wind speed's realisation.
        lowest_frequency: Lower edge of the realised band [Hz].
        highest_frequency: Upper edge of the realised band [Hz] (below the control step's
            Nyquist frequency, 0.625 Hz).
        direction_ratio: σ_θ / I_u: the direction wander's standard deviation [rad] per unit of
            turbulence intensity (σ_v / σ_u of the lateral gust).
        direction_time_constant: τ of the direction wander [s]; None: the wind speed's integral
            time scale (the same eddies).
        current_speed_ratio: σ of the current speed / its mean (0: a steady current speed).
        current_direction_sigma: σ of the current's direction [deg].
        current_time_constant: τ of the current's speed and direction [s].
    """

    name: str = "custom"
    turbulence_intensity: float = 0.145
    length_scale: float = 1800.0
    components: int = 64
    lowest_frequency: float = 5.0e-4
    highest_frequency: float = 0.5
    direction_ratio: float = 0.8
    direction_time_constant: float | None = None
    current_speed_ratio: float = 0.1
    current_direction_sigma: float = 5.0
    current_time_constant: float = 300.0

    def __post_init__(self) -> None:
        require_text("GustModel", self, "name")
        require_range(
            "GustModel",
            self,
            {
                "turbulence_intensity": (0.0, 0.5),
                "length_scale": (10.0, 1.0e4),
                "lowest_frequency": (1.0e-5, 0.1),
                "highest_frequency": (1.0e-3, 0.625),
                "direction_ratio": (0.0, 2.0),
                "current_speed_ratio": (0.0, 0.5),
                "current_direction_sigma": (0.0, 45.0),
                "current_time_constant": (1.0, 1.0e5),
            },
        )
        n = as_count("GustModel.components", self.components, 1, 1024)
        object.__setattr__(self, "components", n)
        if self.lowest_frequency >= self.highest_frequency:
            raise ValueError(
                "GustModel.lowest_frequency must be below highest_frequency, got "
                f"{self.lowest_frequency!r} >= {self.highest_frequency!r}"
            )
        if self.direction_time_constant is not None:
            tau = as_number("GustModel.direction_time_constant", self.direction_time_constant)
            if not 1.0 <= tau <= 1.0e5:
                raise ValueError(
                    "GustModel.direction_time_constant must lie in [1, 1e5] s or be None, got "
                    f"{tau!r}"
                )
            object.__setattr__(self, "direction_time_constant", tau)

    @property
    def is_steady(self) -> bool:
        """Whether wind and current stay constant over an episode (the paper)."""
        return self.turbulence_intensity == 0.0 and self.steady_current

    @property
    def steady_current(self) -> bool:
        """Whether the current stays constant over an episode."""
        return self.current_speed_ratio == 0.0 and self.current_direction_sigma == 0.0

    @functools.cached_property
    def band(self) -> tuple[np.ndarray, np.ndarray]:
        """The harmonics' frequencies [Hz] (geometric bin centres) and bin widths [Hz].

        Log-spaced bins resolve the spectrum's three decades with few components (computed once
        per model).
        """
        edges = np.geomspace(self.lowest_frequency, self.highest_frequency, self.components + 1)
        return np.sqrt(edges[:-1] * edges[1:]), np.diff(edges)

    @functools.cached_property
    def angular_frequencies(self) -> np.ndarray:
        """2π fᵢ of the harmonics [rad/s] (computed once per model)."""
        return 2.0 * math.pi * self.band[0]

    def replace(self, **changes: Any) -> GustModel:
        """Return a copy with some fields overridden (validated like the original)."""
        return dataclasses.replace(self, **changes)


NO_GUSTS = GustModel(
    name="none",
    turbulence_intensity=0.0,
    direction_ratio=0.0,
    current_speed_ratio=0.0,
    current_direction_sigma=0.0,
)
"""Wind and current constant per episode (the paper)."""

STANDARD_GUSTS = GustModel(
    name="standard",
    # [S] EN 1991-1-4 §4.4: I_v = 1/ln(z/z₀) at z = 10 m (the wind's reference height) over
    # terrain category I, z₀ = 0.01 m (lakes, flat land without obstacles): a river port.
    turbulence_intensity=0.145,
    # [S] Harris (1971): L = 1800 m.
    length_scale=1800.0,
    # [S] σ_v/σ_u ≈ 0.8 in the neutral surface layer (Panofsky & Dutton 1984: σ_u ≈ 2.4 u*,
    # σ_v ≈ 1.9 u*): the wander's σ_θ ≈ σ_v / V̄ = 0.8 I_u (6.6°).
    direction_ratio=0.8,
    # [A] the current: σ 10 % of its speed and 5° of direction, changing over 5 minutes
    # (Fossen's first-order model; no measured port series for this route).
    current_speed_ratio=0.1,
    current_direction_sigma=5.0,
    current_time_constant=300.0,
)
"""The standard gust model: Harris gusts, direction wander, a slowly varying current."""

GUST_PRESETS: dict[str, GustModel] = {"none": NO_GUSTS, "standard": STANDARD_GUSTS}


def resolve_gusts(gusts: str | GustModel | Any) -> GustModel:
    """The preset named ``gusts``, ``gusts`` itself, or a GustModel from a mapping."""
    return resolve_preset("gusts", gusts, GUST_PRESETS, GustModel)


class GustSeries(NamedTuple):
    """An episode's gusts (see :func:`gust_series`); ``steps`` rows from t = 0.

    Attributes:
        amplitudes: (M,) aᵢ of the wind speed's harmonics [m/s] (zeros: a steady speed).
        phases: (M,) φᵢ [rad].
        mean_speed: V̄ [m/s].
        direction: (steps, 2) cos and sin of the wind's direction (towards) at each step.
        current: (steps, 2) the current (north, east) at each step [m/s].
        steady_wind: The mean wind (north, east) [m/s] if the wind is steady, else None.
    """

    amplitudes: np.ndarray
    phases: np.ndarray
    mean_speed: float
    direction: np.ndarray
    current: np.ndarray
    steady_wind: tuple[float, float] | None


def gust_series(
    model: GustModel,
    wind: tuple[float, float],
    current: tuple[float, float],
    rng: np.random.Generator,
    steps: int,
    dt: float,
    max_current: float,
) -> GustSeries:
    """An episode's gusts around the means ``wind`` and ``current`` (north, east) [m/s].

    The draws from ``rng`` are the same in number whatever the means: the harmonics' phases
    (uniform on [0, 2π)), then standard normals for the direction wander, the current's speed and
    its direction (``steps`` each). The direction and the current are computed for every step at
    once; the wind speed's harmonics step by step (:func:`wind_at`), which costs less than the
    (steps × M) table for the steps an episode does not reach. The current's speed stays within
    [0, ``max_current``].
    """
    phases, noise = gust_draws(model, rng, steps)
    return shape_gusts(model, wind, current, phases, noise, dt, max_current)


def gust_draws(
    model: GustModel, rng: np.random.Generator, steps: int
) -> tuple[np.ndarray, np.ndarray]:
    """An episode's random numbers of the gusts, in the order drawn.

    The harmonics' phases (uniform on [0, 2π)), then (3, ``steps``) standard normals (the
    direction wander, the current's speed and its direction).
    """
    return 2.0 * math.pi * rng.random(model.components), rng.standard_normal((3, steps))


def current_processes(
    model: GustModel, noise: np.ndarray, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """The current's relative speed and direction processes [-, rad] of the noise's rows 1–2.

    ``noise`` is (3, steps) of :func:`gust_draws`, or (k, 3, steps) of k vessels at once (the
    filter runs along the last axis: the same bits per vessel).
    """
    tau = model.current_time_constant
    ratio = gauss_markov(noise[..., 1, :], model.current_speed_ratio, tau, dt)
    angle = gauss_markov(noise[..., 2, :], math.radians(model.current_direction_sigma), tau, dt)
    return ratio, angle


def shape_gusts(
    model: GustModel,
    wind: tuple[float, float],
    current: tuple[float, float],
    phases: np.ndarray,
    noise: np.ndarray,
    dt: float,
    max_current: float,
    processes: tuple[np.ndarray, np.ndarray] | None = None,
) -> GustSeries:
    """The :class:`GustSeries` of an episode's draws (:func:`gust_draws`) around its means.

    ``processes``: the current's :func:`current_processes` of ``noise`` where the caller has
    them (a batch of vessels); else computed here.
    """
    steps = noise.shape[-1]
    mean_speed = math.hypot(*wind)
    amplitudes = np.zeros(model.components)
    steady_wind: tuple[float, float] | None = (float(wind[0]), float(wind[1]))
    direction = np.zeros((steps, 2))
    if mean_speed > 0.0 and model.turbulence_intensity > 0.0:
        sigma = model.turbulence_intensity * mean_speed
        frequencies, widths = model.band
        density = harris_spectrum(frequencies, sigma, mean_speed, model.length_scale)
        amplitudes = np.sqrt(2.0 * density * widths)
        tau = model.direction_time_constant
        if tau is None:
            tau = harris_integral_time_scale(mean_speed, model.length_scale)
        sigma_theta = model.direction_ratio * model.turbulence_intensity
        angle = math.atan2(wind[1], wind[0]) + gauss_markov(noise[0], sigma_theta, tau, dt)
        direction = np.stack([np.cos(angle), np.sin(angle)], axis=1)
        steady_wind = None
    # A steady current keeps the mean's own bits (a polar round trip would round them).
    current_series = np.tile(np.asarray(current, dtype=float), (steps, 1))
    c_mean = math.hypot(*current)
    if c_mean > 0.0 and not model.steady_current:
        ratio, angle_offset = (
            current_processes(model, noise, dt) if processes is None else processes
        )
        c_speed = np.clip(c_mean * (1.0 + ratio), 0.0, max_current)
        c_angle = math.atan2(current[1], current[0]) + angle_offset
        current_series = np.stack([c_speed * np.cos(c_angle), c_speed * np.sin(c_angle)], axis=1)
    return GustSeries(amplitudes, phases, mean_speed, direction, current_series, steady_wind)


def wind_speed_at(
    model: GustModel,
    amplitudes: np.ndarray,
    phases: np.ndarray,
    mean_speed: Any,
    time: Any,
    max_wind: float,
) -> Any:
    """V(t) = V̄ + Σᵢ aᵢ cos(2π fᵢ t + φᵢ), held within [0, ``max_wind``] [m/s].

    One episode (``amplitudes`` of shape (M,), a float ``time``) or a batch ((N, M) and (N, 1)
    times); the same element-wise operations and the same row sums either way, so they round
    alike.
    """
    gust = np.sum(amplitudes * np.cos(model.angular_frequencies * time + phases), axis=-1)
    # minimum(maximum()) is np.clip's value at a tenth of its call overhead (a step's cost).
    return np.minimum(np.maximum(mean_speed + gust, 0.0), max_wind)


def gusts_at(
    model: GustModel, series: GustSeries, step: int, dt: float, max_wind: float
) -> tuple[tuple[float, float], tuple[float, float]]:
    """The wind and the current (north, east) [m/s] of one episode's step ``step``."""
    wind = series.steady_wind
    if wind is None:
        speed = float(
            wind_speed_at(
                model, series.amplitudes, series.phases, series.mean_speed, step * dt, max_wind
            )
        )
        cos, sin = series.direction[step]
        wind = (speed * float(cos), speed * float(sin))
    return wind, (float(series.current[step, 0]), float(series.current[step, 1]))


def wind_series(model: GustModel, series: GustSeries, dt: float, max_wind: float) -> np.ndarray:
    """The wind (north, east) [m/s] of every step of ``series`` at once (for plots, statistics).

    The same values as :func:`gusts_at` step by step, to rounding (its harmonics are summed in
    blocks of steps here).
    """
    steps = len(series.direction)
    if series.steady_wind is not None:
        return np.tile(np.asarray(series.steady_wind), (steps, 1))
    speed = np.empty(steps)
    for start in range(0, steps, 4096):
        t = dt * np.arange(start, min(start + 4096, steps))[:, None]
        speed[start : start + 4096] = wind_speed_at(
            model, series.amplitudes, series.phases, series.mean_speed, t, max_wind
        )
    return speed[:, None] * series.direction
