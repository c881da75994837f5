"""The layout of a step's ``info``, and the values its keys take at the end of an episode."""

from __future__ import annotations

from typing import Any

__all__ = [
    "EPISODE_KPIS_KEY",
    "INFO_LEVELS",
    "NO_HOLD_CHECK",
    "OUTCOMES",
    "TRAJECTORY_COLUMNS",
    "step_info",
    "trajectory_row",
]

NO_HOLD_CHECK = -1
"""``info["kpis"]["hold_check"]``: -1 no check this step (approach or arrival), 0 eq. (21)
failed, 1 passed. An int in every step, so that vector envs batch it with one dtype."""

EPISODE_KPIS_KEY = "episode_kpis"
"""The key of the last ``info`` of an episode that holds its KPIs (:meth:`episode_summary`).

Not ``"episode"``: that key belongs to Gymnasium's ``RecordEpisodeStatistics`` and to SB3's
``Monitor`` / ``VecMonitor``, which write ``{r, l, t}`` there and refuse or overwrite other
content."""

INFO_LEVELS = ("full", "lean")
"""The env option ``info``: ``"full"`` is the layout of :func:`step_info` in every step;
``"lean"`` (for training, where no one reads it) is an empty dict except at the end of an
episode, whose ``outcome``, ``episode_kpis`` and ``is_success`` it keeps."""

OUTCOMES = ("moored", "mooring_failed", "quay_contact", "left_area", "time_limit")
"""The values of ``info["outcome"]`` at the end of an episode (see :class:`InlineMooringEnv`)."""


def step_info(
    *,
    time: Any,
    phase: Any,
    state: Any,
    surge: Any,
    sway: Any,
    reference: Any,
    desired_surge: Any,
    path_parameter: Any,
    remaining: Any,
    forces: Any,
    azimuth_angle: Any,
    azimuth_command: Any,
    zero: Any,
    disturbance: dict[str, Any],
    reward_terms: dict[str, Any],
    kpis: dict[str, Any],
) -> dict[str, Any]:
    """The layout of a step's ``info`` (floats, or arrays of vessels; see the env's docstring).

    ``reference`` is (x_r, y_r, ψ_r) of eq. (17); ``zero`` fills its v and r. Shared by the
    single and the batched env (which adds Gymnasium's ``_key`` masks).
    """
    x, y, psi, u_r, v_r, r = state
    xr, yr, psi_r = reference
    return {
        "time": time,
        "phase": phase,
        "state": {
            "x": x,
            "y": y,
            "psi": psi,
            "u_r": u_r,
            "v_r": v_r,
            "r": r,
            "u": surge,
            "v": sway,
            "azimuth_angle": azimuth_angle,
        },
        "reference": {
            "x": xr,
            "y": yr,
            "psi": psi_r,
            "u": desired_surge,
            "v": zero,
            "r": zero,
            "s": path_parameter,
            "remaining_distance": remaining,
        },
        "input": {
            "azimuth_force": forces[0],
            "bow_force": forces[1],
            "azimuth_angle": azimuth_angle,
            "azimuth_command": azimuth_command,
        },
        "disturbance": disturbance,
        "reward_terms": reward_terms,
        "kpis": kpis,
    }


TRAJECTORY_COLUMNS = (
    "time_s",
    "phase",
    "x_m",
    "y_m",
    "psi_rad",
    "u_r_mps",
    "v_r_mps",
    "r_radps",
    "u_mps",
    "v_mps",
    "x_ref_m",
    "y_ref_m",
    "psi_ref_rad",
    "u_ref_mps",
    "s_ref",
    "remaining_m",
    "azimuth_force_N",
    "bow_force_N",
    "azimuth_angle_rad",
    "azimuth_command_rad",
    "wind_north_mps",
    "wind_east_mps",
    "current_north_mps",
    "current_east_mps",
    "cte_m",
    "he_deg",
    "hold_check",
    "reward",
)
"""Columns of a trajectory row (:func:`trajectory_row`): the state after a step, the reference
point of eq. (17) at that instant, the input applied during the step, the disturbance, the phase
and the step's KPIs and reward."""


def trajectory_row(info: dict[str, Any], reward: Any) -> dict[str, Any]:
    """One row of a trajectory file from a step's full ``info`` and reward (TRAJECTORY_COLUMNS).

    ``hold_check`` is empty where no check was made (:data:`NO_HOLD_CHECK`).
    """
    s, ref, inp, dist, k = (
        info["state"],
        info["reference"],
        info["input"],
        info["disturbance"],
        info["kpis"],
    )
    hold = k["hold_check"]
    values = (
        info["time"],
        info["phase"],
        s["x"],
        s["y"],
        s["psi"],
        s["u_r"],
        s["v_r"],
        s["r"],
        s["u"],
        s["v"],
        ref["x"],
        ref["y"],
        ref["psi"],
        ref["u"],
        ref["s"],
        ref["remaining_distance"],
        inp["azimuth_force"],
        inp["bow_force"],
        inp["azimuth_angle"],
        inp["azimuth_command"],
        dist["wind_north"],
        dist["wind_east"],
        dist["current_north"],
        dist["current_east"],
        k["cte_m"],
        k["he_deg"],
        "" if hold == NO_HOLD_CHECK else hold,
        reward,
    )
    return dict(zip(TRAJECTORY_COLUMNS, values, strict=True))
