"""The map's grid and its boundary: bisection between neighbouring cells that disagree.

A map judges every point of an n × m grid; wherever two neighbouring cells (along x or along
y) get different verdicts, both PASS or FAIL (an INVALID cell is off the map's domain, not a
side of the boundary), the boundary crosses the segment between their centres.
:func:`refine` bisects each such segment ``rounds`` times, all segments' midpoints of a round
judged in one batch, and brackets the crossing to 1/2^rounds of the cell's width.
:func:`boundary_segments` joins the crossings into line segments, square by square
(marching squares, with the bisected crossings in place of interpolated ones).

Nothing here runs an episode: the verdicts come from a ``judge`` (points → classes), so the
bisection is tested on verdict functions whose boundary is known.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass, replace

__all__ = [
    "FAIL",
    "INVALID",
    "PASS",
    "Crossing",
    "Judge",
    "boundary_segments",
    "class_of",
    "grid_values",
    "refine",
    "rounded",
]

PASS, FAIL, INVALID = "PASS", "FAIL", "INVALID"
#: A batch of points (x, y) → the class of each (PASS, FAIL or INVALID).
Judge = Callable[[Sequence[tuple[float, float]]], list[str]]
Point = tuple[float, float]
Segment = tuple[Point, Point]


def class_of(outcome: str) -> str:
    """The side of the boundary an outcome is on: an ERROR is a failure, INVALID neither."""
    if outcome in (PASS, INVALID):
        return outcome
    return FAIL


def rounded(value: float) -> float:
    """``value`` to 10 significant digits: grid values and midpoints print short in replay
    commands, and the value printed is exactly the value driven."""
    return float(f"{value:.10g}")


def grid_values(low: float, high: float, count: int) -> list[float]:
    """``count`` ≥ 2 equally spaced values from ``low`` to ``high``, both included."""
    return [rounded(low + (high - low) * i / (count - 1)) for i in range(count)]


@dataclass(frozen=True)
class Crossing:
    """Where the verdict changes between cell ``(i, j)`` and its neighbour along ``axis``
    (``"x"``: cell ``(i + 1, j)``, ``"y"``: cell ``(i, j + 1)``).  ``at`` is the other
    coordinate; ``start`` has the verdict ``start_class`` of cell ``(i, j)``'s side and ``end``
    the neighbour's ``end_class``: the boundary lies between them."""

    axis: str
    i: int
    j: int
    at: float
    start: float
    end: float
    start_class: str
    end_class: str

    @property
    def estimate(self) -> float:
        return (self.start + self.end) / 2

    @property
    def point(self) -> Point:
        """The crossing's estimate as a point of the map."""
        return (self.estimate, self.at) if self.axis == "x" else (self.at, self.estimate)


def _pairs(classes: Sequence[Sequence[str]]) -> list[tuple[str, int, int]]:
    """Neighbouring cells (``classes[i][j]``: x index i, y index j) on both sides of a
    boundary: one PASS, the other FAIL."""
    found = []
    nx, ny = len(classes), len(classes[0])
    for i in range(nx):
        for j in range(ny):
            here = classes[i][j]
            if here == INVALID:
                continue
            if i + 1 < nx and classes[i + 1][j] not in (here, INVALID):
                found.append(("x", i, j))
            if j + 1 < ny and classes[i][j + 1] not in (here, INVALID):
                found.append(("y", i, j))
    return found


def refine(
    classes: Sequence[Sequence[str]], xs: Sequence[float], ys: Sequence[float], judge: Judge,
    rounds: int, unsplit: Collection[str] = (),
) -> list[Crossing]:  # fmt: skip
    """Every boundary crossing of the grid (``classes[i][j]`` judged at ``(xs[i], ys[j])``),
    bisected ``rounds`` times, except those along an axis in ``unsplit`` (a categorical one:
    no value lies between two choices).  A midpoint judged neither side's class (INVALID
    between a PASS and a FAIL) stops that crossing's bisection where it is."""
    crossings = []
    for axis, i, j in _pairs(classes):
        if axis == "x":
            ends, at, other = (xs[i], xs[i + 1]), ys[j], classes[i + 1][j]
        else:
            ends, at, other = (ys[j], ys[j + 1]), xs[i], classes[i][j + 1]
        crossings.append(Crossing(axis, i, j, at, ends[0], ends[1], classes[i][j], other))
    active = [k for k, c in enumerate(crossings) if c.axis not in unsplit]
    for _ in range(rounds):
        # a bracket too narrow to split at 10 digits is as refined as it can be
        todo = [(k, rounded(crossings[k].estimate)) for k in active]
        todo = [(k, mid) for k, mid in todo if mid not in (crossings[k].start, crossings[k].end)]
        if not todo:
            break
        points = [(m, crossings[k].at) if crossings[k].axis == "x" else (crossings[k].at, m)
                  for k, m in todo]  # fmt: skip
        verdicts = judge(points)
        active = []
        for (k, mid), verdict in zip(todo, verdicts, strict=True):
            c = crossings[k]
            if verdict == c.start_class:
                crossings[k] = replace(c, start=mid)
            elif verdict == c.end_class:
                crossings[k] = replace(c, end=mid)
            else:
                continue
            active.append(k)
    return crossings


def boundary_segments(shape: tuple[int, int], crossings: Sequence[Crossing]) -> list[Segment]:
    """The boundary as line segments: in each square of four neighbouring cells, its two
    crossings joined (four crossings, a saddle: the corner ``(i, j)`` cut off, and the one
    opposite).  A square with one or three crossings (an INVALID corner) draws none."""
    at = {(c.axis, c.i, c.j): c.point for c in crossings}
    segments: list[Segment] = []
    nx, ny = shape
    for i in range(nx - 1):
        for j in range(ny - 1):
            bottom, right = at.get(("x", i, j)), at.get(("y", i + 1, j))
            top, left = at.get(("x", i, j + 1)), at.get(("y", i, j))
            found = [p for p in (bottom, right, top, left) if p is not None]
            if len(found) == 2:
                segments.append((found[0], found[1]))
            elif bottom and right and top and left:
                segments += [(bottom, left), (top, right)]
    return segments
