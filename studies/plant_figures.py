"""The realistic plant's characteristic numbers, computed from the model itself.

The figures docs/plant.md quotes (resistance curves in deep water and at the port's depth, the
propeller's thrust envelope, top speeds, beam-current forces, shallow-water factors, the
Coriolis terms, bow-thruster loss, thrust lag), written to JSON, and the resistance curves with
the thrust envelope as a figure.

    python -m studies.plant_figures --out results/plant
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import brentq

from baselines.common.files import provenance, write_json
from baselines.running.manoeuvres import TrialWorld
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


def _port_resistance(vessel: VesselParams, speed: float) -> float:
    """R [N] at ``speed`` at the realistic plant's depth (Lackenby's speed map on the curve)."""
    hull = REALISTIC_PLANT.hull_forces(vessel, None)
    assert hull is not None and hull.resistance is not None and hull.shallow_resistance is not None
    return surge_resistance(hull.shallow_resistance.deep_speed(speed), hull.resistance)


def _vessel_figures(vessel: VesselParams) -> dict[str, Any]:
    hull = REALISTIC_PLANT.hull_forces(vessel, None)
    assert hull is not None and hull.resistance is not None and hull.shallow_resistance is not None
    friction = PlantModel(surge_resistance="ittc1957").hull_forces(vessel, None)
    assert friction is not None and friction.resistance is not None
    curve, curve_friction = hull.resistance, friction.resistance

    def top(force: float, coefficients: Any) -> float:
        return float(brentq(lambda u: surge_resistance(u, coefficients) - force, 1e-3, 60.0))

    port = TrialWorld(vessel.replace(area_frontal=0.0, area_lateral=0.0), REALISTIC_PLANT,
                      REALISTIC_ACTUATORS)  # fmt: skip
    deep = TrialWorld(
        port.vessel,
        REALISTIC_PLANT.replace(water_depth=None, shallow_water_resistance=False),
        REALISTIC_ACTUATORS,
    )  # in still air, as the resistance curve

    deep_cross_flow = PlantModel(cross_flow_drag=True).hull_forces(vessel, None)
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
        "port_resistance_kN": {
            f"{u:g}": _port_resistance(vessel, u) / 1e3 for u in SPEEDS if u <= 4.0
        },
        "port_resistance_factor": {
            f"{u:g}": _port_resistance(vessel, u) / surge_resistance(u, curve)
            for u in (1.0, 2.0, 3.0, 4.0)
        },
        "shallow_speed_map": {
            "speed_limit_m_s": hull.shallow_resistance.speed_limit,
            "fit_error": hull.shallow_resistance.fit_error,
        },
        "top_speed_m_s": {
            # The propeller under its engine (the thrust envelope) against the resistance.
            "realistic_actuators": deep.steady_speed(REALISTIC_ACTUATORS.max_azimuth_force),
            "realistic_actuators_port": port.steady_speed(REALISTIC_ACTUATORS.max_azimuth_force),
            "paper_actuators": top(PAPER_ACTUATORS.max_azimuth_force, curve),
            "bollard_pull_at_every_speed": top(REALISTIC_ACTUATORS.max_azimuth_force, curve),
            "bollard_pull_friction_only": top(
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
        # The rigid body's centripetal force in the route's 120 m bends at 2 m/s, m u r.
        "centripetal_force_2m_s_120m_kN": vessel.mass * 2.0 * (2.0 / 120.0) / 1e3,
    }


def _propulsion() -> dict[str, Any]:
    """The realistic actuators' power model: bollard pulls, the envelope, its fit."""
    power = REALISTIC_ACTUATORS.power
    assert power is not None
    envelope = power.envelope
    bollard = power.maximum(0.0)
    return {
        "bollard_pull_kN": power.bollard_pull / 1e3,
        "bollard_shaft_speed_rpm": 60.0 * bollard.shaft_speed,
        "bollard_brake_power_kW": bollard.power / 1e3,
        "bow_thrust_kN": power.bow.bollard_thrust / 1e3,
        "ahead_envelope_kN": {f"{u:g}": envelope.ahead(u) / 1e3 for u in (0, 1, 2, 3, 4, 5, 6)},
        "astern_at_bollard_kN": envelope.astern_factor * envelope.ahead(0.0) / 1e3,
        "envelope_fit_error_N": envelope.fit_error,
        "zero_thrust_advance": power.propeller.zero_thrust_advance,
    }


def figures() -> dict[str, Any]:
    """Every figure of docs/plant.md."""
    half = REALISTIC_PLANT.bow_half_speed or math.inf
    tau = REALISTIC_PLANT.thrust_time_constant
    return {
        "command": "python -m studies.plant_figures --out results/plant",
        "provenance": provenance(),
        "vessels": {name: _vessel_figures(v) for name, v in VESSEL_PRESETS.items()},
        "propulsion": _propulsion(),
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
    """Resistance against speed, deep and at the port's depth, with the thrust envelope."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from baselines.running.plots import caption, save_figure

    speeds = np.linspace(0.05, 8.0, 200)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for name, vessel in VESSEL_PRESETS.items():
        hull = REALISTIC_PLANT.hull_forces(vessel, None)
        assert hull is not None and hull.resistance is not None
        ax.plot(speeds, [surge_resistance(u, hull.resistance) / 1e3 for u in speeds],
                label=f"Holtrop-Mennen, deep, {name}")  # fmt: skip
        port = speeds[speeds <= 4.6]
        ax.plot(port, [_port_resistance(vessel, u) / 1e3 for u in port], ls="-.",
                label=f"at h = {REALISTIC_PLANT.water_depth:g} m (Lackenby), {name}")  # fmt: skip
        ax.plot(speeds, vessel.d11 * speeds / 1e3, ls=":", label=f"paper's linear d11 u, {name}")
    power = REALISTIC_ACTUATORS.power
    assert power is not None
    ax.plot(speeds, [power.envelope.ahead(u) / 1e3 for u in speeds], color="k", ls="--", lw=1,
            label="thrust envelope (300 kW, B4-70 propeller)")  # fmt: skip
    ax.set_ylim(0, 120)
    ax.set_xlabel("speed through the water u_r [m/s]")
    ax.set_ylabel("surge resistance, thrust [kN]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    tops = data["vessels"]["loaded"]["top_speed_m_s"]
    caption(
        fig,
        "Surge resistance of the realistic plant (ITTC-1957 friction with Holtrop-Mennen form "
        "factor, C_A and wave resistance; at the port's depth by Lackenby's speed map) against the "
        "paper's linear damping, and the most thrust the engine gives at each speed; where they "
        f"meet is the top speed (loaded: {tops['realistic_actuators']:.2f} m/s deep, "
        f"{tops['realistic_actuators_port']:.2f} m/s at h = 4 m).",
    )
    save_figure(fig, path)


def main() -> None:
    """The command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("results/plant"))
    args = parser.parse_args()
    data = figures()
    write_json(args.out / "figures.json", data)
    plot(data, args.out / "resistance.png")
    print(f"wrote {args.out}/figures.json, resistance.png")


if __name__ == "__main__":
    main()
