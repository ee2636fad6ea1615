"""An independent, literal model of the SBFT competition's road validator, used as a test oracle.

The official validator (cps-tool-competition ``code_pipeline/validation.py``) cannot be installed
here, so the conformance tests check pytest-enps against this model on fresh roads.  It is written
from the rule table in ``shared/docs/sbst.md`` §1.1 and §2, one rule per function, point by point
in plain Python over lists of tuples, sharing no code with ``pytest_enps.roads`` (only scipy's
``splprep``/``splev`` and shapely, which upstream uses too).  It reproduces upstream *including*
its ``is_inside_map`` precedence bug and its crashes (``splprep`` on repeated points, GEOS on a
one-point road): ``test_conformance.py`` first checks it against the 1,317 verdicts the official
validator gave, and only then uses it as the oracle.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.interpolate import splev, splprep
from shapely.geometry import LineString, Polygon, box

__all__ = ["OracleVerdict", "interpolate", "judge"]

MAP_SIZE = 200
ROAD_WIDTH = 8.0
MIN_LENGTH = 20
MAX_POINTS = 500
SHARPNESS_FEET = 47
FEET_PER_METRE = 3.280839895

Node = tuple[float, float]


@dataclass(frozen=True)
class OracleVerdict:
    """Upstream's ``(is_valid, validation_msg)``, and whether its ``is_inside_map`` bug decided
    the verdict (the fixed check would have said "Not entirely inside the map boundaries")."""

    valid: bool
    message: str
    inside_map_bug: bool = False


def interpolate(points: list[Node]) -> list[Node]:
    """``_interpolate``: splprep(s=0), k = 1/2/3 for 2/3/more points, max(int(length), 20)
    nodes at parameters arange(0, 1 + 1/n, 1/n), each coordinate rounded to 3 decimals."""
    xs = [p[0] for p in points]
    ys = [p[1] for p in points]
    nodes = max(int(LineString(points).length / 1), 20)
    degree = 1 if len(points) == 2 else 2 if len(points) == 3 else 3
    tck, _ = splprep([xs, ys], s=0, k=degree)
    step = 1 / nodes
    new_x, new_y = splev(np.arange(0, 1 + step, step), tck)
    rounded = np.round(np.column_stack([new_x, new_y]), 3)  # what round(v, 3) does to a float64
    return [(x, y) for x, y in rounded.tolist()]


def _edges(p1: Node, p2: Node) -> tuple[Node, Node]:
    """The two points half a width left and right of ``p1``, normal to ``p1 → p2``."""
    direction = np.subtract(p2, p1)
    half = (direction / np.linalg.norm(direction)) * ROAD_WIDTH / 2
    left = (p1[0] - half[1], p1[1] + half[0])
    right = (p1[0] + half[1], p1[1] - half[0])
    return left, right


def _road_edges(nodes: list[Node]) -> tuple[list[Node], list[Node]]:
    lefts, rights = [], []
    for here, ahead in itertools.pairwise(nodes):
        left, right = _edges(here, ahead)
        lefts.append(left)
        rights.append(right)
    # the last node looks back at the one before: its sides swap
    right, left = _edges(nodes[-1], nodes[-2])
    lefts.append(left)
    rights.append(right)
    return lefts, rights


def _quads_valid(lefts: list[Node], rights: list[Node]) -> bool:
    """``RoadPolygon.is_valid``, rule by rule, each asked of shapely for many pairs at once."""
    edge_l, edge_r = np.array(lefts), np.array(rights)
    rings = np.stack([edge_l[:-1], edge_l[1:], edge_r[1:], edge_r[:-1]], axis=1)
    quads = shapely.polygons(rings)  # quad i: left i, left i+1, right i+1, right i
    if len(quads) == 0 or not shapely.is_valid(quads).all():
        return False
    # Only quads whose bounding boxes overlap can touch: ask shapely about those pairs alone.
    low, high = rings.min(axis=1), rings.max(axis=1)
    overlap = np.all((low[:, None] <= high[None, :]) & (low[None, :] <= high[:, None]), axis=2)
    i, j = np.nonzero(overlap & ~np.eye(len(quads), dtype=bool))
    if shapely.contains(quads[i], quads[j]).any():  # no quad contains another
        return False
    apart = np.abs(i - j) > 1
    if shapely.intersects(quads[i[apart]], quads[j[apart]]).any():  # non-neighbours never touch
        return False
    # neighbours meet in a line (a shared edge), not in a point or an overlap
    meeting = shapely.intersection(quads[:-1], quads[1:])
    return all(isinstance(shape, LineString) for shape in meeting)


def _circumradius(p1: Node, p2: Node, p3: Node) -> float:
    """Radius of the circle through three points (centre from the perpendicular bisectors);
    infinite when they are (nearly) collinear."""
    temp = p2[0] * p2[0] + p2[1] * p2[1]
    bc = (p1[0] * p1[0] + p1[1] * p1[1] - temp) / 2
    cd = (temp - p3[0] * p3[0] - p3[1] * p3[1]) / 2
    det = (p1[0] - p2[0]) * (p2[1] - p3[1]) - (p2[0] - p3[0]) * (p1[1] - p2[1])
    if abs(det) < 1.0e-6:
        return math.inf
    cx = (bc * (p2[1] - p3[1]) - cd * (p1[1] - p2[1])) / det
    cy = ((p1[0] - p2[0]) * cd - (p2[0] - p3[0]) * bc) / det
    return float(np.sqrt((cx - p1[0]) ** 2 + (cy - p1[1]) ** 2))


def _min_radius_feet(nodes: list[Node], window: int = 5) -> float:
    smallest = math.inf
    for i in range(len(nodes) - window):
        smallest = min(smallest, _circumradius(nodes[i], nodes[i + 2], nodes[i + 4]))
    return (0.0 if smallest == math.inf else smallest) * FEET_PER_METRE


def _inside_map_as_shipped(nodes: list[Node]) -> bool:
    """Upstream's expression ``0 < min_x or min_x > M and 0 < max_x or ...``: ``and`` binds
    first, so it is true as soon as ``min_x > 0``."""
    min_x, max_x = min(p[0] for p in nodes), max(p[0] for p in nodes)
    min_y, max_y = min(p[1] for p in nodes), max(p[1] for p in nodes)
    size = MAP_SIZE
    return (
        min_x > 0
        or (min_x > size and max_x > 0)
        or (max_x > size and min_y > 0)
        or (min_y > size and max_y > 0)
        or max_y > size
    )


def _inside_map_as_meant(nodes: list[Node]) -> bool:
    return all(0 < x < MAP_SIZE and 0 < y < MAP_SIZE for x, y in nodes)


def judge(points: list[Node], fix_inside_map: bool = False) -> OracleVerdict:
    """Upstream's verdict on ``points`` (raises where upstream crashes); ``fix_inside_map``
    judges ``is_inside_map`` as intended instead of as shipped."""
    nodes = interpolate(points)  # RoadTest() interpolates before the validator runs
    if len(points) <= 1:
        return OracleVerdict(False, "Not enough road points.")
    if len(points) > MAX_POINTS:
        return OracleVerdict(False, "The road definition contains too many points")
    shipped, meant = _inside_map_as_shipped(nodes), _inside_map_as_meant(nodes)
    if not (meant if fix_inside_map else shipped):
        return OracleVerdict(False, "Not entirely inside the map boundaries")
    lefts, rights = _road_edges(nodes)
    outline = Polygon(lefts + rights[::-1])
    if outline.intersects(box(0, 0, MAP_SIZE, MAP_SIZE).boundary):
        return OracleVerdict(False, "Not entirely inside the map boundaries")
    bug = shipped and not meant
    if not _quads_valid(lefts, rights):
        return OracleVerdict(False, "The road is self-intersecting", bug)
    if not LineString(interpolate(nodes)).length > MIN_LENGTH:
        return OracleVerdict(False, "The road is not long enough.", bug)
    if SHARPNESS_FEET > _min_radius_feet(nodes) > 0.0:
        return OracleVerdict(False, "The road is too sharp", bug)
    return OracleVerdict(True, "", bug)
