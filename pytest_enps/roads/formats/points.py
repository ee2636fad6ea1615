"""Point text files: one ``x y`` pair per line, the format of the paper's road files.

Blank lines and ``#`` comments are skipped; commas may separate the two numbers.
"""

from __future__ import annotations

import math
from pathlib import Path

from pytest_enps.errors import EnpsRoadError, Location
from pytest_enps.roads.formats._checks import read_text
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
            try:
                value = float(field)
            except ValueError:
                location = Location(str(path), number, column, line)
                raise EnpsRoadError(f"not a number: {field!r}", location) from None
            if not math.isfinite(value):
                location = Location(str(path), number, column, line)
                raise EnpsRoadError(f"coordinate {field} is not finite", location)
            pair.append(value)
        points.append((pair[0], pair[1]))
    if not points:  # one point is a road (judged "Not enough road points."), none is not
        raise EnpsRoadError(f"{path}: no points; a road needs at least one")
    return points


def points_text(road: Road) -> str:
    """The road's control points, one ``x y`` line each (round-trips exactly)."""
    return "".join(f"{x!r} {y!r}\n" for x, y in road.points)
