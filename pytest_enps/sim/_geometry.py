"""Vectorised 2D geometry for the world: segment tables, a cell grid prefilter, ray casting,
point-to-segment distances and spine tracking.

The kernels are elementwise numpy arithmetic; the single path runs plain-Python twins of them
(:mod:`._scalar`, :func:`track`) and the batched lockstep its own few-call versions
(:mod:`._lockstep`), all with the same operations in the same order, so single and batched
episodes compute the same floats.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "Grid",
    "Segments",
    "Spine",
    "cast",
    "project",
    "surroundings",
    "track",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.integer[Any]]

_FAR = 1.0e9  # a dummy segment sits here; rays and robots never reach it


@dataclass(frozen=True, eq=False)
class Segments:
    """Straight segments a→b with a reflection factor each; the last row is a never-hit dummy."""

    ax: FloatArray
    ay: FloatArray
    ex: FloatArray
    ey: FloatArray
    ee: FloatArray  # |e|², 1 for the dummy
    reflection: FloatArray
    is_border: NDArray[np.bool_]

    @classmethod
    def build(cls, parts: list[tuple[FloatArray, float, bool]]) -> Segments:
        """``parts``: (polyline points (M,2), reflection factor, is a road border) triples."""
        rows: list[FloatArray] = []
        refl: list[FloatArray] = []
        border: list[NDArray[np.bool_]] = []
        for points, factor, is_border in parts:
            pts = np.asarray(points, dtype=np.float64)
            seg = np.hstack([pts[:-1], pts[1:]])
            seg = seg[np.any(seg[:, :2] != seg[:, 2:], axis=1)]
            rows.append(seg)
            refl.append(np.full(len(seg), factor))
            border.append(np.full(len(seg), is_border))
        rows.append(np.array([[_FAR, _FAR, _FAR, _FAR]]))
        refl.append(np.ones(1))
        border.append(np.zeros(1, dtype=bool))
        table = np.vstack(rows)
        ex = table[:, 2] - table[:, 0]
        ey = table[:, 3] - table[:, 1]
        ee = ex * ex + ey * ey
        ee[-1] = 1.0
        return cls(
            table[:, 0], table[:, 1], ex, ey, ee, np.concatenate(refl), np.concatenate(border)
        )

    @cached_property
    def uniform(self) -> bool:
        """Do all real segments share one reflection factor?"""
        real = self.reflection[:-1]
        return bool(len(real) == 0 or np.all(real == real[0]))

    @property
    def dummy(self) -> int:
        return len(self.ax) - 1

    def __len__(self) -> int:
        return len(self.ax) - 1


def project(
    px: FloatArray,
    py: FloatArray,
    ax: FloatArray,
    ay: FloatArray,
    ex: FloatArray,
    ey: FloatArray,
    ee: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """Clamped parameter u of the nearest point on each segment, and the squared distance."""
    wx = px - ax
    wy = py - ay
    u = np.minimum(np.maximum((wx * ex + wy * ey) / ee, 0.0), 1.0)
    qx = wx - u * ex
    qy = wy - u * ey
    return u, qx * qx + qy * qy


def surroundings(
    px: FloatArray, py: FloatArray, idx: IntArray, segs: Segments, reach: Any
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """For points (…,) and their candidate segments idx (…, K): the distance to the nearest
    road border, and which candidates lie within ``reach`` (the only ones a ray can see)."""
    _, d2 = project(px[..., None], py[..., None], segs.ax[idx], segs.ay[idx], segs.ex[idx],
                     segs.ey[idx], segs.ee[idx])  # fmt: skip
    border = np.sqrt(np.min(np.where(segs.is_border[idx], d2, np.inf), axis=-1))
    return border, d2 <= reach * reach


def cast(
    ox: FloatArray, oy: FloatArray, dx: FloatArray, dy: FloatArray, idx: IntArray, segs: Segments
) -> tuple[FloatArray, FloatArray]:
    """Ray casts: rays (…, R) against candidate segments idx (…, K).

    Returns the horizontal distance to the first hit along each ray (``inf`` for none) and the
    hit segment's reflection factor (1 for none).
    """
    ax = segs.ax[idx][..., None, :]
    ay = segs.ay[idx][..., None, :]
    ex = segs.ex[idx][..., None, :]
    ey = segs.ey[idx][..., None, :]
    o_x = ox[..., None]
    o_y = oy[..., None]
    d_x = dx[..., None]
    d_y = dy[..., None]
    wx = ax - o_x
    wy = ay - o_y
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / (d_x * ey - d_y * ex)
        t = (wx * ey - wy * ex) * inv
        u = (wx * d_y - wy * d_x) * inv
    # Parallel rays (1/0 = inf) give inf or nan in t or u, which fail these tests anyway.
    hit = (t >= 0.0) & (u >= 0.0) & (u <= 1.0)
    t = np.where(hit, t, np.inf)
    if segs.uniform:  # one reflection factor for every segment: no need to know which is hit
        # (a contiguous copy with segments first makes the minimum ~3x cheaper than axis=-1)
        t_min = np.ascontiguousarray(np.moveaxis(t, -1, 0)).min(axis=0)
        factor = np.where(t_min < np.inf, segs.reflection[0], 1.0)
        return t_min, factor
    rays = t.shape[-2]
    flat = t.reshape(-1, t.shape[-1])
    rows = np.arange(len(flat))
    j = np.argmin(flat, axis=1)
    t_min = flat[rows, j]
    chosen = idx.reshape(-1, idx.shape[-1])[rows // rays, j]
    factor = np.where(t_min < np.inf, segs.reflection[chosen], 1.0)
    t_min = t_min.reshape(t.shape[:-1])
    factor = factor.reshape(t.shape[:-1])
    return t_min, factor


@dataclass(frozen=True, eq=False)
class Grid:
    """Square cells listing the segments a point in the cell may need; only occupied cells
    are stored (sorted ``keys``), so a grid costs memory along the borders only.

    ``table[row]`` holds candidate segment indices, real ones first, padded with the dummy;
    ``count[row]`` how many are real.  The last row is empty: cells off the grid or with no
    candidates map to it.
    """

    x0: float
    y0: float
    h: float
    nx: int
    ny: int
    keys: NDArray[np.int64]
    table: IntArray
    count: IntArray
    rows: dict[int, int]
    flat: IntArray  # the table's real entries, row after row

    @property
    def empty(self) -> int:
        return len(self.keys)

    @classmethod
    def build(cls, segs: Segments, radius: FloatArray, h: float) -> Grid:
        """Cells of size ``h``; segment i is listed wherever a point comes within radius[i]."""
        from pytest_enps.sim._kernel import grid_cells

        n = len(segs)
        x0, y0, nx, ny, pairs = grid_pairs_of(segs, radius, h)
        found: tuple[NDArray[np.int64], IntArray, NDArray[np.int32], NDArray[np.int32]]
        found = grid_cells(pairs, n, nx * ny, segs.dummy)  # ~4x less than sorting them
        if not len(found[0]):  # nothing on the grid (or off it): the sorted pairs, as before
            found = _sorted_table(pairs, n, segs.dummy)
        keys, count, table, flat = found
        rows = dict(zip(keys.tolist(), range(len(keys)), strict=True))
        return cls(x0, y0, h, nx, ny, keys, table, count.astype(np.intp), rows, flat)

    def row(self, x: float, y: float) -> int:
        """The table row of one point (``empty`` off the grid or far from everything)."""
        ix = math.floor((x - self.x0) / self.h)
        iy = math.floor((y - self.y0) / self.h)
        if 0 <= ix < self.nx and 0 <= iy < self.ny:
            return self.rows.get(ix * self.ny + iy, len(self.keys))
        return len(self.keys)


def grid_pairs_of(
    segs: Segments, radius: FloatArray, h: float
) -> tuple[float, float, int, int, NDArray[np.int64]]:
    """The grid's origin and size, and its (cell, segment) pairs ``cell·(n + 1) + segment``
    (unsorted, in segment order, repeats included) for :meth:`Grid.build`."""
    n = len(segs)
    ax, ay = segs.ax[:n], segs.ay[:n]
    bx, by = ax + segs.ex[:n], ay + segs.ey[:n]
    pad = float(np.max(radius)) + 2.0 * h
    x0 = float(min(ax.min(), bx.min())) - pad
    y0 = float(min(ay.min(), by.min())) - pad
    nx = math.ceil((float(max(ax.max(), bx.max())) + pad - x0) / h)
    ny = math.ceil((float(max(ay.max(), by.max())) + pad - y0) / h)
    # Cut long segments into pieces no longer than h so a fixed cell window covers each.
    pieces = np.maximum(np.ceil(np.sqrt(segs.ee[:n]) / h).astype(np.intp), 1)
    owner = np.repeat(np.arange(n), pieces)
    start = np.cumsum(pieces) - pieces
    k = np.arange(len(owner)) - np.repeat(start, pieces)
    t0 = k / pieces[owner]
    t1 = (k + 1) / pieces[owner]
    pax = ax[owner] + t0 * segs.ex[owner]
    pay = ay[owner] + t0 * segs.ey[owner]
    pex = (t1 - t0) * segs.ex[owner]
    pey = (t1 - t0) * segs.ey[owner]
    pee = np.maximum(pex * pex + pey * pey, 1e-300)
    reach = radius[owner] + h * math.sqrt(0.5)
    span = math.ceil(float(np.max(reach)) / h) + 1
    pairs = _cell_pairs(pax, pay, pex, pey, pee, reach, owner, x0, y0, h, ny, n, span)
    return x0, y0, nx, ny, pairs


def _sorted_table(
    pairs: NDArray[np.int64], n: int, dummy: int
) -> tuple[NDArray[np.int64], IntArray, NDArray[np.int32], NDArray[np.int32]]:
    """:func:`._kernel.grid_cells`'s tables by sorting the unique (cell, segment) ``pairs``:
    the reference it is tested against, and its fallback."""
    pairs = _sorted_unique(pairs)
    cell_of, seg_of = pairs // (n + 1), pairs % (n + 1)
    # pairs are sorted, so each cell's entries are consecutive: rows count the cell changes
    new_cell = np.ones(len(cell_of), dtype=bool)
    np.not_equal(cell_of[1:], cell_of[:-1], out=new_cell[1:])
    keys = cell_of[new_cell]
    row_of = np.cumsum(new_cell) - 1
    count = np.append(np.bincount(row_of, minlength=len(keys)), 0).astype(np.intp)
    table = np.full((len(keys) + 1, max(int(count.max()), 1)), dummy, dtype=np.int32)
    first = np.cumsum(count) - count
    table[row_of, np.arange(len(row_of)) - first[row_of]] = seg_of
    return keys, count, table, seg_of.astype(np.int32)


def _cell_pairs(
    pax: FloatArray, pay: FloatArray, pex: FloatArray, pey: FloatArray, pee: FloatArray,
    reach: FloatArray, owner: IntArray, x0: float, y0: float, h: float, ny: int, n: int,
    span: int,
) -> NDArray[np.int64]:  # fmt: skip
    """``cell·(n + 1) + segment`` for every cell within reach of a segment piece: every cell of
    the (2·span + 1)² window around each piece's start whose centre is within the piece's reach
    (:func:`project`).  A compiled loop: the vectorised form's (pieces × window) temporaries
    cost most of building a world."""
    from pytest_enps.sim._kernel import grid_pairs

    out = np.empty(len(pax) * (2 * span + 1) ** 2, dtype=np.int64)
    count = grid_pairs(pax, pay, pex, pey, pee, reach, owner.astype(np.int64), x0, y0, h,
                       int(ny), int(n), int(span), out)  # fmt: skip
    return out[:count]


def _sorted_unique(values: NDArray[np.int64]) -> NDArray[np.int64]:
    """np.unique by sorting (numpy's hash-based unique is far slower on these arrays)."""
    ordered = np.sort(values)
    if len(ordered) == 0:
        return ordered
    keep = np.empty(len(ordered), dtype=bool)
    keep[0] = True
    np.not_equal(ordered[1:], ordered[:-1], out=keep[1:])
    return ordered[keep]


@dataclass(frozen=True, eq=False)
class Spine:
    """The road's centre line as segments, with cumulative length, for progress and offset."""

    ax: FloatArray
    ay: FloatArray
    ex: FloatArray
    ey: FloatArray
    ee: FloatArray
    cum: FloatArray  # length along the spine at each segment's start
    seglen: FloatArray
    length: float

    @classmethod
    def build(cls, points: FloatArray) -> Spine:
        pts = np.asarray(points, dtype=np.float64)
        keep = np.concatenate([[True], np.any(np.diff(pts, axis=0) != 0.0, axis=1)])
        pts = pts[keep]
        ex = np.diff(pts[:, 0])
        ey = np.diff(pts[:, 1])
        ee = ex * ex + ey * ey
        seglen = np.sqrt(ee)
        cum = np.concatenate([[0.0], np.cumsum(seglen)[:-1]])
        return cls(pts[:-1, 0], pts[:-1, 1], ex, ey, ee, cum, seglen, float(np.sum(seglen)))

    @cached_property
    def rows(self) -> list[tuple[float, float, float, float, float]]:
        """Segments as Python floats (ax, ay, ex, ey, |e|²), for :func:`track`."""
        columns = (self.ax, self.ay, self.ex, self.ey, self.ee)
        return list(zip(*(a.tolist() for a in columns), strict=True))

    @cached_property
    def lengths(self) -> list[tuple[float, float]]:
        """(length before, length) of every segment as Python floats."""
        return list(zip(self.cum.tolist(), self.seglen.tolist(), strict=True))

    def point_at(self, s: float) -> tuple[float, float, float, float]:
        """Point and unit tangent (x, y, cos, sin) at arc length ``s`` along the spine."""
        i = int(np.clip(np.searchsorted(self.cum, s, side="right") - 1, 0, len(self.cum) - 1))
        u = (s - self.cum[i]) / self.seglen[i]
        c = self.ex[i] / self.seglen[i]
        sn = self.ey[i] / self.seglen[i]
        return (
            float(self.ax[i] + u * self.ex[i]),
            float(self.ay[i] + u * self.ey[i]),
            float(c),
            float(sn),
        )


def track(spine: Spine, i: int, x: float, y: float, window: int) -> tuple[int, float, float]:
    """Nearest spine segment to (x, y) among i ± window: (segment, progress m, signed lateral m).

    Pure-Python twin of the batch's :func:`._lockstep.track`, with the same operations in the
    same order, over the spine's rows as Python floats (indexing numpy arrays per element is
    slow).
    """
    best_j = i
    best_d2 = math.inf
    best_u = 0.0
    rows = spine.rows
    lo = max(i - window, 0)
    hi = min(i + window, len(rows) - 1)
    for j in range(lo, hi + 1):
        ax, ay, ex, ey, ee = rows[j]
        wx = x - ax
        wy = y - ay
        u = (wx * ex + wy * ey) / ee
        if u < 0.0:  # min(max(u, 0), 1), without two builtin calls
            u = 0.0
        elif u > 1.0:
            u = 1.0
        qx = wx - u * ex
        qy = wy - u * ey
        d2 = qx * qx + qy * qy
        if d2 < best_d2:
            best_j, best_d2, best_u = j, d2, u
    ax, ay, ex, ey, _ = rows[best_j]
    cross = ex * (y - ay) - ey * (x - ax)
    lateral = math.copysign(math.sqrt(best_d2), cross)
    cum, seglen = spine.lengths[best_j]
    return best_j, cum + best_u * seglen, lateral
