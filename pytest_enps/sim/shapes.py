"""Road geometry for tests, examples and benchmarks: hand-made straight and circular-arc worlds
(independent of :mod:`pytest_enps.roads`) and seeded random curved AmbieGen roads."""

from __future__ import annotations

from typing import Any

import numpy as np
from shapely.geometry import LineString

from pytest_enps.sim.world import DEFAULT_ROAD_WIDTH, World

__all__ = ["arc_spine", "curved_roads", "straight_spine", "world_from_spine"]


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


def curved_roads(count: int, seed: int = 2023, min_turning: float = 90.0) -> list[Any]:
    """``count`` valid epuck-preset AmbieGen roads whose turns add up to ``min_turning``° or more.

    Genes drawn as AmbieGen's random generator does: 6–11 states, straights of 5–30 units,
    turns of 10–85°; invalid or too gentle roads are redrawn.
    """
    from pytest_enps.roads import AmbieGenGenome, Move, State, validate

    rng = np.random.default_rng(seed)
    roads: list[Any] = []
    while len(roads) < count:
        states = []
        for _ in range(int(rng.integers(6, 12))):
            move = Move(int(rng.integers(0, 3)))
            if move is Move.STRAIGHT:
                states.append(State(move, float(rng.integers(5, 31)), 0.0))
            else:
                states.append(State(move, 0.0, float(rng.integers(10, 86))))
        road = AmbieGenGenome(tuple(states)).decode()
        executed = road.genome  # the genome truncated to the moves that fit the map
        turning = executed.total_turning if isinstance(executed, AmbieGenGenome) else 0.0
        if validate(road).valid and turning >= min_turning:
            roads.append(road)
    return roads
