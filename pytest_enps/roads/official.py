"""The SBFT pipeline's own road geometry, for the ``sbst`` preset's verdicts.

The competition does not judge the buffered surface the robot drives: it offsets each
interpolated node by half the width along the direction to the next node
(``RoadPoints.calc_point_edges``; the last node looks back at the one before), joins the edges into
one quad per segment and into an outline, the left edge then the right one backwards
(``RoadPolygon``), and measures sharpness with its own
circumradius formula (``validation.py::find_circle``, which
:func:`~pytest_enps.roads.curvature.window_radii` computes for every preset).  These functions
compute the same shapes with the same arithmetic, vectorised; ``tests/roads/test_conformance.py``
checks them against the official validator's verdicts on 1,317 roads.
"""

from __future__ import annotations

import numpy as np
import shapely
from numpy.typing import NDArray

from pytest_enps.roads.spline import FloatArray

__all__ = [
    "edge_points",
    "has_repeated_nodes",
    "outline_meets_boundary",
    "quads",
    "quads_are_valid",
]

BoolArray = NDArray[np.bool_]
IndexArray = NDArray[np.intp]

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
    """One polygon per segment: ``left[i], left[i+1], right[i+1], right[i]`` (finite edges
    only: GEOS cannot close a ring through NaN)."""
    rings = np.stack([left[:-1], left[1:], right[1:], right[:-1]], axis=1)
    return np.asarray(shapely.polygons(rings))


def has_repeated_nodes(left: FloatArray, right: FloatArray) -> bool:
    """Whether some node has no direction (it repeats the next one): its edges are NaN, and
    upstream crashes building its quad; such a road folds back on itself."""
    return not (bool(np.isfinite(left).all()) and bool(np.isfinite(right).all()))


def outline_meets_boundary(left: FloatArray, right: FloatArray, size: float) -> bool:
    """Upstream's ``Polygon(left + right[::-1]).intersects(box(0, 0, size, size).boundary)``
    for a road whose nodes lie strictly inside the map: the square is convex, so an outline edge
    between two vertices strictly inside stays inside, and the outline meets the boundary exactly
    when one of its vertices is not strictly inside.  (It cannot enclose the boundary: its
    vertices are within half a width of nodes inside the map.)  Exact, and no GEOS overlay."""
    ring = np.concatenate([left, right])
    ring = ring[np.isfinite(ring).all(axis=1)]
    return bool(np.any((ring <= 0.0) | (ring >= size)))


def _cross(origin: FloatArray, towards: FloatArray, point: FloatArray) -> FloatArray:
    a, b = towards - origin, point - origin
    return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]


def _clearly_meet_in_their_edge(left: FloatArray, right: FloatArray) -> BoolArray:
    """For each pair of adjacent quads ``i, i+1``: whether they certainly meet in their shared
    edge ``left[i+1]–right[i+1]`` alone.  True when quad ``i``'s far vertices lie strictly on one
    side of that edge's line and quad ``i+1``'s on the other (each polygon is then inside its
    closed half-plane and touches the line only along the edge).  "Strictly" means by far more
    than rounding (1e-9 of the edge length times the distance); anything closer is left to GEOS."""
    start, end = left[1:-1], right[1:-1]
    before = np.stack([_cross(start, end, left[:-2]), _cross(start, end, right[:-2])])
    after = np.stack([_cross(start, end, left[2:]), _cross(start, end, right[2:])])
    edge = np.hypot(*(end - start).T)
    reach = np.stack(
        [np.hypot(*(p - start).T) for p in (left[:-2], right[:-2], left[2:], right[2:])]
    )
    margin = 1e-9 * edge * reach
    one_side = (before > margin[:2]).all(axis=0) & (after < -margin[2:]).all(axis=0)
    other_side = (before < -margin[:2]).all(axis=0) & (after > margin[2:]).all(axis=0)
    return np.asarray(one_side | other_side)


def _strictly(values: FloatArray, margin: FloatArray, sign: float) -> BoolArray:
    return np.asarray((sign * values > margin).all(axis=0))


def _clearly_apart(
    left: FloatArray, right: FloatArray, first: IndexArray, later: IndexArray
) -> BoolArray:
    """For quads ``first[k] < later[k] − 1``: whether they are certainly disjoint, because the
    line through the edge ``first`` shares with its successor has ``first``'s far vertices
    strictly on one side and all four vertices of ``later`` strictly on the other (same margin
    as :func:`_clearly_meet_in_their_edge`)."""
    start, end = left[first + 1], right[first + 1]
    edge = np.hypot(*(end - start).T)

    def side(points: FloatArray) -> tuple[FloatArray, FloatArray]:
        return _cross(start, end, points), 1e-9 * edge * np.hypot(*(points - start).T)

    near = [side(left[first]), side(right[first])]
    far = [
        side(points) for points in (left[later], left[later + 1], right[later], right[later + 1])
    ]
    near_values, near_margins = np.stack([v for v, _ in near]), np.stack([m for _, m in near])
    far_values, far_margins = np.stack([v for v, _ in far]), np.stack([m for _, m in far])
    return np.asarray(
        (_strictly(near_values, near_margins, 1.0) & _strictly(far_values, far_margins, -1.0))
        | (_strictly(near_values, near_margins, -1.0) & _strictly(far_values, far_margins, 1.0))
    )


def quads_are_valid(left: FloatArray, right: FloatArray) -> bool:
    """``RoadPolygon.is_valid`` on the quads of these edges: every quad valid, non-adjacent
    quads disjoint, adjacent quads meeting in a line (not a point, not an overlap).  Upstream
    also rejects a quad containing another; that needs the two to intersect, so the other two
    rules already reject it."""
    segments = quads(left, right)
    if len(segments) == 0:
        return False
    with np.errstate(all="ignore"):
        if not bool(np.all(shapely.is_valid(segments))):
            return False
        first, second = shapely.STRtree(segments).query(segments)  # bounding boxes overlap
        later = second > first + 1
        first, second = first[later], second[later]
        maybe = ~_clearly_apart(left, right, first, second)
        shapely.prepare(segments)  # each quad is asked about a few neighbours
        if bool(np.any(shapely.intersects(segments[first[maybe]], segments[second[maybe]]))):
            return False
        unclear = np.flatnonzero(~_clearly_meet_in_their_edge(left, right))
        meeting = shapely.intersection(segments[unclear], segments[unclear + 1])
    return bool(np.all(np.isin(shapely.get_type_id(meeting), _LINE_TYPES)))
