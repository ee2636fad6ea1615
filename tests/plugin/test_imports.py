"""The package's imports: any public module can be imported first, in a fresh interpreter, with
or without Hypothesis before it; the import graph has no cycle and goes one way, up the layers
(``.pep`` → psystem; roads → robot → sim → search / report; the plugin and the CLI on top)."""

from __future__ import annotations

import ast
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

PACKAGE = Path(__file__).parents[2] / "pytest_enps"

# Every module a user imports by name (the README's and the package docstring's).
PUBLIC = [
    "pytest_enps",
    "pytest_enps.cli",
    "pytest_enps.envelope",
    "pytest_enps.errors",
    "pytest_enps.files",
    "pytest_enps.jsonfiles",
    "pytest_enps.numbers",
    "pytest_enps.plugin",
    "pytest_enps.psystem",
    "pytest_enps.report",
    "pytest_enps.roads",
    "pytest_enps.robot",
    "pytest_enps.scenarios",
    "pytest_enps.search",
    "pytest_enps.sim",
    "pytest_enps.strategies",
    "pytest_enps.testing",
    "pytest_enps.tune",
    "pytest_enps.values",
    "pytest_enps.webots",
]

# The modules whose import involves Hypothesis's entry point (the others are in no cycle with
# them: the graph test below): each also with Hypothesis imported before and after.
HYPOTHESIS_USERS = [
    "pytest_enps.plugin",
    "pytest_enps.roads",
    "pytest_enps.strategies",
    "pytest_enps.testing",
]

# With Hypothesis first (its entry point loads pytest_enps.strategies), or the module first and
# Hypothesis after it, as a test file may: either way roads() must be registered for Road.
# Without Hypothesis the module alone is imported (most do not need it: cheaper).
ALONE = "import {module}"
WITH_HYPOTHESIS = """
{first}
from hypothesis import strategies as st
from pytest_enps.roads import Road
assert "ambiegen_states" in repr(st.from_type(Road)), repr(st.from_type(Road))
{then}
"""


def _import_first(module: str, hypothesis: str) -> tuple[str, int, str]:
    code = {
        "without": ALONE.format(module=module),
        "before": WITH_HYPOTHESIS.format(first="import hypothesis", then=f"import {module}"),
        "after": WITH_HYPOTHESIS.format(first=f"import {module}", then=""),
    }[hypothesis]
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    return f"{module} (Hypothesis {hypothesis})", done.returncode, done.stderr.strip()[-600:]


def test_every_public_module_imports_first_in_a_fresh_interpreter() -> None:
    # a fresh interpreter per module (an import cycle only shows in the first import), two at
    # a time: the machine has two cores
    cases = [(m, "without") for m in PUBLIC]
    cases += [(m, h) for m in HYPOTHESIS_USERS for h in ("before", "after")]
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda case: _import_first(*case), cases))
    failed = [f"{what}: {err}" for what, status, err in results if status != 0]
    assert not failed, "\n\n".join(failed)


def test_public_modules_are_the_packages_public_names() -> None:
    top = sorted(
        f"pytest_enps.{p.stem if p.suffix else p.name}"
        for p in PACKAGE.iterdir()
        if not p.name.startswith("_") and (p.suffix == ".py" or (p / "__init__.py").is_file())
    )
    assert sorted(set(PUBLIC) - {"pytest_enps"}) == top


# ---- the import graph ------------------------------------------------------------------------

# The layers, lowest first: a module may import its own layer's modules and lower ones.
LAYERS = {
    "errors": 0, "files": 0, "jsonfiles": 0, "numbers": 0, "values": 0,
    "psystem": 1, "roads": 1,
    "robot": 2, "scenarios": 2,
    "sim": 3,
    "search": 4, "report": 4, "strategies": 4, "webots": 4,
    "_plugin": 5, "tune": 5, "envelope": 5,
    "testing": 6,
    "plugin": 7, "cli": 7,
    "__main__": 8,
}  # fmt: skip

# Known before this test existed, outside the plugin: lazy imports inside one subpackage, and
# the plotting convenience of roads/ drawing with report/.  Listed exactly, so a new
# cycle or upward import anywhere fails, and so does one of these once it is removed.
KNOWN_CYCLES: list[set[str]] = []
KNOWN_UPWARD = {
    ("roads.plot", "report.roadplot"),
    ("roads.plot", "report.svg"),
}


def _modules() -> dict[str, Path]:
    found = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        found[name] = path
    return found


def _imports(name: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """The package's modules ``name`` imports anywhere (in functions too: an import cycle is
    one when the function runs), named below the package ("" for the package itself)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    targets: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            wanted = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = ["pytest_enps", *filter(None, package.split("."))]
                base = ".".join([*parts[: len(parts) - node.level + 1], *filter(None, [base])])
            # `from x import y`: y is a module of the package, or a name defined in x
            wanted = [
                f"{base}.{alias.name}" if _inner(f"{base}.{alias.name}") in modules else base
                for alias in node.names
            ]
        else:
            continue
        for full in wanted:
            if full == "pytest_enps" or full.startswith("pytest_enps."):
                inner = _inner(full)
                while inner and inner not in modules:
                    inner = inner.rpartition(".")[0]
                targets.add(inner)
    return targets - {name}


def _inner(full: str) -> str:
    return full.removeprefix("pytest_enps").removeprefix(".")


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    return {name: _imports(name, path, modules) - {name} for name, path in modules.items()}


def _cycles(graph: dict[str, set[str]]) -> list[set[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[set[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        for other in sorted(graph.get(node, ())):
            if other not in index:
                visit(other)
                low[node] = min(low[node], low[other])
            elif other in stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            component = set()
            while True:
                top = stack.pop()
                component.add(top)
                if top == node:
                    break
            if len(component) > 1:
                found.append(component)

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def _layer(name: str) -> int:
    return LAYERS[name.split(".")[0]] if name else 0


def test_the_import_graph_has_no_cycle_but_the_known_ones_outside_the_plugin() -> None:
    cycles = _cycles(_graph())
    plugin = {"plugin", "_plugin", "testing", "strategies"}
    assert [c for c in cycles if any(m.split(".")[0] in plugin for m in c)] == []
    assert sorted(map(sorted, cycles)) == sorted(map(sorted, KNOWN_CYCLES))


def test_no_module_imports_a_higher_layer_and_nothing_imports_the_hook_module() -> None:
    graph = _graph()
    upward = {(a, b) for a, targets in graph.items() for b in targets if _layer(b) > _layer(a)}
    assert upward == KNOWN_UPWARD
    assert [a for a, targets in graph.items() if "plugin" in targets] == []


def test_the_graph_sees_function_level_and_relative_imports(tmp_path: Path) -> None:
    modules = {name: tmp_path / f"{name or 'x'}.py" for name in ("", "a", "a.b", "a.d", "c")}
    source = tmp_path / "b.py"
    source.write_text(
        "def f():\n    from pytest_enps.c import thing\n"
        "from . import d\nfrom .. import c\nfrom .d import value\nimport numpy\n"
    )
    assert _imports("a.b", source, modules) == {"c", "a.d"}
    assert _cycles({"x": {"y"}, "y": {"x"}, "z": {"x"}}) == [{"x", "y"}]
    assert _cycles({"x": {"y"}, "y": set()}) == []


@pytest.mark.parametrize("name", ["plugin", "_plugin.session", "testing", "strategies"])
def test_the_plugin_modules_are_in_the_graph(name: str) -> None:
    assert name in _graph()
