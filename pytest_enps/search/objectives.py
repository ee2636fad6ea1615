"""The two objectives (badness, novelty), the archive novelty is measured against, and the
indicators reported per generation (Pareto front, 2-D hypervolume).

Both objectives are maximised.  *Badness* ranks runs on one continuous scale: a passing run
scores how little clearance it kept (``[0, 1)``), a failing run scores ``1`` plus the mean of the
OOB fraction it reached and the fraction of the road it did not reach, so the search is pulled
towards failing and, among failures, towards the worst and earliest.  Lost progress is weighted
equally rather than used as a tie-break only: with the project's default oracle (tolerance 0, the
episode ends at the first touch of a border) the OOB fraction at the end is always tiny, and a
tie-break of weight 1e-3 would leave failing runs almost indistinguishable.

*Novelty* is the mean distance of a road's heading profile to its nearest neighbours in the
archive of every road run so far (AmbieGen uses 5 neighbours, sbst.md §4.1).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pytest_enps.roads import Road

__all__ = [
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
    "nondominated",
    "run_badness",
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


def badness(
    outcome: str, progress: float, max_oob: float, min_clearance: float, free_clearance: float
) -> float:
    """How bad a run was: ``[0, 1)`` for a pass (1 − kept clearance / free clearance),
    ``[1, 2]`` for a failure (1 + mean of OOB fraction reached and progress lost), ``1`` for
    an ERROR (the controller could not finish) and ``−1`` for an INVALID road (never ran)."""
    if outcome == "INVALID":
        return INVALID_FITNESS[0]
    if outcome == "ERROR":
        return 1.0
    if outcome == "FAIL":
        oob = min(max(max_oob, 0.0), 1.0)
        lost = 1.0 - min(max(progress, 0.0), 1.0)
        return float(1.0 + (oob + lost) / 2)
    if free_clearance <= 0:
        return 0.0
    return float(min(max(1.0 - min_clearance / free_clearance, 0.0), 1.0 - 1e-9))


def run_badness(run: Any) -> float:
    """:func:`badness` of a :class:`~pytest_enps.sim.Run` (its free clearance is half the road
    width less the robot's body radius)."""
    from pytest_enps.robot.epuck import EPUCK as ROBOT

    free = float(run.road_width) / 2 - ROBOT.body_radius
    return badness(run.outcome, run.progress, run.max_oob, run.min_clearance, free)


def failure_kind(description: str) -> str:
    """``"drove off the road at 24 %"`` → ``"drove off the road"``: what "fails the same way"
    compares."""
    head = description.split(" at ", 1)[0]
    return head.split(":", 1)[0].strip()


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
        if not batch:
            return []
        new = np.asarray(batch, dtype=np.float64)
        pool = np.asarray(list(self.descriptors) + [tuple(b) for b in batch], dtype=np.float64)
        distances = _angle_gap(new[:, None, :] - pool[None, :, :]).mean(axis=2)
        offset = len(self.descriptors)
        for index in range(len(new)):
            distances[index, offset + index] = np.inf  # not its own neighbour
        result: list[float] = []
        for row in distances:
            finite = row[np.isfinite(row)]
            if len(finite) == 0:
                result.append(1.0)
                continue
            k = min(self.neighbours, len(finite))
            result.append(float(np.round(np.partition(finite, k - 1)[:k].mean(), 12)))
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
