"""Plain-Python twins of the geometry kernels, for one robot.

numpy costs about a microsecond per call, which dominates for 8 rays and a dozen segments, so
the single path uses these loops over Python floats instead.  Each one performs the same IEEE
operations in the same order as its numpy twin in :mod:`._geometry`, so single and batched
episodes still agree float for float.
"""

from __future__ import annotations

import math

from pytest_enps.sim._geometry import Segments

__all__ = ["Row", "cast_one", "rows_of", "surroundings_one"]

Row = tuple[float, float, float, float, float, float, bool, int, float, float, float, float]
"""One segment: ax, ay, ex, ey, |e|², reflection, is a border, index, and its bounding box
x_lo, x_hi, y_lo, y_hi (for the rays' cheap rejection test)."""


def rows_of(segs: Segments) -> list[Row]:
    """Every real segment of ``segs`` as a :data:`Row`."""
    n = len(segs)
    columns = (segs.ax, segs.ay, segs.ex, segs.ey, segs.ee, segs.reflection)
    ax, ay, ex, ey, ee, refl = (a[:n].tolist() for a in columns)
    border = segs.is_border[:n].tolist()
    return [
        (ax[i], ay[i], ex[i], ey[i], ee[i], refl[i], border[i], i,
         min(ax[i], ax[i] + ex[i]), max(ax[i], ax[i] + ex[i]),
         min(ay[i], ay[i] + ey[i]), max(ay[i], ay[i] + ey[i]))
        for i in range(n)
    ]  # fmt: skip


def surroundings_one(
    px: float, py: float, rows: list[Row], reach: float
) -> tuple[float, list[Row]]:
    """:func:`._geometry.surroundings` for one point: the distance to the nearest border among
    ``rows``, and the rows within ``reach``."""
    reach2 = reach * reach
    nearest = math.inf
    seen = []
    for row in rows:
        ax, ay, ex, ey, ee, _, border = row[:7]
        wx = px - ax
        wy = py - ay
        u = (wx * ex + wy * ey) / ee
        if u < 0.0:  # np.minimum(np.maximum(u, 0), 1), without two builtin calls
            u = 0.0
        elif u > 1.0:
            u = 1.0
        qx = wx - u * ex
        qy = wy - u * ey
        d2 = qx * qx + qy * qy
        if border and d2 < nearest:
            nearest = d2
        if d2 <= reach2:
            seen.append(row)
    return math.sqrt(nearest), seen


def cast_one(
    rays: list[tuple[float, float, float, float]], seen: list[Row], reach: float
) -> tuple[list[float], list[float]]:
    """:func:`._geometry.cast` for one robot's rays (ox, oy, dx, dy) against ``seen``.

    Only hits within ``reach`` along a ray can change a reading (anything farther reads as
    nothing), so a segment whose bounding box misses the ray's first ``reach`` metres (plus a
    1 µm margin, far above rounding) is skipped without computing t and u.  Survivors go
    through numpy's formula unchanged; the first of equal minima wins, as with ``argmin``.
    The one case this could miss is a ray collinear with a segment to 1e-17 m, where the
    formula's t and u are rounding noise.
    """
    margin = 1e-6
    hits: list[float] = []
    factors: list[float] = []
    for ox, oy, dx, dy in rays:
        tx = ox + reach * dx
        ty = oy + reach * dy
        x_lo, x_hi = (ox, tx) if ox < tx else (tx, ox)
        y_lo, y_hi = (oy, ty) if oy < ty else (ty, oy)
        x_lo -= margin
        x_hi += margin
        y_lo -= margin
        y_hi += margin
        best = math.inf
        factor = 1.0
        for ax, ay, ex, ey, _, refl, _, _, sx_lo, sx_hi, sy_lo, sy_hi in seen:
            if sx_lo > x_hi or sx_hi < x_lo or sy_lo > y_hi or sy_hi < y_lo:
                continue
            den = dx * ey - dy * ex
            if den == 0.0:  # parallel: numpy's 1/0 = inf makes t or u inf/nan, never a hit
                continue
            inv = 1.0 / den
            wx = ax - ox
            wy = ay - oy
            t = (wx * ey - wy * ex) * inv
            if not t >= 0.0 or not t < best:  # numpy's argmin keeps the first minimum
                continue
            u = (wx * dy - wy * dx) * inv
            if u >= 0.0 and u <= 1.0:
                best = t
                factor = refl
        hits.append(best)
        factors.append(factor)
    return hits, factors
