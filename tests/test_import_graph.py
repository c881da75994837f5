"""No import circles in the package or the baselines, counting every import a module names.

The graph is read from the source with ``ast``: top-level imports, imports inside functions
(deferred ones) and those under ``TYPE_CHECKING`` all count, since each is a dependency of the
module's idea. An import of ``package.module`` is an arrow to that module; importing a package
(``import mooring_gym``, ``from mooring_gym import ENV_ID``) is an arrow to its ``__init__``.
"""

from __future__ import annotations

import ast
import fnmatch
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("mooring_gym", "baselines")


def _modules() -> dict[str, Path]:
    found = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = path.relative_to(ROOT).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            found[name] = path
    return found


def _imports(path: Path, name: str, modules: dict[str, Path]) -> set[str]:
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    targets: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative: from the package, one level up per extra dot
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([base] if base else [])])
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                targets.add(sub if sub in modules else base)
    return {t for t in targets if t in modules and t != name}


def import_graph() -> dict[str, set[str]]:
    """Each module of the two packages and the modules of theirs it imports."""
    modules = _modules()
    return {name: _imports(path, name, modules) for name, path in modules.items()}


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan 1972)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for nxt in sorted(graph.get(node, ())):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def test_the_circle_finder_finds_a_circle_and_only_a_circle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert circles(graph) == [["a", "b", "c"]]
    assert circles({"a": {"b"}, "b": set()}) == []


def test_the_graph_sees_deferred_and_type_checking_imports():
    graph = import_graph()
    # The engine imports the episode loop inside a function and EvalConfig for its types.
    assert "baselines.running.protocol" in graph["baselines.running.engine"]
    assert "mooring_gym.task" in graph["mooring_gym.envs.inline_mooring"]
    assert len(graph) > 50


def test_the_package_and_the_baselines_have_no_import_circles():
    assert circles(import_graph()) == []


LAYERS = ("common", "controllers", "running", "learning")
"""baselines' subpackages, each allowed to import only those before it."""


def test_the_baselines_subpackages_import_only_the_layers_below_them():
    graph = import_graph()
    top = {
        p.name
        for p in (ROOT / "baselines").iterdir()
        if p.is_dir() and (p / "__init__.py").exists()
    }
    assert top == set(LAYERS), "a subpackage of baselines is missing from LAYERS"
    upward = []
    for module, targets in graph.items():
        parts = module.split(".")
        if parts[0] != "baselines" or len(parts) < 3:
            continue  # the package's __init__, the command modules, mooring_gym
        rank = LAYERS.index(parts[1])
        for target in targets:
            tparts = target.split(".")
            if tparts[0] == "baselines" and len(tparts) >= 2 and tparts[1] in LAYERS:
                if LAYERS.index(tparts[1]) > rank:
                    upward.append(f"{module} -> {target}")
    assert upward == []


def test_the_command_modules_only_start_their_commands():
    for path in sorted((ROOT / "baselines").glob("*.py")):
        if path.name == "__init__.py":
            continue
        tree = ast.parse(path.read_text())
        imports = [n for n in tree.body if isinstance(n, ast.ImportFrom)]
        assert len(imports) == 1 and [a.name for a in imports[0].names] == ["main"], path
        assert imports[0].module == f"baselines.{imports[0].module.split('.')[1]}.{path.stem}"


def test_the_studies_are_not_installed_and_nothing_installed_imports_them():
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    included = project["tool"]["setuptools"]["packages"]["find"]["include"]
    assert not any(fnmatch.fnmatch("studies", pattern) for pattern in included)
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text())):
                names = (
                    [a.name for a in node.names]
                    if isinstance(node, ast.Import)
                    else [node.module or ""]
                    if isinstance(node, ast.ImportFrom)
                    else []
                )
                assert not any(n.split(".")[0] == "studies" for n in names), path


def test_a_policy_spec_imports_its_own_kind_only():
    import subprocess
    import sys

    probe = (
        "import sys; from baselines.controllers.policies import check_policy_spec\n"
        "check_policy_spec('pd')\n"
        "kinds = ('nmpc', 'sb3_policy', 'distilled_policy')\n"
        "heavy = ['baselines.controllers.' + m for m in kinds]\n"
        "print([m for m in heavy if m in sys.modules])"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, cwd=ROOT, check=True
    )
    assert done.stdout.strip() == "[]"
