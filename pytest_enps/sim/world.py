"""The world the E-puck drives in: road borders it sees but can cross, and solid obstacles.

Physics lives in a pymunk ``Space``: the robot is a kinematic circle (Webots' kinematic mode),
the road borders are sensor segments (IR-visible, passable, as the paper's borders with bounding
objects off) and obstacles are static boxes the robot collides with (pymunk shape queries).
IR rays are cast against the same segments, after a cell-grid prefilter, by our own kernels
rather than pymunk's queries: the batched lockstep casts all N × 8 rays in one numpy pass, and
the single path runs plain-Python twins of the same operations (:mod:`._scalar`; numpy's
per-call cost dominates for one robot), so both compute the same floats.

A scenario's perturbations live here too: the robot's faults (:attr:`World.faults`, applied by
:meth:`World.sense_one` and the episode's motors), its start pose's offset and heading, the
cruise speed the episode writes into the model, the borders' reflection and the road's width
(:meth:`World.from_scenario`).  Obstacles are boxes or cylinders (``pymunk.Circle`` contact).
``bench/bench_sim.py`` times the plain-Python, numpy and pymunk casts.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Any

import numpy as np
import pymunk
import shapely
from numpy.typing import NDArray
from shapely.geometry import LineString, Point, Polygon

from pytest_enps.robot.epuck import EPUCK, EPuck, IRSensor
from pytest_enps.robot.faults import NO_FAULTS, Faults
from pytest_enps.robot.ir import response
from pytest_enps.scenarios import Obstacle, Scenario, validate_scenario
from pytest_enps.sim._geometry import (
    Grid,
    IntArray,
    Segments,
    Spine,
    cast,
    surroundings,
)
from pytest_enps.sim._scalar import Row, cast_one, rows_of, surroundings_one

__all__ = [
    "DEFAULT_BORDER_REFLECTION",
    "DEFAULT_ROAD_WIDTH",
    "Obstacle",
    "Scenario",
    "SensorFrames",
    "World",
    "effective_distance",
    "world_of",
]

FloatArray = NDArray[np.float64]

DEFAULT_BORDER_REFLECTION = 0.25
"""Reflection factor f of the road borders: dark, as calibrated against the authors' runs."""
DEFAULT_ROAD_WIDTH = 0.19
"""m between the borders, calibrated (epuck.md §4.4)."""
_REACH_MARGIN = 1e-6
"""m added to how far a ray can see: far above rounding, so what lies beyond reads as nothing."""


@dataclass(frozen=True, eq=False)
class SensorFrames:
    """The sensors' ray origins (x, y) and unit directions (c, s) in the body frame."""

    x: FloatArray
    y: FloatArray
    c: FloatArray
    s: FloatArray

    @classmethod
    def of(cls, robot: EPuck) -> SensorFrames:
        return _frames(robot.sensors)

    def rays(
        self, x: Any, y: Any, c: Any, s: Any
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """World ray origins and directions (…, n_sensors) for robots at (x, y) heading (c, s)."""
        # Origins and directions rotate alike: one pass over both halves of (x | c), (y | s).
        n = len(self.x)
        along = c * self._xc - s * self._ys  # c·x − s·y | c·c − s·s
        across = s * self._xc + c * self._ys  # s·x + c·y | s·c + c·s
        return x + along[..., :n], y + across[..., :n], along[..., n:], across[..., n:]

    @cached_property
    def _xc(self) -> FloatArray:
        return np.concatenate([self.x, self.c])

    @cached_property
    def _ys(self) -> FloatArray:
        return np.concatenate([self.y, self.s])


@lru_cache(maxsize=8)
def _frames(sensors: tuple[IRSensor, ...]) -> SensorFrames:
    return SensorFrames(
        np.array([q.x for q in sensors]), np.array([q.y for q in sensors]),
        np.array([math.cos(q.heading) for q in sensors]),
        np.array([math.sin(q.heading) for q in sensors]),
    )  # fmt: skip


def _coords(line: Any) -> FloatArray:
    return np.asarray(line.coords, dtype=np.float64)[:, :2]


class World:
    """A road (polygon, its two border lines, its spine) plus obstacles, and the robot's sensing.

    Takes plain shapely geometry so it does not depend on how roads are made;
    :meth:`from_road` adapts a :class:`pytest_enps.roads.Road`.
    """

    def __init__(
        self,
        polygon: Polygon,
        left_border: LineString,
        right_border: LineString,
        spine: LineString | FloatArray,
        *,
        width: float = DEFAULT_ROAD_WIDTH,
        obstacles: Sequence[Obstacle] = (),
        border_reflection: float = DEFAULT_BORDER_REFLECTION,
        robot: EPuck = EPUCK,
        cell: float = 0.01,
        faults: Faults = NO_FAULTS,
        start_offset: float = 0.0,
        start_heading: float = 0.0,
        cruise_speed: float | None = None,
    ) -> None:
        if not 0.0 < border_reflection <= 1.0:
            raise ValueError(f"border reflection factor must be in (0, 1], got {border_reflection}")
        self.faults = faults
        self.start_offset = float(start_offset)
        self.start_heading = float(start_heading)
        self.cruise_speed = cruise_speed
        self.polygon = polygon
        self.width = float(width)
        self.robot = robot
        self.obstacles = tuple(obstacles)
        self.border_reflection = float(border_reflection)
        points = spine if isinstance(spine, np.ndarray) else _coords(spine)
        self.spine = Spine.build(points)
        # Spine segments searched either side of the last one when tracking the robot: enough
        # to cover the farthest it can move in one step.
        step = robot.wheel_radius * robot.max_wheel_speed * robot.time_step
        self.track_window = _window(self.spine.seglen, step)
        parts = [
            (_coords(left_border), self.border_reflection, True),
            (_coords(right_border), self.border_reflection, True),
        ]
        parts += [(ob.corners(), ob.reflection, False) for ob in self.obstacles]
        self.segments = Segments.build(parts)
        self.ir = response(robot.lookup_table)
        self.frames = SensorFrames.of(robot)
        self._no_hit = np.full(len(robot.sensors), np.inf)
        reach = max(math.hypot(q.x, q.y) for q in robot.sensors)
        sense = reach + robot.ir_range * math.cos(robot.ir_pitch) * self.segments.reflection
        # Farthest along a ray that a hit still changes a reading: its effective distance
        # (t / (f·cos pitch)) stays within range only up to here, for the lightest segment.
        # One length for all segments (not each one's own), so a dark border still occludes
        # what lies behind it.  The dummy segment (f = 1) is not a real one.
        lightest = float(np.max(self.segments.reflection[: len(self.segments)], initial=0.0))
        self.ray_reach = robot.ir_range * math.cos(robot.ir_pitch) * lightest + _REACH_MARGIN
        # Farthest a ray can see anything from the robot's centre.
        self.sense_reach = reach + self.ray_reach
        radius = np.maximum(sense, robot.body_radius + 0.01)[: len(self.segments)]
        self.grid = Grid.build(self.segments, radius, cell)
        # The single path's plain-Python forms: segment lists per grid cell (filled as the
        # robot visits cells; the rows themselves are built on first use) and sensor frames.
        self._cell_rows: dict[int, list[Row]] = {}
        self._frame_rows = list(
            zip(*(a.tolist() for a in (self.frames.x, self.frames.y, self.frames.c,
                                       self.frames.s)), strict=True)
        )  # fmt: skip
        self._cos_pitch = math.cos(robot.ir_pitch)
        self._cell = cell
        shapely.prepare(self.polygon)

    @cached_property
    def _segment_rows(self) -> list[Row]:
        """The segments as plain-Python rows, for the single path (built on first use: a
        batch needs them only for the episodes it hands over)."""
        return rows_of(self.segments)

    @cached_property
    def ray_grid(self) -> Grid:
        """Cells listing every segment within half a ray's reach (+1 µm) of any of their
        points: the cell of a ray's midpoint lists all it can hit within its reach (the batch's
        ray candidates; built on first use)."""
        radius = np.full(len(self.segments), 0.5 * self.ray_reach + _REACH_MARGIN)
        return Grid.build(self.segments, radius, self._cell / 2)

    @classmethod
    def from_road(cls, road: Any, **options: Any) -> World:
        """The world of a ``pytest_enps.roads.Road`` (its polygon, borders, spine and width)."""
        options.setdefault("width", road.width)
        return cls(road.polygon, road.left_border, road.right_border, road.spine_points, **options)

    @classmethod
    def from_scenario(cls, scenario: Scenario, **options: Any) -> World:
        """The world of a :class:`~pytest_enps.scenarios.Scenario`: its road at the perturbed
        width, its obstacles, the borders' reflection, the start and the robot's faults."""
        p = scenario.perturbations
        if p.border_reflection is not None:
            options.setdefault("border_reflection", p.border_reflection)
        options.setdefault("obstacles", scenario.solids())
        return cls.from_road(
            scenario.driven_road, faults=p.faults, start_offset=p.start_offset,
            start_heading=p.start_heading, cruise_speed=p.cruise_speed, **options,
        )  # fmt: skip

    @property
    def needs_reference(self) -> bool:
        """Perturbations the numpy lockstep does not apply (the reference episode and the
        compiled loop do): the robot's faults, the cruise speed."""
        return not self.faults.is_default or self.cruise_speed is not None

    @cached_property
    def space(self) -> pymunk.Space:
        """The pymunk space (borders as sensor segments, obstacles, the robot's body), built on
        first use: the episodes never need it (contact asks :meth:`collides`, whose space holds
        no borders); ``bench/bench_sim.py --only rays`` casts its rays against it."""
        space = pymunk.Space()
        for ax, ay, bx, by in _border_coords(self.segments):
            border = pymunk.Segment(space.static_body, (ax, ay), (bx, by), 0.0)
            border.sensor = True  # seen by the IR rays, crossed by the body
            space.add(border)
        _add_solids(space, self.obstacles)
        body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        space.add(body, pymunk.Circle(body, self.robot.body_radius))
        return space

    # ---- the robot's start, sensing and the oracle's geometry (one robot) -----------------
    def start_pose(self) -> tuple[float, float, float, float]:
        """Centre one body radius along the spine (back edge on the start line), along it;
        moved ``start_offset`` m to the left and turned by ``start_heading`` when perturbed."""
        x, y, c, s = self.spine.point_at(self.robot.body_radius)
        if self.start_offset == 0.0 and self.start_heading == 0.0:
            return x, y, c, s
        x, y = x - self.start_offset * s, y + self.start_offset * c
        turn_c, turn_s = math.cos(self.start_heading), math.sin(self.start_heading)
        return x, y, c * turn_c - s * turn_s, s * turn_c + c * turn_s

    def candidates(self, x: float, y: float) -> IntArray:
        """Segments that may matter to a robot centred at (x, y) (empty far from everything)."""
        row = self.grid.row(x, y)
        result: IntArray = self.grid.table[row, : self.grid.count[row]].astype(np.intp)
        return result

    def sense(
        self, x: float, y: float, c: float, s: float, noise: FloatArray | None,
        idx: IntArray | None = None,
    ) -> FloatArray:  # fmt: skip
        """Readings of ps0…ps7 for the robot at (x, y) heading (c, s), as its :attr:`faults`
        let it read them."""
        faulty = self.faults.senses_faultily
        if faulty and noise is not None:
            noise = noise * self.faults.noise_scale
        if idx is None:
            idx = self.candidates(x, y)
        if len(idx) == 0:
            readings = self.ir.noisy(self._no_hit, noise)
        else:
            ox, oy, dx, dy = self.frames.rays(x, y, c, s)
            t, factor = cast(ox, oy, dx, dy, idx, self.segments)
            readings = self.ir.noisy(effective_distance(t, factor, self.robot), noise)
        if faulty:
            return np.array(self.faults.readings(readings.tolist()))
        return readings

    def nearby(self, x: float, y: float) -> list[Row]:
        """:meth:`candidates` as plain-Python rows, cached per grid cell."""
        row = self.grid.row(x, y)
        rows = self._cell_rows.get(row)
        if rows is None:
            segments = self.grid.table[row, : self.grid.count[row]].tolist()
            rows = self._cell_rows[row] = [self._segment_rows[i] for i in segments]
        return rows

    def sense_one(
        self, x: float, y: float, c: float, s: float, noise: list[float] | None, seen: list[Row]
    ) -> list[float]:
        """:meth:`sense` in plain Python, for the segments in sight (from :meth:`nearby_one`),
        as the robot's :attr:`faults` let it read them."""
        if self.faults.senses_faultily:
            healthy = self._sense_one(x, y, c, s, self.faults.noise(noise), seen)
            return self.faults.readings(healthy)
        return self._sense_one(x, y, c, s, noise, seen)

    def _sense_one(
        self, x: float, y: float, c: float, s: float, noise: list[float] | None, seen: list[Row]
    ) -> list[float]:
        if not seen:
            return self.ir.far(noise, len(self._frame_rows))
        rays = [
            (x + (c * fx - s * fy), y + (s * fx + c * fy), c * fc - s * fs, s * fc + c * fs)
            for fx, fy, fc, fs in self._frame_rows
        ]
        t, factor = cast_one(rays, seen, self.ray_reach)
        # effective_distance(), with the same operations
        distances = [ti / (fi * self._cos_pitch) for ti, fi in zip(t, factor, strict=True)]
        return self.ir.many(distances, noise)

    def surroundings(self, x: float, y: float, idx: IntArray) -> tuple[float, IntArray]:
        """Distance to the nearest border among candidates ``idx``, and the candidates the
        robot's rays can reach from (x, y)."""
        border, seen = surroundings(np.array(x), np.array(y), idx, self.segments, self.sense_reach)
        visible: IntArray = idx[seen]
        return float(border), visible

    def nearby_one(self, x: float, y: float, near: list[Row]) -> tuple[float, list[Row]]:
        """:meth:`surroundings` in plain Python, for rows from :meth:`nearby`."""
        return surroundings_one(x, y, near, self.sense_reach)

    def oob_fraction(self, x: float, y: float) -> float:
        """Fraction of the robot's footprint outside the road polygon."""
        disc = Point(x, y).buffer(self.robot.body_radius, quad_segs=32)
        inside = float(self.polygon.intersection(disc).area)
        return max(0.0, 1.0 - inside / float(disc.area))

    @cached_property
    def _contact(self) -> tuple[pymunk.Space, pymunk.Body, pymunk.Shape, list[pymunk.Shape]]:
        """A pymunk space of the obstacles and the robot's body alone, for :meth:`collides`:
        the borders of :attr:`space` are sensors the body crosses, so they never answer a
        contact query, and adding them cost ~30 ms per world that met an obstacle."""
        space = pymunk.Space()
        shapes = _add_solids(space, self.obstacles)
        body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        shape = pymunk.Circle(body, self.robot.body_radius)
        space.add(body, shape)
        return space, body, shape, shapes

    def collides(self, x: float, y: float) -> bool:
        """Does the robot's body at (x, y) overlap an obstacle (pymunk shape query)?"""
        if not self.obstacles:
            return False
        space, body, shape, solids = self._contact
        body.position = (x, y)
        space.reindex_shapes_for_body(body)
        hits = space.shape_query(shape)
        return any(hit.shape in solids for hit in hits)


def world_of(item: Any, **options: Any) -> World | str:
    """The world of a road or scenario, or the reason it is INVALID (its own verdict)."""
    scenario = Scenario.of(item)
    verdict = validate_scenario(scenario)
    if not verdict.valid:
        return str(verdict.reason)
    return World.from_scenario(scenario, **options)


def _add_solids(space: pymunk.Space, obstacles: Sequence[Obstacle]) -> list[pymunk.Shape]:
    """The obstacles as static pymunk shapes in ``space`` (cylinders as circles)."""
    shapes: list[pymunk.Shape] = []
    for ob in obstacles:
        solid: pymunk.Shape
        if ob.kind == "cylinder":
            solid = pymunk.Circle(space.static_body, ob.radius, (ob.x, ob.y))
        else:
            solid = pymunk.Poly(space.static_body, [tuple(p) for p in ob.corners()[:-1]])
        space.add(solid)
        shapes.append(solid)
    return shapes


def _window(seglen: FloatArray, step: float, most: int = 64) -> int:
    """Fewest segments w such that any w consecutive ones span a step, plus slack (3 at least)."""
    ends = np.concatenate([[0.0], np.cumsum(seglen)])
    for w in range(1, min(most, len(seglen))):
        if float(np.min(ends[w:] - ends[:-w])) >= step:
            return max(3, w + 1)
    return min(most, max(3, len(seglen)))


def _border_coords(segs: Segments) -> list[tuple[float, float, float, float]]:
    n = len(segs)
    mask = segs.is_border[:n]
    ax, ay = segs.ax[:n][mask], segs.ay[:n][mask]
    return list(zip(ax, ay, ax + segs.ex[:n][mask], ay + segs.ey[:n][mask], strict=True))


def effective_distance(t: FloatArray, factor: FloatArray, robot: EPuck) -> FloatArray:
    """Horizontal hit distance → distance along the tilted ray, divided by the reflection factor."""
    result: FloatArray = t / (factor * math.cos(robot.ir_pitch))
    return result
