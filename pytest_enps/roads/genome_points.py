"""Turning genome points (AmbieGen units) into a road of a preset.

Both genomes decode in AmbieGen/competition units and then hand their points to the preset the way
the paper's tool chain did: for the E-puck the points are first densified by the competition's
interpolation (splprep, one point per unit, which is what AmbieGen exported and the paper's road
files hold), then scaled; for the ``sbst`` preset the sparse points are the road points.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pytest_enps.roads.preset import Preset
from pytest_enps.roads.road import Road
from pytest_enps.roads.spline import FloatArray, splprep_spine

__all__ = ["road_from_unit_points"]


def road_from_unit_points(points: FloatArray, preset: Preset, genome: Any) -> Road:
    """The road of ``preset`` whose control points are ``points`` (AmbieGen units)."""
    if preset.densify_genomes and len(points) >= 2:
        points = splprep_spine(points, unit=1.0)
    return Road.from_points(np.asarray(points) * preset.scale, preset, genome=genome)
