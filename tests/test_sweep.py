"""The sweep: cells from a spec, one scheduler for their episodes, equal results on any backend."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from baselines.running.sweep import comparable_records, load_spec, main

SPEC = {
    "policies": ["pd", "random"],
    "scenarios": ["none", "mild"],
    "episodes": 2,
}


# Ray's tests share one pytest-xdist worker: a cluster's `ray stop` ends every Ray on the machine.
RAY_GROUP = pytest.mark.xdist_group("ray")


def _write(tmp_path, spec=SPEC):
    path = tmp_path / "spec.json"
    path.write_text(json.dumps(spec))
    return path


def _run(tmp_path, name, *extra):
    out = tmp_path / name
    rows = main([str(_write(tmp_path)), "--out", str(out), "--no-figures", *extra])
    return out, rows


def test_cells_are_the_combinations_of_the_axes_and_each_is_an_evaluation_folder(tmp_path):
    out, rows = _run(tmp_path, "serial")
    cells = sorted(p.name for p in out.iterdir() if p.is_dir())
    assert cells == ["pd__paper__loaded__default", "random__paper__loaded__default"]
    for cell in cells:
        files = {p.name for p in (out / cell).iterdir()}
        assert files == {"run.json", "summary.json", "episodes.csv", "report.md", "records",
                         "records.sha256.json", "trajectories"}  # fmt: skip
        summary = json.loads((out / cell / "summary.json").read_text())
        assert summary["complete"] and summary["episodes_done"] == 4
    assert len(rows) == 4 and {r["scenario"] for r in rows} == {"none", "mild"}
    table = json.loads((out / "sweep.json").read_text())
    assert table["rows"] == json.loads(json.dumps(rows))
    assert (out / "sweep.csv").read_text().count("\n") == 5
    assert (out / "sweep.md").read_text().startswith("| policy |")


def test_nmpc_settings_vary_only_the_nmpc_cells():
    spec = load_spec({"policies": ["nmpc", "pd"], "nmpc": [{}, {"horizon": 10}], "episodes": 1})
    names = [c.name for c in spec.cells]
    assert names == [
        "nmpc__paper__loaded__default",
        "nmpc__paper__loaded__horizon=10",
        "pd__paper__loaded__default",
    ]
    assert spec.cells[1].config.nmpc == {"horizon": 10} and spec.cells[2].config.nmpc == {}


def test_plants_are_an_axis_of_presets_or_field_mappings():
    spec = load_spec(
        {
            "policies": ["pd"],
            "plants": {"paper": "paper", "lag": {"thrust_time_constant": 2.0}},
            "episodes": 1,
        }
    )
    assert [c.name for c in spec.cells] == [
        "pd__paper__paper__loaded__default",
        "pd__paper__lag__loaded__default",
    ]
    assert spec.cells[1].config.plant == {"thrust_time_constant": 2.0}
    assert spec.cells[1].config.env_kwargs("none")["plant"] == {"thrust_time_constant": 2.0}
    assert [c.labels["plant"] for c in load_spec({"plants": ["realistic"]}).cells] == ["realistic"]


def test_a_process_pool_gives_the_serial_records(tmp_path):
    serial, _ = _run(tmp_path, "serial")
    pooled, _ = _run(tmp_path, "pool", "--workers", "2")
    assert (
        comparable_records(serial) == comparable_records(pooled)
        and len(comparable_records(serial)) == 8
    )


def test_resume_runs_only_the_missing_episodes_and_equals_an_uninterrupted_sweep(tmp_path):
    whole, _ = _run(tmp_path, "whole")
    out = tmp_path / "cut"
    shutil.copytree(whole, out)
    # An interrupted sweep: one cell half done, the other not started.
    for path in sorted((out / "pd__paper__loaded__default" / "records").glob("mild_*.json")):
        path.unlink()
    shutil.rmtree(out / "random__paper__loaded__default")
    kept = {
        p.name: p.stat().st_mtime_ns
        for p in (out / "pd__paper__loaded__default" / "records").iterdir()
    }
    main([str(_write(tmp_path)), "--out", str(out), "--no-figures", "--resume"])
    again = {
        p.name: p.stat().st_mtime_ns
        for p in (out / "pd__paper__loaded__default" / "records").iterdir()
    }
    assert all(again[name] == stamp for name, stamp in kept.items())  # not rerun
    assert comparable_records(out) == comparable_records(whole)


def test_a_sweep_run_part_by_part_with_select_equals_the_whole(tmp_path, capsys):
    whole, _ = _run(tmp_path, "whole")
    out = tmp_path / "parts"
    _, first = _run(tmp_path, "parts", "--select", "policy=random")
    assert {r["policy"] for r in first} == {"random"}
    assert not (out / "pd__paper__loaded__default").exists()  # left for the other part
    _, second = _run(tmp_path, "parts", "--select", "policy=pd", "--resume")
    assert comparable_records(out) == comparable_records(whole)
    # The table is the whole sweep's, the part run earlier included, in the spec's order.
    table = json.loads((out / "sweep.json").read_text())["rows"]
    assert [r["cell"] for r in table] == [r["cell"] for r in second]
    strip = ("decision_median_ms",)
    assert [{k: v for k, v in r.items() if k not in strip} for r in table] == [
        {k: v for k, v in r.items() if k not in strip}
        for r in json.loads((whole / "sweep.json").read_text())["rows"]
    ]
    # A cell kept as summaries without its bulk (trajectories gone, as in results/) still counts:
    # its summary is recomputed from its checked records; a tampered record leaves it out.
    import shutil

    shutil.rmtree(out / "random__paper__loaded__default" / "trajectories")
    _run(tmp_path, "parts", "--select", "policy=pd", "--resume")
    assert json.loads((out / "sweep.json").read_text())["rows"] == table
    record = out / "random__paper__loaded__default" / "records" / "none_000.json"
    record.write_text(record.read_text().replace('"outcome": "left_area"', '"outcome": "moored"'))
    capsys.readouterr()
    _, tampered = _run(tmp_path, "parts", "--select", "policy=pd", "--resume")
    assert {r["policy"] for r in tampered} == {"pd"}
    err = capsys.readouterr().err
    assert "random__paper__loaded__default: 1 of its 4 episodes are missing" in err
    assert "disagrees with outcome 'moored'" in err
    for words, message in (
        (["--select", "policy"], "AXIS=VALUE"),
        (["--select", "colour=red"], "no such axis"),
        (["--select", "policy=nmpc"], "values are ['pd', 'random']"),
        (["--select", "policy=pd", "--overwrite"], "replaces the whole folder"),
    ):
        with pytest.raises(SystemExit):
            main([str(_write(tmp_path)), "--out", str(out), "--no-figures", *words])
        assert message in capsys.readouterr().err, words


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ({"policies": ["pd"], "scenario": ["none"]}, "unknown key(s) ['scenario']"),
        ({"scenarios": ["storm"]}, "scenario 'storm' is not one of"),
        ({"policies": ["nmpc"], "nmpc": [{"horizon": 0}]}, "horizon"),
        ({"policies": ["nmpc"], "nmpc": [{"preset": "fast"}]}, "NMPC preset must be one of"),
        ({"episodes": 0}, "episodes must be a whole number >= 1"),
        ({"policies": ["ppo:/nowhere.zip"]}, "policy 'ppo_nowhere.zip'"),
        ({"plants": ["harbour"]}, "plant 'harbour' is not one of ['paper', 'realistic']"),
        ({"plants": {"x": {"water_depth": 3.0}}}, "plant 'x' with vessel 'loaded': plant: water"),
        ({"plants": {"x": {"lag": 2.0}}}, "plant 'x': plant: unknown key(s) ['lag']"),
        ({"effects": {"x": {}}, "sensors": ["rtk"]}, "give either it or the axes ['sensors']"),
        ({"effects": {"x": {"sensor": "rtk"}}}, "effects 'x' must be a mapping of ['plant'"),
        ({"effects": {"x": {"sensors": "gps"}}}, "sensors 'x': sensors must be one of ['dgps'"),
    ],
)
def test_a_bad_spec_is_one_line_before_any_episode(tmp_path, capsys, spec, message):
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exc:
        main([str(_write(tmp_path, spec)), "--out", str(out), "--no-figures"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and message in err, err
    assert not out.exists()


def test_an_occupied_folder_is_refused_without_overwrite_or_resume(tmp_path, capsys):
    out, _ = _run(tmp_path, "first")
    with pytest.raises(SystemExit):
        main([str(_write(tmp_path)), "--out", str(out), "--no-figures"])
    assert "--overwrite" in capsys.readouterr().err


@pytest.mark.slow
@RAY_GROUP
def test_local_ray_gives_the_serial_records_and_names_its_node(tmp_path):
    pytest.importorskip("ray")
    serial, _ = _run(tmp_path, "serial")
    on_ray, _ = _run(tmp_path, "ray", "--backend", "ray", "--workers", "2")
    assert comparable_records(serial) == comparable_records(on_ray)
    workers = [json.loads(p.read_text())["worker"] for p in on_ray.glob("*/records/*.json")]
    assert all(w["node"] for w in workers)


def _ray_cli():
    ray = Path(sys.executable).with_name("ray")
    if not ray.is_file():
        pytest.skip("the ray command line is not installed")
    return str(ray)


@pytest.mark.slow
@RAY_GROUP
def test_a_two_node_cluster_runs_the_sweep_on_both_nodes_with_the_serial_records(
    tmp_path,
):
    pytest.importorskip("ray")
    ray = _ray_cli()
    port = 6390
    env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0"}
    head = [ray, "start", "--head", "--num-cpus", "1", "--port", str(port),
            "--include-dashboard=false", "--disable-usage-stats"]  # fmt: skip
    worker = [ray, "start", "--address", f"127.0.0.1:{port}", "--num-cpus", "1"]
    try:
        subprocess.run(head, check=True, capture_output=True, env=env, timeout=120)
        subprocess.run(worker, check=True, capture_output=True, env=env, timeout=120)
        serial, _ = _run(tmp_path, "serial")
        cluster, _ = _run(tmp_path, "cluster", "--address", f"127.0.0.1:{port}")
    finally:
        subprocess.run([ray, "stop", "--force"], capture_output=True, env=env, timeout=120)
    assert comparable_records(serial) == comparable_records(cluster)
    nodes = {json.loads(p.read_text())["worker"]["node"] for p in cluster.glob("*/records/*.json")}
    assert len(nodes) == 2, nodes


@pytest.mark.slow
@RAY_GROUP
def test_a_killed_ray_worker_is_retried_and_every_episode_runs_once(tmp_path):
    pytest.importorskip("ray")
    spec = {"policies": ["nmpc"], "scenarios": ["none", "mild"], "episodes": 3}
    out = tmp_path / "killed"
    command = [sys.executable, "-m", "baselines.running.sweep", str(_write(tmp_path, spec)),
               "--out", str(out), "--no-figures", "--backend", "ray", "--workers", "2"]  # fmt: skip
    sweep = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        victim = None
        deadline = time.monotonic() + 300  # a loaded machine starts Ray slowly
        while victim is None and time.monotonic() < deadline:
            time.sleep(0.5)
            listing = subprocess.run(["ps", "-eo", "pid,args"], capture_output=True, text=True)
            busy = [
                line.split()[0] for line in listing.stdout.splitlines() if "ray::run_job" in line
            ]
            started = list((out / "nmpc__paper__loaded__default" / "records").glob("*.json"))
            if busy and started:  # mid-sweep: some episodes done, one running
                victim = int(busy[0])
        assert victim is not None, "no Ray worker was seen running an episode"
        os.kill(victim, signal.SIGKILL)
        _, err = sweep.communicate(timeout=300)
    finally:
        if sweep.poll() is None:
            sweep.kill()
    assert sweep.returncode == 0, err[-2000:]
    records = sorted(p.name for p in out.glob("*/records/*.json"))
    assert records == [f"{s}_{i:03d}.json" for s in ("mild", "none") for i in range(3)]
    summary = json.loads((out / "nmpc__paper__loaded__default" / "summary.json").read_text())
    assert summary["complete"] and summary["episodes_done"] == 6
    serial = tmp_path / "serial"
    main([str(_write(tmp_path, spec)), "--out", str(serial), "--no-figures"])
    assert comparable_records(out) == comparable_records(serial)


@pytest.mark.slow
def test_an_interrupted_sweep_resumes_to_the_uninterrupted_result(tmp_path):
    spec = {"policies": ["nmpc", "pd"], "scenarios": ["none", "mild"], "episodes": 2}
    path = _write(tmp_path, spec)
    out = tmp_path / "interrupted"
    command = [sys.executable, "-m", "baselines.running.sweep", str(path), "--out", str(out),
               "--no-figures"]  # fmt: skip
    run = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not list(out.glob("*/records/*.json")) and time.monotonic() < deadline:
        time.sleep(0.2)
    run.send_signal(signal.SIGINT)  # Ctrl-C after the first finished episode
    run.communicate(timeout=60)
    done = {p.name: p.stat().st_mtime_ns for p in out.glob("*/records/*.json")}
    assert 0 < len(done) < 8, "the interrupt came too late to test anything"
    main([str(path), "--out", str(out), "--no-figures", "--resume"])
    again = {p.name: p.stat().st_mtime_ns for p in out.glob("*/records/*.json")}
    assert all(again[name] == stamp for name, stamp in done.items())  # not rerun
    whole = tmp_path / "whole"
    main([str(path), "--out", str(whole), "--no-figures"])
    assert comparable_records(out) == comparable_records(whole)


def test_a_figure_per_varied_axis(tmp_path):
    pytest.importorskip("matplotlib")
    from baselines.running.sweep import plot_axes

    out, rows = _run(tmp_path, "figures")
    written = plot_axes(rows, out)
    assert [p.name for p in written] == ["sweep_policy.png"]  # the only axis with two values
    assert written[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_effects_bundle_the_options_of_a_cell_and_name_it():
    spec = load_spec(
        {
            "effects": {"calm": {}, "world": {"plant": "realistic", "sensors": "dgps",
                                              "gusts": {"turbulence_intensity": 0.1}}},
            "policies": ["pd"],
        }
    )  # fmt: skip
    assert [c.name for c in spec.cells] == ["pd__paper__calm__loaded__default",
                                            "pd__paper__world__loaded__default"]  # fmt: skip
    world = spec.cells[1]
    assert world.config.plant == "realistic" and world.config.sensors == "dgps"
    assert world.config.gusts == {"turbulence_intensity": 0.1}
    assert world.labels["gusts"] == "custom" and world.labels["effects"] == "world"
    assert spec.cells[0].config.sensors == "ideal"  # what an entry leaves out: the default


def test_the_robustness_study_spec_in_miniature(tmp_path):
    # The shipped study's spec, cut to two cells of one episode: the NMPC with the EKF on the
    # paper world and with RTK sensors; the estimator's figures reach the trajectories.
    import yaml

    root = Path(__file__).resolve().parents[1]
    data = yaml.safe_load((root / "examples/sweeps/robustness.yaml").read_text())
    full = load_spec(data)
    assert len(full.cells) == 96  # 4 NMPC settings + PD + PPO, 8 effects, 2 thruster sets
    data.update(policies={"nmpc": "nmpc"}, nmpc=[{"estimator": "ekf"}], actuators=["paper"],
                effects={k: data["effects"][k] for k in ("paper", "rtk")}, scenarios=["none"],
                episodes=1)  # fmt: skip
    path = tmp_path / "mini.yaml"
    path.write_text(yaml.safe_dump(data))
    rows = main([str(path), "--out", str(tmp_path / "mini"), "--no-figures"])
    assert [r["effects"] for r in rows] == ["paper", "rtk"]
    assert all(r["successes"] == 1 for r in rows)
    trajectory = tmp_path / "mini/nmpc__paper__rtk__loaded__estimator=ekf/trajectories/none_000.csv"
    header = trajectory.read_text().splitlines()[0].split(",")
    assert "estimate_current_north_mps" in header
    # The study's report from it: the thrust impulse is the trajectory's sum of |F_T| + |F_B|
    # times 0.8 s; a moored episode's hooks stay within reach and outside the safety distance,
    # and the berth itself leaves them 1 m outside it (7 m from the quay against 6 m).
    import csv

    from studies.robustness import main as report

    rows = report([str(tmp_path / "mini"), "--out", str(tmp_path / "report"), "--no-figures"])
    rtk = next(r for r in rows if r["effects"] == "rtk")
    with open(trajectory, newline="") as fh:
        steps = list(csv.DictReader(fh))
    impulse = sum(abs(float(r["azimuth_force_N"])) + abs(float(r["bow_force_N"])) for r in steps)
    assert rtk["thrust_impulse_MNs"] == pytest.approx(impulse * 0.8 / 1e6, rel=1e-12)
    assert rtk["held_episodes"] == 1 and 0.0 <= rtk["reach_margin_m"] <= 15.0
    assert 0.0 <= rtk["safety_margin_m"] <= 1.0 + 0.05
    assert (tmp_path / "report" / "robustness.csv").exists()
    # The hold bound's ceiling and the time to the berth come from the cell's own files.
    cell = tmp_path / "mini/nmpc__paper__rtk__loaded__estimator=ekf"
    summary = json.loads((cell / "summary.json").read_text())["scenarios"]["none"]
    assert rtk["holdable"] == summary["holdable"] == 1
    arrival = float(next(csv.DictReader(open(cell / "episodes.csv")))["arrival_time_s"])
    assert rtk["time_to_berth_s"] == pytest.approx(arrival)
    # A study run part by part: --merge keeps the rows of the cells this folder lacks (rows
    # written before a column existed get it empty).
    saved = json.loads((tmp_path / "report" / "robustness.json").read_text())
    old = {k: v for k, v in saved["rows"][0].items() if k != "holdable"}
    other = {**old, "cell": "pd__realistic__paper__loaded__default"}
    saved["rows"] += [{**other, "scenario": s} for s in ("heavy", "none", "mild")]
    (tmp_path / "report" / "robustness.json").write_text(json.dumps(saved))
    merged = report([str(tmp_path / "mini"), "--out", str(tmp_path / "report"), "--no-figures",
                     "--merge"])  # fmt: skip
    assert [r["cell"] for r in merged] == sorted(r["cell"] for r in merged)
    assert other["cell"] in {r["cell"] for r in merged} and len(merged) == len(rows) + 3
    # Each cell's rows in the spec's scenario order (none, mild, heavy), whatever order they had.
    kept = [r["scenario"] for r in merged if r["cell"] == other["cell"]]
    assert kept == ["none", "mild", "heavy"]
    assert all(r["holdable"] == "" for r in merged if r["cell"] == other["cell"])
    fresh = report([str(tmp_path / "mini"), "--out", str(tmp_path / "report"), "--no-figures"])
    assert len(fresh) == len(rows)  # without --merge the folder's rows alone
