"""Curvature along a polyline: pointwise (for features) and the competition's 5-node window.

The competition judges sharpness with the circumradius through nodes ``i, i+2, i+4`` of a spine
sampled at one unit (a ≈ 4-unit chord), which is robust to the small wiggles of a 1-unit sampling;
pointwise three-point (Menger) curvature is what features and plots want.
"""

from __future__ import annotations

import numpy as np

from pytest_enps.roads.spline import FloatArray

__all__ = ["headings", "menger_curvature", "min_window_radius", "window_radii"]


def headings(points: FloatArray) -> FloatArray:
    """Direction of each segment, radians (``len(points) − 1`` values)."""
    delta = np.diff(points, axis=0)
    return np.arctan2(delta[:, 1], delta[:, 0])


def menger_curvature(points: FloatArray) -> FloatArray:
    """Signed curvature (left turns positive) at each point; 0 at the two ends."""
    curvature = np.zeros(len(points))
    if len(points) < 3:
        return curvature
    a, b, c = points[:-2], points[1:-1], points[2:]
    ab, bc = b - a, c - b
    cross = ab[:, 0] * bc[:, 1] - ab[:, 1] * bc[:, 0]
    denominator = np.hypot(*ab.T) * np.hypot(*bc.T) * np.hypot(*(c - a).T)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        inner = np.where(denominator > 0, 2 * cross / denominator, 0.0)
    curvature[1:-1] = inner
    return curvature


def window_radii(points: FloatArray, window: int = 5, det_epsilon: float = 1e-6) -> FloatArray:
    """The competition's ``find_circle`` through nodes ``i, i + (w−1)/2, i + w − 1`` for
    ``i < len − w`` (upstream's range, which skips the last window), with upstream's arithmetic:
    the centre from the perpendicular bisectors, the radius its distance to the first node;
    ``inf`` where the three nodes are (nearly) collinear, i.e. where ``|det| < det_epsilon``
    (upstream uses 1e-6 in its own metres)."""
    count = len(points) - window
    if count <= 0:
        return np.empty(0)
    p1 = points[:count]
    p2 = points[(window - 1) // 2 : (window - 1) // 2 + count]
    p3 = points[window - 1 : window - 1 + count]
    temp = p2[:, 0] * p2[:, 0] + p2[:, 1] * p2[:, 1]
    bc = (p1[:, 0] * p1[:, 0] + p1[:, 1] * p1[:, 1] - temp) / 2
    cd = (temp - p3[:, 0] * p3[:, 0] - p3[:, 1] * p3[:, 1]) / 2
    det = (p1[:, 0] - p2[:, 0]) * (p2[:, 1] - p3[:, 1]) - (p2[:, 0] - p3[:, 0]) * (
        p1[:, 1] - p2[:, 1]
    )
    flat = np.abs(det) < det_epsilon
    safe = np.where(flat, 1.0, det)
    cx = (bc * (p2[:, 1] - p3[:, 1]) - cd * (p1[:, 1] - p2[:, 1])) / safe
    cy = ((p1[:, 0] - p2[:, 0]) * cd - (p2[:, 0] - p3[:, 0]) * bc) / safe
    radius = np.sqrt((cx - p1[:, 0]) ** 2 + (cy - p1[:, 1]) ** 2)
    return np.where(flat, np.inf, radius)


def min_window_radius(points: FloatArray, window: int = 5, det_epsilon: float = 1e-6) -> float:
    """Smallest window circumradius; 0 for a straight road (upstream's convention)."""
    radii = window_radii(points, window, det_epsilon)
    smallest = float(np.min(radii)) if len(radii) else np.inf
    return 0.0 if np.isinf(smallest) else smallest
