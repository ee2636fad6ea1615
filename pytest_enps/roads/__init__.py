"""Roads: the test inputs of lane-keeping tests.

A :class:`Road` is an immutable value (spine control points, width, preset, provenance) whose
geometry follows the Webots Road PROTO the paper used; :func:`validate` applies the SBST/SBFT
competition's validity rules and :func:`road_features` describes a road; genomes
(:class:`AmbieGenGenome`, :class:`KappaGenome`) decode to roads; :func:`read_road` /
:func:`write_road` handle SBST JSON, point text, the project's JSON and Webots worlds.

Layers, bottom up: ``preset``, ``spline``, ``curvature``, ``locate`` → ``road`` (the value) →
``ambiegen``/``kappa`` (genomes), ``official``/``validity``, ``features`` → ``repair``,
``generate``, ``formats``, ``plot``.  No module imports one above it.
"""

from __future__ import annotations

from pytest_enps.roads.ambiegen import AmbieGenGenome, Move, State
from pytest_enps.roads.features import FEATURE_NAMES, road_features
from pytest_enps.roads.formats import FORMATS, read_road, write_road
from pytest_enps.roads.kappa import KappaGenome
from pytest_enps.roads.preset import (
    EPUCK,
    PRESETS,
    SBST,
    Interpolation,
    Preset,
    Validator,
    preset_named,
)
from pytest_enps.roads.road import Genome, Point, Road
from pytest_enps.roads.validity import Validity, validate

__all__ = [
    "EPUCK",
    "FEATURE_NAMES",
    "FORMATS",
    "PRESETS",
    "SBST",
    "AmbieGenGenome",
    "Genome",
    "Interpolation",
    "KappaGenome",
    "Move",
    "Point",
    "Preset",
    "Road",
    "State",
    "Validator",
    "Validity",
    "preset_named",
    "read_road",
    "road_features",
    "validate",
    "write_road",
]
