"""The :class:`Scenario` value: a road, the obstacles on it and the perturbations of the robot
and its world.  A plain road is a scenario with nothing added (:meth:`Scenario.of`).

Immutable and hashable (obstacles and perturbations are frozen values; equality is the road's,
which ignores provenance).  :func:`validate_scenario` judges one as roads are judged: the road's
own rules first, then the start and the passability of the obstacles.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from functools import cached_property, lru_cache
from typing import Any

import shapely

from pytest_enps.roads import Road, Validity, validate
from pytest_enps.robot.epuck import EPUCK
from pytest_enps.scenarios.obstacles import Placed, spine_pose
from pytest_enps.scenarios.perturbations import NO_PERTURBATIONS, Perturbations
from pytest_enps.scenarios.solids import Obstacle

__all__ = ["DEFAULT_MARGIN", "Scenario", "validate_scenario"]

DEFAULT_MARGIN = 0.01
"""m of room beyond the robot's body that the corridor past the obstacles must leave."""


@dataclass(frozen=True)
class Scenario:
    """A road plus obstacles plus perturbations."""

    road: Road
    obstacles: tuple[Placed, ...] = ()
    perturbations: Perturbations = NO_PERTURBATIONS
    source: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "obstacles", tuple(self.obstacles))

    @classmethod
    def of(cls, item: Road | Scenario) -> Scenario:
        """``item`` as a scenario (a road with nothing added)."""
        return item if isinstance(item, Scenario) else cls(item, source=item.source)

    @property
    def is_plain(self) -> bool:
        """Nothing added to the road."""
        return not self.obstacles and self.perturbations == NO_PERTURBATIONS

    @cached_property
    def driven_road(self) -> Road:
        """The road the robot drives: the scenario's, at the perturbed width if any."""
        width = self.perturbations.road_width
        if width is None or width == self.road.width:
            return self.road
        return replace(self.road, width=width)

    def solids(self) -> list[Obstacle]:
        """The obstacles in world coordinates, on :attr:`driven_road`."""
        return [ob.solid(self.driven_road) for ob in self.obstacles]

    def with_obstacles(self, obstacles: Iterable[Placed]) -> Scenario:
        return replace(self, obstacles=tuple(obstacles))

    def with_road(self, road: Road) -> Scenario:
        return replace(self, road=road)

    def with_perturbations(self, perturbations: Perturbations) -> Scenario:
        return replace(self, perturbations=perturbations)

    def __repr__(self) -> str:
        parts = [repr(self.road)]
        if self.obstacles:
            parts.append(f"obstacles={self.obstacles!r}")
        if self.perturbations != NO_PERTURBATIONS:
            changed = ", ".join(f"{k}={v!r}" for k, v in self.perturbations.changed().items())
            parts.append(f"perturbations=Perturbations({changed})")
        return f"Scenario({', '.join(parts)})"


def start_point(road: Road, perturbations: Perturbations, radius: float) -> tuple[float, float]:
    """Where the robot's centre starts: one body radius along the spine, offset as perturbed."""
    fraction = radius / float(road.length)
    x, y, _ = spine_pose(road, fraction, perturbations.start_offset)
    return x, y


def validate_scenario(scenario: Scenario, margin: float = DEFAULT_MARGIN) -> Validity:
    """VALID, or INVALID with the reason: the road's rules, then the start's footprint must be
    on the road and clear of the obstacles, then a corridor as wide as the body plus ``margin``
    must lead from the start to the goal line.

    The corridor test works on the robot centre's free space: the road polygon shrunk, and
    every obstacle grown, by the body radius plus half the margin; the start's part of it must
    reach the goal line (where the oracle declares PASS: two radii before the end).

    The verdict at the default margin is kept on the scenario (it is immutable): a search
    asks it of one scenario several times, from its repair to its world."""
    if margin == DEFAULT_MARGIN:
        kept = vars(scenario).get("_validity")
        if kept is None:
            kept = vars(scenario)["_validity"] = _validate(scenario, margin)
        return kept
    return _validate(scenario, margin)


def _validate(scenario: Scenario, margin: float) -> Validity:
    road = scenario.driven_road
    verdict = validate(road)
    if not verdict.valid:
        return verdict
    radius = EPUCK.body_radius
    x, y = start_point(road, scenario.perturbations, radius)
    start = shapely.Point(x, y)
    # Off the road: across a border (the start edge, which the back of the body touches, is
    # no border; the oracle's floor of 1e-9 forgives rounding).
    border = min(road.left_border.distance(start), road.right_border.distance(start))
    if border < radius - 1e-9 or not road.polygon.contains(start):
        return Validity(False, "The robot starts off the road")
    solids = [ob.footprint() for ob in scenario.solids()]
    if not solids:
        return verdict
    body = start.buffer(radius, quad_segs=32)
    if any(body.intersects(s) for s in solids):
        return Validity(False, "An obstacle overlaps the robot's start")
    grow = radius + margin / 2
    free = _shrunk(road, grow).difference(shapely.union_all(solids).buffer(grow))
    parts = getattr(free, "geoms", [free])
    # The start centre lies one radius from the road's start edge, just outside the shrunk
    # road: its part is the nearest one, if any lies within the grown radius.
    near = [p for p in parts if not p.is_empty and p.distance(start) <= grow]
    mine = min(near, key=start.distance, default=None)
    if mine is None or not mine.intersects(_goal_line(road, radius)):
        return Validity(
            False, f"The obstacles block the road: no corridor {2 * radius + margin:g} m wide"
        )
    return verdict


@lru_cache(maxsize=64)
def _shrunk(road: Road, by: float) -> Any:
    """The road's polygon shrunk by ``by`` m (cached: generators and minimisers place many
    obstacle sets on one road)."""
    return road.polygon.buffer(-by)


@lru_cache(maxsize=64)
def _goal_line(road: Road, radius: float) -> Any:
    """The line across the road where the robot's centre has made it (the oracle's goal)."""
    fraction = max(0.0, 1.0 - 2.0 * radius / float(road.length))
    half = road.width
    a = spine_pose(road, fraction, half)
    b = spine_pose(road, fraction, -half)
    return shapely.LineString([a[:2], b[:2]])
