"""First-order Gauss–Markov processes, sampled once per episode.

The gusts' direction wander, the slowly varying current and correlated sensor errors are time
series that the envs draw at reset from the vessel's own generator, for the whole episode: a step
then only reads its entry, and the single and the batched env, which call the same function on
the same generator, get the same bits. The process starts in its stationary distribution, so an
episode's statistics do not depend on when in the series it is looked at.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import lfilter

__all__ = ["gauss_markov", "gauss_markov_step"]


def gauss_markov_step(sigma: float, time_constant: float, dt: float) -> tuple[float, float]:
    """φ = e^(−Δt/τ) and the driving noise's σ √(1 − φ²) of one step x_{k+1} = φ x_k + … w_k.

    The exact discretisation of ẋ = −x/τ + w with stationary variance σ² (Fossen 2021, §10.3);
    ``time_constant`` > 0. The sensors' correlated errors and the EKF's model of them use it.
    """
    phi = math.exp(-dt / time_constant)
    return phi, sigma * math.sqrt(1.0 - phi * phi)


def gauss_markov(noise: np.ndarray, sigma: float, time_constant: float, dt: float) -> np.ndarray:
    """A first-order Gauss–Markov process (Fossen 2021, §10.3) from standard normal ``noise``.

    ẋ = −x/τ + w has the exact discretisation x_{k+1} = φ x_k + σ √(1 − φ²) w_k, φ = e^(−Δt/τ)
    (the stationary variance σ² and the autocorrelation e^(−|t|/τ) at every Δt); x_0 = σ w_0.
    ``noise`` has the samples along its last axis; ``time_constant`` 0 gives white noise σ w_k.
    """
    if sigma == 0.0:
        return np.zeros_like(noise)
    if time_constant == 0.0:
        return sigma * noise
    phi, gain = gauss_markov_step(sigma, time_constant, dt)
    if gain == 0.0:  # τ ≫ Δt (φ rounds to 1): the process keeps its first value, x_k = x_0
        return np.repeat(sigma * noise[..., :1], noise.shape[-1], axis=-1)
    scaled = noise.copy()
    scaled[..., 0] *= sigma / gain  # the first sample from the stationary distribution
    return np.asarray(lfilter([gain], [1.0, -phi], scaled, axis=-1))
