"""Point text files: one ``x y`` pair per line, the format of the paper's road files.

Blank lines and ``#`` comments are skipped; commas may separate the two numbers.  Numbers are
plain decimals (:mod:`pytest_enps.numbers`: no ``1_0``, no non-ASCII digits, no ``nan``), at
most :data:`~pytest_enps.roads.formats._checks.MAX_COORDINATE` in size.
"""

from __future__ import annotations

from pathlib import Path

from pytest_enps.errors import EnpsRoadError, Location
from pytest_enps.numbers import plain_float
from pytest_enps.roads.formats._checks import MAX_COORDINATE, read_text
from pytest_enps.roads.road import Road

__all__ = ["parse_points_text", "points_text"]


def parse_points_text(path: Path) -> list[tuple[float, float]]:
    """The (x, y) pairs of the point file at ``path``."""
    text = read_text(path)
    points = []
    for number, line in enumerate(text.splitlines(), start=1):
        content = line.split("#", 1)[0].replace(",", " ")
        fields = content.split()
        if not fields:
            continue
        column = line.index(fields[0]) + 1
        if len(fields) != 2:
            message = f"expected two numbers 'x y', found {len(fields)} field(s)"
            raise EnpsRoadError(message, Location(str(path), number, column, line))
        pair = []
        for field in fields:
            column = line.index(field) + 1
            location = Location(str(path), number, column, line if len(line) <= 200 else "")
            shown = field if len(field) <= 30 else field[:27] + "..."
            try:
                value = plain_float(field)
            except ValueError as error:
                raise EnpsRoadError(f"not a number: {shown!r} ({error})", location) from None
            if abs(value) > MAX_COORDINATE:
                message = f"coordinate {shown} is beyond {MAX_COORDINATE:g} in size"
                raise EnpsRoadError(message, location)
            pair.append(value)
        points.append((pair[0], pair[1]))
    if not points:  # one point is a road (judged "Not enough road points."), none is not
        raise EnpsRoadError(f"{path}: no points; a road needs at least one")
    return points


def points_text(road: Road) -> str:
    """The road's control points, one ``x y`` line each (round-trips exactly)."""
    return "".join(f"{x!r} {y!r}\n" for x, y in road.points)
