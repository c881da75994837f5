import json
import runpy
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]


def test_run_episode_example_writes_its_files(tmp_path, monkeypatch):
    pytest.importorskip("pygame")
    out = tmp_path / "episode"
    monkeypatch.setattr(sys, "argv", ["run_episode.py", "--scenario", "mild", "--out", str(out)])
    runpy.run_path(str(ROOT / "examples" / "run_episode.py"), run_name="__main__")
    result = json.loads((out / "kpis.json").read_text())
    assert result["episode"]["outcome"] == "moored"
    assert (out / "final.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    lines = (out / "trajectory.csv").read_text().splitlines()
    assert len(lines) == result["episode"]["steps"] + 1


def test_env_benchmark_prints_json(capsys):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import bench_env
    finally:
        sys.path.pop(0)
    result = bench_env.main(["--steps", "200", "--repeats", "1"])
    printed = json.loads(capsys.readouterr().out)
    assert printed["inline_mooring_steps_per_s"]["median"] > 0
    assert set(printed) >= {"cartpole_steps_per_s", "ratio_to_cartpole"}
    assert result == printed
