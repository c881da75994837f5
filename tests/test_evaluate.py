import csv
import json
import math

import numpy as np
import pytest

from baselines.running.evaluate import evaluate, main
from baselines.running.plots import load_trajectory
from baselines.running.protocol import TRAJECTORY_COLUMNS, EvalConfig
from mooring_gym.metrics import cross_track_error, heading_error


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    pytest.importorskip("matplotlib")
    out = tmp_path_factory.mktemp("eval")
    config = EvalConfig(policy="nmpc", scenarios=("none", "heavy"), episodes=1, seed=4)
    summary = evaluate(config, out, workers=1, quiet=True)
    return out, summary


@pytest.mark.slow
def test_run_writes_every_file(run):
    out, _ = run
    for name in (
        "summary.json",
        "report.md",
        "episodes.csv",
        "fig1_route.png",
        "fig2_time.png",
        "fig3_mean_he.png",
        "fig4_hold.png",
    ):
        assert (out / name).stat().st_size > 0, name
    for sc in ("none", "heavy"):
        with open(out / "trajectories" / f"{sc}_000.csv") as fh:
            assert tuple(next(csv.reader(fh))) == TRAJECTORY_COLUMNS


@pytest.mark.slow
def test_summary_schema(run):
    out, summary = run
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk["scenarios"].keys() == {"none", "heavy"}
    for entry in on_disk["scenarios"].values():
        for key in (
            "episodes",
            "successes",
            "failures",
            "mean_cte_m",
            "max_cte_m",
            "mean_he_deg",
            "max_he_deg",
        ):
            assert key in entry
        assert set(entry["decision_time_ms"]) >= {"median", "p95", "max"}
    assert set(on_disk["decision_time_ms"]) >= {"median", "p95", "max"}
    assert on_disk["scenarios"] == json.loads(json.dumps(summary["scenarios"]))


@pytest.mark.slow
def test_report_numbers_equal_a_recomputation_from_the_trajectories(run):
    out, summary = run
    report = (out / "report.md").read_text()
    for sc in ("none", "heavy"):
        t = load_trajectory(out / "trajectories" / f"{sc}_000.csv")
        phase = t["phase"]
        # The approach phase: every step before the first hold step, plus the arrival step.
        hold = np.flatnonzero(phase == "hold")
        last = hold[0] if hold.size else len(phase) - 1
        idx = np.arange(last + 1)
        cte = [
            cross_track_error(
                t["x_m"][i], t["y_m"][i], t["x_ref_m"][i], t["y_ref_m"][i], t["psi_ref_rad"][i]
            )
            for i in idx
        ]
        he = [math.degrees(heading_error(t["psi_rad"][i], t["psi_ref_rad"][i])) for i in idx]
        entry = summary["scenarios"][sc]
        assert entry["mean_cte_m"] == pytest.approx(np.mean(np.abs(cte)), rel=1e-9)
        assert entry["max_cte_m"] == pytest.approx(np.max(np.abs(cte)), rel=1e-9)
        assert entry["mean_he_deg"] == pytest.approx(np.mean(np.abs(he)), rel=1e-9)
        assert entry["max_he_deg"] == pytest.approx(np.max(np.abs(he)), rel=1e-9)
        # Mooring success: every hold check after the arrival step passed, for the hold duration.
        checks = t["hold_check"][hold[1:]] if hold.size else np.array([])
        moored = bool(checks.size == 75 and np.all(checks == 1))
        assert entry["successes"] == int(moored)
        assert f"{entry['mean_cte_m']:.4f} / " in report
        assert f"| {sc} | 1 | {int(moored)} | {1 - int(moored)} |" in report
        # Decision times in the report are those of the trajectory.
        assert entry["decision_time_ms"]["max"] == pytest.approx(t["decision_time_ms"].max())
        # The paper's 700 kN / 150 kN hold every protocol berth at rest, so the hold bound is
        # the static witness and the ceiling is the one episode.
        record = json.loads((out / "records" / f"{sc}_000.json").read_text())
        assert record["station_keeping"]["feasible"]
        assert record["hold_bound"]["holdable"] and record["hold_bound"]["status"] == "static"
        assert entry["holdable"] == 1 and entry["moored_beyond_bound"] == 0
        assert f"| {int(moored)} / 1 | 1 |" in report


def test_command_line_runs_other_policies(tmp_path):
    summary = main(
        [
            "--policy",
            "pd",
            "--scenarios",
            "mild",
            "--episodes",
            "2",
            "--out",
            str(tmp_path),
            "--no-figures",
        ]
    )
    assert summary["scenarios"]["mild"]["episodes"] == 2
    assert (tmp_path / "trajectories" / "mild_001.csv").exists()


def test_same_seeds_give_the_same_disturbances_for_every_policy(tmp_path):
    a = main(
        [
            "--policy",
            "random",
            "--scenarios",
            "heavy",
            "--episodes",
            "2",
            "--out",
            str(tmp_path / "a"),
            "--no-figures",
        ]
    )
    b = main(
        [
            "--policy",
            "pd",
            "--scenarios",
            "heavy",
            "--episodes",
            "2",
            "--out",
            str(tmp_path / "b"),
            "--no-figures",
        ]
    )
    rows_a = list(csv.DictReader(open(tmp_path / "a" / "episodes.csv")))
    rows_b = list(csv.DictReader(open(tmp_path / "b" / "episodes.csv")))
    for ra, rb in zip(rows_a, rows_b, strict=True):
        assert ra["wind_north"] == rb["wind_north"] and ra["current_east"] == rb["current_east"]
    assert a["config"]["policy"] == "random" and b["config"]["policy"] == "pd"


@pytest.mark.slow
def test_parallel_workers_match_serial(tmp_path):
    serial = main(
        [
            "--policy",
            "pd",
            "--scenarios",
            "none",
            "mild",
            "--episodes",
            "2",
            "--out",
            str(tmp_path / "s"),
            "--no-figures",
        ]
    )
    parallel = main(
        [
            "--policy",
            "pd",
            "--scenarios",
            "none",
            "mild",
            "--episodes",
            "2",
            "--workers",
            "2",
            "--out",
            str(tmp_path / "p"),
            "--no-figures",
        ]
    )
    for sc in ("none", "mild"):
        for key in ("mean_cte_m", "max_cte_m", "mean_he_deg", "max_he_deg", "successes"):
            assert serial["scenarios"][sc][key] == parallel["scenarios"][sc][key]


@pytest.mark.slow
def test_figures_of_a_run_without_a_hold_phase(tmp_path):
    pytest.importorskip("matplotlib")
    summary = evaluate(
        EvalConfig(policy="random", scenarios=("none",), episodes=1), tmp_path, quiet=True
    )
    assert summary["scenarios"]["none"]["successes"] == 0
    for name in ("fig1_route.png", "fig2_time.png", "fig3_mean_he.png", "fig4_hold.png"):
        assert (tmp_path / name).stat().st_size > 0, name


def test_randomisation_records_each_episodes_drawn_vessel(tmp_path):
    from mooring_gym.envs.inline_mooring import InlineMooringEnv

    words = ["--policy", "pd", "--scenarios", "heavy", "--episodes", "2", "--no-figures"]
    main([*words, "--randomisation", "standard", "--out", str(tmp_path / "r")])
    rows = list(csv.DictReader(open(tmp_path / "r" / "episodes.csv")))
    # The draught of each episode is the one a single env draws for that seed.
    config = EvalConfig(randomisation="standard")
    env = InlineMooringEnv(**config.env_kwargs("heavy"))
    for row in rows:
        env.reset(seed=int(row["seed"]))
        assert float(row["vessel_draught"]) == env.episode_vessel.draught
    assert rows[0]["vessel_draught"] != rows[1]["vessel_draught"]
    record = json.loads((tmp_path / "r" / "records" / "heavy_000.json").read_text())
    assert 1.4 <= record["vessel"]["draught"] <= 2.6
    assert abs(record["vessel"]["lift_damping"] - 1.0) <= 0.2
    # Without it the records are those of the vessel preset (no vessel entry, no columns).
    main([*words, "--out", str(tmp_path / "p")])
    assert "vessel_draught" not in next(csv.DictReader(open(tmp_path / "p" / "episodes.csv")))


def test_the_approach_start_puts_the_vessel_in_the_last_200_m_at_cruise_speed():
    """``start="approach"``: the route's last 200 m, 2 m/s over ground, within ±1 m and ±3°."""
    import gymnasium as gym

    import mooring_gym
    from mooring_gym.observation import OBSERVATION_INDEX as I

    env = gym.make(mooring_gym.ENV_ID, **EvalConfig(start="approach").env_kwargs("heavy"))
    remaining = []
    for seed in range(40):
        obs, info = env.reset(seed=seed)
        remaining.append(obs[I["remaining_distance"]])
        assert abs(obs[I["cross_track_error"]]) <= 1.0 + 1e-6
        assert abs(obs[I["heading_error"]]) <= math.radians(3.0) + 1e-6
        state = info["state"]  # the truth; u, v over ground (u_r, v_r through the water)
        assert (state["u"], state["v"], state["r"]) == pytest.approx((2.0, 0.0, 0.0), abs=1e-9)
    assert max(remaining) <= 200.0 + 1e-6
    assert min(remaining) < 50.0 and max(remaining) > 150.0  # spread over the last 200 m
