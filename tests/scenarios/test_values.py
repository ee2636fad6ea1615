"""The Scenario value, its obstacles and perturbations: ranges at their boundaries, validity."""

from __future__ import annotations

import math
from dataclasses import fields

import pytest

from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import Road
from pytest_enps.scenarios import (
    OBSTACLE_RANGES,
    PERTURBATION_RANGES,
    Box,
    Cylinder,
    Perturbations,
    Scenario,
    validate_scenario,
)

BODY = 0.074


def test_a_plain_road_is_a_scenario_with_nothing_added(straight: Road) -> None:
    scenario = Scenario.of(straight)
    assert scenario.is_plain
    assert scenario.road == straight
    assert Scenario.of(scenario) is scenario
    assert scenario.driven_road is straight
    assert not Scenario(straight, (Box(0.5, 0.0),)).is_plain
    assert not Scenario(straight, perturbations=Perturbations(left_gain=0.9)).is_plain


def test_scenarios_are_immutable_and_hashable_by_value(straight: Road) -> None:
    a = Scenario(straight, [Box(0.5, 0.01)], Perturbations(sensor_bias=3.0))  # type: ignore[arg-type]
    b = Scenario(straight, (Box(0.5, 0.01),), Perturbations(sensor_bias=3.0))
    assert a == b
    assert hash(a) == hash(b)
    assert isinstance(a.obstacles, tuple)
    assert a != b.with_obstacles([Box(0.5, 0.02)])
    with pytest.raises(AttributeError):
        a.road = straight  # type: ignore[misc]


@pytest.mark.parametrize("name", sorted(PERTURBATION_RANGES))
def test_each_perturbation_takes_its_range_and_refuses_past_it(name: str) -> None:
    low, high = PERTURBATION_RANGES[name]
    assert getattr(Perturbations(**{name: low}), name) == low
    assert getattr(Perturbations(**{name: high}), name) == high
    span = high - low
    for bad in (low - 1e-6 * span, high + 1e-6 * span, math.nan, True, "1"):
        with pytest.raises(EnpsInputError, match=name):
            Perturbations(**{name: bad})


def test_every_perturbation_is_off_by_default() -> None:
    assert Perturbations().changed() == {}
    assert Perturbations().faults.is_default
    assert {f.name for f in fields(Perturbations)} >= set(PERTURBATION_RANGES) | {"stuck_sensor"}


def test_a_stuck_sensor_must_be_one_of_the_eight() -> None:
    assert Perturbations(stuck_sensor="ps7").stuck_sensor == "ps7"
    with pytest.raises(EnpsInputError, match="stuck_sensor must be one of ps0"):
        Perturbations(stuck_sensor="ps8")


@pytest.mark.parametrize("name", sorted(OBSTACLE_RANGES))
def test_each_obstacle_field_takes_its_range_and_refuses_past_it(name: str) -> None:
    kind = Cylinder if name == "radius" else Box
    low, high = OBSTACLE_RANGES[name]
    base = {"at": 0.5, "offset": 0.0}
    for good in (low, high):
        assert getattr(kind(**{**base, name: good}), name) == good  # type: ignore[arg-type]
    for bad in (low - 1e-6, high + 1e-6, math.inf):
        with pytest.raises(EnpsInputError, match=name):
            kind(**{**base, name: bad})  # type: ignore[arg-type]


def test_an_obstacle_stands_where_the_road_says(straight: Road) -> None:
    box = Box(0.25, 0.03, length=0.04, width=0.02, angle=0.3).solid(straight)
    assert box.x == pytest.approx(0.3)
    assert box.y == pytest.approx(1.03)
    assert box.angle == pytest.approx(0.3)
    assert box.kind == "box"
    bend = Road.from_points([(0.2, 1.0), (0.6, 1.0), (0.6, 1.4)])
    end = Cylinder(1.0, 0.0, 0.01).solid(bend)
    assert (end.x, end.y) == pytest.approx(bend.spine_points[-1].tolist())
    assert end.length == end.width == pytest.approx(0.02)
    assert end.kind == "cylinder"


def _gap_scenario(straight: Road, gap: float) -> Scenario:
    """A box filling the road from its right border up to ``gap`` m short of the left one."""
    width = straight.width - gap
    return Scenario(straight, (Box(0.5, -straight.width / 2 + width / 2, 0.03, width),))


def test_passable_only_through_a_corridor_of_the_body_plus_the_margin(straight: Road) -> None:
    corridor = BODY + 0.01
    assert validate_scenario(_gap_scenario(straight, corridor + 0.001)).valid
    blocked = validate_scenario(_gap_scenario(straight, corridor - 0.001))
    assert not blocked.valid
    assert blocked.reason == "The obstacles block the road: no corridor 0.084 m wide"
    wide_margin = validate_scenario(_gap_scenario(straight, corridor + 0.001), margin=0.012)
    assert not wide_margin.valid


def test_the_start_must_be_on_the_road_and_clear(straight: Road) -> None:
    on_start = Scenario(straight, (Cylinder(0.05, 0.0, 0.01),))
    assert validate_scenario(on_start).reason == "An obstacle overlaps the robot's start"
    narrow = Perturbations(road_width=0.08, start_offset=0.004)
    assert validate_scenario(Scenario(straight, perturbations=narrow)).reason == (
        "The robot starts off the road"
    )
    assert validate_scenario(
        Scenario(straight, perturbations=Perturbations(road_width=0.08, start_offset=0.002))
    ).valid


def test_an_invalid_road_is_invalid_as_a_scenario() -> None:
    short = Road.from_points([(0.2, 1.0), (0.3, 1.0)])
    assert validate_scenario(Scenario(short)).reason == "The road is not long enough."


def test_the_perturbed_width_is_the_driven_road(straight: Road) -> None:
    scenario = Scenario(straight, perturbations=Perturbations(road_width=0.12))
    assert scenario.driven_road.width == 0.12
    assert scenario.road.width == straight.width
    assert scenario.driven_road.points == straight.points
