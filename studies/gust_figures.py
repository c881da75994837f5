"""The gust model's characteristic numbers and a sample of its series.

The figures docs/gusts.md quotes (Harris integral time scales, the variance the realised band
holds, the direction wander, the sample statistics of a long series), written to JSON, and ten
minutes of the heavy scenario's wind and current as a figure.

    python -m studies.gust_figures --out results/gusts
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np
from scipy.integrate import quad

from baselines.common.files import write_json
from mooring_gym.disturbances import MAX_CURRENT_SPEED, MAX_WIND_SPEED, SCENARIOS
from mooring_gym.gusts import (
    STANDARD_GUSTS,
    gust_series,
    harris_integral_time_scale,
    harris_spectrum,
    wind_series,
)
from mooring_gym.task import CONTROL_DT, MAX_EPISODE_STEPS

LONG_SERIES_STEPS = 250_000  # 55 h of 0.8 s steps


def _series(wind_speed: float, current_speed: float, steps: int, seed: int) -> Any:
    rng = np.random.default_rng(seed)
    g = gust_series(
        STANDARD_GUSTS, (wind_speed, 0.0), (current_speed, 0.0), rng, steps, CONTROL_DT,
        MAX_CURRENT_SPEED,
    )  # fmt: skip
    return wind_series(STANDARD_GUSTS, g, CONTROL_DT, MAX_WIND_SPEED), g.current


def _wind_figures(speed: float) -> dict[str, Any]:
    g = STANDARD_GUSTS
    sigma = g.turbulence_intensity * speed

    def spectrum(f: float) -> float:
        return float(harris_spectrum(f, sigma, speed, g.length_scale))

    band = quad(spectrum, g.lowest_frequency, g.highest_frequency, limit=400)[0]
    wind, _ = _series(speed, 0.0, LONG_SERIES_STEPS, seed=0)
    v = np.hypot(wind[:, 0], wind[:, 1])
    return {
        "sigma_m_s": sigma,
        "integral_time_scale_s": harris_integral_time_scale(speed, g.length_scale),
        "band_variance_fraction": band / sigma**2,
        "long_series": {
            "mean_m_s": float(v.mean()),
            "std_m_s": float(v.std()),
            "band_std_m_s": math.sqrt(band),
            "max_m_s": float(v.max()),
        },
    }


def figures() -> dict[str, Any]:
    """Every figure of docs/gusts.md."""
    g = STANDARD_GUSTS
    return {
        "wind": {f"{s:g}": _wind_figures(s) for s in (10.0, 20.0)},
        "direction_sigma_deg": math.degrees(g.direction_ratio * g.turbulence_intensity),
        "current_sigma_ratio": g.current_speed_ratio,
        # at the registration's time limit (steps 0 … 1000)
        "series_draws_per_episode": g.components + 3 * (MAX_EPISODE_STEPS + 1),
    }


def plot(path: Path) -> None:
    """Ten minutes of the heavy scenario's wind speed, wind direction and current speed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from baselines.running.plots import caption, save_figure

    heavy = SCENARIOS["heavy"]
    steps = int(600 / CONTROL_DT) + 1
    t = CONTROL_DT * np.arange(steps)
    wind, current = _series(heavy.wind_speed, heavy.current_speed, steps, seed=1)
    fig, axes = plt.subplots(3, 1, figsize=(8, 6.5), sharex=True)
    panels = (
        (np.hypot(*wind.T), heavy.wind_speed, "wind speed [m/s]"),
        (np.degrees(np.arctan2(wind[:, 1], wind[:, 0])), 0.0, "wind direction [deg]"),
        (np.hypot(*current.T), heavy.current_speed, "current speed [m/s]"),
    )
    for ax, (values, mean, label) in zip(axes, panels, strict=True):
        ax.plot(t, values, lw=1, label="gusts='standard'")
        ax.axhline(mean, color="k", ls="--", lw=1, label="scenario mean")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Gusts of the heavy scenario (20 m/s wind, 2 m/s current), seed 1")
    caption(
        fig,
        "Wind speed with the Harris spectrum (I_u = 0.145), direction wander and current speed "
        "as first-order Gauss-Markov processes, sampled at the 0.8 s control step; the dashed "
        "lines are the means the scenario sets.",
    )
    save_figure(fig, path)


def main() -> None:
    """The command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("results/gusts"))
    args = parser.parse_args()
    write_json(args.out / "figures.json", figures())
    plot(args.out / "gusts.png")
    print(f"wrote {args.out}/figures.json, gusts.png")


if __name__ == "__main__":
    main()
