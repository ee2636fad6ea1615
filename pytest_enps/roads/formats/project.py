"""The project's own road JSON: everything needed to rebuild the same :class:`Road`.

``{"format": "pytest-enps-road", "version": 1, "preset": ..., "width": ..., "points": [[x, y]...],
"genome": null | {"type": "ambiegen", "states": [[t, l, a]...]} | {"type": "kappa", "kappas": [...],
"step": ...}, "source": ..., "validity": ..., "features": ...}``.  ``validity`` and ``features``
are written for readers' convenience and recomputed, not trusted, on reading.  Being our own format
it is read strictly: unknown fields and wrong types are errors, a genome's numbers are finite and
sane, and a genome must give the file's points (decoded in the file's preset, within
:data:`GENOME_TOLERANCE`): a file whose genome and points disagree is refused rather than guessed
at, since shrinking works on the genome and reporting on the points.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from pytest_enps.errors import EnpsRoadError
from pytest_enps.roads.ambiegen import AmbieGenGenome
from pytest_enps.roads.features import road_features
from pytest_enps.roads.formats._checks import (
    MAX_COORDINATE,
    check_points,
    check_type,
    check_width,
)
from pytest_enps.roads.kappa import KappaGenome
from pytest_enps.roads.preset import Preset, preset_named
from pytest_enps.roads.road import Road
from pytest_enps.roads.validity import validate

__all__ = [
    "FORMAT_TAG",
    "GENOME_TOLERANCE",
    "is_project_document",
    "project_document",
    "project_road",
]

FORMAT_TAG = "pytest-enps-road"
#: Largest difference (in the file's metres) between a point and the genome's decoding of it:
#: far above float noise of a JSON round trip, far below a change anyone would make on purpose.
GENOME_TOLERANCE = 1e-6
#: Most genes or curvatures read: AmbieGen genomes have tens, a shrunk one fewer.
_MAX_GENES = 10_000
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
    known = {"ambiegen": {"type", "states"}, "kappa": {"type", "kappas", "step"}}
    fields = known.get(kind) if isinstance(kind, str) else None
    if fields is None:
        shown = repr(kind)[:40]
        raise EnpsRoadError(f"{path}: unknown genome type {shown} (known: ambiegen, kappa)")
    unknown = sorted(set(document) - fields)
    if unknown:
        raise EnpsRoadError(f"{path}: unknown field {unknown[0][:40]!r} in the {kind} genome")
    if kind == "ambiegen":
        genes = _list(path, "genome.states", document.get("states"))
        for index, gene in enumerate(genes):
            where = f"genome.states[{index}]"
            if not isinstance(gene, list) or len(gene) != 3:
                raise EnpsRoadError(f"{path}: {where} must be [0|1|2, length, angle]")
            for value in gene:
                _number(path, where, value)
        return AmbieGenGenome.from_lists(genes)
    kappas = [
        _number(path, "genome.kappas", k)
        for k in _list(path, "genome.kappas", document.get("kappas"))
    ]
    step = _number(path, "genome.step", document.get("step", 10.0))
    if not step > 0:
        raise EnpsRoadError(f"{path}: genome.step must be positive, got {step:g}")
    return KappaGenome.of(kappas, step)


def _list(path: Path, where: str, value: Any) -> list[Any]:
    if not isinstance(value, list):
        raise EnpsRoadError(f"{path}: {where} must be a list")
    if len(value) > _MAX_GENES:
        raise EnpsRoadError(f"{path}: {where} has {len(value):,} items; at most {_MAX_GENES:,}")
    return value


def _number(path: Path, where: str, value: Any) -> float:
    """A finite JSON number (not a string, not a boolean) of sane size."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        shown = repr(value) if len(repr(value)) <= 40 else repr(value)[:37] + "..."
        raise EnpsRoadError(f"{path}: {where} must hold numbers, not {shown}")
    if not (math.isfinite(value) and abs(value) <= MAX_COORDINATE):
        raise EnpsRoadError(f"{path}: {where}: {value:g} is beyond {MAX_COORDINATE:g} in size")
    return float(value)


def _check_genome_gives_points(
    path: Path,
    genome: AmbieGenGenome | KappaGenome,
    preset: Preset,
    points: list[tuple[float, float]],
) -> None:
    decoded = genome.decode(preset).points
    if len(decoded) != len(points):
        raise EnpsRoadError(
            f"{path}: the genome gives {len(decoded)} points, the file has {len(points)}: "
            "the two disagree (drop the genome, or rewrite the points from it)"
        )
    offsets = np.hypot(*(np.asarray(decoded) - np.asarray(points)).T)
    worst = int(np.argmax(offsets)) if len(offsets) else 0
    if len(offsets) and offsets[worst] > GENOME_TOLERANCE:
        raise EnpsRoadError(
            f"{path}: the genome puts point {worst} {offsets[worst]:.3g} m from the file's: the "
            "two disagree (drop the genome, or rewrite the points from it)"
        )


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
    if width is not None:
        width = check_width(path, float(width) * scale)
    genome = _genome(path, document.get("genome"))
    if genome is not None:
        _check_genome_gives_points(path, genome, named, points)
    return Road.from_points(
        [(x * scale, y * scale) for x, y in points], chosen, width, genome=genome, source=str(path)
    )
