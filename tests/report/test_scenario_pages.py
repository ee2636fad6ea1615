"""A failing scenario's page and thumbnail: its obstacles drawn to scale and turned as they
stand, its perturbations listed, its files carrying both (a pytester run through the
plugin's ``drive`` fixture)."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from pytest_enps.report.scenario import perturbation_rows, scenario_section
from pytest_enps.roads import Road
from pytest_enps.scenarios import Box, Perturbations, Scenario

pytest_plugins = ["pytester"]

ANGLE = 0.5  # rad: the box turned on the road
SCENARIO = f"""
from pytest_enps.roads import Road
from pytest_enps.scenarios import Box, Cylinder, Perturbations, Scenario
from pytest_enps.testing import assert_reaches_end

def test_boxed(drive):
    road = Road.from_points([(0.2, 1.0), (0.6, 1.0)])
    obstacles = (Box(0.5, 0.02, 0.03, 0.02, angle={ANGLE}), Cylinder(0.8, 0.06, radius=0.01))
    assert_reaches_end(drive(Scenario(road, obstacles, Perturbations(sensor_bias=10.0))))
"""


def _points(d: str) -> np.ndarray:
    """The vertices of an SVG path's ``d`` (M/L/C/z with numbers, as matplotlib and the
    thumbnails write them)."""
    numbers = [float(n) for n in re.findall(r"-?\d+(?:\.\d+)?", d)]
    return np.array(numbers).reshape(-1, 2)


def _group_path(svg: str, gid: str) -> np.ndarray:
    group = svg[svg.index(f'<g id="{gid}">') :]
    return _points(re.search(r'<path d="([^"]+)"', group)[1])  # type: ignore[index]


def _sides(corners: np.ndarray) -> tuple[float, float, float]:
    """A rectangle's two side lengths and the angle of the first side (in the picture's y
    up: the SVG's y is down)."""
    a, b, c = corners[:3]
    first, second = b - a, c - b
    return (float(np.hypot(*first)), float(np.hypot(*second)),
            math.atan2(-first[1], first[0]))  # fmt: skip


def _turned(angle: float) -> float:
    """An undirected side's angle folded into [0, π)."""
    return angle % math.pi


def test_a_failing_scenarios_page_draws_its_obstacles_and_lists_its_perturbations(
    project: pytest.Pytester,
) -> None:
    project.makepyfile(test_scenario=SCENARIO)
    result = project.runpytest("--enps-builtin", "no", "--enps-model", "m2.pep")
    result.assert_outcomes(failed=1)
    out = project.path / "reports"
    (page_path,) = (out / "cases").glob("*.html")
    html = page_path.read_text()
    # the section: both obstacles with their sizes and angle, the one perturbation
    section = html[html.index('<section id="scenario">') :].split("</section>")[0]
    rows = re.findall(r"<tr>(.*?)</tr>", section)
    cells = [re.findall(r"<td[^>]*>(.*?)</td>", row) for row in rows]
    assert ["1", "box", "50.0%", "+20 mm", "30 × 20 mm", "28.6°", "1"] in cells
    assert ["2", "cylinder", "80.0%", "+60 mm", "⌀ 20 mm", "–", "1"] in cells
    assert ["<code>sensor_bias</code>", "10 raw", "added to every IR reading"] in cells
    assert "Dark outlined shapes: the obstacles, to scale" in html
    # the road figure: the box a 3:2 rectangle turned by its angle, the cylinder a circle
    # whose diameter is 2/3 of the box's length, in the figure's own pixels
    svg = (page_path.with_suffix("") / "road.svg").read_text()
    assert svg in html
    length, width, angle = _sides(_group_path(svg, "road-obstacle-0")[:4])
    long, short = max(length, width), min(length, width)
    assert long / short == pytest.approx(1.5, rel=0.02)
    side = angle if length > width else angle + math.pi / 2
    assert _turned(side) == pytest.approx(ANGLE, abs=0.02)
    circle = _group_path(svg, "road-obstacle-1")
    extent = circle.max(axis=0) - circle.min(axis=0)
    assert extent[0] == pytest.approx(extent[1], rel=0.02)
    assert extent[0] / long == pytest.approx(0.02 / 0.03, rel=0.03)
    assert '<g id="zoom-obstacle-0">' in svg  # the failure's zoom shows the box too
    # the files carry the scenario, not the bare road
    folder = page_path.with_suffix("")
    assert json.loads((folder / "road.json").read_text())["format"] == "pytest-enps-scenario"
    assert "enps_scenario" in json.loads((folder / "road.sbst.json").read_text())
    assert (folder / "road.wbt").read_text().count("Solid {") >= 2
    # the index's thumbnail: both outlines, the box again 3:2 and turned
    index = (out / "index.html").read_text()
    outlines = re.findall(r'<path class="obstacle" d="([^"]+)"', index)
    assert len(outlines) == 2
    length, width, angle = _sides(_points(outlines[0]))
    assert max(length, width) / min(length, width) == pytest.approx(1.5, rel=0.1)
    side = angle if length > width else angle + math.pi / 2
    assert _turned(side) == pytest.approx(ANGLE, abs=0.1)


def test_the_scenario_section_lists_only_what_is_not_default() -> None:
    road = Road.from_points([(0.2, 1.0), (0.6, 1.0)])
    assert scenario_section(Scenario(road)) == ""
    dead = Scenario(road, perturbations=Perturbations(stuck_sensor="ps5", start_heading=0.1))
    names = [row[0] for row in perturbation_rows(dead)]
    # a sensor stuck at 0 is dead: its value is shown though it is the default
    assert names == ["<code>stuck_sensor</code>", "<code>start_heading</code>",
                     "<code>stuck_value</code>"]  # fmt: skip
    rows = {row[0]: row[1] for row in perturbation_rows(dead)}
    assert rows["<code>start_heading</code>"] == "0.1 rad (5.7°)"
    assert rows["<code>stuck_value</code>"] == "0 raw"
    section = scenario_section(dead)
    assert "Obstacles" not in section
    assert "Perturbations not at their default" in section
    boxed = scenario_section(Scenario(road, (Box(0.5, -0.02),)))
    assert "-20 mm" in boxed
    assert "Perturbations" not in boxed


def test_the_search_report_names_each_perturbation_with_its_unit() -> None:
    from pytest_enps.report.campaignruns import scenario_summary

    road = Road.from_points([(0.2, 1.0), (0.6, 1.0)])
    faults = Perturbations(start_offset=-0.022, noise_scale=2.5, stuck_sensor="ps2",
                           border_reflection=0.2)  # fmt: skip
    summary = scenario_summary(Scenario(road, (Box(0.5, -0.03, 0.02, 0.02),), faults))
    assert summary.startswith("1 obstacle (box at 50 %, 30 mm right); ")
    assert "start_offset=-0.022 m" in summary
    assert "noise_scale=2.5 × Webots σ" in summary
    assert "stuck_sensor=ps2" in summary
    assert "border_reflection=0.2," in summary + ","  # a factor: no unit, no trailing space
    assert scenario_summary(Scenario.of(road)) == ""
