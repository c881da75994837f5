"""How far the randomisation's loading line lies from the data sheet's own regressions.

``plant.randomisation`` moves the vessel's mass, added masses, damping and wind areas along the
straight line between the ballast (T 1.4 m) and loaded (T 2.6 m) presets. The data sheet derives
both presets from Clarke, Gedling & Hine's (1983) regressions, Söding's surge added mass and
m = ρ C_B L B T; this script evaluates those formulas at every draught between (C_B taken linear
in T between its 0.82 and 0.85, the data sheet's [D] values) and writes their ratio to the line,
as JSON and a figure.

    python -m studies.loading_line --out results/randomisation

The regressions here are a check, not the model: the env's vessel is the line (see
``mooring_gym.randomisation``). The ballast preset's symmetrised N_v̇ and both presets' rounding
to three digits make the ends differ from the formulas by up to a few per cent.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np

from baselines.common.files import write_json
from mooring_gym.randomisation import vessel_at_draught
from mooring_gym.vessel import KEMPENAAR_BALLAST, KEMPENAAR_LOADED

RHO = 1000.0  # fresh water [kg/m³], the data sheet's
U_REF = 2.0  # the data sheet's reference speed of the linear damping [m/s]
FIELDS = ("mass", "inertia_z", "X_udot", "Y_vdot", "N_rdot", "d11", "d22", "d33")


def data_sheet_values(draught: float) -> dict[str, float]:
    """The data sheet's formulas at draught T [m] for the Kempenaar (L 54 m, B 6.6 m)."""
    length, beam, t = KEMPENAAR_LOADED.lpp, KEMPENAAR_LOADED.beam, draught
    t_low, t_high = KEMPENAAR_BALLAST.draught, KEMPENAAR_LOADED.draught
    c_b = 0.82 + (0.85 - 0.82) * (t - t_low) / (t_high - t_low)
    s = math.pi * (t / length) ** 2
    mass = RHO * c_b * length * beam * t
    volume = mass / RHO
    x_udot = -2.7 * RHO * volume ** (5.0 / 3.0) / length**2
    half = 0.5 * RHO
    return {
        "mass": mass,
        "inertia_z": mass * (0.25 * length) ** 2,
        "X_udot": x_udot,
        "Y_vdot": -s * (1.0 + 0.16 * c_b * beam / t - 5.1 * (beam / length) ** 2)
        * half * length**3,
        "N_rdot": -s * (1.0 / 12.0 + 0.017 * c_b * beam / t - 0.33 * beam / length)
        * half * length**5,
        "d11": (mass - x_udot) / length,  # T_surge = L seconds
        "d22": half * length**2 * U_REF * s * (1.0 + 0.4 * c_b * beam / t),
        "d33": half * length**4 * U_REF * s * (0.25 + 0.039 * beam / t - 0.56 * beam / length),
    }  # fmt: skip


def compare(draughts: np.ndarray) -> dict[str, Any]:
    """Line / formulas for every field at each draught, and the largest deviation per field."""
    ratios: dict[str, list[float]] = {name: [] for name in FIELDS}
    for t in draughts:
        line = vessel_at_draught(KEMPENAAR_LOADED, float(t))
        sheet = data_sheet_values(float(t))
        for name in FIELDS:
            ratios[name].append(getattr(line, name) / sheet[name])
    return {
        "draught_m": draughts.tolist(),
        "line_over_formulas": ratios,
        "max_deviation": {k: float(np.max(np.abs(np.array(v) - 1.0))) for k, v in ratios.items()},
        "at_presets": {k: [v[0], v[-1]] for k, v in ratios.items()},  # ballast, loaded
    }


def figure(result: dict[str, Any], path: Path) -> None:
    """The figure of the loading line, drawn to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from baselines.running.plots import caption, save_figure

    fig, ax = plt.subplots(figsize=(7, 4))
    for name, values in result["line_over_formulas"].items():
        ax.plot(result["draught_m"], values, label=name)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xlabel("draught T [m]")
    ax.set_ylabel("line / data-sheet formulas [-]")
    ax.set_title("The loading line against the data sheet's regressions")
    ax.grid(alpha=0.3)
    ax.legend(ncol=4, fontsize=8)
    caption(
        fig,
        "Each field of the randomisation's vessel (straight line between the ballast and loaded "
        "presets) over the data sheet's formulas (Clarke 1983, Söding 1982, m = ρ C_B L B T) "
        "at the same draught; 1 = equal.",
    )
    save_figure(fig, path)


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """The command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("results/randomisation"))
    parser.add_argument("--no-figures", action="store_true")
    args = parser.parse_args(argv)
    result = compare(np.linspace(KEMPENAAR_BALLAST.draught, KEMPENAAR_LOADED.draught, 25))
    write_json(args.out / "loading.json", result)
    if not args.no_figures:
        figure(result, args.out / "loading.png")
    print({k: round(v, 4) for k, v in result["max_deviation"].items()})
    return result


if __name__ == "__main__":
    main()
