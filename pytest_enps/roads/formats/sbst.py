"""SBST/SBFT competition test JSON (``test.NNNN.json``), same field names as the pipeline.

Read: ``road_points`` (required) and the pipeline's other known fields, type-checked; unknown
fields (``execution_data`` ...) are ignored.  Write: ``is_valid``, ``validation_message``,
``road_points``, ``interpolated_points`` (the spine, 3 decimals), ``id``; ``test_outcome``,
``description`` and ``features`` once a run exists.  Unlike the pipeline, invalid roads are written
with ``test_outcome: "INVALID"`` and the reason as ``description``.

Extension: a scenario's obstacles and perturbations travel in the object field
:data:`EXTENSION` (``"enps_scenario"``), read and written by :mod:`pytest_enps.scenarios.io`;
read here as a road, the file is its road alone.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsRoadError
from pytest_enps.roads.formats._checks import check_points, check_type
from pytest_enps.roads.road import Road
from pytest_enps.roads.validity import validate

__all__ = ["EXTENSION", "OUTCOMES", "is_sbst_document", "sbst_document", "sbst_points"]

OUTCOMES = ("PASS", "FAIL", "ERROR", "INVALID")
#: The field of a test document holding a scenario's obstacles and perturbations.
EXTENSION = "enps_scenario"
_KNOWN_TYPES: dict[str, type | tuple[type, ...]] = {
    "is_valid": bool,
    "validation_message": str,
    "id": (int, str),
    "test_outcome": str,
    "description": str,
    "features": dict,
    "execution_data": list,
    EXTENSION: dict,
}


def is_sbst_document(document: Any) -> bool:
    """Whether a parsed JSON document looks like a competition test."""
    return isinstance(document, dict) and "road_points" in document


def sbst_points(path: Path, document: Any) -> list[tuple[float, float]]:
    """The checked road points of a competition test document."""
    check_type(path, "top level", document, dict)
    if "road_points" not in document:
        raise EnpsRoadError(f"{path}: no 'road_points' field (not an SBST test file)")
    for name, kind in _KNOWN_TYPES.items():
        if name in document:
            check_type(path, name, document[name], kind)
    if "interpolated_points" in document:
        check_points(path, "interpolated_points", document["interpolated_points"], min_points=0)
    return check_points(path, "road_points", document["road_points"])


def sbst_document(
    road: Road,
    test_id: int = 1,
    outcome: str | None = None,
    description: str | None = None,
    features: Mapping[str, float] | None = None,
) -> dict[str, Any]:
    """The competition's test JSON for ``road`` (and its run, when ``outcome`` is given)."""
    validity = validate(road)
    document: dict[str, Any] = {
        "is_valid": validity.valid,
        "validation_message": validity.reason or "",
        "road_points": [list(point) for point in road.points],
        "interpolated_points": [[round(x, 3), round(y, 3)] for x, y in road.spine_points.tolist()],
        "id": test_id,
    }
    if not validity.valid:
        outcome, description = "INVALID", validity.reason
    if outcome is not None:
        if outcome not in OUTCOMES:
            raise EnpsRoadError(f"unknown test outcome {outcome!r} (known: {', '.join(OUTCOMES)})")
        document["test_outcome"] = outcome
        document["description"] = description or ""
        if features is not None:
            document["features"] = dict(features)
    return document
