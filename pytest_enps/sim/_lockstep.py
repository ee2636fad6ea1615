"""The batched lockstep's geometry: every world packed into shared tables, and sensing,
clearance and spine tracking for all running episodes at once.

Each kernel performs the same IEEE operations in the same order as the single path's
plain-Python twin (:mod:`._scalar`, :func:`._geometry.track`), so batched and single episodes
agree float for float.  At the batch sizes the search uses (25-100 episodes, fewer as they
finish) a step costs numpy's per-call overhead far more than arithmetic, so these are written
for few calls: the fields a kernel reads are rows of one stacked table, fetched with one
gather instead of one per field.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pytest_enps.sim._geometry import Grid, Segments
from pytest_enps.sim.world import SensorFrames, World

__all__ = ["Grids", "Pack", "clearance", "sense", "track"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.integer[Any]]


@dataclass(eq=False)
class Grids:
    """Several worlds' sparse grids as one: candidate lists stored flat
    (``flat[start[row] : start[row] + count[row]]``, global segment indices).

    ``dense`` maps every cell of every world, framed by one empty cell on each side, to its
    row (a few MB at N = 100): one gather instead of a binary search in all worlds' keys, and
    a point off its grid is clipped onto the empty frame instead of being tested for it.
    """

    dense: NDArray[np.int32]
    flat: IntArray
    start: IntArray
    count: IntArray
    occupied: NDArray[np.bool_]  # count > 0
    dummy: int
    params: FloatArray  # per world: x0, y0, h, nx, ny, framed row stride, offset of cell (0, 0)

    @classmethod
    def build(cls, grids: list[Grid], seg_off: IntArray, segs: Segments) -> Grids:
        nx = np.array([g.nx for g in grids], dtype=np.int64)
        ny = np.array([g.ny for g in grids], dtype=np.int64)
        sizes = (nx + 2) * (ny + 2)
        key_off = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
        # ~10 M entries at N = 100: filled in place, no concatenated temporaries; padded at
        # the end so that a row's candidates, read as wide as the fullest, stay inside
        pad = max(int(g.count.max()) for g in grids) + 1
        flat = np.full(sum(len(g.flat) for g in grids) + pad, len(segs.ax) - 1, dtype=np.int32)
        keys, counts = [], []
        at = 0
        for g, s_off, k_off in zip(grids, seg_off, key_off, strict=False):
            np.add(g.flat, s_off, out=flat[at : at + len(g.flat)], dtype=np.int32)
            at += len(g.flat)
            ix, iy = np.divmod(g.keys, g.ny)
            keys.append((ix + 1) * (g.ny + 2) + (iy + 1) + k_off)
            counts.append(g.count[:-1])
        counts.append(np.zeros(1, dtype=np.intp))  # the empty row
        count = np.concatenate(counts).astype(np.intp)
        start = (np.cumsum(count) - count).astype(np.intp)
        occupied = np.concatenate(keys)
        dense = np.full(int(sizes.sum()), len(occupied), dtype=np.int32)
        dense[occupied] = np.arange(len(occupied), dtype=np.int32)
        params = np.column_stack([
            [g.x0 for g in grids], [g.y0 for g in grids], [g.h for g in grids], nx, ny,
            ny + 2, key_off + ny + 3,
        ]).astype(np.float64)  # fmt: skip
        return cls(dense, flat, start, count, count > 0, len(segs.ax) - 1, params)

    def rows(self, p: FloatArray | Sequence[FloatArray], x: FloatArray, y: FloatArray) -> IntArray:
        """Global table rows for points (x, y) of episodes whose :attr:`params` rows are ``p``
        (p[0] … p[6], each broadcast against x, y; an array's rows or a tuple of them)."""
        x0, y0, h, nx, ny, stride, origin = p
        ix = np.minimum(np.maximum(np.floor((x - x0) / h), -1.0), nx)  # (np.clip is slower)
        iy = np.minimum(np.maximum(np.floor((y - y0) / h), -1.0), ny)
        # integers below 2**53, exact in float64
        result: IntArray = self.dense[(ix * stride + iy + origin).astype(np.intp)]
        return result

    def candidates(self, rows: IntArray) -> IntArray:
        """Candidate segments of rows, as wide as the fullest of them, padded with the dummy."""
        count = self.count[rows]
        width = max(int(count.max()), 1)
        column = np.arange(width)
        pos = self.start[rows][:, None] + column
        result: IntArray = np.where(column < count[:, None], self.flat[pos], self.dummy)
        return result


@dataclass(eq=False)
class Pack:
    """Every world's segments, grids and spine concatenated, with per-episode offsets.

    Stacked tables, one column per segment: ``cast_table`` rows ex, ey, ax, ay (what a ray
    cast reads); ``near_table`` rows ax, ay, ex, ey, |e|² and 0 for a border, inf for another
    segment (added to a squared distance, it keeps only the borders' with one addition);
    ``spine_table`` rows ax, ay, ex, ey, |e|², length before, length.
    """

    segs: Segments
    grid: Grids
    rays: Grids  # the worlds' ray grids
    lo: IntArray
    hi: IntArray
    cast_table: FloatArray
    near_table: FloatArray
    spine_table: FloatArray
    cast_divisor: float | None  # reflection × cos(pitch) when all segments share one factor

    @classmethod
    def build(cls, worlds: Sequence[World]) -> Pack:
        seg_off = np.cumsum([0] + [len(w.segments.ax) for w in worlds])
        segs = Segments(
            *(np.concatenate([getattr(w.segments, f) for w in worlds])
              for f in ("ax", "ay", "ex", "ey", "ee", "reflection", "is_border"))
        )  # fmt: skip
        grid = Grids.build([w.grid for w in worlds], seg_off, segs)
        rays = Grids.build([w.ray_grid for w in worlds], seg_off, segs)
        sp_off = np.cumsum([0] + [len(w.spine.ax) for w in worlds])
        fields = ("ax", "ay", "ex", "ey", "ee", "cum", "seglen")
        spine = np.stack([np.concatenate([getattr(w.spine, f) for w in worlds]) for f in fields])
        lo, hi = sp_off[:-1].astype(np.intp), (sp_off[1:] - 1).astype(np.intp)
        penalty = np.where(segs.is_border, 0.0, np.inf)
        near = np.stack([segs.ax, segs.ay, segs.ex, segs.ey, segs.ee, penalty])
        cast = np.stack([segs.ex, segs.ey, segs.ax, segs.ay])
        robot = worlds[0].robot
        real = np.concatenate([w.segments.reflection[:-1] for w in worlds])
        divisor = None
        if len(real) and np.all(real == real[0]):
            divisor = float(real[0]) * math.cos(robot.ir_pitch)
        return cls(segs, grid, rays, lo, hi, cast, near, spine, divisor)


def sense(
    pack: Pack, frames: SensorFrames, cos_pitch: float, ray_p: FloatArray, x: FloatArray,
    y: FloatArray, c: FloatArray, s: FloatArray, half_ray: FloatArray,
) -> FloatArray:  # fmt: skip
    """Effective distances (M, n_sensors) of every robot's rays (inf for no hit): the hit
    distance along the tilted ray over the hit segment's reflection factor
    (:func:`~.world.effective_distance`).

    Each ray is cast only at the segments its midpoint's ray-grid cell lists: all it can hit
    within its reach, beyond which any hit reads as nothing anyway (so a far robot whose
    ray cell lists a segment it cannot reach still reads nothing).  Parallel rays divide by
    zero: call under ``np.errstate(divide="ignore", invalid="ignore")``.
    """
    ox, oy, dx, dy = frames.rays(x[:, None], y[:, None], c[:, None], s[:, None])
    cells = pack.rays.rows(ray_p, ox + half_ray * dx, oy + half_ray * dy).ravel()
    d_eff = np.empty(ox.size)
    d_eff.fill(np.inf)
    aim = pack.rays.occupied[cells].nonzero()[0]
    if len(aim):
        idx = pack.rays.candidates(cells[aim])
        shape = idx.shape
        # The rays (R,) repeated along their candidates: numpy combines two (R, K) arrays ~3x
        # faster than it broadcasts an (R, 1) one against (R, K).
        rays = np.concatenate((ox, oy, dx, dy)).reshape(4, -1).take(aim, axis=1)
        o_x, o_y, d_x, d_y = rays.repeat(shape[1], axis=1).reshape(4, *shape)
        ex, ey, ax, ay = pack.cast_table.take(idx, axis=1)
        wx = ax - o_x
        wy = ay - o_y
        inv = 1.0 / (d_x * ey - d_y * ex)
        t = (wx * ey - wy * ex) * inv
        u = (wx * d_y - wy * d_x) * inv
        hit = (t >= 0.0) & (u >= 0.0) & (u <= 1.0)  # parallel rays (1/0) fail these
        t = np.where(hit, t, np.inf)
        rows = np.arange(shape[0])
        j = t.argmin(axis=1)  # the first of equal minima, as the single path keeps
        t_min = t[rows, j]
        if pack.cast_divisor is not None:  # t / (f·cos pitch); inf stays inf
            d_eff[aim] = t_min / pack.cast_divisor
        else:
            factor = np.where(t_min < np.inf, pack.segs.reflection[idx[rows, j]], 1.0)
            d_eff[aim] = t_min / (factor * cos_pitch)
    return d_eff.reshape(ox.shape)


def clearance(
    pack: Pack, gcell: IntArray, x: FloatArray, y: FloatArray, far: FloatArray, r: float
) -> FloatArray:
    """Clearances: exact (nearest border minus ``r``) for robots whose cell lists segments,
    ``far`` (from the spine offset) for the others; ``far`` is overwritten.

    The candidates are taken as one flat run per robot rather than rows padded to the
    fullest cell's width: cells list ~20 segments on average but up to ~50.
    """
    grid = pack.grid
    near = grid.occupied[gcell].nonzero()[0]
    if len(near) == len(gcell):  # the usual case: no gathers of the robots
        rows, px, py = gcell, x, y
    elif len(near):
        rows, px, py = gcell[near], x[near], y[near]
    else:
        return far
    count = grid.count[rows]
    first = count.cumsum() - count  # each robot's run in the flat list
    # (array methods: numpy's function forms add a Python wrapper, ~0.5 µs a call)
    idx = grid.flat[np.arange(first[-1] + count[-1]) + (grid.start[rows] - first).repeat(count)]
    ax, ay, ex, ey, ee, penalty = pack.near_table.take(idx, axis=1)
    # _geometry.project, on each robot's run
    wx = px.repeat(count) - ax
    wy = py.repeat(count) - ay
    u = np.minimum(np.maximum((wx * ex + wy * ey) / ee, 0.0), 1.0)
    qx = wx - u * ex
    qy = wy - u * ey
    nearest = np.minimum.reduceat(qx * qx + qy * qy + penalty, first)
    far[near] = np.sqrt(nearest) - r
    return far


def track(
    pack: Pack, i: IntArray, x: FloatArray, y: FloatArray, first: IntArray, last: IntArray,
    offsets: IntArray,
) -> tuple[IntArray, FloatArray, FloatArray]:  # fmt: skip
    """:func:`._geometry.track` for every robot: the nearest spine segment among i + offsets,
    clipped to [first, last] (i ± the robot's window within its own spine), with progress
    and signed lateral offset."""
    j = np.minimum(np.maximum(i[:, None] + offsets, first), last)
    ax, ay, ex, ey, ee = pack.spine_table[:5].take(j, axis=1)
    wx = x[:, None] - ax
    wy = y[:, None] - ay
    u = np.minimum(np.maximum((wx * ex + wy * ey) / ee, 0.0), 1.0)
    qx = wx - u * ex
    qy = wy - u * ey
    d2 = qx * qx + qy * qy
    k = d2.argmin(axis=1)  # the first of equal distances, as the single path keeps
    rows = np.arange(len(i))
    best = j[rows, k]
    bx, by, bex, bey, _, cum, seglen = pack.spine_table.take(best, axis=1)
    cross = bex * (y - by) - bey * (x - bx)
    lateral = np.copysign(np.sqrt(d2[rows, k]), cross)
    return best, cum + u[rows, k] * seglen, lateral
