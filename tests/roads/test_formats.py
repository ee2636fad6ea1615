"""Reading and writing road files, and the one-line errors for malformed ones."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pytest_enps.errors import EnpsFileNotFoundError, EnpsRoadError
from pytest_enps.roads import (
    EPUCK,
    SBST,
    AmbieGenGenome,
    KappaGenome,
    Road,
    read_road,
    validate,
    write_road,
)

GENOME = AmbieGenGenome.from_lists([[0, 30, 0], [2, 0, 50], [0, 25, 0], [1, 0, 30]])


@pytest.fixture
def road() -> Road:
    return GENOME.decode(EPUCK)


def test_points_round_trip_exactly(tmp_path: Path, road: Road) -> None:
    path = write_road(road, tmp_path / "road.txt")
    again = read_road(path)
    assert again == road
    assert again.source == str(path)


def test_project_json_round_trips_with_genome(tmp_path: Path, road: Road) -> None:
    path = write_road(road, tmp_path / "road.json")
    document = json.loads(path.read_text())
    assert document["validity"] == {"valid": True, "reason": None}
    assert set(document["features"]) >= {"length", "MAX_CURV", "DIR_COV"}
    again = read_road(path)
    assert again == road
    assert again.genome == road.genome


def test_project_json_keeps_preset_and_kappa_genome(tmp_path: Path) -> None:
    road = KappaGenome.of([0.0, 0.01, 0.02, 0.01, 0.0]).decode(SBST)
    again = read_road(write_road(road, tmp_path / "road.json"))
    assert again.preset is SBST
    assert again == road
    assert again.genome == road.genome


def test_sbst_json_has_the_competitions_fields(tmp_path: Path) -> None:
    road = GENOME.decode(SBST)
    path = write_road(road, tmp_path / "test.0001.json", fmt="sbst")
    document = json.loads(path.read_text())
    assert list(document) == [
        "is_valid",
        "validation_message",
        "road_points",
        "interpolated_points",
        "id",
    ]
    assert document["interpolated_points"][0] == [100.0, 100.0]
    assert read_road(path, SBST) == road


def test_sbst_json_writes_invalid_roads_as_invalid(tmp_path: Path) -> None:
    road = Road.from_points([(50.0, 50.0), (55.0, 50.0)], SBST)
    path = write_road(road, tmp_path / "t.json", fmt="sbst")
    document = json.loads(path.read_text())
    assert document["is_valid"] is False
    assert document["test_outcome"] == "INVALID"
    assert document["description"] == "The road is not long enough."


def test_sbst_json_with_a_run(tmp_path: Path) -> None:
    road = GENOME.decode(SBST)
    path = write_road(road, tmp_path / "t.json", fmt="sbst", outcome="FAIL", features={"MAX_LP": 1})
    document = json.loads(path.read_text())
    assert document["test_outcome"] == "FAIL"
    assert document["features"] == {"MAX_LP": 1}


def test_reads_the_competition_samples(shared_dir: Path) -> None:
    folder = shared_dir / "reference/roads/sbst"
    road = read_road(folder / "cps-tool-competition__results__test.0001.json", SBST)
    assert len(road.points) == 19
    assert validate(road).valid


def test_units_ambiegen_scales_raw_coordinates(tmp_path: Path) -> None:
    path = tmp_path / "raw.txt"
    path.write_text("100 100\n100 70\n")
    road = read_road(path, units="ambiegen")
    assert road.points[0] == pytest.approx((1.57783, 1.57783))


def test_webots_world_has_road_epuck_gps_and_controller(tmp_path: Path, road: Road) -> None:
    text = write_road(road, tmp_path / "world.wbt", controller="model2").read_text()
    assert text.startswith("#VRML_SIM R2023b utf8")
    assert "Road {" in text
    assert "width 0.19" in text
    assert "splineSubdivision 4" in text
    assert text.count(" 0,\n") == len(road.points) - 1  # one way point per control point
    assert 'controller "model2"' in text
    assert "turretSlot [\n    GPS {" in text
    assert "rightBorderBoundingObject FALSE" in text


@pytest.mark.parametrize(
    ("name", "content", "message"),
    [
        ("bad.json", '{"road_points": [[1, 2], [3, 4]', "bad.json:1:"),
        ("nan.json", '{"road_points": [[1, 2], [NaN, 4]]}', "nan.json:1:27: NaN is not a JSON"),
        ("inf.txt", "1 2\n3 inf\n", "inf.txt:2:3: not a number: 'inf'"),
        ("none.json", '{"road_points": []}', "0 point(s); a road needs at least 1"),
        ("none.txt", "# nothing\n", "no points"),
        ("word.txt", "1 2\n3 x\n", "word.txt:2:3: not a number: 'x'"),
        ("three.txt", "1 2 3\n", "two numbers"),
        ("type.json", '{"road_points": [[1, 2], [3, 4]], "is_valid": "yes"}', "'is_valid' must be"),
        ("pts.json", '{"road_points": "abc"}', "'road_points' must be a list"),
        ("pair.json", '{"road_points": [[1, 2], [3]]}', "road_points[1] must be an [x, y]"),
        ("other.json", '{"roads": []}', "not a road"),
        (
            "ours.json",
            '{"format": "pytest-enps-road", "points": [[0, 0], [1, 1]], "colour": 1}',
            "unknown field 'colour'",
        ),
        (
            "ours2.json",
            '{"format": "pytest-enps-road", "points": [[0, 0], [1, 1]], "width": "w"}',
            "'width'",
        ),
    ],
)
def test_malformed_files_give_one_line_errors(
    tmp_path: Path, name: str, content: str, message: str
) -> None:
    path = tmp_path / name
    path.write_text(content)
    with pytest.raises(EnpsRoadError) as caught:
        read_road(path)
    line = caught.value.one_line
    assert "\n" not in line
    assert message in line
    assert name in line


@pytest.mark.parametrize(("name", "content"), [("one.json", '{"road_points": [[1, 2]]}'),
                                               ("one.txt", "1 2\n")])  # fmt: skip
def test_a_one_point_road_is_read_and_judged(tmp_path: Path, name: str, content: str) -> None:
    path = tmp_path / name
    path.write_text(content)
    road = read_road(path, SBST)
    assert road.points == ((1.0, 2.0),)
    assert validate(road).reason == "Not enough road points."  # as upstream's validator says


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(EnpsFileNotFoundError, match=r"nope\.txt: no such file"):
        read_road(tmp_path / "nope.txt")


def test_unknown_suffix_needs_a_format(tmp_path: Path, road: Road) -> None:
    with pytest.raises(EnpsRoadError, match="suffix"):
        write_road(road, tmp_path / "road.xyz")
    assert write_road(road, tmp_path / "road.xyz", fmt="points").exists()


def test_webots_world_of_an_sbst_road_draws_the_competition_spine(tmp_path: Path) -> None:
    road = GENOME.decode(SBST)
    text = write_road(road, tmp_path / "world.wbt").read_text()
    assert "splineSubdivision 0" in text
    assert text.count(" 0,\n") == len(road.spine_points) - 1
