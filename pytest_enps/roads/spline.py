"""Spine interpolation: how control points become the line the robot actually drives.

Two interpolations matter.  Webots' Road PROTO (``wbgeometry.bSpline3``) draws an approximating
uniform cubic B-spline whose linear phantom end points make it hit both end points exactly; the
E-puck drives that.  The SBST pipeline's ``_interpolate`` instead fits an interpolating
``scipy.interpolate.splprep(s=0)`` spline and samples it at about one point per metre; the
competition's verdicts are computed on that.  Both are written from the documented formulas.
"""

from __future__ import annotations

import numpy as np
import shapely
from numpy.typing import NDArray

from pytest_enps.errors import EnpsRoadError

__all__ = [
    "FloatArray",
    "drop_unparametrisable",
    "resample",
    "splprep_spine",
    "webots_bspline",
]

FloatArray = NDArray[np.float64]


def webots_bspline(points: FloatArray, subdivision: int = 4) -> FloatArray:
    """Webots' ``bSpline3``: ``1 + (N − 1)·subdivision`` points, exact end points.

    Each segment ``P_i → P_{i+1}`` is the uniform cubic B-spline on ``P_{i−1} … P_{i+2}``
    evaluated at ``t = j/subdivision, j = 1…subdivision``, with the phantoms
    ``P_{−1} = 2P_0 − P_1`` and ``P_N = 2P_{N−1} − P_{N−2}``.
    """
    count = len(points)
    if count < 2 or subdivision <= 0:
        return points.copy()
    extended = np.vstack([2 * points[0] - points[1], points, 2 * points[-1] - points[-2]])
    t = np.arange(1, subdivision + 1, dtype=np.float64) / subdivision
    basis = (
        np.stack(
            [
                (1 - t) ** 3,
                3 * t**3 - 6 * t**2 + 4,
                -3 * t**3 + 3 * t**2 + 3 * t + 1,
                t**3,
            ],
            axis=1,
        )
        / 6.0
    )  # (subdivision, 4)
    windows = np.stack([extended[k : k + count - 1] for k in range(4)], axis=1)  # (N-1, 4, 2)
    segments = np.einsum("sk,nkd->nsd", basis, windows).reshape(-1, 2)
    return np.vstack([points[:1], segments])


def _fitpack_parameters(points: FloatArray) -> FloatArray:
    """The parameters FITPACK's ``parcur`` gives ``points`` (``splprep`` without ``u``): the
    cumulative chord length, in its order of operations, divided by the total, the last set to 1."""
    delta = np.diff(points, axis=0)
    chords = np.sqrt(delta[:, 0] ** 2 + delta[:, 1] ** 2)
    cumulative: FloatArray = np.concatenate([[0.0], np.cumsum(chords)])
    if cumulative[-1] <= 0:
        return cumulative
    parameters: FloatArray = cumulative / cumulative[-1]
    parameters[-1] = 1.0
    return parameters


def drop_unparametrisable(points: FloatArray) -> FloatArray:
    """``points`` without the ones FITPACK rejects, and only those.

    ``splprep`` fails ("Invalid inputs") when a point's chord-length parameter does not exceed the
    previous one: an exact repeat, or a repeat closer than about 1e-16 of the road's length.  Such
    a point is dropped (the later of the two, or the one before the end point, which stays exact);
    nearer repeats that FITPACK accepts are kept, as upstream keeps them.
    """
    kept = np.asarray(points, dtype=np.float64)
    while len(kept) >= 2:
        parameters = _fitpack_parameters(kept)
        if parameters[-1] <= 0:  # every point is the same point
            return kept[:1].copy()
        stalled = np.flatnonzero(np.diff(parameters) <= 0)
        if not len(stalled):
            break
        index = int(stalled[0]) + 1
        kept = np.delete(kept, index - 1 if index == len(kept) - 1 else index, axis=0)
    return kept


def splprep_spine(
    points: FloatArray,
    unit: float = 1.0,
    min_nodes: int = 20,
    decimals: int | None = None,
) -> FloatArray:
    """The SBST pipeline's ``_interpolate``: ``splprep(s=0)``, degree ``min(3, N − 1)``, about one
    point per ``unit`` of polyline length (at least ``min_nodes + 1`` points), optionally rounded.

    The node count is upstream's ``int(LineString(points).length / unit)`` with shapely's length
    (a summed ``np.hypot`` differs in the last digit, which for lengths that are whole multiples
    of the unit changes ``int()`` and so every sample).  The parameter grid is upstream's
    ``arange(0, 1 + 1/n, 1/n)``, quirk included: floating-point rounding sometimes adds a last
    parameter just above 1, a point slightly past the end.  Kept, so that competition files get
    the competition's own interpolated points (and verdicts).  Points FITPACK rejects are dropped
    first (:func:`drop_unparametrisable`; upstream crashes on them)."""
    from scipy.interpolate import splev, splprep  # scipy is slow to import; only sbst needs it

    points = drop_unparametrisable(points)
    if len(points) < 2:
        return points.copy()
    degree = min(3, len(points) - 1)
    polyline_length = float(shapely.length(shapely.linestrings(points)))
    nodes = max(int(polyline_length / unit), min_nodes)
    try:
        tck, _ = splprep([points[:, 0], points[:, 1]], s=0, k=degree)
    except ValueError as error:  # not expected after the drop above; kept as a clear message
        raise EnpsRoadError(f"cannot interpolate the road points with splprep: {error}") from None
    step = 1.0 / nodes
    x, y = splev(np.arange(0.0, 1.0 + step, step), tck)
    spine = np.column_stack([x, y]).astype(np.float64)
    if decimals is not None:
        spine = np.round(spine, decimals)
    return spine


def resample(points: FloatArray, step: float) -> FloatArray:
    """``points`` re-sampled at (about) ``step`` along the polyline, end points kept."""
    if len(points) < 2:
        return points.copy()
    lengths = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    total = float(lengths[-1])
    if total == 0.0:
        return points[:1].copy()
    stations = np.linspace(0.0, total, max(round(total / step), 1) + 1)
    return np.column_stack(
        [np.interp(stations, lengths, points[:, 0]), np.interp(stations, lengths, points[:, 1])]
    )
