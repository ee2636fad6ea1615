"""The SBST/SBFT validity rules, in the competition's order and with its messages.

Invalid roads are reported, never simulated.  Thresholds come from the road's preset (already in
its metres).  Two deliberate departures from upstream ``code_pipeline/validation.py``:

* ``is_inside_map`` there is true for any road with ``min_x > 0`` (operator precedence), so a road
  wholly outside the map passed; here the polygon must lie strictly inside the map square.
* The turn radius is compared with a relative tolerance (``preset.radius_rtol``), because
  AmbieGen's own roads sit right at the 14.33-unit limit and must not fail on rounding.

Self-intersection follows upstream's intent (no part of the road surface may overlap another part):
the spine must be simple and the buffered surface must have no holes and lose no area to overlap
(beyond a hundredth of a width squared: the round joins of a non-overlapping buffer lose about
a tenth of that on a 200-point road, and passes that overlap lose far more).
"""

from __future__ import annotations

from dataclasses import dataclass

import shapely

from pytest_enps.roads.curvature import min_window_radius
from pytest_enps.roads.road import Road

__all__ = [
    "NOT_ENOUGH_POINTS",
    "NOT_INSIDE_MAP",
    "NOT_LONG_ENOUGH",
    "SELF_INTERSECTING",
    "TOO_MANY_POINTS",
    "TOO_SHARP",
    "Validity",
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


def _overlaps_itself(road: Road) -> bool:
    if not shapely.is_simple(road.spine):
        return True
    polygon = road.polygon
    if not isinstance(polygon, shapely.Polygon) or len(polygon.interiors) > 0:
        return True
    lost = road.length * road.width - shapely.area(polygon)
    return bool(lost > _OVERLAP_WIDTHS_SQUARED * road.width**2)


def _too_sharp(road: Road) -> bool:
    preset = road.preset
    radius = min_window_radius(road.unit_spine_points, det_epsilon=1e-6 * preset.unit**2)
    return 0 < radius < preset.min_radius * (1 - preset.radius_rtol)


def validate(road: Road) -> Validity:
    """The first SBST rule ``road`` breaks, or ``VALID``."""
    preset = road.preset
    count = len(road.points)
    if count < preset.min_points:
        return Validity(False, NOT_ENOUGH_POINTS)
    if count > preset.max_points:
        return Validity(False, TOO_MANY_POINTS)
    arena = shapely.box(0.0, 0.0, preset.map_size, preset.map_size)
    if not shapely.contains_properly(arena, road.polygon):
        return Validity(False, NOT_INSIDE_MAP)
    if _overlaps_itself(road):
        return Validity(False, SELF_INTERSECTING)
    if not road.length > preset.min_length:
        return Validity(False, NOT_LONG_ENOUGH)
    if _too_sharp(road):
        return Validity(False, TOO_SHARP)
    return VALID
