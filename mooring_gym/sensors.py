"""Sensors: what the controller is told of the state, with noise and delay.

``sensors="ideal"`` (the default) reports the exact state (the paper). ``"rtk"`` and ``"dgps"``
report the state [x, y, ψ, u_r, v_r, r] as a GNSS receiver with a dual-antenna heading, its
velocity and a rate gyro would: each component plus Gaussian noise (the position's as a
first-order Gauss–Markov process where its errors are correlated in time), the whole state
``delay_steps`` control steps old. The observation and ``measurement()`` carry the reported
state and the route tracking of it (closest point, CTE, HE, distance to go, over-ground speeds);
the KPIs, the reward, termination and ``info["state"]`` use the truth.

The noise series of an episode are drawn at reset from the vessel's own generator (after the
disturbance, the start and the gusts), for every step; the speed noise is on the body-frame
velocities u_r, v_r (a GNSS velocity rotated by the heading, less the known current).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from mooring_gym.random_processes import gauss_markov
from mooring_gym.validation import as_count, require_range, require_text, resolve_preset

__all__ = [
    "IDEAL_SENSORS",
    "MAX_DELAY_STEPS",
    "SENSOR_PRESETS",
    "SensorModel",
    "reported_state",
    "resolve_sensors",
    "sensor_noise",
    "shape_sensor_noise",
]

MAX_DELAY_STEPS = 25
"""Largest accepted measurement delay [control steps] (20 s)."""


@dataclass(frozen=True)
class SensorModel:
    """Noise (one standard deviation) and delay of the reported state; defaults: ideal.

    Attributes:
        name: Preset name.
        position_sigma: σ of the north and east position [m].
        position_time_constant: τ of the position error's Gauss–Markov process [s] (0: white).
        heading_sigma: σ of the heading [deg].
        speed_sigma: σ of the surge and sway speeds [m/s].
        yaw_rate_sigma: σ of the yaw rate [deg/s].
        delay_steps: Age of the reported state [control steps of 0.8 s].
    """

    name: str = "custom"
    position_sigma: float = 0.0
    position_time_constant: float = 0.0
    heading_sigma: float = 0.0
    speed_sigma: float = 0.0
    yaw_rate_sigma: float = 0.0
    delay_steps: int = 0

    def __post_init__(self) -> None:
        require_text("SensorModel", self, "name")
        require_range(
            "SensorModel",
            self,
            {
                "position_sigma": (0.0, 5.0),
                "position_time_constant": (0.0, 1.0e4),
                "heading_sigma": (0.0, 10.0),
                "speed_sigma": (0.0, 2.0),
                "yaw_rate_sigma": (0.0, 10.0),
            },
        )
        k = as_count("SensorModel.delay_steps", self.delay_steps, 0, MAX_DELAY_STEPS)
        object.__setattr__(self, "delay_steps", k)

    @property
    def is_ideal(self) -> bool:
        """Whether the reported state is the exact state (no noise, no delay)."""
        return self.delay_steps == 0 and not self.noisy

    @property
    def noisy(self) -> bool:
        """Whether any component has noise."""
        return any(sigma > 0.0 for sigma in self.sigmas())

    def sigmas(self) -> tuple[float, float, float, float, float, float]:
        """σ of [x, y, ψ, u_r, v_r, r] in the state's units [m, m, rad, m/s, m/s, rad/s]."""
        p, s = self.position_sigma, self.speed_sigma
        return p, p, math.radians(self.heading_sigma), s, s, math.radians(self.yaw_rate_sigma)

    def replace(self, **changes: Any) -> SensorModel:
        """Return a copy with some fields overridden (validated like the original)."""
        return dataclasses.replace(self, **changes)


IDEAL_SENSORS = SensorModel(name="ideal")
"""The exact state, at once (the paper)."""

SENSOR_PRESETS: dict[str, SensorModel] = {
    "ideal": IDEAL_SENSORS,
    "rtk": SensorModel(
        name="rtk",
        # [S] RTK GNSS 0.01–0.03 m σ (data sheet): 0.02 m, white [A].
        position_sigma=0.02,
        # [S] dual-antenna GNSS heading 0.1–0.2° σ (data sheet): the better end with RTK.
        heading_sigma=0.1,
        # [A] GNSS Doppler velocity about 0.02 m/s σ; a MEMS rate gyro about 0.05 °/s.
        speed_sigma=0.02,
        yaw_rate_sigma=0.05,
        # [S] latencies of 0.05–0.2 s at 10 Hz (data sheet): under one 0.8 s step, so none.
        delay_steps=0,
    ),
    "dgps": SensorModel(
        name="dgps",
        # [S] DGPS 0.5–1 m σ (data sheet): 0.75 m, [A] correlated over a minute (its residual
        # atmospheric and multipath errors drift; white noise would average away).
        position_sigma=0.75,
        position_time_constant=60.0,
        # [S] dual-antenna heading 0.1–0.2° σ: the worse end.
        heading_sigma=0.2,
        # [A] velocity 0.05 m/s σ, rate gyro 0.1 °/s.
        speed_sigma=0.05,
        yaw_rate_sigma=0.1,
        # [A] 1 Hz fixes and up to 0.2 s latency (data sheet): a fix is about 0.7 s old when a
        # step reads it, one control step.
        delay_steps=1,
    ),
}


def resolve_sensors(sensors: str | SensorModel | Any) -> SensorModel:
    """The preset named ``sensors``, ``sensors`` itself, or a SensorModel from a mapping."""
    return resolve_preset("sensors", sensors, SENSOR_PRESETS, SensorModel)


def sensor_noise(model: SensorModel, rng: np.random.Generator, steps: int, dt: float) -> np.ndarray:
    """The noise of [x, y, ψ, u_r, v_r, r] at t = 0, Δt, … (shape (6, ``steps``)).

    Draws 6 × ``steps`` standard normals from ``rng`` whatever the σ (one stream per model).
    """
    return shape_sensor_noise(model, rng.standard_normal((6, steps)), dt)


def shape_sensor_noise(model: SensorModel, noise: np.ndarray, dt: float) -> np.ndarray:
    """The sensors' noise of standard normals (6, steps), or (k, 6, steps) of k vessels at once.

    Each channel's Gauss–Markov filter runs along the last axis: the same bits per vessel.
    """
    taus = (model.position_time_constant,) * 2 + (0.0,) * 4
    parts = zip(range(6), model.sigmas(), taus, strict=True)
    return np.stack([gauss_markov(noise[..., c, :], s, tau, dt) for c, s, tau in parts], axis=-2)


def reported_state(state: Any, noise: Any) -> tuple[Any, ...]:
    """The reported [x, y, ψ, u_r, v_r, r]: the (delayed) true state plus its noise."""
    return tuple(s + n for s, n in zip(state, noise, strict=True))
