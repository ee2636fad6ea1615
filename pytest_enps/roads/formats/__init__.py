"""Reading and writing road files, dispatched on format.

Read: SBST/SBFT test JSON, point text (``x y`` per line) and the project's JSON (told apart by
content for ``.json``).  Write: the project's JSON (``json``), competition JSON (``sbst``), point
text (``points``) and Webots worlds (``wbt``).  Every malformed file gives one
:class:`~pytest_enps.errors.EnpsRoadError` line naming the file and the problem.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsRoadError
from pytest_enps.files import atomic_write
from pytest_enps.roads.formats._checks import UNITS, load_json, read_text
from pytest_enps.roads.formats.points import parse_points_text, points_text
from pytest_enps.roads.formats.project import is_project_document, project_document, project_road
from pytest_enps.roads.formats.sbst import is_sbst_document, sbst_document, sbst_points
from pytest_enps.roads.formats.webots import DEFAULT_CONTROLLER, webots_world
from pytest_enps.roads.preset import EPUCK, Preset
from pytest_enps.roads.road import Road

__all__ = ["FORMATS", "UNITS", "format_for", "read_road", "road_text", "write_road"]

FORMATS = ("json", "sbst", "points", "wbt")
_SUFFIXES = {".json": "json", ".wbt": "wbt", ".txt": "points", ".dat": "points"}


def format_for(path: Path) -> str:
    """The write format implied by a file name (``.json``, ``.wbt``, ``.txt``/``.dat``)."""
    try:
        return _SUFFIXES[path.suffix.lower()]
    except KeyError:
        raise EnpsRoadError(
            f"{path}: cannot tell the road format from the suffix; choose one of {FORMATS}"
        ) from None


def _scale(units: str, preset: Preset) -> float:
    if units not in UNITS:
        raise EnpsRoadError(f"unknown units {units!r} (known: {', '.join(UNITS)})")
    return preset.scale if units == "ambiegen" else 1.0


def read_road(path: str | Path, preset: Preset | None = None, units: str = "metres") -> Road:
    """The road in the file at ``path``.

    ``preset`` defaults to the file's own (project JSON) or :data:`EPUCK`; coordinates are the
    preset's metres unless ``units="ambiegen"``, which scales them by the preset's factor.
    """
    path = Path(path)
    text = read_text(path)
    if path.suffix.lower() != ".json" and not text.lstrip().startswith(("{", "[")):
        chosen = preset or EPUCK
        scale = _scale(units, chosen)
        points = [(x * scale, y * scale) for x, y in parse_points_text(path)]
        return Road.from_points(points, chosen, source=str(path))
    document = load_json(path, text)
    if is_project_document(document):
        named = preset or EPUCK
        return project_road(path, document, preset, _scale(units, named))
    if not is_sbst_document(document):
        raise EnpsRoadError(f"{path}: JSON without 'road_points' or our 'format' tag: not a road")
    chosen = preset or EPUCK
    scale = _scale(units, chosen)
    points = [(x * scale, y * scale) for x, y in sbst_points(path, document)]
    return Road.from_points(points, chosen, source=str(path))


def road_text(road: Road, fmt: str, **options: Any) -> str:
    """The text of ``road`` in format ``fmt`` (see :data:`FORMATS`).

    Options: ``sbst`` takes ``test_id``, ``outcome``, ``description``, ``features``; ``wbt``
    takes ``controller``.
    """
    if fmt == "json":
        return json.dumps(project_document(road), indent=2) + "\n"
    if fmt == "sbst":
        return json.dumps(sbst_document(road, **options), indent=2) + "\n"
    if fmt == "points":
        return points_text(road)
    if fmt == "wbt":
        return webots_world(road, controller=options.get("controller", DEFAULT_CONTROLLER))
    raise EnpsRoadError(f"unknown road format {fmt!r} (known: {', '.join(FORMATS)})")


def write_road(road: Road, path: str | Path, fmt: str | None = None, **options: Any) -> Path:
    """Write ``road`` to ``path`` in ``fmt`` (default: from the suffix); returns the path."""
    path = Path(path)
    text = road_text(road, fmt or format_for(path), **options)
    atomic_write(path, text)
    return path
