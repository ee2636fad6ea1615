"""The experiment report opened in headless Chromium: the road plot is drawn and the page
fetches nothing but itself."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from pytest_enps.report import PAPER_COLOURS, ROAD_GREY, write_experiment_report
from pytest_enps.roads import Road
from pytest_enps.sim import Run
from tests.report.browser import CHROMIUM, count_colour, visit

# CI installs chromium and sets ENPS_REQUIRE_CHROMIUM: there, a missing browser is a failure
if CHROMIUM is None and os.environ.get("ENPS_REQUIRE_CHROMIUM"):
    pytest.fail("ENPS_REQUIRE_CHROMIUM is set but chromium is not on PATH", pytrace=False)
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed")
pytest_plugins = ["pytester"]


def test_index_shows_road_and_trajectories_and_loads_nothing_else(
    tmp_path: Path, roads: list[tuple[str, Road]], runs: dict[str, list[Run]],
    models: dict[str, Path],
) -> None:  # fmt: skip
    index = write_experiment_report(tmp_path / "report", roads=roads, runs=runs, models=models,
                                    meta={"seed": 0})  # fmt: skip
    seen = visit(index, tmp_path)
    assert seen.requests == [index.resolve().as_uri()]
    assert seen.errors == []
    grey = count_colour(seen.pixels, ROAD_GREY)
    red = count_colour(seen.pixels, PAPER_COLOURS["m1"])
    green = count_colour(seen.pixels, PAPER_COLOURS["m2"])
    assert grey > 5000, "the road surface is not drawn"
    assert red > 50, "M1's trajectory is not drawn"
    assert green > 50, "M2's trajectory is not drawn"


def test_the_check_sees_a_page_that_fetches_a_missing_file(tmp_path: Path) -> None:
    page = tmp_path / "page.html"
    page.write_text('<!DOCTYPE html><html><body><img src="missing.png"></body></html>')
    seen = visit(page, tmp_path, size=(200, 200))
    missing = (tmp_path / "missing.png").as_uri()
    assert seen.requests == [page.as_uri(), missing]
    assert seen.errors == [missing]


def test_the_plugin_report_and_its_failure_page_load_and_show_both_models(
    tmp_path: Path, roads: list[tuple[str, Road]], runs: dict[str, list[Run]],
    models: dict[str, Path],
) -> None:  # fmt: skip
    from pytest_enps.report import Case, TestResult, write_test_report

    _, road = roads[0]
    both = {"m1": runs["m1"][0], "m2": runs["m2"][0]}
    assert both["m1"].outcome == "FAIL"  # the failure page's subject
    case = Case(slug="test_curve--m1", title="test_curve on m1", road=road, runs=both,
                replay=["enps drive m1.pep --road road.json"])  # fmt: skip
    results = [TestResult("test_curve", "m1", "FAIL", "drove off", case),
               TestResult("test_curve", "m2", "PASS")]  # fmt: skip
    index = write_test_report(tmp_path / "report", results, models=models, meta={"seed": 0})
    seen = visit(index, tmp_path / "index")
    assert seen.requests == [index.resolve().as_uri()]
    assert seen.errors == []
    page = tmp_path / "report" / "cases" / "test_curve--m1.html"
    seen = visit(page, tmp_path / "page")
    assert seen.requests == [page.resolve().as_uri()]  # plots inline, files only linked
    assert seen.errors == []
    assert count_colour(seen.pixels, ROAD_GREY) > 5000, "the road surface is not drawn"
    assert count_colour(seen.pixels, PAPER_COLOURS["m1"]) > 50, "M1's trajectory is missing"
    assert count_colour(seen.pixels, PAPER_COLOURS["m2"]) > 50, "M2's trajectory is missing"


PLUGIN_LANE = """
from pytest_enps.sim.shapes import curved_roads
from pytest_enps.testing import assert_keeps_lane

def test_curve(drive):
    assert_keeps_lane(drive(curved_roads(1)[0]))
"""


def test_a_two_model_plugin_report_draws_m1_red_and_m2_green_with_thumbnails(
    project: pytest.Pytester, tmp_path: Path
) -> None:
    """Through the plugin itself (the path that once coloured M1 blue and M2 orange): the
    failure page and the index's thumbnail show the paper's colours, and the thumbnail
    links to the page."""
    project.makepyfile(test_lane=PLUGIN_LANE)
    result = project.runpytest(
        "--enps-builtin", "no", "--enps-model", "m1.pep", "--enps-model", "m2.pep"
    )
    result.assert_outcomes(passed=1, failed=1)
    index = project.path / "reports" / "index.html"
    (page,) = sorted((project.path / "reports" / "cases").glob("*.html"))
    text = index.read_text()
    assert f'<a href="cases/{page.name}"><div class="cell"><div class="thumb"><svg' in text
    seen = visit(page, tmp_path / "page")
    assert seen.errors == []
    for label in ("m1", "m2"):
        assert count_colour(seen.pixels, PAPER_COLOURS[label]) > 50, f"{label} not in its colour"
    for other in ("#1f5fd1", "#ff8c00"):  # the palette's first two: the old, wrong colours
        assert count_colour(seen.pixels, other) < 20
    seen = visit(index, tmp_path / "index")
    assert seen.requests == [index.resolve().as_uri()]
    assert count_colour(seen.pixels, ROAD_GREY) > 2000, "the thumbnail's road is not drawn"
    assert count_colour(seen.pixels, PAPER_COLOURS["m1"]) > 30, "M1 missing from the thumbnail"
    assert count_colour(seen.pixels, PAPER_COLOURS["m2"]) > 30, "M2 missing from the thumbnail"
