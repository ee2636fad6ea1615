"""The road layer imports one way: the :class:`Road` value at the bottom, genomes, validity and
features above it (every import counts, function-level and ``TYPE_CHECKING`` ones too)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest_enps.roads

PACKAGE = Path(pytest_enps.roads.__file__).parent
PREFIX = "pytest_enps.roads."

#: What the value type may build on; everything else in the package sits above it.
BELOW_ROAD = {"preset", "spline", "curvature", "locate"}
#: Modules that judge, describe or decode roads: they import ``road``, never the reverse.
ABOVE_ROAD = {"ambiegen", "kappa", "genome_points", "validity", "official", "features"}


def _module_name(path: Path) -> str:
    relative = path.relative_to(PACKAGE).with_suffix("")
    parts = [part for part in relative.parts if part != "__init__"]
    return ".".join(parts) or "__init__"


def _imports() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        name = _module_name(path)
        found: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module:
                targets = [node.module]
            elif isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            else:
                continue
            found |= {target[len(PREFIX) :] for target in targets if target.startswith(PREFIX)}
        graph[name] = found
    return graph


def test_the_road_value_builds_on_geometry_only() -> None:
    graph = _imports()
    assert graph["road"] <= BELOW_ROAD, graph["road"]
    for name in BELOW_ROAD:
        assert not graph[name] & ({"road"} | ABOVE_ROAD), (name, graph[name])


def test_genomes_validity_and_features_sit_above_the_road() -> None:
    graph = _imports()
    for name in ABOVE_ROAD:
        assert "road" in graph[name] or name == "official", name
    assert not graph["validity"] & {"ambiegen", "kappa", "features"}
    assert not graph["features"] & {"ambiegen", "kappa", "validity"}
    assert not (graph["ambiegen"] | graph["kappa"]) & {"validity", "features", "official"}


def test_no_import_circles_in_the_road_layer() -> None:
    graph = _imports()
    done: set[str] = set()

    def visit(name: str, path: tuple[str, ...]) -> None:
        assert name not in path, " -> ".join((*path, name))
        if name in done:
            return
        for target in graph.get(name, set()):
            if target in graph:  # a submodule of ours (not a name imported from a package)
                visit(target, (*path, name))
        done.add(name)

    for name in graph:
        visit(name, ())
