"""An independent model of AmbieGen's road decoder (``ambiegen/utils/car_road.py::Map``), used as
a test oracle on genomes AmbieGen itself never decoded for us.

Written from ``shared/docs/sbst.md`` §1.3 in the decoder's own terms: it moves the two *ends* of
a 10-unit vector (not a midpoint and a heading, as :mod:`pytest_enps.roads.ambiegen` does).  A
straight translates both ends along the direction of travel; a turn rotates both ends about a
pivot 15 units beyond the end on the turn's side; each executed move records the midpoint.  A
move runs while both ends are in range (``4 < x < 196``, ``4 <= y < 196``), so the move that
leaves the map runs and is the last; the road is every recorded midpoint but the last
(``road_points_list[:-1]``).  Checked first against 300 genomes AmbieGen decoded itself.
"""

from __future__ import annotations

import math

__all__ = ["decode"]

Vector = tuple[float, float]

MAP_SIZE = 200.0
HALF_VECTOR = 5.0
TURN_RADIUS = 15.0
MARGIN = 4.0


def _rotate(point: Vector, pivot: Vector, degrees: float) -> Vector:
    """``point`` rotated anticlockwise by ``degrees`` about ``pivot``."""
    angle = math.radians(degrees)
    dx, dy = point[0] - pivot[0], point[1] - pivot[1]
    return (
        pivot[0] + dx * math.cos(angle) - dy * math.sin(angle),
        pivot[1] + dx * math.sin(angle) + dy * math.cos(angle),
    )


def _in_range(end: Vector) -> bool:
    x, y = end
    return MARGIN < x < MAP_SIZE - MARGIN and MARGIN <= y < MAP_SIZE - MARGIN


def decode(genes: list[list[float]]) -> tuple[list[Vector], list[list[float]]]:
    """AmbieGen's road points for ``genes`` (``[type, length, angle]``; 0 straight, 1 right,
    2 left) and the genes it executed."""
    centre = (MAP_SIZE / 2, MAP_SIZE / 2)
    # The vector lies across the map centre; the road sets off towards -y, except when it starts
    # with a left turn, which AmbieGen draws setting off towards +y.
    travel = (0.0, 1.0) if genes and int(genes[0][0]) == 2 else (0.0, -1.0)
    left_of_travel = (-travel[1], travel[0])
    left_end = (
        centre[0] + HALF_VECTOR * left_of_travel[0],
        centre[1] + HALF_VECTOR * left_of_travel[1],
    )
    right_end = (
        centre[0] - HALF_VECTOR * left_of_travel[0],
        centre[1] - HALF_VECTOR * left_of_travel[1],
    )
    midpoints = [centre]
    executed: list[list[float]] = []
    for gene in genes:
        if not (_in_range(left_end) and _in_range(right_end)):
            break
        kind, length, angle = int(gene[0]), float(gene[1]), float(gene[2])
        if kind == 0:
            step = (travel[0] * length, travel[1] * length)
            left_end = (left_end[0] + step[0], left_end[1] + step[1])
            right_end = (right_end[0] + step[0], right_end[1] + step[1])
        else:
            near, far = (left_end, right_end) if kind == 2 else (right_end, left_end)
            across = (
                (near[0] - far[0]) / (2 * HALF_VECTOR),
                (near[1] - far[1]) / (2 * HALF_VECTOR),
            )
            pivot = (near[0] + TURN_RADIUS * across[0], near[1] + TURN_RADIUS * across[1])
            turn = angle if kind == 2 else -angle
            left_end, right_end = _rotate(left_end, pivot, turn), _rotate(right_end, pivot, turn)
            travel = _rotate(travel, (0.0, 0.0), turn)
        midpoints.append(((left_end[0] + right_end[0]) / 2, (left_end[1] + right_end[1]) / 2))
        executed.append([kind, length, angle])
    return midpoints[:-1], executed
