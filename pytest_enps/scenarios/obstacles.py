"""Obstacles placed along a road: where they stand is said in the road's own terms.

``at`` is the fraction of the road's length (0 the start, 1 the end) at which the obstacle's
centre stands, measured along the spine; ``offset`` is metres to the left of the spine (negative:
right), ``angle`` is radians relative to the road's direction there.  A fraction rather than
metres keeps an obstacle on the road when the minimiser shortens the road under it.

Ranges (closed): ``at`` 0…1, ``offset`` −0.5…0.5 m, box ``length``/``width`` and cylinder
``radius`` 0.001…0.5 m / 0.001…0.25 m, ``angle`` −π…π, ``reflection`` 0.01…1 (Webots' factor:
white 1, the road's dark border 0.25).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from pytest_enps.robot.faults import check_range
from pytest_enps.scenarios.solids import Obstacle

__all__ = ["OBSTACLE_RANGES", "Box", "Cylinder", "Placed", "spine_pose"]

#: Each field's accepted closed range.
OBSTACLE_RANGES: dict[str, tuple[float, float]] = {
    "at": (0.0, 1.0),
    "offset": (-0.5, 0.5),
    "length": (0.001, 0.5),
    "width": (0.001, 0.5),
    "radius": (0.001, 0.25),
    "angle": (-math.pi, math.pi),
    "reflection": (0.01, 1.0),
}
_STEP = 1e-4  # m along the spine either side, for the road's direction at a point


def _check(item: Any, names: tuple[str, ...]) -> None:
    for name in names:
        low, high = OBSTACLE_RANGES[name]
        object.__setattr__(item, name, check_range(name, getattr(item, name), low, high))


def spine_pose(road: Any, at: float, offset: float) -> tuple[float, float, float]:
    """The point ``offset`` m left of the spine at fraction ``at`` of the road, and the road's
    heading (rad) there."""
    spine, length = road.spine, float(road.length)
    d = at * length
    p = spine.interpolate(d)
    a = spine.interpolate(max(0.0, d - _STEP))
    b = spine.interpolate(min(length, d + _STEP))
    heading = math.atan2(b.y - a.y, b.x - a.x)
    return p.x - offset * math.sin(heading), p.y + offset * math.cos(heading), heading


@dataclass(frozen=True, slots=True)
class Box:
    """A box: ``length`` along the road, ``width`` across it (before ``angle``), metres."""

    at: float
    offset: float
    length: float = 0.03
    width: float = 0.02
    angle: float = 0.0
    reflection: float = 1.0

    def __post_init__(self) -> None:
        _check(self, ("at", "offset", "length", "width", "angle", "reflection"))

    @property
    def across(self) -> float:
        """Half its extent across the road (m), whatever its angle."""
        c, s = abs(math.cos(self.angle)), abs(math.sin(self.angle))
        return (self.length * s + self.width * c) / 2

    def solid(self, road: Any) -> Obstacle:
        x, y, heading = spine_pose(road, self.at, self.offset)
        return Obstacle(x, y, self.length, self.width, heading + self.angle, self.reflection)


@dataclass(frozen=True, slots=True)
class Cylinder:
    """An upright cylinder of ``radius`` metres."""

    at: float
    offset: float
    radius: float = 0.015
    reflection: float = 1.0

    def __post_init__(self) -> None:
        _check(self, ("at", "offset", "radius", "reflection"))

    @property
    def across(self) -> float:
        return self.radius

    def solid(self, road: Any) -> Obstacle:
        x, y, heading = spine_pose(road, self.at, self.offset)
        d = 2 * self.radius
        return Obstacle(x, y, d, d, heading, self.reflection, kind="cylinder")


Placed = Box | Cylinder
