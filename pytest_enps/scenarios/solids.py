"""Obstacles in world coordinates: what the simulator's world collides with and the IR rays see.

A box is a rectangle (length along its own axis, width across it, turned by ``angle``); a
cylinder is a disc of diameter ``length`` (= ``width``).  The IR rays see a cylinder as a
regular polygon of :data:`CYLINDER_SIDES` sides inscribed in its circle (under 0.9 % of the
radius off the circle); contact uses the true circle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import NDArray

__all__ = ["CYLINDER_SIDES", "KINDS", "Obstacle"]

KINDS = ("box", "cylinder")
CYLINDER_SIDES = 24


@dataclass(frozen=True, slots=True)
class Obstacle:
    """A solid on the road: centre, size along/across its own axis (m), angle (rad), its IR
    reflection factor and its ``kind`` (``"box"`` or ``"cylinder"``, of diameter ``length``)."""

    x: float
    y: float
    length: float = 0.05
    width: float = 0.01
    angle: float = 0.0
    reflection: float = 1.0
    kind: str = "box"

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"obstacle kind must be one of {KINDS}, got {self.kind!r}")

    @property
    def radius(self) -> float:
        """A cylinder's radius (m)."""
        return self.length / 2

    def corners(self) -> NDArray[np.float64]:
        """The outline as a closed ring (first point repeated last), counter-clockwise."""
        if self.kind == "cylinder":
            turns = [self.angle + 2 * math.pi * k / CYLINDER_SIDES for k in range(CYLINDER_SIDES)]
            ring = [(self.x + self.radius * math.cos(a), self.y + self.radius * math.sin(a))
                    for a in turns]  # fmt: skip
            return np.array([*ring, ring[0]])
        c, s = math.cos(self.angle), math.sin(self.angle)
        hl, hw = self.length / 2, self.width / 2
        local = [(hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw), (hl, hw)]
        return np.array([(self.x + c * a - s * b, self.y + s * a + c * b) for a, b in local])

    def footprint(self) -> shapely.Polygon:
        """The solid's area (a cylinder's true disc)."""
        if self.kind == "cylinder":
            return shapely.Point(self.x, self.y).buffer(self.radius, quad_segs=32)
        return shapely.Polygon(self.corners())
