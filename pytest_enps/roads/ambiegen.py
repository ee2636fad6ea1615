"""AmbieGen's state genome: a list of ``[type, length, angle]`` moves of a 10-unit vector.

Decoding follows ``ambiegen/utils/car_road.py::Map`` (AmbieGen-tool): the vector starts across the
map centre; a straight translates it forward by ``length``; a turn rotates it by ``angle`` degrees
about a centre ``turn_radius`` beyond its near end (so the road point, the vector's midpoint, moves
on a circle of ``turn_radius + width/2``); each move appends the midpoint.  The first move heads
towards −y, except a first left turn, which heads towards +y (as upstream).  As upstream, a move
runs only while both ends of the vector are inside ``(margin, map − margin)`` before it, so the
move that leaves the map runs and is the last; the genome is truncated to the executed moves (that
one included), and the road points are the midpoints *without the last one*
(``road_points_list[:-1]``): the last executed move never shapes the road.  Checked against 300
genomes decoded by AmbieGen itself (``tests/roads/test_conformance.py``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from enum import IntEnum

import numpy as np

from pytest_enps.errors import EnpsRoadError
from pytest_enps.roads.genome_points import road_from_unit_points
from pytest_enps.roads.preset import EPUCK, Preset
from pytest_enps.roads.road import Road
from pytest_enps.roads.spline import FloatArray

__all__ = ["AmbieGenGenome", "Move", "State"]

UNIT_MAP_SIZE = 200.0


class Move(IntEnum):
    """AmbieGen's state types."""

    STRAIGHT = 0
    RIGHT = 1
    LEFT = 2


@dataclass(frozen=True, slots=True)
class State:
    """One gene: a straight of ``length`` units, or a turn of ``angle`` degrees."""

    move: Move
    length: float = 0.0
    angle: float = 0.0

    def as_list(self) -> list[float]:
        """AmbieGen's ``[type, length, angle]``."""
        return [int(self.move), self.length, self.angle]


@dataclass(frozen=True, slots=True)
class AmbieGenGenome:
    """A sequence of AmbieGen states plus the decoder's geometry (AmbieGen units)."""

    states: tuple[State, ...]
    turn_radius: float = 15.0
    vector_width: float = 10.0
    margin: float = 4.0

    @classmethod
    def of(cls, states: Iterable[State]) -> AmbieGenGenome:
        """A genome of ``states`` with AmbieGen's decoder geometry."""
        return cls(tuple(states))

    @classmethod
    def from_lists(cls, genes: Iterable[Sequence[float]]) -> AmbieGenGenome:
        """From AmbieGen's own ``[[type, length, angle], ...]`` lists."""
        states = []
        for index, gene in enumerate(genes):
            if len(gene) != 3 or int(gene[0]) not in (0, 1, 2):
                raise EnpsRoadError(f"AmbieGen gene {index} must be [0|1|2, length, angle]: {gene}")
            states.append(State(Move(int(gene[0])), float(gene[1]), float(gene[2])))
        return cls(tuple(states))

    def __repr__(self) -> str:
        # Valid Python, and short: AmbieGen's own list form when the geometry is the default.
        if (self.turn_radius, self.vector_width, self.margin) == _DEFAULTS:
            return f"AmbieGenGenome.from_lists({self.as_lists()!r})"
        geometry = f"{self.turn_radius!r}, {self.vector_width!r}, {self.margin!r}"
        return f"AmbieGenGenome({self.states!r}, {geometry})"

    def as_lists(self) -> list[list[float]]:
        """AmbieGen's ``[[type, length, angle], ...]``."""
        return [state.as_list() for state in self.states]

    @property
    def drawn(self) -> tuple[State, ...]:
        """The moves that shape the road: all but the last, which AmbieGen executes without
        drawing its point."""
        return self.states[:-1]

    @property
    def total_turning(self) -> float:
        """Sum of the turn angles of the drawn moves, degrees."""
        return float(sum(state.angle for state in self.drawn if state.move is not Move.STRAIGHT))

    def _in_range(self, centre: FloatArray, heading: float, map_size: float) -> bool:
        """Upstream's ``point_in_range`` for both ends of the vector: ``margin < x < map −
        margin`` and ``margin <= y < map − margin`` (the ``<=`` on the low y bound is
        upstream's)."""
        normal = _direction(heading + math.pi / 2) * (self.vector_width / 2)
        low, high = self.margin, map_size - self.margin
        for x, y in (centre + normal, centre - normal):
            if not (low < x < high and low <= y < high):
                return False
        return True

    def _moved(self, state: State, centre: FloatArray, heading: float) -> tuple[FloatArray, float]:
        """The vector's midpoint and heading after ``state``."""
        if state.move is Move.STRAIGHT:
            return centre + state.length * _direction(heading), heading
        side = 1.0 if state.move is Move.LEFT else -1.0
        path_radius = self.turn_radius + self.vector_width / 2
        pivot = centre + side * path_radius * _direction(heading + math.pi / 2)
        turn = side * math.radians(state.angle)
        rotation = np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])
        return pivot + rotation @ (centre - pivot), heading + turn

    def start_pose(self, map_size: float = UNIT_MAP_SIZE) -> tuple[FloatArray, float]:
        """The vector's midpoint and heading before the first move (the heading depends on that
        move)."""
        centre = np.array([map_size / 2, map_size / 2])
        first = self.states[0].move if self.states else Move.STRAIGHT
        return centre, (math.pi / 2 if first is Move.LEFT else -math.pi / 2)

    def advance(
        self, state: State, centre: FloatArray, heading: float, map_size: float = UNIT_MAP_SIZE
    ) -> tuple[FloatArray, float] | None:
        """The midpoint and heading after ``state`` from ``centre, heading``, or ``None`` when the
        vector is out of range there, so that the move does not run.  One step of
        :meth:`executed_points`, for decoders that grow a genome a move at a time."""
        if not self._in_range(centre, heading, map_size):
            return None
        return self._moved(state, centre, heading)

    def executed_points(self, map_size: float = UNIT_MAP_SIZE) -> tuple[FloatArray, AmbieGenGenome]:
        """Every midpoint of the vector (start included), one per executed move, and the genome
        truncated to the executed moves.  A move runs when the vector is in range *before* it, so
        the move that leaves the map runs (its midpoint is the last) and ends the decoding."""
        centre, heading = self.start_pose(map_size)
        points = [centre]
        for state in self.states:
            pose = self.advance(state, centre, heading, map_size)
            if pose is None:
                break
            centre, heading = pose
            points.append(centre)
        executed = len(points) - 1
        truncated = (
            self if executed == len(self.states) else replace(self, states=self.states[:executed])
        )
        return np.array(points), truncated

    def unit_points(self, map_size: float = UNIT_MAP_SIZE) -> tuple[FloatArray, AmbieGenGenome]:
        """AmbieGen's road points in AmbieGen units on a ``map_size`` map (the executed
        midpoints without the last one, as upstream's ``road_points_list[:-1]``), and the genome
        truncated to the executed moves (the move that left the map included).

        An empty genome gives the start point alone (upstream: no point at all), so that every
        genome decodes to a road; it is judged "not enough road points"."""
        points, truncated = self.executed_points(map_size)
        return (points[:-1] if len(points) > 1 else points), truncated

    def decode(self, preset: Preset = EPUCK) -> Road:
        """The road of this genome in ``preset``; ``road.genome`` is the truncated genome."""
        points, truncated = self.unit_points(preset.map_size / preset.scale)
        return road_from_unit_points(points, preset, truncated)


_DEFAULTS = (15.0, 10.0, 4.0)


def _direction(heading: float) -> FloatArray:
    return np.array([math.cos(heading), math.sin(heading)])
