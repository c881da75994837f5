"""The README is a front page, docs/ holds the reference, and every quoted number is its file's."""

from __future__ import annotations

import csv
import importlib.util
import json
import re
from pathlib import Path

import pytest

from mooring_gym import OBSERVATION_FIELDS
from studies.results_tables import (
    ROOT,
    documents,
    lookup,
    quoted_numbers,
    render,
    value_matches,
)

README = (ROOT / "README.md").read_text()


def test_readme_is_a_front_page_with_the_two_commands():
    assert len(README.splitlines()) <= 300
    quick = README.index("## Quick start")
    main_marker, test_marker = "<!-- ci: main command -->", "<!-- ci: test command -->"
    assert quick < README.index(main_marker) < README.index(test_marker)
    assert README.index(test_marker) < README.index("\n## ", quick + 1)
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")


def test_readme_names_the_quick_loop_its_timing_runs():
    spec = importlib.util.spec_from_file_location("tc", ROOT / "benchmarks" / "time_commands.py")
    assert spec is not None and spec.loader is not None
    timing = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(timing)
    assert f"`{timing.QUICK_LOOP}`" in README


@pytest.mark.parametrize("path", documents(), ids=lambda p: p.name)
def test_links_to_files_of_the_project_resolve(path):
    text = path.read_text()
    for target in re.findall(r"\]\(([^)\s#]+)(?:#[^)\s]*)?(?: \"[^\"]*\")?\)", text):
        if "://" not in target:
            assert (path.parent / target).exists(), f"{path.name}: {target}"


@pytest.mark.parametrize("path", documents(), ids=lambda p: p.name)
def test_generated_tables_equal_their_result_files(path):
    text = path.read_text()
    assert render(text) == text, f"stale tables in {path.name}: python -m studies.results_tables"


def test_every_quoted_number_matches_its_file():
    quoted = [(path, *q) for path in documents() for q in quoted_numbers(path.read_text())]
    assert quoted, "no number is quoted with its file"
    for path, shown, file, key in quoted:
        value = lookup(json.loads((path.parent / file).read_text()), key)
        assert value_matches(shown, value), f"{path.name}: {shown!r} but {file} {key} = {value!r}"


def test_value_matching_reads_the_shown_precision():
    assert value_matches("528k", 528195.0) and not value_matches("529k", 528195.0)
    assert value_matches("3.1", 3.097) and value_matches("3.10", 3.097)
    assert not value_matches("3.2", 3.097) and not value_matches("3.09", 3.097)
    assert value_matches("107 s", 107.0772) and value_matches("100 %", 1.0)
    assert not value_matches("1.0", None) and not value_matches("1", True)


def test_generated_table_is_an_independent_reading_of_the_file():
    # One cell recomputed here from the comparison file, not through the generator.
    rows = json.loads((ROOT / "results/compare/comparison.json").read_text())["rows"]
    nmpc = [r for r in rows if r["agent"] == "nmpc"]
    cte = sorted(f"{r['mean_abs_cte_m']:.3f}" for r in nmpc)
    results = (ROOT / "docs" / "results.md").read_text()
    table = results[results.index("<!-- table: comparison -->") :]
    line = next(row for row in table.splitlines() if row.startswith("| nmpc |"))
    assert f"| {cte[0]}–{cte[-1]} |" in line or f"| {cte[0]} |" in line
    assert "| 30 / 30 / 30 |" in line
    assert f"| {max(r['peak_speed_mps'] for r in nmpc):.1f} |" in line


def test_readme_benchmark_rows_are_the_seeds_episodes():
    # PPO's success mean over seeds x episodes, counted here from the five seeds' episode files
    # (every run has 30 episodes per scenario, so the mean of the run-scenario rates is the
    # share of moored episodes), against the README's generated row.
    for folder in ("benchmark-paper-8M", "benchmark-realistic-8M"):
        cells = sorted((ROOT / "results" / folder / "evaluations").glob("ppo.seed_*"))
        assert len(cells) == 5
        outcomes = []
        for cell in cells:
            with open(cell / "episodes.csv", newline="") as fh:
                outcomes += [row["outcome"] for row in csv.DictReader(fh)]
        assert len(outcomes) == 450
        share = sum(o == "moored" for o in outcomes) / len(outcomes)
        table = README[README.index(f"<!-- table: {folder} -->") :]
        line = next(row for row in table.splitlines() if row.startswith("| ppo |"))
        assert line.split(" | ")[3].startswith(f"{share:.2f} [")


def test_observation_page_matches_the_code():
    page = (ROOT / "docs" / "observation.md").read_text()
    for i, (name, unit, meaning) in enumerate(OBSERVATION_FIELDS):
        assert f"| {i} | `{name}` | {unit} | {meaning} |" in page


def test_every_reference_page_is_linked_from_the_readme():
    for page in sorted((ROOT / "docs").glob("*.md")):
        assert f"(docs/{page.name})" in README, page.name


def test_the_layout_page_names_every_module():
    page = (ROOT / "docs" / "layout.md").read_text()
    layers = [f"baselines/{p.name}" for p in (ROOT / "baselines").iterdir() if p.is_dir()]
    for folder in ("mooring_gym", "mooring_gym/envs", *layers, "benchmarks", "studies"):
        for module in sorted((ROOT / folder).glob("*.py")):
            if module.name != "__init__.py":
                assert f"`{folder}/{module.name}`" in page, module.name
    commands = page[page.index("## baselines/") : page.index("### `baselines/common/`")]
    for module in sorted((ROOT / "baselines").glob("*.py")):
        if module.name != "__init__.py":  # a command's module: named in the commands' sentence
            assert f"`{module.stem}`" in commands, module.name


def test_results_readme_names_a_command_for_every_result():
    index = (ROOT / "results" / "README.md").read_text()
    for entry in sorted(Path(ROOT / "results").iterdir()):
        if entry.name != "README.md":
            assert f"`{entry.name}" in index, entry.name
