"""The ``.wbt`` export: user text (controller name, road source) cannot add a node."""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import pytest

from pytest_enps.cli import main
from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import EPUCK, AmbieGenGenome, Road
from pytest_enps.roads.formats.webots import webots_world

NODES = ["WorldInfo", "Viewpoint", "TexturedBackground", "TexturedBackgroundLight", "Floor",
         "Road", "E-puck"]  # fmt: skip
_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|#[^\n]*|[{}\[\]]|[^\s{}\[\]"#]+')


def top_level(text: str) -> tuple[list[str], list[str]]:
    """The world's top-level node names and every string's value, as a VRML reader sees
    them (strings with their backslash escapes, ``#`` comments to the end of the line)."""
    nodes, strings, depth, previous = [], [], 0, ""
    for token in _TOKEN.findall(text):
        if token.startswith("#"):
            continue
        if token.startswith('"'):
            strings.append(re.sub(r"\\(.)", r"\1", token[1:-1]))
        elif token in "{[":
            if depth == 0 and token == "{":
                nodes.append(previous)
            depth += 1
        elif token in "}]":
            depth -= 1
        previous = token
    assert depth == 0
    return nodes, strings


@pytest.fixture
def road() -> Road:
    return AmbieGenGenome.from_lists([[0, 10, 0], [2, 0, 30]]).decode(EPUCK)


def test_a_plain_world_has_the_expected_nodes(road: Road) -> None:
    nodes, strings = top_level(webots_world(road))
    assert nodes == NODES
    assert "enps_controller" in strings


def test_a_quote_and_backslash_in_the_controller_name_stay_in_its_string(road: Road) -> None:
    name = 'my "controller" \\ } Robot {'
    nodes, strings = top_level(webots_world(road, controller=name))
    assert nodes == NODES
    assert name in strings


@pytest.mark.parametrize("name", ['x"\n}\nRobot {\n  controller "evil', "a\nb", "tab\there",
                                  "nel\x85", "ls\u2028"])  # fmt: skip
def test_a_controller_name_with_a_line_break_is_refused_in_one_line(road: Road, name: str) -> None:
    with pytest.raises(EnpsInputError, match="control character") as caught:
        webots_world(road, controller=name)
    assert "\n" not in str(caught.value)


def test_a_road_source_with_line_breaks_stays_in_the_comment(road: Road) -> None:
    evil = replace(road, source='road.json\nRobot { controller "evil" }\n# ')
    text = webots_world(evil)
    nodes, strings = top_level(text)
    assert nodes == NODES
    assert "evil" not in strings
    assert text.splitlines()[1].startswith("# Written by pytest-enps from road.json Robot {")


def test_road_convert_refuses_a_bad_controller_name_without_writing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], road: Road
) -> None:
    from pytest_enps.roads import write_road

    source = write_road(road, tmp_path / "road.json")
    out = tmp_path / "world.wbt"
    status = main(["road", "convert", str(source), "--to", "wbt", "-o", str(out),
                   "--controller", 'a"\nRobot {'])  # fmt: skip
    assert status == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not out.exists()
