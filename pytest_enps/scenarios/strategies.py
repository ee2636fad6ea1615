"""Hypothesis strategies for scenarios (:func:`pytest_enps.strategies.scenarios` is the public
one: it gives :func:`scenario_strategy` its default roads).

Every scenario drawn is valid by construction, never filtered: obstacles that would block the
road (or cover the start) are dropped, last first, and a perturbation that would put the robot
off the road is bounded by the road it is drawn for.

Shrinking, in the order the draws are made: towards no obstacles (the list is drawn first);
each obstacle towards a box, smaller (sizes in whole millimetres towards 5 mm) and closer to
its border (the gap to the border towards 0 mm, on the left), square to the road, white; then
towards no perturbations (their names are drawn as a list), each towards its default (whole
steps of a fixed quantum from it; a stuck sensor towards ps0 and dead, stuck at 0); then the
road's own shrink (:func:`pytest_enps.strategies.roads`: a short straight).
"""

from __future__ import annotations

import math
from collections.abc import Collection
from dataclasses import replace
from typing import Any

from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from pytest_enps.roads import Road
from pytest_enps.robot.epuck import EPUCK, IR_SENSORS
from pytest_enps.scenarios.obstacles import Box, Cylinder, Placed
from pytest_enps.scenarios.perturbations import PERTURBATION_RANGES, SIMPLEST, Perturbations
from pytest_enps.scenarios.scenario import DEFAULT_MARGIN, Scenario, validate_scenario

__all__ = ["PERTURBATION_NAMES", "obstacle_specs", "scenario_strategy"]

#: What a strategy may perturb: the numeric perturbations and ``stuck_sensor``.
PERTURBATION_NAMES = (
    "noise_scale", "stuck_sensor", "sensor_gain", "sensor_bias", "left_gain", "right_gain",
    "cruise_speed", "start_offset", "start_heading", "border_reflection", "road_width",
)  # fmt: skip
#: Per perturbation: the grid its values are drawn on, in steps from :data:`SIMPLEST`.
_QUANTUM = {
    "noise_scale": 0.1, "sensor_gain": 0.05, "sensor_bias": 10.0, "left_gain": 0.01,
    "right_gain": 0.01, "cruise_speed": 0.05, "start_offset": 0.001, "start_heading": 0.01,
    "border_reflection": 0.01, "road_width": 0.005,
}  # fmt: skip
_MM = 0.001
_SMALLEST, _LARGEST = 5, 60  # mm: obstacle sizes drawn


@st.composite
def obstacle_specs(draw: st.DrawFn) -> dict[str, Any]:
    """One obstacle, relative to a road not drawn yet (see :func:`_place`); it shrinks towards
    a 5 × 5 mm box at the left border, square to the road, white, 30 % along the road."""
    kind = draw(st.sampled_from(("box", "cylinder")))
    length = draw(st.integers(_SMALLEST, _LARGEST))
    width = draw(st.integers(_SMALLEST, _LARGEST)) if kind == "box" else length
    return {
        "kind": kind,
        "length": length * _MM,
        "width": width * _MM,
        "gap": draw(st.integers(0, 100)) * _MM,  # to its border
        "side": draw(st.sampled_from((1, -1))),  # left first
        "at": draw(st.integers(300, 900)) / 1000,
        "angle": math.radians(draw(st.integers(-45, 45))) if kind == "box" else 0.0,
        "reflection": draw(st.sampled_from((1.0, 0.5, 0.25))),
    }


def _place(spec: dict[str, Any], width: float) -> Placed:
    """The obstacle of ``spec`` on a road ``width`` m wide: its across-the-road extent
    ``gap`` m from the border on its side (the centre line when it does not fit)."""
    if spec["kind"] == "cylinder":
        shape: Placed = Cylinder(spec["at"], 0.0, spec["length"] / 2, spec["reflection"])
    else:
        shape = Box(spec["at"], 0.0, spec["length"], spec["width"], spec["angle"],
                    spec["reflection"])  # fmt: skip
    offset = max(0.0, width / 2 - spec["gap"] - shape.across)
    return replace(shape, offset=min(0.5, spec["side"] * offset))


def _value(draw: st.DrawFn, name: str, road: Road) -> tuple[str, Any]:
    low, high = PERTURBATION_RANGES[name]
    centre, quantum = SIMPLEST[name], _QUANTUM[name]
    centre = road.width if centre is None else centre
    lo, hi = (
        math.ceil((low - centre) / quantum - 1e-9),
        math.floor((high - centre) / quantum + 1e-9),
    )
    k = draw(st.integers(lo, hi))
    return name, min(max(round(centre + k * quantum, 9), low), high)


@st.composite
def _scenario(
    draw: st.DrawFn, roads: st.SearchStrategy[Road], max_obstacles: int, names: tuple[str, ...],
    margin: float,
) -> Scenario:  # fmt: skip
    specs = draw(st.lists(obstacle_specs(), max_size=max_obstacles))
    chosen = draw(st.lists(st.sampled_from(names), unique=True, max_size=3)) if names else []
    sensor = (
        draw(st.sampled_from([s.name for s in IR_SENSORS])) if "stuck_sensor" in chosen else None
    )
    stuck = float(draw(st.integers(0, 4095))) if sensor is not None else 0.0
    road = draw(roads)
    values = dict(_value(draw, name, road) for name in chosen if name != "stuck_sensor")
    if sensor is not None:
        values |= {"stuck_sensor": sensor, "stuck_value": stuck}
    width = values.get("road_width", road.width)
    room = max(0.0, width / 2 - EPUCK.body_radius - _MM)  # the start stays on the road
    if "start_offset" in values:
        values["start_offset"] = min(max(values["start_offset"], -room), room)
    perturbed = Perturbations(**values)
    scenario = Scenario(road, (), perturbed)
    if not validate_scenario(scenario, margin).valid:  # the road at the perturbed width
        scenario = Scenario(road, (), perturbed.without("road_width"))
        width = road.width
    placed: list[Placed] = []
    for spec in specs:
        attempt = scenario.with_obstacles([*placed, _place(spec, width)])
        if validate_scenario(attempt, margin).valid:
            placed.append(attempt.obstacles[-1])
    return scenario.with_obstacles(placed)


def scenario_strategy(
    roads: st.SearchStrategy[Road],
    *,
    obstacles: int = 3,
    perturbations: bool | Collection[str] = True,
    margin: float = DEFAULT_MARGIN,
) -> st.SearchStrategy[Scenario]:
    """Valid scenarios on roads from ``roads``, up to ``obstacles`` obstacles and up to three
    perturbations chosen among ``perturbations`` (names of :data:`PERTURBATION_NAMES`; True:
    all, False: none).  Shrinks as the module docstring says: no obstacles, smaller and at the
    border, no perturbations, then the road.  (:func:`pytest_enps.strategies.scenarios` gives
    ``roads`` its default.)"""
    if isinstance(obstacles, bool) or not isinstance(obstacles, int) or obstacles < 0:
        raise InvalidArgument(f"obstacles must be a whole number >= 0, got {obstacles!r}")
    names: tuple[str, ...]
    if isinstance(perturbations, str):  # one name, not its letters
        raise InvalidArgument(f"perturbations must be a list of names, got {perturbations!r}")
    if perturbations is True:
        names = PERTURBATION_NAMES
    elif perturbations is False:
        names = ()
    else:
        names = tuple(perturbations)
        unknown = sorted(set(names) - set(PERTURBATION_NAMES))
        if unknown:
            raise InvalidArgument(
                f"unknown perturbation {unknown[0]!r}; choose among {', '.join(PERTURBATION_NAMES)}"
            )
    return _scenario(roads, obstacles, names, margin)
