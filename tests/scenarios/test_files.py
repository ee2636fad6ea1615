"""Scenario files: the project's JSON and the SBST extension round-trip; bad input is one line
naming the file and the value; outputs are written whole or not at all."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import Road, read_road, write_road
from pytest_enps.roads.formats import road_text
from pytest_enps.scenarios import (
    Box,
    Cylinder,
    Perturbations,
    Scenario,
    read_scenario,
    scenario_text,
    write_scenario,
)

FAULTY = Perturbations(left_gain=0.8, stuck_sensor="ps0", cruise_speed=2.0, road_width=0.15)


@pytest.fixture
def scenario(straight: Road) -> Scenario:
    return Scenario(straight, (Box(0.5, 0.04, 0.03, 0.02, 0.2, 0.5), Cylinder(0.7, -0.05)), FAULTY)


@pytest.mark.parametrize("fmt", ["json", "sbst"])
def test_a_scenario_round_trips(scenario: Scenario, tmp_path: Path, fmt: str) -> None:
    path = write_scenario(scenario, tmp_path / "s.json", fmt)
    again = read_scenario(path)
    assert again == scenario
    assert again.source == str(path)


def test_the_sbst_form_is_a_competition_test_with_one_extension_field(
    scenario: Scenario, tmp_path: Path
) -> None:
    path = write_scenario(scenario, tmp_path / "test.0001.json", "sbst")
    document = json.loads(path.read_text())
    assert document["enps_scenario"]["perturbations"] == FAULTY.changed()
    assert [ob["kind"] for ob in document["enps_scenario"]["obstacles"]] == ["box", "cylinder"]
    # other tools read the road alone (at the driven width: the SBST form has no width field)
    assert read_road(path).points == scenario.road.points


def test_a_road_file_is_a_plain_scenario(straight: Road, tmp_path: Path) -> None:
    path = write_road(straight, tmp_path / "road.json")
    assert read_scenario(path) == Scenario(straight)
    points = write_road(straight, tmp_path / "road.txt")
    assert read_scenario(points).is_plain


def test_obstacle_fields_default_and_the_road_may_be_bare_points(tmp_path: Path) -> None:
    path = tmp_path / "s.json"
    path.write_text(
        '{"format": "pytest-enps-scenario", "road": {"points": [[0.2, 1.0], [0.6, 1.0]]},'
        ' "obstacles": [{"at": 0.5, "offset": 0}, {"kind": "cylinder", "at": 0.2, "offset": 0.05}]}'
    )
    scenario = read_scenario(path)
    assert scenario.obstacles == (Box(0.5, 0.0), Cylinder(0.2, 0.05))
    assert scenario.perturbations == Perturbations()


def _document(**changes: object) -> str:
    base: dict[str, object] = {
        "format": "pytest-enps-scenario",
        "road": {"points": [[0.2, 1.0], [0.6, 1.0]]},
        "obstacles": [{"at": 0.5, "offset": 0.0}],
        "perturbations": {},
    }
    return json.dumps({**base, **changes})


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (_document(obstacles=[{"at": 1.5, "offset": 0}]),
         "obstacles[0].at must be in [0, 1], got 1.5"),
        (_document(obstacles=[{"at": 0.5}]), "obstacles[0]: no 'offset' field"),
        (_document(obstacles=[{"kind": "cone", "at": 0.5, "offset": 0}]),
         "obstacles[0].kind must be 'box' or 'cylinder', got 'cone'"),
        (_document(obstacles=[{"at": 0.5, "offset": 0, "radius": 1}]),
         "obstacles[0]: unknown field 'radius' of a box"),
        (_document(obstacles={"at": 0.5}), "obstacles must be a list"),
        (_document(perturbations={"left_gain": -1}),
         "perturbations.left_gain must be in [0, 2], got -1"),
        (_document(perturbations={"wind": 3}), "perturbations: unknown perturbation 'wind'"),
        (_document(perturbations={"stuck_sensor": "ps9"}),
         "perturbations.stuck_sensor must be one of ps0"),
        (_document(version=2), "unsupported scenario version 2"),
        (_document(extra=1), "unknown field 'extra' of a scenario"),
        (_document(road=[1]), "no 'road' object"),
        ('{"road_points": [[0, 0], [1, 0]], "enps_scenario": []}', "enps_scenario"),
    ],
)  # fmt: skip
def test_bad_values_are_one_line_naming_the_file(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(EnpsInputError) as caught:
        read_scenario(path)
    line = caught.value.one_line
    assert line.startswith(f"{path}")
    assert message in line
    assert "\n" not in line


def test_a_syntax_error_is_located(tmp_path: Path) -> None:
    path = tmp_path / "bad.json"
    path.write_text('{"format": "pytest-enps-scenario",\n "road": {"points": [[0, 1]],}}')
    with pytest.raises(EnpsInputError) as caught:
        read_scenario(path)
    assert caught.value.one_line.startswith(f"{path}:2:")


def test_formats_without_room_for_obstacles_refuse_them(scenario: Scenario) -> None:
    with pytest.raises(EnpsInputError, match="cannot carry obstacles"):
        scenario_text(scenario, "points")
    plain = scenario_text(Scenario(scenario.road), "points")
    assert plain == road_text(scenario.road, "points")


def test_the_webots_world_places_the_obstacles_as_solids(scenario: Scenario) -> None:
    text = scenario_text(scenario, "wbt")
    assert text.count("Solid {") == 2
    assert "geometry DEF OBSTACLE_0 Box { size 0.03 0.02 0.05 }" in text
    assert "geometry DEF OBSTACLE_1 Cylinder { height 0.05 radius 0.015 }" in text
    assert "boundingObject USE OBSTACLE_1" in text
    # reflection 0.5 = 0.2 + 0.8 red: red 0.375; the default 1.0: white
    assert "baseColor 0.375 0.375 0.375" in text
    assert "baseColor 1 1 1" in text
    box = scenario.solids()[0]
    assert f"translation {box.x:.9g} {box.y:.9g} 0.025" in text
    assert "width 0.15" in text  # the driven road


def test_a_webots_project_of_a_scenario_holds_its_obstacles(
    scenario: Scenario, tmp_path: Path
) -> None:
    from pytest_enps.sim.bindings import Binding
    from pytest_enps.webots.project import write_project

    model = Path(__file__).parents[2] / "models" / "m2.pep"
    with pytest.raises(EnpsInputError, match="perturbation cruise_speed has no Webots form"):
        write_project(tmp_path / "p", model, scenario, Binding())
    assert not (tmp_path / "p").exists()  # refused before any write
    geometric = scenario.with_perturbations(Perturbations(road_width=0.15))
    world = write_project(tmp_path / "p", model, geometric, Binding())
    assert world.read_text().count("Solid {") == 2
    assert read_scenario(world.parent / "road.json") == geometric
