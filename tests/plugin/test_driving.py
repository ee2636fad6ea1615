"""Driving through the plugin: the built-in suite of a .pep file, user properties with the
``drive`` fixture, minimal counterexamples, the corpus and xdist (all through pytester)."""

from __future__ import annotations

import shlex

import pytest

from pytest_enps.cli import main

pytest_plugins = ["pytester"]


PROPERTY = """
from hypothesis import given
from pytest_enps.strategies import roads
from pytest_enps.testing import assert_keeps_lane

@given(road=roads(max_segments=3))
def test_keeps_lane(drive, road):
    assert_keeps_lane(drive(road))

def test_straight_clearance(drive):
    from pytest_enps.roads import EPUCK, AmbieGenGenome
    from pytest_enps.testing import assert_min_clearance
    run = drive(AmbieGenGenome.from_lists([[0, 30, 0]]).decode(EPUCK))
    assert run.passed and run.max_lateral < 0.05     # a property on Run fields
    assert_min_clearance(run, 0.001)
"""


def _replay(result: pytest.RunResult) -> list[str]:
    line = next(x for x in result.stdout.lines if x.startswith("replay: enps drive"))
    return shlex.split(line.removeprefix("replay: "))[1:]


def test_model_file_m1_fails_with_a_minimal_road_that_replays(
    project: pytest.Pytester, capsys: pytest.CaptureFixture[str]
) -> None:
    result = project.runpytest("m1.pep", "--hypothesis-profile", "few", "-k", "hypothesis")
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(
        [
            "*keeps_lane[[]hypothesis[]]*",
            "the robot left the lane*",
            "FAIL: drove off the road at *",
            "minimal failing road -> *enps-corpus/keeps_lane--m1--*.json",
        ]
    )
    (road_file,) = (project.path / "enps-corpus").glob("keeps_lane--m1--*.json")
    capsys.readouterr()
    assert main(_replay(result)) == 1  # the replay reproduces the failure exactly
    assert capsys.readouterr().out.startswith("FAIL: drove off the road")
    # Next run: the corpus road is replayed first, as its own test, before any generation.
    again = project.runpytest("m1.pep", "--hypothesis-profile", "few", "-k", "not search")
    again.assert_outcomes(failed=2)
    again.stdout.fnmatch_lines([f"FAILED m1.pep::corpus[[]{road_file.stem}[]]*"])


def test_model_file_m2_keeps_the_lane_in_every_part_of_the_suite(project: pytest.Pytester) -> None:
    result = project.runpytest(
        "m2.pep", "--hypothesis-profile", "few", "--enps-search-budget", "20",
        "--enps-workers", "1", "-v",
    )  # fmt: skip
    result.assert_outcomes(passed=2)
    result.stdout.fnmatch_lines(["*m2.pep::keeps_lane[[]hypothesis[]] PASSED*",
                                 "*m2.pep::keeps_lane[[]search[]] PASSED*"])  # fmt: skip


def test_user_property_minimal_counterexample_and_corpus_replay(project: pytest.Pytester) -> None:
    project.makepyfile(test_props=PROPERTY)
    args = ["--enps-model", "m1.pep", "--enps-model", "m2.pep", "-p", "no:randomly"]
    result = project.runpytest(*args, "--hypothesis-profile", "few")
    result.assert_outcomes(passed=3, failed=1)
    result.stdout.fnmatch_lines(
        [
            "*test_keeps_lane[[]m1[]]*",
            "*replay: enps drive *m1.pep --road *enps-corpus/test_keeps_lane--m1--*.json --seed 0",
            "*minimal failing road written to *test_keeps_lane--m1--*.json",
        ]
    )
    corpus = sorted((project.path / "enps-corpus").glob("*.json"))
    assert [p.name.split("--")[:2] for p in corpus] == [["test_keeps_lane", "m1"]]
    # With only the explicit phase, only corpus roads run: m1 fails again, m2 passes them.
    replayed = project.runpytest(*args, "--hypothesis-profile", "explicit")
    replayed.assert_outcomes(passed=3, failed=1)


def test_seed_and_tolerance_options_reach_the_replay_command(project: pytest.Pytester) -> None:
    project.makepyfile(test_props=PROPERTY)
    result = project.runpytest(
        "--enps-model", "m1.pep", "--enps-seed", "7", "--enps-oob-tolerance", "0.01",
        "--hypothesis-profile", "few", "-k", "keeps_lane", "-rs",
    )  # fmt: skip
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*replay: enps drive *--seed 7 --oob-tolerance 0.01*"])


def test_xdist_gives_the_serial_results_and_writes_the_corpus_once(
    project: pytest.Pytester,
) -> None:
    project.makepyfile(test_props=PROPERTY)
    args = ["--enps-model", "m1.pep", "--enps-model", "m2.pep", "--hypothesis-profile", "few"]
    serial = project.runpytest_subprocess(*args)  # both in fresh processes, like xdist's
    serial_corpus = sorted(p.read_text() for p in (project.path / "enps-corpus").glob("*"))
    for p in (project.path / "enps-corpus").glob("*"):
        p.unlink()
    parallel = project.runpytest_subprocess(*args, "-n", "2")
    assert parallel.parseoutcomes() == serial.parseoutcomes()
    parallel_corpus = sorted(p.read_text() for p in (project.path / "enps-corpus").glob("*"))
    assert parallel_corpus == serial_corpus
    assert len(parallel_corpus) == 1


SEARCHED = """
from pytest_enps.testing import assert_keeps_lane, search_roads

@search_roads(budget=20, candidates=4, counterexamples=2)
def test_no_road_breaks_it(run):
    assert_keeps_lane(run)
"""


def test_search_as_a_test_reports_minimal_counterexamples_most_severe_first(
    project: pytest.Pytester,
) -> None:
    project.makepyfile(test_searched=SEARCHED)
    result = project.runpytest(
        "--enps-model", "m1.pep", "--enps-model", "m2.pep", "--enps-workers", "1", "-v"
    )
    result.assert_outcomes(passed=1, failed=1)
    result.stdout.fnmatch_lines(
        [
            "*test_no_road_breaks_it[[]m1[]] FAILED*",
            "*test_no_road_breaks_it[[]m2[]] PASSED*",
            "*search (nsga2, 20 evaluations, seed 0) found * road(s) breaking the property*",
            "*1. the robot left the lane*",
            "*(minimised in * steps, * runs: *",
        ]
    )
    progress = [
        float(line.split("progress ")[1].split("%")[0])
        for line in result.stdout.lines
        if line.strip().startswith("E") and "% of " in line and "progress " in line
    ]
    assert progress == sorted(progress)  # most severe (least progress) first
    written = sorted((project.path / "enps-corpus").glob("test_no_road_breaks_it--m1--*.json"))
    assert 1 <= len(written) <= 2
    # Only the failure's own lines: under CI=true pytest repeats the whole message untruncated
    # in the short test summary.
    files = [
        line.split("road file: ")[1]
        for line in result.stdout.lines
        if line.startswith("E ") and "road file: " in line
    ]
    assert len(files) == len(set(files)) == len(written)  # one entry per distinct minimal road
