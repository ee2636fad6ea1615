"""Vectorised 2D geometry for the world: segment tables, a cell grid prefilter, ray casting,
point-to-segment distances and spine tracking.

Every kernel is written once in elementwise numpy arithmetic and is called with one robot's
arrays or a whole batch's, so single and batched episodes compute the same floats.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["Grid", "Segments", "Spine", "cast", "nearest_distance", "track", "track_many"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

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

    @property
    def dummy(self) -> int:
        return len(self.ax) - 1

    def __len__(self) -> int:
        return len(self.ax) - 1


def _project(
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


def nearest_distance(
    px: FloatArray, py: FloatArray, idx: IntArray, segs: Segments, borders_only: bool
) -> FloatArray:
    """Distance from points (…,) to the nearest of their candidate segments idx (…, K)."""
    p_x = px[..., None]
    p_y = py[..., None]
    _, d2 = _project(p_x, p_y, segs.ax[idx], segs.ay[idx], segs.ex[idx], segs.ey[idx], segs.ee[idx])
    if borders_only:
        d2 = np.where(segs.is_border[idx], d2, np.inf)
    result: FloatArray = np.sqrt(np.min(d2, axis=-1))
    return result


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
    denom = d_x * ey - d_y * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (wx * ey - wy * ex) / denom
        u = (wx * d_y - wy * d_x) / denom
    hit = (denom != 0.0) & (t >= 0.0) & (u >= 0.0) & (u <= 1.0)
    t = np.where(hit, t, np.inf)
    rays = t.shape[-2]
    flat = t.reshape(-1, t.shape[-1])
    rows = np.arange(len(flat))
    j = np.argmin(flat, axis=1)
    t_min = flat[rows, j]
    chosen = idx.reshape(-1, idx.shape[-1])[rows // rays, j]
    factor = np.where(np.isfinite(t_min), segs.reflection[chosen], 1.0)
    t_min = t_min.reshape(t.shape[:-1])
    factor = factor.reshape(t.shape[:-1])
    return t_min, factor


@dataclass(frozen=True, eq=False)
class Grid:
    """Square cells listing the segments any point in the cell may need (sense, touch).

    ``table[cell]`` holds candidate segment indices padded with the dummy; ``count[cell]`` how
    many are real.  Cells off the grid map to ``empty``, a cell with no candidates.
    """

    x0: float
    y0: float
    h: float
    nx: int
    ny: int
    table: IntArray
    count: IntArray
    empty: int

    @classmethod
    def build(cls, segs: Segments, radius: FloatArray, h: float) -> Grid:
        """Cells of size ``h``; segment i is listed wherever a point comes within radius[i]."""
        n = len(segs)
        ax, ay = segs.ax[:n], segs.ay[:n]
        bx, by = ax + segs.ex[:n], ay + segs.ey[:n]
        pad = float(np.max(radius)) + 2.0 * h if n else 2.0 * h
        x0 = float(min(ax.min(), bx.min())) - pad if n else 0.0
        y0 = float(min(ay.min(), by.min())) - pad if n else 0.0
        x1 = float(max(ax.max(), bx.max())) + pad if n else 1.0
        y1 = float(max(ay.max(), by.max())) + pad if n else 1.0
        nx = math.ceil((x1 - x0) / h)
        ny = math.ceil((y1 - y0) / h)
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
        span = math.ceil(float(np.max(radius)) / h) + 2 if n else 1
        offsets = np.arange(-span, span + 1)
        cx0 = np.floor((pax - x0) / h).astype(np.intp)
        cy0 = np.floor((pay - y0) / h).astype(np.intp)
        off_x, off_y = (a.ravel() for a in np.meshgrid(offsets, offsets, indexing="ij"))
        cx = cx0[:, None] + off_x[None, :]
        cy = cy0[:, None] + off_y[None, :]
        centre_x = x0 + (cx + 0.5) * h
        centre_y = y0 + (cy + 0.5) * h
        _, d2 = _project(
            centre_x,
            centre_y,
            pax[:, None],
            pay[:, None],
            pex[:, None],
            pey[:, None],
            pee[:, None],
        )
        keep = (d2 <= (reach * reach)[:, None]) & (cx >= 0) & (cx < nx) & (cy >= 0) & (cy < ny)
        cells = (cx * ny + cy)[keep]
        segs_of = np.broadcast_to(owner[:, None], keep.shape)[keep]
        pairs = np.unique(cells.astype(np.int64) * (n + 1) + segs_of)
        cells_u = pairs // (n + 1)
        segs_u = pairs % (n + 1)
        n_cells = nx * ny + 1
        count = np.bincount(cells_u, minlength=n_cells).astype(np.intp)
        k_max = max(int(count.max()) if len(count) else 0, 1)
        table = np.full((n_cells, k_max), segs.dummy, dtype=np.intp)
        first = np.cumsum(count) - count
        slot = np.arange(len(cells_u)) - first[cells_u]
        table[cells_u, slot] = segs_u
        return cls(x0, y0, h, nx, ny, table, count, nx * ny)

    def cell(self, x: float, y: float) -> int:
        """The cell index of one point (``empty`` off the grid)."""
        ix = math.floor((x - self.x0) / self.h)
        iy = math.floor((y - self.y0) / self.h)
        if 0 <= ix < self.nx and 0 <= iy < self.ny:
            return ix * self.ny + iy
        return self.empty

    def cells(self, x: FloatArray, y: FloatArray) -> IntArray:
        """Cell indices of many points."""
        ix = np.floor((x - self.x0) / self.h).astype(np.intp)
        iy = np.floor((y - self.y0) / self.h).astype(np.intp)
        inside = (ix >= 0) & (ix < self.nx) & (iy >= 0) & (iy < self.ny)
        result: IntArray = np.where(inside, ix * self.ny + iy, self.empty)
        return result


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

    Pure-Python twin of :func:`track_many`, with the same operations in the same order.
    """
    best_j = i
    best_d2 = math.inf
    best_u = 0.0
    lo = max(i - window, 0)
    hi = min(i + window, len(spine.ax) - 1)
    ax, ay, ex, ey, ee = spine.ax, spine.ay, spine.ex, spine.ey, spine.ee
    for j in range(lo, hi + 1):
        wx = x - float(ax[j])
        wy = y - float(ay[j])
        u = min(max((wx * float(ex[j]) + wy * float(ey[j])) / float(ee[j]), 0.0), 1.0)
        qx = wx - u * float(ex[j])
        qy = wy - u * float(ey[j])
        d2 = qx * qx + qy * qy
        if d2 < best_d2:
            best_j, best_d2, best_u = j, d2, u
    cross = float(ex[best_j]) * (y - float(ay[best_j])) - float(ey[best_j]) * (
        x - float(ax[best_j])
    )
    lateral = math.copysign(math.sqrt(best_d2), cross)
    return best_j, float(spine.cum[best_j]) + best_u * float(spine.seglen[best_j]), lateral


def track_many(
    spine: Spine,
    i: IntArray,
    x: FloatArray,
    y: FloatArray,
    lo: IntArray,
    hi: IntArray,
    window: int,
) -> tuple[IntArray, FloatArray, FloatArray]:
    """Vectorised :func:`track`: segment windows clipped to each robot's own [lo, hi] range."""
    offsets = np.arange(-window, window + 1)
    j = np.minimum(np.maximum(i[:, None] + offsets[None, :], lo[:, None]), hi[:, None])
    u, d2 = _project(
        x[:, None], y[:, None], spine.ax[j], spine.ay[j], spine.ex[j], spine.ey[j], spine.ee[j]
    )
    k = np.argmin(d2, axis=1)
    rows = np.arange(len(i))
    best = j[rows, k]
    best_u = u[rows, k]
    cross = spine.ex[best] * (y - spine.ay[best]) - spine.ey[best] * (x - spine.ax[best])
    lateral = np.copysign(np.sqrt(d2[rows, k]), cross)
    return best, spine.cum[best] + best_u * spine.seglen[best], lateral
