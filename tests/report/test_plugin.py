"""The plugin's report: written by default when lane-keeping tests ran, by the controller under
xdist, with pytest-html extras and JUnit properties; off with ``--enps-report none``."""

from __future__ import annotations

import json
import re
import shlex
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from pytest_enps.cli import main
from pytest_enps.report import PAPER_COLOURS
from pytest_enps.report.closest import nearest_border
from pytest_enps.roads import read_road
from pytest_enps.search.objectives import run_badness
from pytest_enps.sim import drive
from pytest_enps.sim.shapes import curved_roads

pytest_plugins = ["pytester"]


LANE = """
from pytest_enps.sim.shapes import curved_roads
from pytest_enps.testing import assert_keeps_lane

ROAD = curved_roads(2)[0]  # the conftest's first road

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


def _without_generated_line(text: str) -> list[str]:
    lines = text.splitlines()
    generated = [line for line in lines if line.startswith('<p class="generated">generated ')]
    assert len(generated) == 1
    return [line for line in lines if line not in generated]


def test_xdist_report_matches_the_serial_one_with_junit_and_html_extras(
    project: pytest.Pytester, monkeypatch: pytest.MonkeyPatch
) -> None:
    project.makepyfile(test_lane=LANE)
    models = ["--enps-model", "m1.pep", "--enps-model", "m2.pep", "-p", "no:cacheprovider",
              "--enps-builtin", "no"]  # fmt: skip
    # in this process: runpytest_subprocess adds a --basetemp of its own to each run, and the
    # index shows the command line; in-process runs share one (and the xdist workers are
    # fresh processes all the same)
    args = [*models, "--junitxml", "junit.xml", "--html", "html/report.html"]
    serial = project.runpytest(*args)
    serial.assert_outcomes(passed=3, failed=1)
    index_path = project.path / "reports" / "index.html"
    serial_index = index_path.read_text()
    serial_pages = _pages(project.path / "reports")
    # the same command line (the index shows it), with xdist switched on from outside it
    monkeypatch.setenv("PYTEST_ADDOPTS", "-n 2")
    result = project.runpytest(*args)
    result.assert_outcomes(passed=3, failed=1)
    result.stdout.fnmatch_lines(
        ["created: 2/2 workers", f"pytest-enps: HTML report written to {index_path}"]
    )
    index = index_path.read_text()
    assert _without_generated_line(index) == _without_generated_line(serial_index)
    assert 'id="closest"' not in index  # a failure to show: no closest call
    assert not (project.path / "reports" / "closest-road.json").exists()
    assert _cells(index) == {
        "test_lane.py::test_curve": ["FAIL", "PASS"],
        "test_lane.py::test_starts": ["PASS", "PASS"],
    }
    pages = _pages(project.path / "reports")
    assert list(pages) == [n for n in pages if n.startswith("test_lane.py-test_curve--m1--")]
    assert len(pages) == 1
    assert pages == serial_pages
    (page,) = pages.values()
    # M1's failure with M2 driven on the same road beside it, as in the paper's Figure 1
    assert "run-m1.json" in page
    assert "run-m2.json" in page
    assert "IR" in page
    assert "enps drive m1.pep --road" in page
    (run_file,) = (project.path / "reports" / "cases").glob("*/run-m1.json")
    variables = json.loads(run_file.read_text())["variables"]  # recorded for the report
    assert {"lw", "rw"} <= set(variables)
    (other,) = (project.path / "reports" / "cases").glob("*/run-m2.json")
    assert json.loads(other.read_text())["outcome"] == "PASS"

    cases = {}
    for case in ET.parse(project.path / "junit.xml").getroot().iter("testcase"):
        cases[case.get("name")] = {p.get("name"): p.get("value") for p in case.iter("property")}
    assert cases["test_curve[m1]"]["enps_outcome"] == "FAIL"
    assert cases["test_curve[m2]"]["enps_outcome"] == "PASS"
    assert float(cases["test_curve[m1]"]["enps_progress"]) < 1.0
    road_file = Path(cases["test_curve[m1]"]["enps_road_file"])
    assert (project.path / road_file).is_file()
    assert "enps_road_file" not in cases["test_curve[m2]"]  # a pass writes no road

    html = (project.path / "html" / "report.html").read_text()
    svg_assets = re.findall(r"assets/[^\"' ]+\.svg", html)
    assert svg_assets, "the road plot is not among the failing test's extras"
    assert (project.path / "html" / svg_assets[0]).read_text().lstrip().startswith("<svg")
    assets = list((project.path / "html" / "assets").glob("*"))
    assert any(p.suffix == ".json" for p in assets)
    assert "report page" in html
    assert "../reports/cases/test_lane.py-test_curve--m1--" in html


def test_hypothesis_failure_page_has_the_example_and_the_shrink_history(
    project: pytest.Pytester,
) -> None:
    project.makepyfile(test_any=HYPOTHESIS)
    models = ["--enps-model", "m1.pep", "--enps-model", "m2.pep"]
    result = project.runpytest("--enps-builtin", "no", *models, "--hypothesis-profile", "few")
    result.assert_outcomes(failed=1, passed=1)
    index = (project.path / "reports" / "index.html").read_text()
    assert _cells(index) == {"test_any.py::test_any_road": ["FAIL", "PASS"]}
    (page,) = _pages(project.path / "reports").values()
    assert "Hypothesis example" in page
    assert "test_any_road(" in page
    assert "Shrink history" in page
    assert "Hypothesis shrank" in page


GREEN = """
from pytest_enps.sim.shapes import curved_roads
from pytest_enps.testing import assert_keeps_lane

ROADS = curved_roads(3)

def test_curve(drive):
    assert_keeps_lane(drive(ROADS[0]))

def test_starts(drive):
    for road in (ROADS[2], ROADS[0]):  # M2 passes the first nearer a border: not the last
        assert drive(road).progress > 0.05
"""


def _closest_section(index: str) -> str:
    return index[index.index('<section id="closest">') :].split("</section>")[0]


def test_report_can_be_switched_off_and_is_not_written_without_lane_tests(
    project: pytest.Pytester, models: dict[str, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    project.makepyfile(test_lane=GREEN, test_plain="def test_plain():\n    assert True\n")
    off = project.runpytest(
        "--enps-builtin", "no", "--enps-model", "m2.pep", "--enps-report", "none"
    )
    off.assert_outcomes(passed=3)
    assert not (project.path / "reports").exists()
    assert not (project.path / "none").exists()
    named = project.runpytest(
        "--enps-builtin", "no", "--enps-model", "m2.pep", "--enps-report", "out/none"
    )
    named.assert_outcomes(passed=3)  # only the bare word switches it off, not a folder name
    index = (project.path / "out" / "none" / "index.html").read_text()
    # all green, no search: the closest call is the tests' own passing drive nearest a border,
    # of all the drives of every test (M2 on the third road, in test_starts)
    road = curved_roads(3)[2]
    run = drive(road, models["m2"])
    assert run.passed
    others = [drive(r, models["m2"]).min_clearance for r in curved_roads(2)]
    assert run.min_clearance < min(others)
    section = _closest_section(index)
    assert "The closest call: <code>test_lane.py::test_starts</code> on m2" in section
    assert f"least clearance {1000 * run.min_clearance:.1f} mm" in section
    assert f"badness {run_badness(run):.3f}, " in section
    where = nearest_border(road, run)
    assert where is not None
    assert f"at {where[0]:.0%} of the road (x = {where[1]:.3f} m, y = {where[2]:.3f} m" in section
    assert f'stroke="{PAPER_COLOURS["m2"]}"' in section  # its trajectory, on the thumbnail
    assert 'r="6" fill="none"' in section  # the closest point ringed
    link = re.search(r'<a href="([^"]+)"><code>closest-road.json</code></a>', section)
    assert link is not None
    written = read_road(project.path / "out" / "none" / link[1])
    assert np.allclose(written.points, road.points)
    replay = re.search(r"Replay: <code>([^<]+)</code>", section)
    assert replay is not None
    assert replay[1] == "enps drive m2.pep --road out/none/closest-road.json --seed 0"
    capsys.readouterr()
    assert main(shlex.split(replay[1])[1:]) == 0  # pasted as printed: the same pass
    assert capsys.readouterr().out.startswith("PASS")
    plain = project.runpytest("--enps-builtin", "no", "test_plain.py")
    plain.assert_outcomes(passed=1)
    assert not (project.path / "reports").exists()
    explicit = project.runpytest("--enps-builtin", "no", "test_plain.py", "--enps-report", "out")
    explicit.assert_outcomes(passed=1)
    assert "no lane-keeping test ran" in (project.path / "out" / "index.html").read_text()


SEARCH = """
from pytest_enps.testing import search_roads

@search_roads(budget=12, candidates=1, counterexamples=1)
def test_search(run):
    assert run.sim_time < 12.0, f"took {run.sim_time:.1f} s"
"""


def test_search_tests_add_their_campaign_to_the_index_counting_the_property(
    project: pytest.Pytester,
) -> None:
    # M1 leaves the lane on most roads, early (under 12 s: the property holds), and passes a
    # few slowly: the property's breaks and the lane departures are two different counts
    project.makepyfile(test_search=SEARCH)
    base = project.path / "tmp"
    result = project.runpytest("--enps-builtin", "no", "--enps-model", "m1.pep",
                               "--enps-workers", "1", "--basetemp", str(base))  # fmt: skip
    result.assert_outcomes(failed=1)
    index = (project.path / "reports" / "index.html").read_text()
    label = "nsga2 on m1.pep (test_search.py::test_search, m1)"
    assert label in index
    assert "hypervolume" in index
    assert _cells(index) == {"test_search.py::test_search": ["FAIL"]}
    (page,) = _pages(project.path / "reports").values()
    assert "run-m1.json" in page
    assert re.search(r"<p>\d+ steps?: [a-z]", page)  # the search's minimisation, step by step
    # the message and the report count the same roads: those breaking the property
    said = re.search(r"\): (\d+) of 12 valid roads break test_search \(lane departures apart: "
                     r"(\d+) of the 12 runs did not pass, (\d+) of them breaking it too\)",
                     result.stdout.str())  # fmt: skip
    assert said is not None
    breaking, departed, both = (int(v) for v in said.groups())
    assert 0 < both < breaking < departed  # both kinds, and roads of each kind alone
    folder = next(base.glob("**/search"))
    counts = json.loads((folder / "property.json").read_text())
    assert (len(counts["breaking"]), counts["departed"]) == (breaking, departed)
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["failures"] != breaking  # the campaign's failures hold departures too
    assert (
        f"{label}: {breaking} of 12 valid roads break test_search; lane departures apart: "
        f"{departed} of the 12 runs did not pass, {both} of them breaking it too."
    ) in index
    row = re.search(r"<tr><td>" + re.escape(label) + r"</td>(.*?)</tr>", index)
    assert row is not None
    cells = re.findall(r"<td[^>]*>([^<]*)</td>", row[1])
    assert cells[:3] == ["12", str(breaking), str(len(counts["distinct"]))]
    assert f"Distinct roads breaking test_search of {label} ({len(counts['distinct'])})" in index


ERRORS = """
import pytest

@pytest.fixture
def broken():
    raise OSError("no fixture today")

def test_boom(drive):
    raise RuntimeError("boom")

def test_setup(drive, broken):
    pass
"""


def test_tests_that_fail_before_driving_have_their_cell(project: pytest.Pytester) -> None:
    project.makepyfile(test_errors=ERRORS)
    result = project.runpytest(
        "--enps-builtin",
        "no",
        "--enps-model",
        "m1.pep",
        "--enps-model",
        "m2.pep",
        "--junitxml",
        "junit.xml",
    )
    result.assert_outcomes(failed=2, errors=2)
    junit = {}
    for case in ET.parse(project.path / "junit.xml").getroot().iter("testcase"):
        junit[case.get("name")] = {p.get("name"): p.get("value") for p in case.iter("property")}
    assert junit["test_boom[m1]"] == {"enps_model": "m1", "enps_outcome": "FAIL"}
    assert junit["test_setup[m2]"] == {"enps_model": "m2", "enps_outcome": "ERROR"}
    index = (project.path / "reports" / "index.html").read_text()
    assert _cells(index) == {
        "test_errors.py::test_boom": ["FAIL", "FAIL"],
        "test_errors.py::test_setup": ["ERROR", "ERROR"],
    }
    assert "RuntimeError: boom" in index
    assert "OSError: no fixture today" in index
    assert "Tests × models (2 FAIL, 2 ERROR)" in index


NAMESAKES = """
import pytest

@pytest.mark.parametrize("word", ["m1", "x-m2"])
def test_words(word):
    assert word.startswith("m")

def test_model_file(enps_model):
    assert enps_model.path.endswith(".pep")
"""


def test_cells_are_for_tests_of_the_models_not_for_namesake_parameters(
    project: pytest.Pytester,
) -> None:
    """A test of its own whose parameter id happens to be a model's (``test_words[m1]``) is
    not a lane test: it gets no cell and no JUnit property; a model's test that never
    drives still has its cell."""
    project.makepyfile(test_names=NAMESAKES)
    result = project.runpytest("--enps-builtin", "no",
        "--enps-model", "m1.pep", "--enps-model", "m2.pep", "--enps-report", "out",
        "--junitxml", "junit.xml",
    )  # fmt: skip
    result.assert_outcomes(passed=3, failed=1)
    index = (project.path / "out" / "index.html").read_text()
    assert _cells(index) == {"test_names.py::test_model_file": ["PASS", "PASS"]}
    junit = {}
    for case in ET.parse(project.path / "junit.xml").getroot().iter("testcase"):
        junit[case.get("name")] = {p.get("name"): p.get("value") for p in case.iter("property")}
    assert junit["test_words[m1]"] == junit["test_words[x-m2]"] == {}


@pytest.mark.parametrize("where", ["afile", "afile/sub"])
def test_a_report_folder_that_cannot_be_written_is_a_usage_error(
    project: pytest.Pytester, where: str
) -> None:
    project.makepyfile(test_lane=LANE)
    (project.path / "afile").write_text("a file, not a folder")
    result = project.runpytest(
        "--enps-builtin", "no", "--enps-model", "m2.pep", "--enps-report", where
    )
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    (line,) = [line for line in result.stderr.lines if line.strip()]
    assert line.startswith("ERROR: --enps-report: ")  # checked with the other options
    assert str(project.path / where) in line
    assert "collected" not in result.stdout.str()  # stopped before any test ran


def test_a_report_that_cannot_be_written_at_the_end_is_one_warning_line(
    project: pytest.Pytester,
) -> None:
    project.makepyfile(test_lane=LANE)
    (project.path / "out" / "index.html").mkdir(parents=True)  # the page's name is taken
    result = project.runpytest(
        "--enps-builtin", "no", "--enps-model", "m1.pep", "--enps-report", "out", "-rf"
    )
    result.assert_outcomes(passed=1, failed=1)  # every result is still there
    assert result.ret == pytest.ExitCode.TESTS_FAILED
    result.stdout.fnmatch_lines(["FAILED test_lane.py::test_curve*"])  # the short summary
    problems = [line for line in result.outlines if "could not write the HTML report" in line]
    assert problems == [
        f"pytest-enps: could not write the HTML report: {project.path / 'out' / 'index.html'}"
        ": cannot write (Is a directory)"
    ]
    assert "Traceback" not in result.stdout.str()
    assert "INTERNALERROR" not in result.stdout.str()
