"""Shared checks for road files: every problem becomes a one-line :class:`EnpsRoadError`
naming the file (and, for syntax errors, the line and column)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsFileNotFoundError, EnpsRoadError, Location

__all__ = ["UNITS", "check_points", "check_type", "load_json", "read_text"]

#: ``metres``: coordinates already in the preset's metres; ``ambiegen``: raw AmbieGen /
#: competition units, scaled by the preset's factor.
UNITS = ("metres", "ambiegen")


def read_text(path: Path) -> str:
    """The file's text, or an :class:`EnpsFileNotFoundError` / :class:`EnpsRoadError`."""
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise EnpsFileNotFoundError(str(path)) from None
    except IsADirectoryError:
        raise EnpsFileNotFoundError(str(path), "is a directory") from None
    except PermissionError:
        raise EnpsFileNotFoundError(str(path), "permission denied") from None
    except UnicodeDecodeError as error:
        raise EnpsRoadError(f"{path}: not a UTF-8 text file ({error.reason})") from None


def load_json(path: Path, text: str) -> Any:
    """Parsed JSON, with syntax errors located at their line and column."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as error:
        lines = text.splitlines()
        source = lines[error.lineno - 1] if 0 < error.lineno <= len(lines) else ""
        location = Location(str(path), error.lineno, error.colno, source)
        raise EnpsRoadError(f"invalid JSON: {error.msg}", location) from None


def check_type(path: Path, name: str, value: Any, expected: type | tuple[type, ...]) -> None:
    """Raise unless ``value`` (field ``name``) is an ``expected`` (bools are not numbers)."""
    kinds = expected if isinstance(expected, tuple) else (expected,)
    is_bool_as_number = isinstance(value, bool) and bool not in kinds
    if is_bool_as_number or not isinstance(value, kinds):
        wanted = " or ".join(_json_name(kind) for kind in kinds)
        raise EnpsRoadError(
            f"{path}: field {name!r} must be {wanted}, not {_json_name(type(value))}"
        )


def _json_name(kind: type) -> str:
    names = {bool: "a boolean", int: "an integer", float: "a number", str: "a string"}
    names |= {list: "a list", dict: "an object", type(None): "null"}
    return names.get(kind, kind.__name__)


def check_points(
    path: Path, name: str, value: Any, min_points: int = 1
) -> list[tuple[float, float]]:
    """``value`` as a list of at least ``min_points`` finite (x, y) pairs.

    A one-point road is read (its verdict is the competition's "Not enough road points."); an
    empty one is not a road.

    Competition files sometimes carry ``(x, y, z, width)`` nodes; only x and y are used.
    """
    check_type(path, name, value, list)
    points = []
    for index, item in enumerate(value):
        where = f"{path}: {name}[{index}]"
        if not isinstance(item, list) or not 2 <= len(item) <= 4:
            raise EnpsRoadError(f"{where} must be an [x, y] pair, not {json.dumps(item)}")
        for coordinate in item[:2]:
            if isinstance(coordinate, bool) or not isinstance(coordinate, int | float):
                raise EnpsRoadError(f"{where}: coordinate {json.dumps(coordinate)} is not a number")
            if not math.isfinite(coordinate):
                raise EnpsRoadError(f"{where}: coordinate {coordinate} is not finite")
        points.append((float(item[0]), float(item[1])))
    if len(points) < min_points:
        raise EnpsRoadError(
            f"{path}: {name} has {len(points)} point(s); a road needs at least {min_points}"
        )
    return points
