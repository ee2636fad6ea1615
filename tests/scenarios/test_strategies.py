"""The scenarios() strategy: valid by construction, and shrink quality as documented."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, find, given, settings
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from pytest_enps.roads import Move, Road
from pytest_enps.scenarios import Box, Perturbations, Scenario, validate_scenario
from pytest_enps.strategies import roads, scenarios

DEFAULT = settings(
    database=None, deadline=None, max_examples=40, suppress_health_check=[HealthCheck.too_slow]
)
SHRINK = settings(database=None, max_examples=300, derandomize=True)
SHORT_ROADS = roads(max_segments=2)


@DEFAULT
@given(scenarios(roads=SHORT_ROADS, obstacles=3))
def test_scenarios_are_valid_by_construction(scenario: Scenario) -> None:
    assert validate_scenario(scenario).valid, validate_scenario(scenario).reason
    assert len(scenario.obstacles) <= 3
    assert len(scenario.perturbations.changed()) <= 4  # three names, a stuck sensor's value


def _is_short_straight(scenario: Scenario) -> bool:
    return [s.move for s in scenario.road.genome.drawn] == [Move.STRAIGHT]  # type: ignore[union-attr]


def test_the_simplest_scenario_is_plain_on_the_roads_simplest(straight: Road) -> None:
    bend = Road.from_points([(0.2, 1.0), (0.6, 1.0), (0.8, 1.3)])
    chosen = st.sampled_from([straight, bend])  # shrinks to its first: the road's own shrink
    scenario = find(scenarios(roads=chosen), lambda s: True, settings=SHRINK)
    assert scenario == Scenario(straight)


def test_an_obstacle_shrinks_to_the_smallest_box_at_the_left_border() -> None:
    scenario = find(scenarios(roads=SHORT_ROADS), lambda s: bool(s.obstacles), settings=SHRINK)
    (box,) = scenario.obstacles
    assert isinstance(box, Box)
    assert (box.length, box.width, box.angle, box.reflection) == (0.005, 0.005, 0.0, 1.0)
    assert box.offset == pytest.approx(scenario.road.width / 2 - 0.0025)  # touching the border
    assert scenario.perturbations == Perturbations()
    assert _is_short_straight(scenario)


def test_a_perturbation_shrinks_alone_to_the_boundary_of_the_condition() -> None:
    some = ["left_gain", "right_gain", "cruise_speed", "start_offset"]
    scenario = find(
        scenarios(roads=SHORT_ROADS, perturbations=some),
        lambda s: s.perturbations.left_gain < 0.9,
        settings=SHRINK,
    )
    assert scenario.perturbations == Perturbations(left_gain=0.89)
    assert not scenario.obstacles
    assert _is_short_straight(scenario)


def test_a_stuck_sensor_shrinks_to_a_dead_ps0() -> None:
    scenario = find(
        scenarios(roads=SHORT_ROADS, obstacles=0, perturbations=["stuck_sensor"]),
        lambda s: s.perturbations.stuck_sensor is not None,
        settings=SHRINK,
    )
    assert scenario.perturbations == Perturbations(stuck_sensor="ps0", stuck_value=0.0)


def test_the_choices_are_honoured() -> None:
    @DEFAULT
    @given(scenarios(roads=SHORT_ROADS, obstacles=0, perturbations=["left_gain", "road_width"]))
    def check(scenario: Scenario) -> None:
        assert not scenario.obstacles
        assert set(scenario.perturbations.changed()) <= {"left_gain", "road_width"}

    check()


@pytest.mark.parametrize(
    "options",
    [
        {"obstacles": -1},
        {"obstacles": True},
        {"perturbations": ["wind"]},
        {"perturbations": "left_gain"},
    ],
)
def test_bad_arguments_are_refused(options: dict[str, object]) -> None:
    with pytest.raises(InvalidArgument):
        scenarios(**options).example()  # type: ignore[arg-type]


def test_from_type_scenario_uses_the_strategy() -> None:
    assert repr(st.from_type(Scenario)).startswith("_scenario(roads=lists(ambiegen_states()")
