"""Road files that are not what they claim: each is one located line, at the boundary."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from pytest_enps.errors import EnpsRoadError
from pytest_enps.roads import EPUCK, AmbieGenGenome, KappaGenome, read_road, write_road
from pytest_enps.roads.formats._checks import MAX_COORDINATE, MIN_ROAD_WIDTH
from pytest_enps.roads.formats.project import GENOME_TOLERANCE
from pytest_enps.robot.epuck import EPUCK as ROBOT

GENOME = AmbieGenGenome.from_lists([[0, 30, 0], [2, 0, 50], [0, 25, 0], [1, 0, 30]])


@pytest.fixture(scope="module")
def document(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    path = write_road(GENOME.decode(EPUCK), tmp_path_factory.mktemp("road") / "road.json")
    result: dict[str, Any] = json.loads(path.read_text())
    return result


def _read(tmp_path: Path, document: dict[str, Any] | str, name: str = "road.json") -> Any:
    path = tmp_path / name
    path.write_text(document if isinstance(document, str) else json.dumps(document))
    return read_road(path)


def _refusal(tmp_path: Path, document: dict[str, Any] | str, name: str = "road.json") -> str:
    with pytest.raises(EnpsRoadError) as caught:
        _read(tmp_path, document, name)
    line = caught.value.one_line
    assert "\n" not in line
    assert name in line
    assert len(line) < 300
    return line


def test_the_minimum_width_is_the_robots_body(tmp_path: Path, document: dict[str, Any]) -> None:
    assert MIN_ROAD_WIDTH == ROBOT.body_diameter == 0.074
    assert _read(tmp_path, {**document, "width": MIN_ROAD_WIDTH}).width == MIN_ROAD_WIDTH
    narrower = {**document, "width": MIN_ROAD_WIDTH * (1 - 1e-9)}
    assert "narrower than the E-puck's body: a road is at least 0.074 m" in _refusal(
        tmp_path, narrower
    )
    assert "narrower" in _refusal(tmp_path, {**document, "width": 1e-9})
    assert "beyond 1e+06 m" in _refusal(tmp_path, {**document, "width": 1e307})


def test_a_genome_must_give_the_points(tmp_path: Path, document: dict[str, Any]) -> None:
    points = [list(p) for p in document["points"]]
    points[3][0] += GENOME_TOLERANCE / 2  # float noise: still the same road
    assert _read(tmp_path, {**document, "points": points}).genome == GENOME
    points[3][0] += GENOME_TOLERANCE  # past the tolerance: the two disagree
    line = _refusal(tmp_path, {**document, "points": points})
    assert "the genome puts point 3 1.5e-06 m from the file's" in line
    assert "the genome gives" in _refusal(tmp_path, {**document, "points": points[:-1]})
    # without the genome the same points are a road
    assert _read(tmp_path, {**document, "points": points, "genome": None}).genome is None


@pytest.mark.parametrize(
    ("genome", "message"),
    [
        ({"type": "kappa", "kappas": [0.0, 0.1], "step": "NaN"}, "genome.step must hold numbers"),
        ({"type": "kappa", "kappas": [0.0, 0.1], "step": 0}, "genome.step must be positive"),
        ({"type": "kappa", "kappas": [0.0, True]}, "genome.kappas must hold numbers"),
        ({"type": "kappa", "kappas": [0.0, 1e300]}, "is beyond 1e+06"),
        ({"type": "kappa", "kappas": [0.0], "colour": 1}, "unknown field 'colour'"),
        ({"type": "ambiegen", "states": [[0, "30", 0]]}, "genome.states[0] must hold numbers"),
        ({"type": "ambiegen", "states": [[0, 30]]}, "genome.states[0] must be [0|1|2"),
        ({"type": "ambiegen", "states": "abc"}, "genome.states must be a list"),
        ({"type": "spline"}, "unknown genome type 'spline'"),
    ],
)
def test_genome_numbers_are_checked(
    tmp_path: Path, document: dict[str, Any], genome: dict[str, Any], message: str
) -> None:
    assert message in _refusal(tmp_path, {**document, "genome": genome})


def test_a_consistent_kappa_genome_reads_back(tmp_path: Path) -> None:
    road = KappaGenome.of([0.0, 0.01, 0.02], step=10.0).decode(EPUCK)
    assert read_road(write_road(road, tmp_path / "k.json")).genome == road.genome


def test_json_hostility_is_located(tmp_path: Path, document: dict[str, Any]) -> None:
    text = json.dumps(document)
    assert "nests more than 100" in _refusal(tmp_path, "[" * 10_000)
    assert "appears twice" in _refusal(tmp_path, text[:-1] + ', "width": 0.3}')
    assert "integer of 321 digits" in _refusal(
        tmp_path, text.replace('"width": 0.19', '"width": 1' + "0" * 320)
    )
    assert "integer of 5,001 digits" in _refusal(
        tmp_path, text.replace('"width": 0.19', '"width": 1' + "0" * 5000)
    )


def test_coordinates_are_bounded(tmp_path: Path) -> None:
    at_limit = {"road_points": [[0, 0], [MAX_COORDINATE, 0]]}
    assert len(_read(tmp_path, at_limit).points) == 2  # read (and then INVALID: off the map)
    beyond = {"road_points": [[0, 0], [1e300, 1e300]]}
    assert "coordinate 1e+300 is beyond 1e+06 in size" in _refusal(tmp_path, beyond)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("1 2\n3 1_0\n", "2:3: not a number: '1_0'"),
        ("1 2\n3 \u0663\n", "2:3: not a number: '\u0663'"),
        ("1 2\n3 \uff14\n", "not a number"),
        ("1 2\n3 nan\n", "not a number: 'nan'"),
        ("1 2\n3 1e999\n", "beyond the float range"),
        ("1 2\n3 2e6\n", "coordinate 2e6 is beyond 1e+06 in size"),
    ],
)
def test_point_files_take_plain_decimal_numbers_only(
    tmp_path: Path, text: str, message: str
) -> None:
    assert message in _refusal(tmp_path, text, "road.txt")


def test_point_files_with_bom_crlf_and_exponents_read(tmp_path: Path) -> None:
    road = _read(tmp_path, "\ufeff1.5 2\r\n3e-1 +4.\r\n.5, -1E1\r\n", "road.txt")
    assert road.points == ((1.5, 2.0), (0.3, 4.0), (0.5, -10.0))
