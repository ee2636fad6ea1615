"""Geometric road features, for diversity measures and reports.

All are computed on the spine sampled at one preset unit (the competition's resolution), in the
preset's metres.  ``MAX_CURV`` is the competition's (1 / smallest 5-node circumradius);
``DIR_COV`` is the *fixed* 36-bin direction coverage over [−π, π] (cps-tool-competition issue #16),
not the shipped 25-bin ``arccos`` version that cannot exceed 0.5.  The behavioural features
(``STD_SA``, ``MEAN_LP``, ``MAX_LP``) need a run and live with the runs.
"""

from __future__ import annotations

import math
from weakref import WeakKeyDictionary

import numpy as np

from pytest_enps.roads.curvature import headings, min_window_radius
from pytest_enps.roads.road import Road
from pytest_enps.roads.spline import FloatArray

__all__ = ["DIRECTION_BINS", "FEATURE_NAMES", "count_turns", "direction_coverage", "road_features"]

DIRECTION_BINS = 36
FEATURE_NAMES = (
    "length",
    "turns",
    "total_turning_deg",
    "MAX_CURV",
    "DIR_COV",
    "mean_curvature",
    "max_curvature",
)
#: A turn is a stretch curving one way more tightly than this many minimum radii ...
_TURN_RADIUS_FACTOR = 7.0
#: ... that turns by at least this much in total.
_MIN_TURN_DEG = 5.0


def direction_coverage(points: FloatArray, bins: int = DIRECTION_BINS) -> float:
    """Fraction of ``bins`` equal direction sectors of [−π, π] that some segment points into."""
    delta = np.diff(points, axis=0)
    moving = np.any(delta != 0, axis=1)  # a zero-length segment points nowhere
    if not moving.any():
        return 0.0
    sector = np.floor((headings(points)[moving] + math.pi) / (2 * math.pi) * bins).astype(int)
    return len(np.unique(np.clip(sector, 0, bins - 1))) / bins


def _turning(points: FloatArray) -> FloatArray:
    """Signed heading change at each interior point, wrapped to (−π, π]."""
    return np.angle(np.exp(1j * np.diff(headings(points)))) if len(points) > 2 else np.empty(0)


def count_turns(turning: FloatArray, curvature: FloatArray, threshold: float) -> int:
    """Number of maximal same-sign runs with ``|curvature| ≥ threshold`` turning ≥ 5°."""
    sign = np.where(np.abs(curvature) >= threshold, np.sign(curvature), 0).astype(int)
    turns = 0
    start = 0
    for index in range(1, len(sign) + 1):
        if index == len(sign) or sign[index] != sign[start]:
            if sign[start] != 0 and abs(math.degrees(turning[start:index].sum())) >= _MIN_TURN_DEG:
                turns += 1
            start = index
    return turns


#: Features already computed, per road value (a fresh copy is handed out each time).
_FEATURES: WeakKeyDictionary[Road, dict[str, float]] = WeakKeyDictionary()


def road_features(road: Road) -> dict[str, float]:
    """The features of ``road`` (keys in :data:`FEATURE_NAMES`); the caller's own copy."""
    features = _FEATURES.get(road)
    if features is None:
        features = _FEATURES[road] = _features(road)
    return dict(features)


def _features(road: Road) -> dict[str, float]:
    points = road.unit_spine_points
    turning = _turning(points)
    inner_curvature = road.curvature[1:-1] if len(road.curvature) > 2 else np.empty(0)
    magnitude = np.abs(inner_curvature)
    radius = min_window_radius(points, det_epsilon=1e-6 * road.preset.unit**2)
    threshold = 1.0 / (_TURN_RADIUS_FACTOR * road.preset.min_radius)
    return {
        "length": road.length,
        "turns": float(count_turns(turning, inner_curvature, threshold)),
        "total_turning_deg": float(np.degrees(np.abs(turning).sum())),
        "MAX_CURV": 1.0 / radius if radius > 0 else 0.0,
        "DIR_COV": direction_coverage(points),
        "mean_curvature": float(magnitude.mean()) if len(magnitude) else 0.0,
        "max_curvature": float(magnitude.max()) if len(magnitude) else 0.0,
    }
