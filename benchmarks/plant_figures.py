"""The realistic plant's characteristic numbers, computed from the model itself.

The figures docs/plant.md quotes (resistance curve, top speeds, beam-current forces, shallow-water
factors, bow-thruster loss, thrust lag), written to JSON, and the resistance curve as a figure.

    python benchmarks/plant_figures.py --out results/plant
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import brentq

from baselines.files import write_json
from mooring_gym.dynamics import ModelCoefficients
from mooring_gym.hydrodynamics import (
    SHALLOW_WATER_TABLE,
    hoerner_drag_coefficient,
    shallow_water_factors,
    surge_resistance,
)
from mooring_gym.plant import REALISTIC_PLANT, PlantModel
from mooring_gym.thrusters import PAPER_ACTUATORS, REALISTIC_ACTUATORS
from mooring_gym.vessel import VESSEL_PRESETS, VesselParams
from mooring_gym.wind import WindCoefficients

SPEEDS = (0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0)


class _NoLinearDamping:
    d11 = d22 = d23 = d32 = d33 = 0.0


def _vessel_figures(vessel: VesselParams) -> dict[str, Any]:
    hull = REALISTIC_PLANT.hull_forces(vessel)
    assert hull is not None and hull.resistance is not None
    friction = PlantModel(surge_resistance="ittc1957").hull_forces(vessel)
    assert friction is not None and friction.resistance is not None
    curve, curve_friction = hull.resistance, friction.resistance

    def top(force: float, coefficients: Any) -> float:
        return float(brentq(lambda u: surge_resistance(u, coefficients) - force, 1e-3, 60.0))

    deep_cross_flow = PlantModel(cross_flow_drag=True).hull_forces(vessel)
    assert deep_cross_flow is not None
    beam = {}
    for name, h in (("deep", deep_cross_flow), ("realistic", hull)):
        coeffs = (
            _NoLinearDamping
            if name == "deep"
            else ModelCoefficients.from_params(vessel, WindCoefficients(), REALISTIC_PLANT)
        )
        beam[name] = -h.damping(0.0, 2.0, 0.0, coeffs, math)[1]
    linear = vessel.d22 * 2.0
    depth_ratio = (REALISTIC_PLANT.water_depth or math.inf) / vessel.draught
    return {
        "wetted_surface_m2": curve.wetted_surface,
        "prismatic_coefficient": vessel.mass
        / (curve.half_rho_s * 2.0 / curve.wetted_surface)
        / (vessel.lpp * vessel.beam * vessel.draught)
        / REALISTIC_PLANT.hull_form.midship_coefficient,
        "wave_froude_limit_speed_m_s": curve.froude_limit / curve.froude_per_speed,
        "form_factor": curve.form_factor,
        "correlation_allowance": curve.correlation,
        "resistance_kN": {f"{u:g}": surge_resistance(u, curve) / 1e3 for u in SPEEDS},
        "friction_only_resistance_kN": {
            f"{u:g}": surge_resistance(u, curve_friction) / 1e3 for u in SPEEDS
        },
        "linear_resistance_kN": {f"{u:g}": vessel.d11 * u / 1e3 for u in SPEEDS},
        "resistance_ratio_4_over_2": surge_resistance(4.0, curve) / surge_resistance(2.0, curve),
        "top_speed_m_s": {
            "realistic_actuators": top(REALISTIC_ACTUATORS.max_azimuth_force, curve),
            "paper_actuators": top(PAPER_ACTUATORS.max_azimuth_force, curve),
            "realistic_actuators_friction_only": top(
                REALISTIC_ACTUATORS.max_azimuth_force, curve_friction
            ),
            "paper_actuators_linear_damping": PAPER_ACTUATORS.max_azimuth_force / vessel.d11,
            "realistic_actuators_linear_damping": REALISTIC_ACTUATORS.max_azimuth_force
            / vessel.d11,
        },
        "hoerner_c_d": hoerner_drag_coefficient(vessel.beam, vessel.draught),
        "beam_current_2m_s_kN": {
            "linear_paper": linear / 1e3,
            "cross_flow_deep": beam["deep"] / 1e3,
            "realistic_plant": beam["realistic"] / 1e3,
        },
        "water_depth_m": REALISTIC_PLANT.water_depth,
        "depth_ratio": depth_ratio,
        "shallow_water_factors": dict(
            zip(("Y_v", "N_r", "N_v", "Y_r"), shallow_water_factors(depth_ratio), strict=True)
        ),
    }


def figures() -> dict[str, Any]:
    """Every figure of docs/plant.md."""
    half = REALISTIC_PLANT.bow_half_speed or math.inf
    tau = REALISTIC_PLANT.thrust_time_constant
    return {
        "vessels": {name: _vessel_figures(v) for name, v in VESSEL_PRESETS.items()},
        "shallow_water_table": {f"{k:g}": list(v) for k, v in SHALLOW_WATER_TABLE.items()},
        "shallow_water_fit": {
            f"{k:g}": list(shallow_water_factors(k)) for k in sorted(SHALLOW_WATER_TABLE)
        },
        "bow_thruster_effect": {
            f"{u:g}": 1.0 / (1.0 + (u / half) ** 2) for u in (0.0, 0.5, 1.0, 1.25, 2.0)
        },
        "thrust_lag": {
            "time_constant_s": tau,
            "dead_time_s": REALISTIC_PLANT.dead_time_steps * 0.8,
            "fraction_after_one_control_step": 1.0 - math.exp(-0.8 / tau),
        },
    }


def plot(data: dict[str, Any], path: Path) -> None:
    """Resistance against speed for both loading conditions, with the thrust limits."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from baselines.plots import caption, save_figure

    speeds = np.linspace(0.05, 8.0, 200)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for name, vessel in VESSEL_PRESETS.items():
        hull = REALISTIC_PLANT.hull_forces(vessel)
        assert hull is not None and hull.resistance is not None
        ax.plot(speeds, [surge_resistance(u, hull.resistance) / 1e3 for u in speeds],
                label=f"Holtrop-Mennen, {name}")  # fmt: skip
        ax.plot(speeds, vessel.d11 * speeds / 1e3, ls=":", label=f"paper's linear d11 u, {name}")
    ax.axhline(REALISTIC_ACTUATORS.max_azimuth_force / 1e3, color="k", ls="--", lw=1,
               label="realistic bollard pull 50 kN")  # fmt: skip
    ax.set_ylim(0, 120)
    ax.set_xlabel("speed through the water u_r [m/s]")
    ax.set_ylabel("surge resistance [kN]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    top = data["vessels"]["loaded"]["top_speed_m_s"]["realistic_actuators"]
    caption(
        fig,
        "Surge resistance of the realistic plant (ITTC-1957 friction with Holtrop-Mennen form "
        f"factor, C_A and wave resistance) against the paper's linear damping; where the curve "
        f"meets the 50 kN line is the top speed ({top:.2f} m/s loaded).",
    )
    save_figure(fig, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("results/plant"))
    args = parser.parse_args()
    data = figures()
    write_json(args.out / "figures.json", data)
    plot(data, args.out / "resistance.png")
    print(f"wrote {args.out}/figures.json, resistance.png")


if __name__ == "__main__":
    main()
