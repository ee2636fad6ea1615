"""Shared checks for road files: every problem becomes a one-line :class:`EnpsRoadError`
naming the file (and, for syntax errors, the line and column).

Coordinates are finite and at most :data:`MAX_COORDINATE` in size (a road beyond it is no road
any preset can drive, and a spline through 1e300 asks NumPy for more points than exist); a
road is at least :data:`MIN_ROAD_WIDTH` wide, the E-puck's body.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsInputError, EnpsRoadError
from pytest_enps.files import read_input_text
from pytest_enps.jsonfiles import parse_json_text
from pytest_enps.roads.formats.webots import EPUCK_RADIUS

__all__ = [
    "MAX_COORDINATE",
    "MIN_ROAD_WIDTH",
    "UNITS",
    "check_points",
    "check_type",
    "check_width",
    "load_json",
    "read_text",
]

#: ``metres``: coordinates already in the preset's metres; ``ambiegen``: raw AmbieGen /
#: competition units, scaled by the preset's factor.
UNITS = ("metres", "ambiegen")
#: Largest coordinate (in the file's units) read: 1,000 km, far beyond any preset's map.
MAX_COORDINATE = 1e6
#: Narrowest road (m): the E-puck's body (2 x 0.037 m, robot/epuck.py) must fit between the
#: borders.  Roads sit below the robot in the layering, hence the Webots export's own radius.
MIN_ROAD_WIDTH = 2 * EPUCK_RADIUS


def read_text(path: Path) -> str:
    """The file's text (a regular UTF-8 file under the size cap), or one error line."""
    try:
        return read_input_text(path).removeprefix("\ufeff")  # a BOM is no part of the text
    except EnpsInputError as error:
        raise EnpsRoadError(error.one_line) from None


def load_json(path: Path, text: str) -> Any:
    """Parsed JSON, through the package's one JSON reader (errors located, as roads')."""
    return parse_json_text(text, str(path), error=EnpsRoadError)


def check_width(path: Path, width: float) -> float:
    """``width`` (m), if the robot fits on such a road and the number is sane."""
    if not math.isfinite(width) or width < MIN_ROAD_WIDTH:
        raise EnpsRoadError(
            f"{path}: road width {width:g} m is narrower than the E-puck's body: a road is at "
            f"least {MIN_ROAD_WIDTH:g} m wide"
        )
    if width > MAX_COORDINATE:
        raise EnpsRoadError(f"{path}: road width {width:g} m is beyond {MAX_COORDINATE:g} m")
    return width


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
            raise EnpsRoadError(f"{where} must be an [x, y] pair, not {_shown(item)}")
        for coordinate in item[:2]:
            if isinstance(coordinate, bool) or not isinstance(coordinate, int | float):
                raise EnpsRoadError(f"{where}: coordinate {_shown(coordinate)} is not a number")
            if not abs(coordinate) <= MAX_COORDINATE:
                raise EnpsRoadError(
                    f"{where}: coordinate {coordinate:g} is beyond {MAX_COORDINATE:g} in size"
                )
        points.append((float(item[0]), float(item[1])))
    if len(points) < min_points:
        raise EnpsRoadError(
            f"{path}: {name} has {len(points)} point(s); a road needs at least {min_points}"
        )
    return points


def _shown(value: Any) -> str:
    """``value`` as JSON, cut short: a message stays one readable line."""
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."
