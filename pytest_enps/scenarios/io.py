"""Scenario files: the project's scenario JSON, and the SBST JSON's extension field.

The project's form::

    {"format": "pytest-enps-scenario", "version": 1,
     "road": {...a pytest-enps-road document, or {"points": [[x, y], ...]}...},
     "obstacles": [{"kind": "box", "at": 0.5, "offset": 0.0, "length": 0.03, "width": 0.02,
                    "angle": 0.0, "reflection": 1.0},
                   {"kind": "cylinder", "at": 0.7, "offset": -0.04, "radius": 0.015}],
     "perturbations": {"left_gain": 0.8, "stuck_sensor": "ps0"}}

An obstacle's omitted fields take their defaults; ``perturbations`` lists only those changed
(names, units and ranges: :mod:`.perturbations`).  An SBST/SBFT test document carries the same
two lists in its extension field ``"enps_scenario": {"obstacles": [...], "perturbations":
{...}}``, which other tools ignore.  Every file is read through the package's one JSON reader
and written through its atomic writer; a bad value is one line naming the file, the field and
the value.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsInputError, EnpsRoadError
from pytest_enps.files import atomic_write
from pytest_enps.roads import EPUCK, Road, read_road
from pytest_enps.roads.formats import road_text
from pytest_enps.roads.formats._checks import check_points, load_json, read_text
from pytest_enps.roads.formats.project import (
    is_project_document,
    project_document,
    project_road,
)
from pytest_enps.roads.formats.sbst import EXTENSION, sbst_document
from pytest_enps.roads.formats.webots import DEFAULT_CONTROLLER, webots_world
from pytest_enps.scenarios.obstacles import Box, Cylinder, Placed
from pytest_enps.scenarios.perturbations import Perturbations
from pytest_enps.scenarios.scenario import Scenario, validate_scenario

__all__ = [
    "SCENARIO_TAG",
    "extension_document",
    "is_scenario_document",
    "read_scenario",
    "scenario_document",
    "scenario_of_document",
    "scenario_text",
    "write_scenario",
]

SCENARIO_TAG = "pytest-enps-scenario"
_KINDS: dict[str, type[Box] | type[Cylinder]] = {"box": Box, "cylinder": Cylinder}
_TOP = ("format", "version", "road", "obstacles", "perturbations", "validity")


def is_scenario_document(document: Any) -> bool:
    """A project scenario, or an SBST test with the extension field."""
    if not isinstance(document, dict):
        return False
    return document.get("format") == SCENARIO_TAG or EXTENSION in document


def obstacle_document(obstacle: Placed) -> dict[str, Any]:
    kind = "box" if isinstance(obstacle, Box) else "cylinder"
    return {"kind": kind, **{f.name: getattr(obstacle, f.name) for f in fields(obstacle)}}


def extension_document(scenario: Scenario) -> dict[str, Any]:
    """The obstacles and changed perturbations, as the SBST extension field holds them."""
    return {
        "obstacles": [obstacle_document(ob) for ob in scenario.obstacles],
        "perturbations": scenario.perturbations.changed(),
    }


def scenario_document(scenario: Scenario) -> dict[str, Any]:
    """The project's JSON document of ``scenario``."""
    validity = validate_scenario(scenario)
    return {
        "format": SCENARIO_TAG,
        "version": 1,
        "road": project_document(scenario.road),
        **extension_document(scenario),
        "validity": {"valid": validity.valid, "reason": validity.reason},
    }


def _obstacle(where: str, item: Any) -> Placed:
    if not isinstance(item, dict):
        raise EnpsInputError(f"{where} must be an object, not {type(item).__name__}")
    kind = _KINDS.get(item.get("kind", "box"))
    if kind is None:
        raise EnpsInputError(f"{where}.kind must be 'box' or 'cylinder', got {item['kind']!r}")
    known = {f.name for f in fields(kind)}
    unknown = sorted(set(item) - known - {"kind"})
    if unknown:
        kind_name = item.get("kind", "box")
        raise EnpsInputError(f"{where}: unknown field {unknown[0]!r} of a {kind_name}")
    for name in ("at", "offset"):
        if name not in item:
            raise EnpsInputError(f"{where}: no {name!r} field")
    try:
        return kind(**{k: v for k, v in item.items() if k != "kind"})
    except EnpsInputError as error:
        raise EnpsInputError(f"{where}.{error.one_line}") from None


def _perturbations(where: str, item: Any) -> Perturbations:
    if not isinstance(item, dict):
        raise EnpsInputError(f"{where} must be an object, not {type(item).__name__}")
    known = {f.name for f in fields(Perturbations)}
    unknown = sorted(set(item) - known)
    if unknown:
        names = ", ".join(sorted(known))
        raise EnpsInputError(f"{where}: unknown perturbation {unknown[0]!r} (known: {names})")
    try:
        return Perturbations(**item)
    except EnpsInputError as error:
        raise EnpsInputError(f"{where}.{error.one_line}") from None


def _extras(path: Path, document: Mapping[str, Any], road: Road) -> Scenario:
    obstacles = document.get("obstacles", [])
    if not isinstance(obstacles, list):
        raise EnpsInputError(f"{path}: obstacles must be a list")
    placed = tuple(_obstacle(f"{path}: obstacles[{i}]", ob) for i, ob in enumerate(obstacles))
    changed = _perturbations(f"{path}: perturbations", document.get("perturbations", {}))
    return Scenario(road, placed, changed, source=str(path))


def scenario_of_document(path: Path, document: Any) -> Scenario:
    """The scenario in a parsed project scenario document, or an SBST test with the extension."""
    if not isinstance(document, dict):
        raise EnpsInputError(f"{path}: a scenario is a JSON object")
    if document.get("format") != SCENARIO_TAG:
        extension = document[EXTENSION]
        if not isinstance(extension, dict):
            raise EnpsInputError(f"{path}: {EXTENSION} must be an object")
        return _extras(path, extension, read_road(path))
    unknown = sorted(set(document) - set(_TOP))
    if unknown:
        raise EnpsInputError(f"{path}: unknown field {unknown[0]!r} of a scenario")
    if document.get("version", 1) != 1:
        raise EnpsInputError(f"{path}: unsupported scenario version {document['version']!r}")
    road_part = document.get("road")
    if not isinstance(road_part, dict):
        raise EnpsInputError(f"{path}: no 'road' object")
    if is_project_document(road_part):
        road = project_road(path, road_part, None, 1.0)
    else:
        points = check_points(path, "road.points", road_part.get("points"))
        road = Road.from_points(points, EPUCK, source=str(path))
    return _extras(path, document, road)


def read_scenario(path: str | Path) -> Scenario:
    """The scenario in any file a road can be read from (a plain road: nothing added)."""
    path = Path(path)
    text = read_text(path)
    if text.lstrip().startswith("{"):
        document = load_json(path, text)
        if is_scenario_document(document):
            return scenario_of_document(path, document)
    return Scenario.of(read_road(path))


def scenario_text(scenario: Scenario, fmt: str = "json", **options: Any) -> str:
    """``scenario`` in format ``json`` (ours), ``sbst`` (with the extension field) or ``wbt``
    (obstacles as Box/Cylinder solids); a plain scenario in any road format."""
    import json

    if fmt == "json":
        return json.dumps(scenario_document(scenario), indent=2) + "\n"
    if fmt == "sbst":
        document = sbst_document(scenario.driven_road, **options)
        document[EXTENSION] = extension_document(scenario)
        return json.dumps(document, indent=2) + "\n"
    if fmt == "wbt":
        controller = options.get("controller", DEFAULT_CONTROLLER)
        return webots_world(scenario.driven_road, controller=controller,
                            obstacles=scenario.solids())  # fmt: skip
    if scenario.is_plain:
        return road_text(scenario.road, fmt, **options)
    raise EnpsRoadError(f"format {fmt!r} cannot carry obstacles or perturbations")


def write_scenario(scenario: Scenario, path: str | Path, fmt: str = "json", **options: Any) -> Path:
    """Write ``scenario`` to ``path`` atomically (see :func:`scenario_text`)."""
    path = Path(path)
    atomic_write(path, scenario_text(scenario, fmt, **options))
    return path
