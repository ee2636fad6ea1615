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
    assert seen.requests == [page.as_uri(), (tmp_path / "missing.png").as_uri()]
