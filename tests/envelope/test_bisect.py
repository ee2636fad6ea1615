"""The grid and its boundary: bisection on verdict functions whose boundary is known."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import pytest

from pytest_enps.envelope.bisect import (
    FAIL,
    INVALID,
    PASS,
    boundary_segments,
    class_of,
    grid_values,
    refine,
)

XS = grid_values(0.0, 1.0, 5)  # cells 0.25 wide
YS = grid_values(0.0, 2.0, 5)  # cells 0.5 high


def _line(x: float, y: float) -> str:
    """PASS below the line x + y / 2 = 0.8 (strictly), FAIL on and above it."""
    return PASS if x + y / 2 < 0.8 else FAIL


class Counted:
    """A judge over a verdict function that counts its batches and points."""

    def __init__(self, verdict: Callable[[float, float], str]) -> None:
        self.verdict, self.batches, self.points = verdict, 0, 0

    def __call__(self, points: Sequence[tuple[float, float]]) -> list[str]:
        self.batches += 1
        self.points += len(points)
        return [self.verdict(x, y) for x, y in points]


def _classes(verdict: Callable[[float, float], str]) -> list[list[str]]:
    return [[verdict(x, y) for y in YS] for x in XS]


def test_grid_values_include_both_ends_and_print_short() -> None:
    assert grid_values(0.096, 0.4, 5) == [0.096, 0.172, 0.248, 0.324, 0.4]
    assert grid_values(0.5, 6.28, 8)[3] == 2.977142857  # 10 significant digits
    assert repr(grid_values(0.0, 1.0, 11)[3]) == "0.3"


def test_class_of_counts_an_error_as_a_failure_and_invalid_as_neither() -> None:
    assert [class_of(o) for o in ("PASS", "FAIL", "ERROR", "INVALID")] == [
        PASS, FAIL, FAIL, INVALID,
    ]  # fmt: skip


@pytest.mark.parametrize("rounds", [0, 1, 3, 6])
def test_bisection_brackets_a_known_boundary_to_a_cell_over_two_to_the_rounds(
    rounds: int,
) -> None:
    judge = Counted(_line)
    crossings = refine(_classes(_line), XS, YS, judge, rounds)
    assert crossings
    assert judge.batches == (rounds if rounds else 0)  # one batch per round, all crossings
    assert judge.points == rounds * len(crossings)
    for c in crossings:
        cell = 0.25 if c.axis == "x" else 0.5
        # the true crossing on this segment: x = 0.8 - y/2, or y = 2 (0.8 - x)
        truth = 0.8 - c.at / 2 if c.axis == "x" else 2 * (0.8 - c.at)
        assert c.start_class == PASS
        assert c.end_class == FAIL
        assert c.start < truth <= c.end or c.start <= truth < c.end
        assert c.end - c.start == pytest.approx(cell / 2**rounds, rel=1e-6)
        assert abs(c.estimate - truth) <= cell / 2 ** (rounds + 1) + 1e-9


def test_every_disagreeing_neighbour_pair_is_a_crossing_and_no_other() -> None:
    classes = _classes(_line)
    crossings = refine(classes, XS, YS, Counted(_line), 0)
    pairs = {(c.axis, c.i, c.j) for c in crossings}
    expected = {
        ("x", i, j) for i in range(4) for j in range(5) if classes[i][j] != classes[i + 1][j]
    }
    expected |= {
        ("y", i, j) for i in range(5) for j in range(4) if classes[i][j] != classes[i][j + 1]
    }
    assert pairs == expected
    assert len(expected) >= 6


def test_invalid_cells_are_never_a_side_and_an_invalid_midpoint_stops_bisection() -> None:
    def verdict(x: float, y: float) -> str:
        if y > 1.6 or x > 0.9:
            return INVALID
        if 0.3 < x < 0.4:  # a gap of INVALID between PASS and FAIL along y = 0
            return INVALID
        return PASS if x < 0.5 else FAIL

    classes = _classes(verdict)
    crossings = refine(classes, XS, YS, Counted(verdict), 5)
    assert all(c.axis == "x" and c.i == 1 for c in crossings)  # only between x = 0.25 and 0.5
    for c in crossings:
        # the first midpoint 0.375 is INVALID: the bracket stays the whole cell
        assert (c.start, c.end) == (0.25, 0.5)
    assert len(crossings) == 4  # y = 2.0 is INVALID on both sides
    assert {(c.start_class, c.end_class) for c in crossings} == {(PASS, FAIL)}


def test_the_boundary_joins_the_crossings_square_by_square() -> None:
    crossings = refine(_classes(_line), XS, YS, Counted(_line), 8)
    segments = boundary_segments((5, 5), crossings)
    points = {c.point for c in crossings}
    assert segments
    assert all(a in points and b in points for a, b in segments)
    for (x1, y1), (x2, y2) in segments:  # each segment lies on the line, bisected to 1e-3
        for x, y in ((x1, y1), (x2, y2)):
            assert x + y / 2 == pytest.approx(0.8, abs=2e-3)
    # one line across the map: one chain through every crossing, its two ends on the map's edge
    degree: dict[tuple[float, float], int] = {}
    for a, b in segments:
        degree[a], degree[b] = degree.get(a, 0) + 1, degree.get(b, 0) + 1
    assert len(segments) == len(crossings) - 1
    assert sorted(degree.values()) == [1, 1] + [2] * (len(crossings) - 2)


def test_a_saddle_square_draws_two_segments() -> None:
    xs, ys = [0.0, 1.0], [0.0, 1.0]
    classes = [[PASS, FAIL], [FAIL, PASS]]  # classes[i][j]: diagonal corners agree

    def verdict(x: float, y: float) -> str:
        return PASS if (x < 0.5) == (y < 0.5) else FAIL

    crossings = refine(classes, xs, ys, Counted(verdict), 3)
    assert len(crossings) == 4
    segments = boundary_segments((2, 2), crossings)
    assert len(segments) == 2
    # corner (0, 0) is cut off by the segment joining the bottom and left crossings
    assert {(0.4375, 0.0), (0.0, 0.4375)} == set(segments[0])  # [0.375, 0.5]
