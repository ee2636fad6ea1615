"""The SBST/SBFT validity rules, in the competition's order and with its messages.

Invalid roads are reported, never simulated.  Thresholds come from the road's preset (already in
its metres).  A preset says how the rules are judged (:class:`~pytest_enps.roads.preset.Validator`):

* ``OFFICIAL`` (the ``sbst`` preset) is upstream ``code_pipeline/validation.py`` itself: on the
  pipeline's interpolated points, with its quads and outline (:mod:`pytest_enps.roads.official`),
  its length (of the road interpolated once more, as ``get_road_length(interpolate_road_points=
  True)`` does), its circumradius and no tolerance.  One departure: upstream's ``is_inside_map`` is
  true for any road with ``min_x > 0`` (operator precedence), so a road wholly outside the map
  passed; here every interpolated point must lie inside the map, as the check intends.
* ``SURFACE`` (the ``epuck`` preset) judges the surface the robot drives: the buffered polygon
  must lie strictly inside the map, must not overlap itself (the spine must be simple and the
  surface must have no holes and lose no area to overlap, beyond a hundredth of a width squared:
  the round joins of a non-overlapping buffer lose about a tenth of that on a 200-point road, and
  passes that overlap lose far more), a turn tighter than half the width folds the inner edge (as
  upstream's quads then say: self-intersecting), the spine must be long enough, and the turn
  radius is compared with a relative tolerance (``preset.radius_rtol``), because AmbieGen's roads
  sit right at the 14.33-unit limit and the Webots B-spline cuts corners by about 0.1 %.

Both count *distinct* points: a road whose points are all one point is "not enough road points"
(upstream crashes in ``splprep`` on it), and points ``splprep`` cannot parametrise are dropped
(:func:`~pytest_enps.roads.spline.drop_unparametrisable`; upstream crashes on those too).
The README's "where pytest-enps departs from the upstream tools" table lists every difference.
"""

from __future__ import annotations

from dataclasses import dataclass
from weakref import WeakKeyDictionary

import numpy as np
import shapely

from pytest_enps.roads.curvature import min_window_radius, window_radii
from pytest_enps.roads.official import (
    edge_points,
    has_repeated_nodes,
    outline_meets_boundary,
    quads_are_valid,
)
from pytest_enps.roads.preset import FEET_PER_METRE, Validator
from pytest_enps.roads.road import Road
from pytest_enps.roads.spline import drop_unparametrisable, splprep_spine

__all__ = [
    "NOT_ENOUGH_POINTS",
    "NOT_INSIDE_MAP",
    "NOT_LONG_ENOUGH",
    "SELF_INTERSECTING",
    "TOO_MANY_POINTS",
    "TOO_SHARP",
    "Validity",
    "breaks_a_rule_besides_length",
    "carry_verdict",
    "validate",
]

NOT_ENOUGH_POINTS = "Not enough road points."
TOO_MANY_POINTS = "The road definition contains too many points"
NOT_INSIDE_MAP = "Not entirely inside the map boundaries"
SELF_INTERSECTING = "The road is self-intersecting"
NOT_LONG_ENOUGH = "The road is not long enough."
TOO_SHARP = "The road is too sharp"

#: Area (in widths squared) a road's surface may lose, against length × width, before it counts
#: as overlapping itself.
_OVERLAP_WIDTHS_SQUARED = 0.01


@dataclass(frozen=True, slots=True)
class Validity:
    """A verdict: ``valid``, and the competition's ``reason`` when it is not."""

    valid: bool
    reason: str | None = None

    def __bool__(self) -> bool:
        return self.valid

    def __str__(self) -> str:
        return "VALID" if self.valid else f"INVALID: {self.reason}"


VALID = Validity(True)


#: Verdicts already given, per road value (roads are immutable; search asks again and again).
_VERDICTS: WeakKeyDictionary[Road, Validity] = WeakKeyDictionary()


def _overlaps_itself(road: Road) -> bool:
    if not shapely.is_simple(road.spine):
        return True
    polygon = road.polygon
    if not isinstance(polygon, shapely.Polygon) or len(polygon.interiors) > 0:
        return True
    lost = road.length * road.width - shapely.area(polygon)
    return bool(lost > _OVERLAP_WIDTHS_SQUARED * road.width**2)


def _surface_radius(road: Road) -> float:
    """The smallest window circumradius of the driven spine (0 for a straight road)."""
    return min_window_radius(road.unit_spine_points, det_epsilon=1e-6 * road.preset.unit**2)


def _folds(road: Road, radius: float) -> bool:
    """A turn tighter than half the width folds the inner edge (self-intersecting)."""
    return 0 < radius < road.width / 2


def _too_sharp(road: Road, radius: float) -> bool:
    preset = road.preset
    return 0 < radius < preset.min_radius * (1 - preset.radius_rtol)


def _long_enough(road: Road) -> bool:
    return road.length > road.preset.min_length


def _surface_verdict(road: Road, radius: float) -> Validity:
    """The surface rules after the counts; ``radius`` is :func:`_surface_radius`."""
    preset = road.preset
    arena = shapely.box(0.0, 0.0, preset.map_size, preset.map_size)
    if not shapely.contains_properly(arena, road.polygon):
        return Validity(False, NOT_INSIDE_MAP)
    if _overlaps_itself(road) or _folds(road, radius):
        return Validity(False, SELF_INTERSECTING)
    if not _long_enough(road):
        return Validity(False, NOT_LONG_ENOUGH)
    if _too_sharp(road, radius):
        return Validity(False, TOO_SHARP)
    return VALID


def _official_feet(road: Road) -> tuple[float, float]:
    """The competition's smallest circumradius of the nodes and its limit, both in its feet (0
    for a straight road)."""
    preset = road.preset
    radii = window_radii(road.spine_points, det_epsilon=1e-6 * preset.unit**2)
    smallest = float(np.min(radii)) if len(radii) else np.inf
    feet = 0.0 if np.isinf(smallest) else smallest / preset.unit * FEET_PER_METRE
    return feet, preset.min_radius / preset.unit * FEET_PER_METRE * (1 - preset.radius_rtol)


def _official_long_enough(road: Road) -> bool:
    """Upstream's length: of the interpolated nodes interpolated once more."""
    preset = road.preset
    again = splprep_spine(road.spine_points, preset.unit, decimals=preset.round_decimals)
    return float(shapely.length(shapely.linestrings(again))) > preset.min_length


def _official_verdict(road: Road) -> Validity:
    preset = road.preset
    nodes = road.spine_points
    size = preset.map_size
    low, high = nodes.min(axis=0), nodes.max(axis=0)
    if not (np.all(low > 0) and np.all(high < size)):  # is_inside_map as intended
        return Validity(False, NOT_INSIDE_MAP)
    left, right = edge_points(nodes, road.width)
    if outline_meets_boundary(left, right, size):
        return Validity(False, NOT_INSIDE_MAP)
    if has_repeated_nodes(left, right) or not quads_are_valid(left, right):
        return Validity(False, SELF_INTERSECTING)
    if not _official_long_enough(road):
        return Validity(False, NOT_LONG_ENOUGH)
    feet, limit = _official_feet(road)
    if limit > feet > 0.0:
        return Validity(False, TOO_SHARP)
    return VALID


def validate(road: Road) -> Validity:
    """The first SBST rule ``road`` breaks, or ``VALID`` (cached per road value)."""
    verdict = _VERDICTS.get(road)
    if verdict is None:
        verdict = _VERDICTS[road] = _verdict(road)
    return verdict


def _count_verdict(road: Road) -> Validity | None:
    """The point-count rules, checked before any other."""
    preset = road.preset
    count = len(road.points)
    if count < preset.min_points or len(drop_unparametrisable(road.control_points)) < 2:
        return Validity(False, NOT_ENOUGH_POINTS)
    if count > preset.max_points:
        return Validity(False, TOO_MANY_POINTS)
    return None


def carry_verdict(source: Road, target: Road) -> None:
    """Let ``target``, a road equal to ``source`` (another genome, say), hold the verdict
    cached for ``source``.  The cache is keyed by the road first stored: re-keying is the only
    way the verdict outlives ``source``."""
    verdict = _VERDICTS.pop(source, None)
    if verdict is not None and target == source:
        _VERDICTS[target] = verdict


def _verdict(road: Road) -> Validity:
    counted = _count_verdict(road)
    if counted is not None:
        return counted
    if road.preset.validator is Validator.OFFICIAL:
        return _official_verdict(road)
    return _surface_verdict(road, _surface_radius(road))


def breaks_a_rule_besides_length(road: Road) -> bool:
    """``validate(road).reason not in (None, NOT_LONG_ENOUGH)``, the question the greedy repair
    asks once per gene, with the cheap rules first.  About a third of its trials cross
    themselves, fold or are too sharp and long enough, which the spine alone shows: any of these
    rejects the road whatever the rules before them say, so their surface (or the official
    quads) is never built.  A verdict reached in full is cached as :func:`validate` caches it."""
    verdict = _VERDICTS.get(road)
    if verdict is None:
        verdict = _count_verdict(road)
        if verdict is None and road.preset.validator is Validator.OFFICIAL:
            feet, limit = _official_feet(road)
            if limit > feet > 0.0 and _official_long_enough(road):
                return True
            verdict = _official_verdict(road)
        elif verdict is None:
            if not shapely.is_simple(road.spine):
                return True
            radius = _surface_radius(road)
            if _folds(road, radius) or (_too_sharp(road, radius) and _long_enough(road)):
                return True
            verdict = _surface_verdict(road, radius)
        _VERDICTS[road] = verdict
    return verdict.reason not in (None, NOT_LONG_ENOUGH)
