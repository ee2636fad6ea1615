"""The parameter registry, the test road and how values become an episode's setup."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pytest_enps.envelope.parameters import (
    PARAMETERS,
    Target,
    parameter_named,
    parse_assignments,
    parse_range,
)
from pytest_enps.envelope.turn import ENVELOPE_PRESET, setup_of, turn_road
from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import validate
from pytest_enps.roads.curvature import min_window_radius
from pytest_enps.robot.epuck import EPUCK
from pytest_enps.scenarios import NO_PERTURBATIONS, Box, Cylinder


def test_the_registry_holds_the_parameters_of_roads_and_worlds_with_units_and_ranges() -> None:
    assert list(PARAMETERS) == [
        "radius", "angle", "width", "cruise", "reflection", "noise", "obstacle", "obstacle_size",
        "obstacle_offset", "obstacle_at", "wheel_asymmetry", "left_gain", "right_gain",
        "sensor_gain", "sensor_bias", "dead_sensor", "start_offset", "start_heading",
    ]  # fmt: skip
    for p in PARAMETERS.values():
        assert p.unit
        assert p.description
        assert p.label
        assert p.low < p.high
        for value in (p.low, p.high, p.default):  # each a value it takes, printed exactly
            assert p.limits.parse(p.text(value)) == value, p.name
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


def test_values_go_to_the_road_the_binding_and_the_perturbations() -> None:
    setup = setup_of({"radius": 0.2, "width": 0.1, "cruise": 3.0, "reflection": 0.5, "noise": 0.0})
    assert setup.road == turn_road(0.2, 90.0, 0.1)
    assert setup.constants == {"cruiseSpeed": 3.0}
    p = setup.scenario.perturbations
    assert p.changed() == {"border_reflection": 0.5, "noise_scale": 0.0}
    assert {p.target for p in PARAMETERS.values()} == set(Target)
    default = setup_of({})
    assert default.scenario.is_plain  # every default changes nothing: the compiled loop's
    assert default.scenario.perturbations == NO_PERTURBATIONS


def test_faults_become_the_scenarios_perturbations() -> None:
    p = setup_of({
        "wheel_asymmetry": 0.5, "left_gain": 0.8, "sensor_gain": 2.0, "sensor_bias": -100.0,
        "dead_sensor": 3.0, "start_offset": 0.01, "start_heading": 30.0,
    }).scenario.perturbations  # fmt: skip
    assert p.left_gain == pytest.approx(0.8 * 0.75)
    assert p.right_gain == 1.25
    assert (p.sensor_gain, p.sensor_bias) == (2.0, -100.0)
    assert (p.stuck_sensor, p.stuck_value) == ("ps2", 0.0)  # index 3: none, ps0, ps1, ps2
    assert p.start_offset == 0.01
    assert p.start_heading == pytest.approx(math.pi / 6)
    assert setup_of({"wheel_asymmetry": -1.0}).scenario.perturbations.changed() == {
        "left_gain": 1.5, "right_gain": 0.5,
    }  # fmt: skip


def test_an_obstacle_exists_only_above_size_zero_and_takes_its_kind() -> None:
    assert setup_of({"obstacle_offset": 0.05}).scenario.obstacles == ()
    box = setup_of({"obstacle_size": 0.02, "obstacle_offset": -0.03, "obstacle_at": 0.25})
    assert box.scenario.obstacles == (Box(0.25, -0.03, length=0.02, width=0.02),)
    cylinder = setup_of({"obstacle": 1.0, "obstacle_size": 0.02})
    assert cylinder.scenario.obstacles == (Cylinder(0.5, 0.0, radius=0.01),)


def test_a_combination_out_of_the_scenarios_ranges_is_one_line_naming_it() -> None:
    with pytest.raises(
        EnpsInputError,
        match=r"^wheel_asymmetry=0.5, right_gain=1.8: right_gain must be in \[0, 2\], got 2.25$",
    ):
        setup_of({"wheel_asymmetry": 0.5, "right_gain": 1.8})
    setup_of({"wheel_asymmetry": 0.5, "right_gain": 1.6})  # 2.0: at the limit, accepted


def test_categorical_and_zero_or_values_parse_print_and_refuse() -> None:
    kind, size = PARAMETERS["obstacle"], PARAMETERS["obstacle_size"]
    sensor = PARAMETERS["dead_sensor"]
    words = ["obstacle=cylinder", "dead_sensor=ps7", "obstacle_size=0"]
    assert parse_assignments(words, "--set") == {
        "obstacle": 1.0, "dead_sensor": 8.0, "obstacle_size": 0.0,
    }  # fmt: skip
    assert (kind.text(1.0), sensor.text(0.0), size.text(0.02)) == ("cylinder", "none", "0.02")
    assert sensor.grid(0.0, 8.0, 3) == [float(k) for k in range(9)]  # every choice
    assert sensor.json_value(2.0) == "ps1"
    assert parse_range("ps2:ps5", sensor, "--range-x") == (3.0, 6.0)
    for words, message in (
        (["obstacle=sphere"], r"--set: obstacle expected one of box\|cylinder, got 'sphere'"),
        (["obstacle_size=0.001"], r"obstacle_size expected 0 or a decimal number in \[0.002"),
        (["obstacle_size=0.51"], "obstacle_size expected 0 or"),
        (["obstacle_size=-0.01"], "obstacle_size expected 0 or"),
    ):
        with pytest.raises(EnpsInputError, match=message):
            parse_assignments(words, "--set")
    assert parse_assignments(["obstacle_size=0.002", "noise=20"], "--set")["noise"] == 20.0
    with pytest.raises(EnpsInputError, match=r"noise expected a decimal number in \[0, 20\]"):
        parse_assignments(["noise=20.5"], "--set")
