"""The parameter registry, the test road and how values become an episode's setup."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pytest_enps.envelope.parameters import (
    PARAMETERS,
    Target,
    noisy_robot,
    parameter_named,
    parse_assignments,
    parse_range,
)
from pytest_enps.envelope.turn import ENVELOPE_PRESET, setup_of, turn_road
from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import validate
from pytest_enps.roads.curvature import min_window_radius
from pytest_enps.robot.epuck import EPUCK


def test_the_registry_holds_the_parameters_of_roads_and_worlds_with_units_and_ranges() -> None:
    assert list(PARAMETERS) == ["radius", "angle", "width", "cruise", "reflection", "noise"]
    for p in PARAMETERS.values():
        assert p.unit
        assert p.description
        assert p.label
        assert p.limits.minimum <= p.low < p.high <= p.limits.maximum
        assert p.limits.minimum <= p.default <= p.limits.maximum
    # pushed past the SBST rules: the turn to half the road's width, the road to the body
    # plus 1 cm, the cruise speed to the motors' limit
    assert PARAMETERS["radius"].low < ENVELOPE_PRESET.width / 2 + 0.002
    assert PARAMETERS["width"].low == pytest.approx(EPUCK.body_diameter + 0.01)
    assert PARAMETERS["cruise"].high == PARAMETERS["cruise"].limits.maximum == EPUCK.max_wheel_speed


def test_an_unknown_parameter_is_one_line_with_a_close_spelling() -> None:
    with pytest.raises(
        EnpsInputError, match=r"--x: unknown parameter 'radus' \(did you mean 'radius'\?\)"
    ):
        parameter_named("radus", "--x")
    with pytest.raises(EnpsInputError, match=r"unknown parameter 'zzz'; known: radius, angle") as e:
        parameter_named("zzz")
    assert "did you mean" not in str(e.value)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("0.1", "expected LO:HI"),
        ("0.3:0.1", "LO must be below HI"),
        ("0.2:0.2", "LO must be below HI"),
        ("0.01:0.2", r"radius expected a decimal number in \[0.02, 1\]"),
        ("0.1:1_0", "radius expected"),
        ("0.1:nan", "radius expected"),
    ],
)
def test_a_bad_range_is_one_line(text: str, message: str) -> None:
    with pytest.raises(EnpsInputError, match=message):
        parse_range(text, PARAMETERS["radius"], "--range-x")


def test_ranges_at_the_limits_are_accepted() -> None:
    assert parse_range("0.02:1", PARAMETERS["radius"], "--range-x") == (0.02, 1.0)


def test_assignments_are_known_in_range_and_given_once() -> None:
    assert parse_assignments(["radius=0.1", "cruise=6.28"], "--cell") == {
        "radius": 0.1,
        "cruise": 6.28,
    }
    for words, message in (
        (["radius"], "expected NAME=VALUE"),
        (["radius=0.1", "radius=0.2"], "radius is given twice"),
        (["cruise=6.29"], "cruise expected a decimal number"),
        (["widht=0.1"], "did you mean 'width'"),
    ):
        with pytest.raises(EnpsInputError, match=message):
            parse_assignments(words, "--cell")


@pytest.mark.parametrize(("radius", "angle"), [(0.1, 90.0), (0.3, 45.0), (0.2, -135.0)])
def test_the_test_road_turns_at_its_radius_through_its_angle(radius: float, angle: float) -> None:
    road = turn_road(radius, angle, 0.19)
    assert validate(road).valid
    assert min_window_radius(road.unit_spine_points) == pytest.approx(radius, rel=2e-3)
    heading = np.diff(road.spine_points, axis=0)
    turned = math.degrees(np.unwrap(np.arctan2(heading[:, 1], heading[:, 0]))[-1])
    assert turned == pytest.approx(angle, abs=0.5)
    assert road.length == pytest.approx(0.25 + 0.4 + math.radians(abs(angle)) * radius, rel=0.01)
    assert road.width == 0.19
    assert road.preset is ENVELOPE_PRESET


def test_a_turn_tighter_than_half_the_width_is_invalid_and_one_at_it_is_not() -> None:
    assert not validate(turn_road(0.094, 90.0, 0.19)).valid  # sharper than the SBST rules allow
    assert validate(turn_road(0.096, 90.0, 0.19)).valid  # below the SBST minimum 0.226 m
    assert str(validate(turn_road(0.094, 90.0, 0.19)).reason) == "The road is self-intersecting"


def test_values_go_to_the_road_the_world_and_the_binding() -> None:
    setup = setup_of({"radius": 0.2, "width": 0.1, "cruise": 3.0, "reflection": 0.5, "noise": 0.0})
    assert setup.road == turn_road(0.2, 90.0, 0.1)
    assert setup.constants == {"cruiseSpeed": 3.0}
    assert setup.world_options["border_reflection"] == 0.5
    robot = setup.world_options["robot"]
    assert [row[2] for row in robot.lookup_table] == [0.0] * len(EPUCK.lookup_table)
    assert {p.target for p in PARAMETERS.values()} == set(Target)
    default = setup_of({})
    assert default.world_options["robot"] is EPUCK  # Webots' own noise at the default
    assert default.world_options["border_reflection"] == 0.25


def test_the_noise_scale_multiplies_webots_sigma() -> None:
    doubled = noisy_robot(2.0)
    assert [r[2] for r in doubled.lookup_table] == [2 * r[2] for r in EPUCK.lookup_table]
    assert [r[:2] for r in doubled.lookup_table] == [r[:2] for r in EPUCK.lookup_table]
