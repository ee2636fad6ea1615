"""The plugin's report: written by default when lane-keeping tests ran, by the controller under
xdist, with pytest-html extras and JUnit properties; off with ``--enps-report none``."""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

pytest_plugins = ["pytester"]


LANE = """
from pytest_enps.sim.shapes import curved_roads
from pytest_enps.testing import assert_keeps_lane

ROAD = curved_roads(1)[0]

def test_curve(drive):
    assert_keeps_lane(drive(ROAD))

def test_starts(drive):
    assert drive(ROAD).progress > 0.05
"""

HYPOTHESIS = """
from hypothesis import given
from pytest_enps.strategies import roads
from pytest_enps.testing import assert_keeps_lane

@given(road=roads(max_segments=3))
def test_any_road(drive, road):
    assert_keeps_lane(drive(road))
"""


def _cells(index: str) -> dict[str, list[str]]:
    """The tests × models table: test → the badges of its row."""
    table = index[index.index("<h2>Tests × models") :].split("</section>")[0]
    rows = re.findall(r"<tr><td><code>([^<]+)</code></td>(.*?)</tr>", table)
    return {name: re.findall(r'class="badge (\w+)"', cells) for name, cells in rows}


def _pages(folder: Path) -> dict[str, str]:
    return {p.name: p.read_text() for p in sorted((folder / "cases").glob("*.html"))}


def test_xdist_report_matches_the_serial_one_with_junit_and_html_extras(
    project: pytest.Pytester,
) -> None:
    project.makepyfile(test_lane=LANE)
    models = ["--enps-model", "m1.pep", "--enps-model", "m2.pep", "-p", "no:cacheprovider"]
    serial = project.runpytest_subprocess(*models, "--enps-report", "serial")
    serial.assert_outcomes(passed=3, failed=1)
    args = [*models, "-n", "2", "--junitxml", "junit.xml", "--html", "html/report.html"]
    result = project.runpytest_subprocess(*args)
    result.assert_outcomes(passed=3, failed=1)
    index_path = project.path / "reports" / "index.html"
    result.stdout.fnmatch_lines([f"pytest-enps: HTML report written to {index_path}"])
    index = index_path.read_text()
    assert _cells(index) == {
        "test_lane.py::test_curve": ["FAIL", "PASS"],
        "test_lane.py::test_starts": ["PASS", "PASS"],
    }
    pages = _pages(project.path / "reports")
    assert list(pages) == [n for n in pages if n.startswith("test_lane.py-test_curve--m1--")]
    assert len(pages) == 1
    assert pages == _pages(project.path / "serial")
    (page,) = pages.values()
    assert "run-m1.json" in page
    assert "IR" in page
    assert "enps drive m1.pep --road" in page
    (run_file,) = (project.path / "reports" / "cases").glob("*/run-m1.json")
    variables = json.loads(run_file.read_text())["variables"]  # recorded for the report
    assert {"lw", "rw"} <= set(variables)

    cases = {}
    for case in ET.parse(project.path / "junit.xml").getroot().iter("testcase"):
        cases[case.get("name")] = {p.get("name"): p.get("value") for p in case.iter("property")}
    assert cases["test_curve[m1]"]["enps_outcome"] == "FAIL"
    assert cases["test_curve[m2]"]["enps_outcome"] == "PASS"
    assert float(cases["test_curve[m1]"]["enps_progress"]) < 1.0
    assert cases["test_curve[m1]"]["enps_road_file"].endswith(".json")

    html = (project.path / "html" / "report.html").read_text()
    assert "image/svg+xml;base64," in html or "assets" in html
    assets = list((project.path / "html" / "assets").glob("*"))
    assert any(p.suffix == ".svg" for p in assets)
    assert any(p.suffix == ".json" for p in assets)
    assert "report page" in html
    assert "../reports/cases/test_lane.py-test_curve--m1--" in html


def test_hypothesis_failure_page_has_the_example_and_the_shrink_history(
    project: pytest.Pytester,
) -> None:
    project.makepyfile(test_any=HYPOTHESIS)
    models = ["--enps-model", "m1.pep", "--enps-model", "m2.pep"]
    result = project.runpytest(*models, "--hypothesis-profile", "few")
    result.assert_outcomes(failed=1, passed=1)
    index = (project.path / "reports" / "index.html").read_text()
    assert _cells(index) == {"test_any.py::test_any_road": ["FAIL", "PASS"]}
    (page,) = _pages(project.path / "reports").values()
    assert "Hypothesis example" in page
    assert "test_any_road(" in page
    assert "Shrink history" in page
    assert "Hypothesis shrank" in page


def test_report_can_be_switched_off_and_is_not_written_without_lane_tests(
    project: pytest.Pytester,
) -> None:
    project.makepyfile(test_lane=LANE, test_plain="def test_plain():\n    assert True\n")
    off = project.runpytest("--enps-model", "m2.pep", "--enps-report", "none")
    off.assert_outcomes(passed=3)
    assert not (project.path / "reports").exists()
    plain = project.runpytest("test_plain.py")
    plain.assert_outcomes(passed=1)
    assert not (project.path / "reports").exists()
    explicit = project.runpytest("test_plain.py", "--enps-report", "out")
    explicit.assert_outcomes(passed=1)
    assert "no lane-keeping test ran" in (project.path / "out" / "index.html").read_text()


SEARCH = """
from pytest_enps.testing import assert_keeps_lane, search_roads

@search_roads(budget=8, candidates=2, counterexamples=1)
def test_search(run):
    assert_keeps_lane(run)
"""


def test_search_tests_add_their_campaign_to_the_index(project: pytest.Pytester) -> None:
    project.makepyfile(test_search=SEARCH)
    result = project.runpytest_subprocess("--enps-model", "m1.pep", "-p", "no:cacheprovider")
    result.assert_outcomes(failed=1)
    index = (project.path / "reports" / "index.html").read_text()
    assert "nsga2 on m1.pep (test_search.py::test_search, m1)" in index
    assert "hypervolume" in index
    assert _cells(index) == {"test_search.py::test_search": ["FAIL"]}
    (page,) = _pages(project.path / "reports").values()
    assert "run-m1.json" in page
    assert re.search(r"<p>\d+ steps: [a-z]", page)  # the search's minimisation, step by step
