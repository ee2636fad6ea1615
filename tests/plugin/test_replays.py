"""A failure of a user's own property says what failed, points at the user's code, and prints a
command that reproduces it when pasted (the pytest node id with every option), beside the drive
alone (``enps drive``); the report's cell and page carry the property's message (pytester)."""

from __future__ import annotations

import re
import shlex

import pytest

from pytest_enps.cli import main

pytest_plugins = ["pytester"]

PLAIN = """
from pytest_enps.roads import EPUCK, AmbieGenGenome
from pytest_enps.testing import assert_max_time

STRAIGHT = AmbieGenGenome.from_lists([[0, 30, 0], [0, 1, 0]]).decode(EPUCK)

def test_quick(drive):
    run = drive(STRAIGHT)
    assert_max_time(run, 1.0)

def test_centred(drive):
    run = drive(STRAIGHT)
    assert run.max_lateral < -1.0
"""

GIVEN = """
from hypothesis import given
from pytest_enps.strategies import roads
from pytest_enps.testing import assert_keeps_lane

@given(road=roads(max_segments=3))
def test_keeps_lane(drive, road):
    assert_keeps_lane(drive(road))
"""

SEARCHED = """
from pytest_enps.testing import assert_max_time, search_roads

@search_roads(budget=12, candidates=2, counterexamples=1)
def test_under_a_second(run):
    assert_max_time(run, 1.0)
"""


def _line(result: pytest.RunResult, prefix: str) -> str:
    """The first line starting with ``prefix``, in the failure's message (``E   ...``) or the
    pytest-enps section."""
    lines = (x.removeprefix("E").strip() for x in result.stdout.lines)
    return next(x for x in lines if x.startswith(prefix)).removeprefix(prefix)


def _rerun(project: pytest.Pytester, command: str) -> pytest.RunResult:
    words = shlex.split(command)
    assert words[0] == "pytest"
    return project.runpytest(*words[1:], "-p", "no:randomly")


def _message(result: pytest.RunResult, test: str) -> str:
    """The failure's first line in the short summary (``FAILED id - message``)."""
    line = next(x for x in result.stdout.lines if x.startswith(f"FAILED {test}"))
    return line.partition(" - ")[2]


def test_a_passing_drive_that_breaks_the_property_replays_with_pytest(
    project: pytest.Pytester, capsys: pytest.CaptureFixture[str]
) -> None:
    project.makepyfile(test_plain=PLAIN)
    result = project.runpytest("test_plain.py", "--enps-model", "m2.pep", "--enps-seed", "3",
                               "--enps-oob-tolerance", "0.5")  # fmt: skip
    result.assert_outcomes(failed=2)
    replay = _line(result, "replay: ")
    assert replay == (
        "pytest 'test_plain.py::test_quick[m2]' --enps-model m2.pep --enps-seed 3 "
        "--enps-oob-tolerance 0.5"
    )
    # the traceback ends in the user's code, not in the helpers
    text = result.stdout.str()
    assert "pytest_enps/_plugin" not in text
    result.stdout.fnmatch_lines(["test_plain.py:8: LaneKeepingError", "test_plain.py:12: *"])
    assert max(len(line) for line in result.stdout.lines) < 400  # no kilobyte reprs
    # pasted as printed: the same test fails the same way
    again = _rerun(project, replay)
    again.assert_outcomes(failed=1)
    assert _message(again, "test_plain.py::test_quick[m2]") == _message(
        result, "test_plain.py::test_quick[m2]"
    )
    # the drive alone passes (the property, not the lane, failed), as it says
    drive_alone = _line(result, "drive alone: ")
    assert drive_alone.startswith("enps drive m2.pep --road enps-corpus/test_plain--test_quick--")
    capsys.readouterr()
    assert main(shlex.split(drive_alone)[1:]) == 0
    assert capsys.readouterr().out.strip() == "PASS"


def test_the_report_shows_what_the_property_said(project: pytest.Pytester) -> None:
    project.makepyfile(test_plain=PLAIN)
    result = project.runpytest("test_plain.py", "--enps-model", "m2.pep", "-k", "quick")
    result.assert_outcomes(failed=1)
    index = (project.path / "reports" / "index.html").read_text()
    assert "PASS, property failed: took " in index
    (page,) = (project.path / "reports" / "cases").glob("*.html")
    html = page.read_text()
    assert "PASS, property failed" in html
    assert "defined at test_plain.py:6" in html  # the test's own line
    assert re.search(r"<h2>Failure</h2>\s*<pre>LaneKeepingError: took [\d.]+ s", html)


def test_a_hypothesis_property_replays_its_corpus_road_first(project: pytest.Pytester) -> None:
    project.makepyfile(test_given=GIVEN)
    args = ["test_given.py", "--enps-model", "m1.pep", "--hypothesis-profile", "few"]
    result = project.runpytest(*args)
    result.assert_outcomes(failed=1)
    replay = _line(result, "replay: ")
    assert replay == "pytest 'test_given.py::test_keeps_lane[m1]' --enps-model m1.pep --enps-seed 0"
    assert _line(result, "drive alone: ").startswith("enps drive m1.pep --road enps-corpus/")
    # pasted with only explicit examples: the corpus road alone fails, the same way
    again = _rerun(project, replay + " --hypothesis-profile explicit")
    again.assert_outcomes(failed=1)
    node = "test_given.py::test_keeps_lane[m1]"
    assert _message(again, node) == _message(result, node)
    escaped = "".join(f"[{c}]" if c in "[]*?" else c for c in node)  # literal for fnmatch
    again.stdout.fnmatch_lines([f"{escaped}: failed again: replayed *enps-corpus/test_given--*"])


def test_a_search_counts_the_roads_breaking_the_named_property(
    project: pytest.Pytester, capsys: pytest.CaptureFixture[str]
) -> None:
    project.makepyfile(test_searched=SEARCHED)
    args = ["test_searched.py", "--enps-model", "m2.pep", "--enps-workers", "1"]
    result = project.runpytest(*args)
    result.assert_outcomes(failed=1)
    text = result.stdout.str()
    counts = re.search(r"(\d+) of (\d+) valid roads break test_under_a_second", text)
    assert counts is not None
    assert counts[1] == counts[2]  # no m2 drive is under a second
    # the traceback ends at the property's own line, not in the search
    result.stdout.fnmatch_lines(["test_searched.py:5: LaneKeepingError"])
    assert "pytest_enps/_plugin" not in text
    replay = _line(result, "replay: ")
    assert replay.startswith("pytest 'test_searched.py::test_under_a_second[m2]' --enps-model")
    again = _rerun(project, replay + " --enps-workers 1")
    again.assert_outcomes(failed=1)
    node = "test_searched.py::test_under_a_second[m2]"
    assert _message(again, node) == _message(result, node)
    index = (project.path / "reports" / "index.html").read_text()
    assert "PASS, property failed: took " in index


def test_a_builtin_failure_is_one_line_in_the_short_summary_even_on_ci(
    project: pytest.Pytester, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("CI", "true")  # pytest prints whole crash messages on CI
    result = project.runpytest("m1.pep", "--hypothesis-profile", "few", "-k", "hypothesis")
    result.assert_outcomes(failed=1)
    lines = result.stdout.lines
    start = lines.index(next(x for x in lines if "short test summary info" in x))
    assert lines[start + 1].startswith("FAILED m1.pep::keeps_lane[hypothesis] - the robot left")
    assert "=" in lines[start + 2]  # the summary's last line follows at once
    # the road's file and the replay are printed once in the failure section
    assert sum("replay: enps drive" in x for x in lines) == 1
    command = _line(result, "replay: ")
    capsys.readouterr()
    assert main(shlex.split(command)[1:]) == 1
    assert capsys.readouterr().out.startswith("FAIL: drove off the road")


def test_a_builtin_search_failure_replays_with_enps_drive(
    project: pytest.Pytester, capsys: pytest.CaptureFixture[str]
) -> None:
    result = project.runpytest(
        "m1.pep", "--enps-search-budget", "12", "--enps-workers", "1", "-k", "search"
    )
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*12 valid roads break the lane-keeping property;*"])
    commands = [x.removeprefix("replay: ") for x in result.stdout.lines if x.startswith("replay: ")]
    assert commands
    for command in commands:  # each counterexample, pasted as printed
        capsys.readouterr()
        assert main(shlex.split(command)[1:]) == 1
        assert capsys.readouterr().out.startswith("FAIL: ")
