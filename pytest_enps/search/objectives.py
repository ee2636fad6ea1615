"""The two objectives (badness, novelty), the archive novelty is measured against, and the
indicators reported per generation (Pareto front, 2-D hypervolume).

Both objectives are maximised.  *Badness* ranks runs on one continuous scale, ``pass < 1 ≤
fail``:

- a passing run scores its lack of clearance, ``[0, 1)``: the mean of the lack at its worst
  moment (``1 − min clearance / free clearance``) and of the lack averaged over the run.  The
  worst moment alone saturates: a wall-following controller such as the paper's M2 holds the
  same ~6 mm from a border on every curved road, so the minimum barely moves (0.876–0.898 over
  30 random roads) while the time-averaged lack ranges over ~0.45–0.75 and is a property of
  the road (correlation 0.98 across simulator seeds; ``bench_search.py objective``);
- a failing run scores ``1 + 0.8 · depth + 0.2 · lost progress``, in ``[1, 2]``.  *Depth* is the
  OOB fraction reached: with the default oracle (tolerance 0, the episode ends at the first touch
  of a border) the fraction at the verdict is always ~0, so the evaluator may keep simulating a
  failing episode for a fixed horizon after the verdict purely to measure how far off the road
  it goes (:attr:`.SimEvaluator.depth_horizon`; the verdict is unchanged).  Lost progress (how
  early it failed) breaks ties between equally deep failures.

*Novelty* is the mean distance of a road's heading profile to its nearest neighbours in the
archive of every road run so far (AmbieGen uses 5 neighbours, sbst.md §4.1).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray

from pytest_enps.roads import Road

__all__ = [
    "DEPTH_WEIGHT",
    "DESCRIPTOR_POINTS",
    "DISTINCT_DISTANCE",
    "INVALID_FITNESS",
    "NEIGHBOURS",
    "Archive",
    "badness",
    "descriptor",
    "descriptor_distance",
    "failure_kind",
    "hypervolume_2d",
    "lack_of_clearance",
    "nondominated",
    "run_badness",
    "scenario_lack",
]

FloatArray = NDArray[np.float64]

#: Points of the heading profile (cumulative turning sampled at equal arc lengths).
DESCRIPTOR_POINTS = 48
#: Nearest neighbours novelty averages over (AmbieGen: the first 5 of the population).
NEIGHBOURS = 5
#: Failures closer than this (mean wrapped heading difference / π) are the same failure.
DISTINCT_DISTANCE = 0.1
#: The fitness of an invalid road that was not repaired: dominated by every road that ran.
INVALID_FITNESS = (-1.0, 0.0)
#: Share of a failing run's badness given to its depth; the rest goes to its lost progress.
DEPTH_WEIGHT = 0.8


def badness(
    outcome: str,
    progress: float,
    max_oob: float,
    min_clearance: float,
    free_clearance: float,
    mean_lack: float | None = None,
    scenario: float | None = None,
) -> float:
    """How bad a run was: ``[0, 1)`` for a pass (lack of clearance: ``1 − min clearance /
    free clearance``, averaged with ``mean_lack`` when given, then with a scenario's
    :func:`scenario_lack` when given), ``[1, 2]`` for a failure
    (``1 + 0.8 · OOB fraction reached + 0.2 · progress lost``; pass the depth measured after the
    verdict as ``max_oob`` when there is one), ``1`` for an ERROR (the controller could not
    finish) and ``−1`` for an INVALID road (never ran)."""
    if outcome == "INVALID":
        return INVALID_FITNESS[0]
    if outcome == "ERROR":
        return 1.0
    if outcome == "FAIL":
        depth = min(max(max_oob, 0.0), 1.0)
        lost = 1.0 - min(max(progress, 0.0), 1.0)
        return float(1.0 + DEPTH_WEIGHT * depth + (1.0 - DEPTH_WEIGHT) * lost)
    if free_clearance <= 0:
        return 0.0
    lack = min(max(1.0 - min_clearance / free_clearance, 0.0), 1.0)
    if mean_lack is not None:
        lack = (lack + min(max(mean_lack, 0.0), 1.0)) / 2
    if scenario is not None:
        lack = (lack + min(max(scenario, 0.0), 1.0)) / 2
    return float(min(lack, 1.0 - 1e-9))


def scenario_lack(
    xy: Any, footprints: Any, body_radius: float, free: float, time_used: float
) -> float:
    """How near a passing scenario run came to failing the way scenarios fail, in ``[0, 1]``:
    the larger of its closeness to the obstacles (``1 − gap / free clearance``, the gap
    between the body and the nearest obstacle footprint over the run's centres ``xy``) and
    the share of its time limit it used (``time_used``: a robot slowed by a fault nears its
    timeout or its stop).  Border clearance alone hardly varies on a controller that keeps
    the lane: these are what an obstacle edging inwards or a growing fault changes."""
    closeness = 0.0
    points = np.asarray(xy, dtype=np.float64)
    if len(footprints) and len(points) and free > 0:
        centres = shapely.points(points)
        gap = min(float(np.min(shapely.distance(centres, f))) for f in footprints) - body_radius
        closeness = 1.0 - min(max(gap / free, 0.0), 1.0)
    return float(np.round(max(closeness, min(max(time_used, 0.0), 1.0)), 12))


def lack_of_clearance(lateral: Any, half_width: float, body_radius: float) -> float:
    """Time-averaged lack of clearance of a trace of lateral offsets (one per pose), in
    ``[0, 1]``: ``1 − clearance / free clearance`` per pose, clearance measured from the spine
    offset (``half width − |offset| − body radius``, clipped to ``[0, free]``)."""
    free = half_width - body_radius
    offsets = np.abs(np.asarray(lateral, dtype=np.float64))
    if free <= 0 or len(offsets) == 0:
        return 0.0
    clearance = np.clip(half_width - offsets - body_radius, 0.0, free)
    return float(np.round(np.mean(1.0 - clearance / free), 12))


def run_badness(run: Any) -> float:
    """:func:`badness` of a :class:`~pytest_enps.sim.Run` (its free clearance is half the road
    width less the robot's body radius).  A single run has no depth probe: a failure's depth is
    its OOB fraction at the verdict, so failures rank mostly by how early they happened."""
    from pytest_enps.robot.epuck import EPUCK as ROBOT

    half = float(run.road_width) / 2
    free = half - ROBOT.body_radius
    lack = lack_of_clearance(run.lateral, half, ROBOT.body_radius)
    return badness(run.outcome, run.progress, run.max_oob, run.min_clearance, free, lack)


def failure_kind(description: str) -> str:
    """``"drove off the road at 24 %"`` → ``"drove off the road"``: what "fails the same way"
    compares.  Where and with which value are details: ``"non-finite speed left = nan at
    step 12"`` and ``"... = inf ..."`` are the same kind, ``"non-finite speed left"``."""
    head = description.split(" at ", 1)[0]
    return head.split(":", 1)[0].split(" = ", 1)[0].strip()


def descriptor(road: Road) -> tuple[float, ...]:
    """The road's heading profile: turning since the start (÷ π) at :data:`DESCRIPTOR_POINTS`
    equal fractions of its own length.

    Relative headings make the profile independent of where and which way the road starts;
    sampling the road's own length compares shapes (a fixed metre grid padded past the end of
    short roads would make the final heading dominate every distance).
    """
    points = np.asarray(road.unit_spine_points, dtype=np.float64)
    if len(points) < 2:
        return (0.0,) * DESCRIPTOR_POINTS
    step = np.diff(points, axis=0)
    lengths = np.hypot(step[:, 0], step[:, 1])
    keep = lengths > 0
    step, lengths = step[keep], lengths[keep]
    if len(lengths) == 0:
        return (0.0,) * DESCRIPTOR_POINTS
    heading = np.unwrap(np.arctan2(step[:, 1], step[:, 0]))
    heading = heading - heading[0]
    arc = np.concatenate([[0.0], np.cumsum(lengths)[:-1]]) + lengths / 2
    grid = np.linspace(0.0, float(np.sum(lengths)), DESCRIPTOR_POINTS)
    profile = np.interp(grid, arc, heading) / math.pi
    return tuple(float(value) for value in np.round(profile, 9))


def _angle_gap(difference: FloatArray) -> FloatArray:
    """|difference| of headings in units of π, wrapped to [0, 1] (a heading 2π further on points
    the same way)."""
    gap: FloatArray = np.abs(np.mod(difference + 1.0, 2.0) - 1.0)
    return gap


#: Elements of the (rows × pool × points) difference array :func:`_distances` builds at once.
_CHUNK_ELEMENTS = 4_000_000


def _distances(rows: FloatArray, pool: FloatArray) -> FloatArray:
    """:func:`descriptor_distance` of every row to every pool member, a block of rows at a
    time: the whole difference array of a generation against a long campaign's archive (or of
    a campaign against itself) would take gigabytes."""
    out = np.empty((len(rows), len(pool)))
    step = max(1, _CHUNK_ELEMENTS // max(1, pool.size))
    for start in range(0, len(rows), step):
        block = rows[start : start + step]
        out[start : start + step] = _angle_gap(block[:, None, :] - pool[None, :, :]).mean(axis=2)
    return out


def descriptor_distance(a: Sequence[float], b: Sequence[float]) -> float:
    """Mean wrapped heading difference of two profiles, in [0, 1] (1: opposite everywhere).

    Wrapping keeps spirals from being infinitely novel: distances are bounded, so one odd road
    cannot dominate the novelty objective or the hypervolume.
    """
    return float(np.mean(_angle_gap(np.asarray(a) - np.asarray(b))))


@dataclass
class Archive:
    """Descriptors of every road run so far, in evaluation order (so it checkpoints as a list)."""

    descriptors: list[tuple[float, ...]] = field(default_factory=list)
    neighbours: int = NEIGHBOURS

    def novelty(self, batch: Sequence[Sequence[float]]) -> list[float]:
        """Novelty of each descriptor of ``batch`` against the archive and the rest of the
        batch (a whole generation at once, so it does not depend on how work was split)."""
        return self.novelty_and_nearest(batch)[0]

    def novelty_and_nearest(
        self, batch: Sequence[Sequence[float]]
    ) -> tuple[list[float], list[tuple[float, ...]]]:
        """:meth:`novelty`, and each descriptor's ``neighbours`` smallest distances (sorted),
        which :meth:`update_nearest` keeps current as the archive grows."""
        if not batch:
            return [], []
        new = np.asarray(batch, dtype=np.float64)
        pool = np.asarray(list(self.descriptors) + [tuple(b) for b in batch], dtype=np.float64)
        distances = _distances(new, pool)
        offset = len(self.descriptors)
        for index in range(len(new)):
            distances[index, offset + index] = np.inf  # not its own neighbour
        result: list[float] = []
        nearest: list[tuple[float, ...]] = []
        for row in distances:
            finite = row[np.isfinite(row)]
            if len(finite) == 0:
                result.append(1.0)
                nearest.append(())
                continue
            k = min(self.neighbours, len(finite))
            result.append(float(np.round(np.partition(finite, k - 1)[:k].mean(), 12)))
            nearest.append(tuple(float(d) for d in np.sort(finite)[:k]))
        return result, nearest

    def update_nearest(
        self,
        members: Sequence[Sequence[float]],
        nearest: Sequence[Sequence[float]],
        batch: Sequence[Sequence[float]],
    ) -> list[tuple[float, ...]]:
        """Each member's smallest distances, now that ``batch`` joins the archive: the same
        values :meth:`novelty_of_members` finds in the whole archive, in O(members × batch)."""
        if not members:
            return []
        if not batch:
            return [tuple(n) for n in nearest]
        new = np.asarray(batch, dtype=np.float64)
        updated = []
        for member, old in zip(np.asarray(members, dtype=np.float64), nearest, strict=True):
            row = _angle_gap(member[None, :] - new).mean(axis=1)
            merged = np.sort(np.concatenate([np.asarray(old, dtype=np.float64), row]))
            updated.append(tuple(float(d) for d in merged[: self.neighbours]))
        return updated

    @staticmethod
    def novelty_of_nearest(nearest: Sequence[float]) -> float:
        """The novelty a list of smallest distances stands for (1 with no neighbour yet)."""
        if len(nearest) == 0:
            return 1.0
        return float(np.round(np.mean(np.asarray(nearest, dtype=np.float64)), 12))

    def novelty_of_members(self, members: Sequence[Sequence[float]]) -> list[float]:
        """Novelty of descriptors already in the archive, against the whole archive less one
        copy of themselves: what a road's novelty is now, rather than when it was run."""
        if not members:
            return []
        pool = np.asarray(self.descriptors, dtype=np.float64)
        result: list[float] = []
        for member in np.asarray(members, dtype=np.float64):
            row = np.sort(_angle_gap(member[None, :] - pool).mean(axis=1))[1:]  # drop itself
            if len(row) == 0:
                result.append(1.0)
                continue
            k = min(self.neighbours, len(row))
            result.append(float(np.round(row[:k].mean(), 12)))
        return result

    def extend(self, batch: Sequence[Sequence[float]]) -> None:
        self.descriptors.extend(tuple(b) for b in batch)


def nondominated(points: Sequence[tuple[float, float]]) -> list[int]:
    """Indices of the points no other point dominates (both objectives maximised), in input
    order; of equal points only the first is kept."""
    order = sorted(range(len(points)), key=lambda i: (-points[i][0], -points[i][1], i))
    front: list[int] = []
    best_second = -math.inf
    for index in order:
        if points[index][1] > best_second:
            front.append(index)
            best_second = points[index][1]
    return sorted(front)


def hypervolume_2d(
    points: Sequence[tuple[float, float]], reference: tuple[float, float] = (0.0, 0.0)
) -> float:
    """Area dominated by ``points`` (maximised) and bounded below by ``reference``.

    Points that do not strictly beat the reference in both objectives add nothing.  Equal to
    ``deap.benchmarks.tools.hypervolume`` on the negated values (checked in the tests); written
    out because a 2-D sweep is a few lines and needs no reference-point convention.
    """
    inside = [(a, b) for a, b in points if a > reference[0] and b > reference[1]]
    if not inside:
        return 0.0
    front = sorted((inside[i] for i in nondominated(inside)), key=lambda p: -p[0])
    area = 0.0
    covered = reference[1]
    for first, second in front:
        if second > covered:
            area += (first - reference[0]) * (second - covered)
            covered = second
    return float(area)
