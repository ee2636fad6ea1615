"""The project's own road JSON: everything needed to rebuild the same :class:`Road`.

``{"format": "pytest-enps-road", "version": 1, "preset": ..., "width": ..., "points": [[x, y]...],
"genome": null | {"type": "ambiegen", "states": [[t, l, a]...]} | {"type": "kappa", "kappas": [...],
"step": ...}, "source": ..., "validity": ..., "features": ...}``.  ``validity`` and ``features``
are written for readers' convenience and recomputed, not trusted, on reading.  Being our own format
it is read strictly: unknown fields and wrong types are errors.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsRoadError
from pytest_enps.roads.ambiegen import AmbieGenGenome
from pytest_enps.roads.features import road_features
from pytest_enps.roads.formats._checks import check_points, check_type
from pytest_enps.roads.kappa import KappaGenome
from pytest_enps.roads.preset import Preset, preset_named
from pytest_enps.roads.road import Road
from pytest_enps.roads.validity import validate

__all__ = ["FORMAT_TAG", "is_project_document", "project_document", "project_road"]

FORMAT_TAG = "pytest-enps-road"
_FIELDS: dict[str, type | tuple[type, ...]] = {
    "format": str,
    "version": int,
    "preset": str,
    "width": (int, float),
    "points": list,
    "genome": (dict, type(None)),
    "source": (str, type(None)),
    "validity": dict,
    "features": dict,
}


def is_project_document(document: Any) -> bool:
    """Whether a parsed JSON document is one of ours."""
    return isinstance(document, dict) and document.get("format") == FORMAT_TAG


def _genome_document(genome: Any) -> dict[str, Any] | None:
    if isinstance(genome, AmbieGenGenome):
        return {"type": "ambiegen", "states": genome.as_lists()}
    if isinstance(genome, KappaGenome):
        return {"type": "kappa", "kappas": list(genome.kappas), "step": genome.step}
    return None


def _genome(path: Path, document: dict[str, Any] | None) -> AmbieGenGenome | KappaGenome | None:
    if document is None:
        return None
    kind = document.get("type")
    try:
        if kind == "ambiegen":
            return AmbieGenGenome.from_lists(document["states"])
        if kind == "kappa":
            return KappaGenome.of(document["kappas"], float(document.get("step", 10.0)))
    except (KeyError, TypeError, ValueError) as error:
        raise EnpsRoadError(f"{path}: malformed {kind} genome: {error}") from None
    raise EnpsRoadError(f"{path}: unknown genome type {kind!r} (known: ambiegen, kappa)")


def project_document(road: Road) -> dict[str, Any]:
    """Our JSON document for ``road``."""
    validity = validate(road)
    return {
        "format": FORMAT_TAG,
        "version": 1,
        "preset": road.preset.name,
        "width": road.width,
        "points": [list(point) for point in road.points],
        "genome": _genome_document(road.genome),
        "source": road.source,
        "validity": {"valid": validity.valid, "reason": validity.reason},
        "features": road_features(road),
    }


def project_road(path: Path, document: Any, preset: Preset | None, scale: float) -> Road:
    """The road in one of our documents (``preset`` overrides the file's)."""
    check_type(path, "top level", document, dict)
    for name, value in document.items():
        if name not in _FIELDS:
            raise EnpsRoadError(f"{path}: unknown field {name!r}")
        check_type(path, name, value, _FIELDS[name])
    if document.get("version", 1) != 1:
        raise EnpsRoadError(f"{path}: unsupported version {document['version']}")
    if "points" not in document:
        raise EnpsRoadError(f"{path}: no 'points' field")
    points = check_points(path, "points", document["points"])
    named = preset_named(document.get("preset", "epuck"))
    chosen = preset or named
    # The file's width belongs to the file's preset; another preset brings its own width.
    width = document.get("width") if chosen.name == named.name else None
    return Road.from_points(
        [(x * scale, y * scale) for x, y in points],
        chosen,
        None if width is None else float(width) * scale,
        genome=_genome(path, document.get("genome")),
        source=str(path),
    )
