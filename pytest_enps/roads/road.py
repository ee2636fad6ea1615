"""The :class:`Road` value: control points, width and preset, with its geometry cached.

A road is built once and then queried many times (every simulation step asks where the robot is),
so every derived shape is a ``cached_property`` computed on first use.  Equality and hashing use
the defining fields only (points, width, preset), never the provenance or the caches.

This is the bottom of the road layer: it knows presets and geometry only.  Genomes (which decode
*to* roads), validity rules and features (which judge and describe roads) sit above it and
import it, never the other way round; a road holds its genome as any :class:`Genome`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Protocol

import numpy as np
import shapely

from pytest_enps.errors import EnpsRoadError
from pytest_enps.roads.curvature import menger_curvature
from pytest_enps.roads.locate import SpineLocator
from pytest_enps.roads.preset import EPUCK, Interpolation, Preset
from pytest_enps.roads.spline import FloatArray, resample, splprep_spine, webots_bspline

__all__ = ["Genome", "Point", "Road"]

Point = tuple[float, float]
_REPR_POINTS = 12


class Genome(Protocol):
    """What a road can be decoded from (its provenance): AmbieGen or κ genomes, or any other."""

    def decode(self, preset: Preset = ...) -> Road:
        """The road of this genome in ``preset``."""
        ...


def _frozen(array: FloatArray) -> FloatArray:
    array.flags.writeable = False
    return array


def _as_points(points: Iterable[Sequence[float]] | FloatArray) -> FloatArray:
    try:
        array = np.asarray(points if isinstance(points, np.ndarray) else list(points), dtype=float)
    except (TypeError, ValueError) as error:
        raise EnpsRoadError(f"road points must be (x, y) number pairs: {error}") from None
    if array.size == 0:
        raise EnpsRoadError("a road needs at least one point")
    if array.ndim != 2 or array.shape[1] != 2:
        raise EnpsRoadError(
            f"road points must be (x, y) pairs, got an array of shape {array.shape}"
        )
    bad = np.flatnonzero(~np.isfinite(array).all(axis=1))
    if len(bad):
        raise EnpsRoadError(f"road point {bad[0]} is not finite: {tuple(array[bad[0]])}")
    return array


@dataclass(frozen=True)
class Road:
    """An immutable road: spine control points (preset metres), width, preset and provenance.

    Build one with :meth:`from_points`, a genome's ``decode``, or :func:`read_road`.  ``genome``
    and ``source`` say where it came from; they do not take part in equality.
    """

    points: tuple[Point, ...]
    width: float
    preset: Preset = EPUCK
    genome: Genome | None = field(default=None, compare=False, repr=False)
    source: str | None = field(default=None, compare=False)

    @classmethod
    def from_points(
        cls,
        points: Iterable[Sequence[float]] | FloatArray,
        preset: Preset = EPUCK,
        width: float | None = None,
        *,
        genome: Genome | None = None,
        source: str | None = None,
    ) -> Road:
        """A road through ``points`` (metres of ``preset``); ``width`` defaults to the preset's."""
        array = _as_points(points)
        road_width = preset.width if width is None else float(width)
        if not (math.isfinite(road_width) and road_width > 0):
            raise EnpsRoadError(f"road width must be a positive number, got {width}")
        # ``tolist`` gives the same Python floats as ``float()`` of each element, at C speed
        # (the greedy repair builds a road per gene).
        pairs = tuple(map(tuple, array.tolist()))
        road = cls(pairs, road_width, preset, genome=genome, source=source)
        # The same values as ``control_points`` would rebuild from ``pairs``, without the walk.
        vars(road)["control_points"] = _frozen(array.copy())
        return road

    def with_genome(self, genome: Genome | None) -> Road:
        """This road with another provenance, keeping the geometry already computed (an equal
        road: equality does not look at the genome)."""
        road = replace(self, genome=genome)
        cached = _CACHED_GEOMETRY.intersection(vars(self))
        vars(road).update({name: vars(self)[name] for name in cached})
        return road

    def __repr__(self) -> str:
        """Valid Python that rebuilds the road: its genome's decoding when that is what it is,
        else its points (elided beyond a dozen, to keep failure reports readable)."""
        preset = repr(self.preset)
        if self.genome is not None and self.genome.decode(self.preset) == self:
            return f"{self.genome!r}.decode({preset})"
        width = "" if self.width == self.preset.width else f", width={self.width!r}"
        if len(self.points) <= _REPR_POINTS:
            points = repr([list(point) for point in self.points])
        else:
            first, last = self.points[0], self.points[-1]
            points = f"[{list(first)!r}, ...{len(self.points) - 2} more..., {list(last)!r}]"
        return f"Road.from_points({points}, {preset}{width})"

    # --- spine -----------------------------------------------------------------------------

    @cached_property
    def control_points(self) -> FloatArray:
        """The control points as a read-only (N, 2) array."""
        return _frozen(np.array(self.points, dtype=np.float64))

    @cached_property
    def spine_points(self) -> FloatArray:
        """The interpolated spine the robot drives, read-only (M, 2)."""
        preset = self.preset
        if preset.interpolation is Interpolation.SPLPREP:
            spine = splprep_spine(self.control_points, preset.unit, decimals=preset.round_decimals)
        else:
            spine = webots_bspline(self.control_points, preset.subdivision)
        if len(spine) < 2:  # a one-point road: a degenerate zero-length spine
            spine = np.vstack([spine, spine])
        return _frozen(spine)

    @cached_property
    def spine(self) -> shapely.LineString:
        """The spine as a shapely ``LineString``."""
        return shapely.linestrings(self.spine_points)

    @cached_property
    def unit_spine_points(self) -> FloatArray:
        """The spine sampled at one preset unit: what the competition's sharpness check and the
        curvature features look at.  The splprep spine is already sampled that way."""
        if self.preset.interpolation is Interpolation.SPLPREP:
            return self.spine_points
        return _frozen(resample(self.spine_points, self.preset.unit))

    @cached_property
    def length(self) -> float:
        """Spine length, metres."""
        return float(shapely.length(self.spine))

    @property
    def start(self) -> Point:
        """First spine point."""
        x, y = self.spine_points[0]
        return (float(x), float(y))

    @property
    def end(self) -> Point:
        """Last spine point."""
        x, y = self.spine_points[-1]
        return (float(x), float(y))

    @cached_property
    def start_heading(self) -> float:
        """Direction of the first spine segment, radians counter-clockwise from +x."""
        dx, dy = self.spine_points[1] - self.spine_points[0]
        return math.atan2(dy, dx)

    # --- surface and borders ---------------------------------------------------------------

    @cached_property
    def polygon(self) -> shapely.Polygon:
        """The road surface: the spine buffered by ``width/2`` with flat caps."""
        with np.errstate(all="ignore"):  # GEOS divides by zero on (near-)zero-length segments
            return shapely.buffer(self.spine, self.width / 2, cap_style="flat")

    @cached_property
    def _normals(self) -> FloatArray:
        """Unit left normals at the spine points, from Webots' edge headings: forward differences
        for the first ``subdivision + 1`` points, central inside, backward at the last point."""
        spine = self.spine_points
        forward = np.diff(spine, axis=0)
        direction = np.empty_like(spine)
        direction[:-1] = forward
        direction[-1] = forward[-1]
        head = (
            self.preset.subdivision
            if self.preset.interpolation is Interpolation.WEBOTS_BSPLINE
            else 0
        )
        inner = slice(head + 1, len(spine) - 1)
        direction[inner] = spine[head + 2 :] - spine[head : len(spine) - 2]
        theta = np.arctan2(direction[:, 1], direction[:, 0])
        return np.column_stack([-np.sin(theta), np.cos(theta)])

    def border_points(self, side: int) -> FloatArray:
        """Edge line points: ``side=+1`` left, ``-1`` right (what the IR sensors see)."""
        return _frozen(self.spine_points + side * (self.width / 2) * self._normals)

    @cached_property
    def left_border(self) -> shapely.LineString:
        """The left edge line (left of the direction of travel)."""
        return shapely.linestrings(self.border_points(+1))

    @cached_property
    def right_border(self) -> shapely.LineString:
        """The right edge line."""
        return shapely.linestrings(self.border_points(-1))

    # --- queries ---------------------------------------------------------------------------

    def locate(self, xy: FloatArray | Sequence[float]) -> tuple[FloatArray, FloatArray]:
        """Progress along the spine (m) and signed lateral offset (m, left positive) of each
        row of ``xy`` (K, 2); a single (x, y) pair is accepted as K = 1."""
        return self._locator.locate(np.asarray(xy, dtype=np.float64))

    @cached_property
    def _locator(self) -> SpineLocator:
        return SpineLocator(self.spine_points)

    @cached_property
    def curvature(self) -> FloatArray:
        """Signed curvature (1/m, left positive) at each point of :attr:`unit_spine_points`."""
        return _frozen(menger_curvature(self.unit_spine_points))


#: The geometry :meth:`Road.with_genome` carries over: everything computed from the defining
#: fields alone.
_CACHED_GEOMETRY = frozenset(
    name for name, value in vars(Road).items() if isinstance(value, cached_property)
)
