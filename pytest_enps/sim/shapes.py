"""Hand-made road geometry (straight and circular-arc roads) for tests, examples and benchmarks,
independent of :mod:`pytest_enps.roads`."""

from __future__ import annotations

from typing import Any

import numpy as np
from shapely.geometry import LineString

from pytest_enps.sim.world import DEFAULT_ROAD_WIDTH, World

__all__ = ["arc_spine", "straight_spine", "world_from_spine"]


def straight_spine(length: float, step: float = 0.004) -> np.ndarray:
    """A spine along +x from the origin, points every ``step`` metres."""
    n = max(2, round(length / step) + 1)
    return np.column_stack([np.linspace(0.0, length, n), np.zeros(n)])


def arc_spine(
    radius: float, angle: float, lead: float = 0.1, step: float = 0.004, left: bool = True
) -> np.ndarray:
    """A straight lead-in of ``lead`` m along +x, then a circular arc turning ``angle`` rad."""
    lead_pts = straight_spine(lead, step)
    n = max(2, round(radius * abs(angle) / step) + 1)
    t = np.linspace(0.0, angle, n)[1:]
    sign = 1.0 if left else -1.0
    arc = np.column_stack([lead + radius * np.sin(t), sign * radius * (1.0 - np.cos(t))])
    return np.vstack([lead_pts, arc])


def world_from_spine(
    points: np.ndarray, width: float = DEFAULT_ROAD_WIDTH, **options: Any
) -> World:
    """A :class:`World` whose road is the spine buffered by width/2 with flat caps."""
    spine = LineString(points)
    half = width / 2
    polygon = spine.buffer(half, cap_style="flat", join_style="round", quad_segs=16)
    left = spine.offset_curve(half, join_style="round", quad_segs=16)
    right = spine.offset_curve(-half, join_style="round", quad_segs=16)
    return World(polygon, left, right, np.asarray(points), width=width, **options)
