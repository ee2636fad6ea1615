"""The SBFT pipeline's own road geometry, for the ``sbst`` preset's verdicts.

The competition does not judge the buffered surface the robot drives: it offsets each
interpolated node by half the width along the direction to the next node
(``RoadPoints.calc_point_edges``; the last node looks back at the one before), joins the edges into
one quad per segment and into an outline (``RoadPolygon``), and measures sharpness with its own
circumradius formula (``validation.py::find_circle``).  These functions compute the same shapes
with the same arithmetic, vectorised; ``tests/roads/test_conformance.py`` checks them against the
official validator's verdicts on 1,317 roads.
"""

from __future__ import annotations

import numpy as np
import shapely

from pytest_enps.roads.spline import FloatArray

__all__ = ["edge_points", "outline", "quads", "quads_are_valid", "window_circumradii"]

#: GEOS type ids whose geometries are ``LineString`` instances in shapely (LinearRing included).
_LINE_TYPES = (1, 2)


def edge_points(nodes: FloatArray, width: float) -> tuple[FloatArray, FloatArray]:
    """Left and right edge points: each node offset by ``±width/2`` normal to the direction to
    the next node; the last node uses the direction from the one before (upstream swaps its
    sides, which comes to the same).  A repeated node has no direction: its edges are NaN, as
    upstream's division by a zero norm makes them."""
    ahead = np.empty_like(nodes)
    ahead[:-1] = nodes[1:] - nodes[:-1]
    ahead[-1] = nodes[-1] - nodes[-2]
    norm = np.sqrt(ahead[:, 0] * ahead[:, 0] + ahead[:, 1] * ahead[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        half = (ahead / norm[:, None]) * width / 2
    normal = np.column_stack([-half[:, 1], half[:, 0]])
    return nodes + normal, nodes - normal


def quads(left: FloatArray, right: FloatArray) -> FloatArray:
    """One polygon per segment: ``left[i], left[i+1], right[i+1], right[i]``."""
    rings = np.stack([left[:-1], left[1:], right[1:], right[:-1]], axis=1)
    return np.asarray(shapely.polygons(rings))


def outline(left: FloatArray, right: FloatArray) -> shapely.Polygon:
    """The whole road as upstream builds it: the left edge, then the right edge backwards.

    Edge points of a repeated node are NaN and make GEOS raise (upstream crashes there); they are
    left out, so the map check still sees the rest of the road (the quads then fail)."""
    ring = np.concatenate([left, right[::-1]])
    ring = ring[np.isfinite(ring).all(axis=1)]
    if len(ring) < 3:
        return shapely.Polygon()
    return shapely.polygons(ring)


def quads_are_valid(segments: FloatArray) -> bool:
    """``RoadPolygon.is_valid``: every quad valid, none containing another, non-adjacent quads
    disjoint, adjacent quads meeting in a line (not a point, not an overlap)."""
    count = len(segments)
    if count == 0:
        return False
    with np.errstate(all="ignore"):
        if not bool(np.all(shapely.is_valid(segments))):
            return False
        tree = shapely.STRtree(segments)
        first, second = tree.query(segments, predicate="contains")
        if np.any(first != second):
            return False
        first, second = tree.query(segments, predicate="intersects")
        if np.any(np.abs(first - second) > 1):
            return False
        meeting = shapely.intersection(segments[:-1], segments[1:])
    return bool(np.all(np.isin(shapely.get_type_id(meeting), _LINE_TYPES)))


def window_circumradii(nodes: FloatArray, window: int = 5, det_epsilon: float = 1e-6) -> FloatArray:
    """``find_circle`` through nodes ``i, i + (w−1)/2, i + w − 1`` for ``i < len − w``: the
    circle's centre from the perpendicular bisectors, the radius its distance to the first node;
    ``inf`` where ``|det| < det_epsilon`` (upstream: 1e-6 in its metres)."""
    count = len(nodes) - window
    if count <= 0:
        return np.empty(0)
    p1 = nodes[:count]
    p2 = nodes[(window - 1) // 2 : (window - 1) // 2 + count]
    p3 = nodes[window - 1 : window - 1 + count]
    temp = p2[:, 0] * p2[:, 0] + p2[:, 1] * p2[:, 1]
    bc = (p1[:, 0] * p1[:, 0] + p1[:, 1] * p1[:, 1] - temp) / 2
    cd = (temp - p3[:, 0] * p3[:, 0] - p3[:, 1] * p3[:, 1]) / 2
    det = (p1[:, 0] - p2[:, 0]) * (p2[:, 1] - p3[:, 1]) - (p2[:, 0] - p3[:, 0]) * (
        p1[:, 1] - p2[:, 1]
    )
    flat = np.abs(det) < det_epsilon
    safe = np.where(flat, 1.0, det)
    cx = (bc * (p2[:, 1] - p3[:, 1]) - cd * (p1[:, 1] - p2[:, 1])) / safe
    cy = ((p1[:, 0] - p2[:, 0]) * cd - (p2[:, 0] - p3[:, 0]) * bc) / safe
    radius = np.sqrt((cx - p1[:, 0]) ** 2 + (cy - p1[:, 1]) ** 2)
    return np.where(flat, np.inf, radius)
