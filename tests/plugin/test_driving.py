"""Driving through the plugin: the built-in suite of a .pep file, user properties with the
``drive`` fixture, minimal counterexamples, the corpus and xdist (all through pytester)."""

from __future__ import annotations

import json
import re
import shlex
import shutil

import pytest

from pytest_enps.cli import main
from tests.inprocess import PROFILES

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
    run = drive(AmbieGenGenome.from_lists([[0, 30, 0], [0, 1, 0]]).decode(EPUCK))
    assert run.passed and run.max_lateral < 0.05     # a property on Run fields
    assert_min_clearance(run, 0.001)
"""


def _replay(result: pytest.RunResult) -> list[str]:
    """The first ``enps drive`` replay printed: a built-in test's, or a user test's drive."""
    line = next(
        x for x in result.stdout.lines
        if x.startswith(("replay: enps drive", "drive alone: enps drive"))
    )  # fmt: skip
    return shlex.split(line.partition(": ")[2])[1:]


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
            "road: * points, * m, * turn*, total turning * deg, genome AmbieGenGenome*",
            "minimal failing road -> *enps-corpus/keeps_lane--m1--s0--*.json (model m1: FAIL*",
        ]
    )
    (road_file,) = (project.path / "enps-corpus").glob("keeps_lane--m1--s0--*.json")
    capsys.readouterr()
    assert main(_replay(result)) == 1  # the replay reproduces the failure exactly
    assert capsys.readouterr().out.startswith("FAIL: drove off the road")
    # Next run: the corpus road is replayed first, as its own test, before any generation;
    # its failure points at its own file (no duplicate written).
    again = project.runpytest("m1.pep", "--hypothesis-profile", "few", "-k", "not search")
    again.assert_outcomes(failed=2)
    again.stdout.fnmatch_lines(
        [f"corpus road replayed {road_file} (model m1: FAIL: *",
         f"FAILED m1.pep::corpus[[]{road_file.stem}[]]*"]
    )  # fmt: skip
    assert list((project.path / "enps-corpus").iterdir()) == [road_file]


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
    result = project.runpytest("--enps-builtin", "no", *args, "--hypothesis-profile", "few")
    result.assert_outcomes(passed=3, failed=1)
    result.stdout.fnmatch_lines(
        [
            "*test_keeps_lane[[]m1[]]*",
            "drive = drive[[]m1[]]",  # Hypothesis prints the fixture: no memory address
            "*replay: pytest 'test_props.py::test_keeps_lane[[]m1[]]' --enps-model m1.pep "
            "--enps-model m2.pep --enps-seed 0",
            "*drive alone: enps drive m1.pep --road enps-corpus/test_props--test_keeps_lane--m1--"
            "s0--*.json --seed 0",
            "*failing road written to *test_props--test_keeps_lane--m1--s0--*.json",
        ]
    )
    corpus = sorted((project.path / "enps-corpus").glob("*.json"))
    assert [p.name.split("--")[:4] for p in corpus] == [
        ["test_props", "test_keeps_lane", "m1", "s0"]
    ]
    # With only the explicit phase, only corpus roads run: m1 fails again, m2 passes them.
    replayed = project.runpytest("--enps-builtin", "no", *args, "--hypothesis-profile", "explicit")
    replayed.assert_outcomes(passed=3, failed=1)


def test_seed_and_tolerance_options_reach_the_replay_command(project: pytest.Pytester) -> None:
    project.makepyfile(test_props=PROPERTY)
    result = project.runpytest("--enps-builtin", "no",
        "--enps-model", "m1.pep", "--enps-seed", "7", "--enps-oob-tolerance", "0.01",
        "--hypothesis-profile", "few", "-k", "keeps_lane", "-rs",
    )  # fmt: skip
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(
        ["*replay: pytest *--enps-seed 7 --enps-oob-tolerance 0.01",
         "*drive alone: enps drive *--seed 7 --oob-tolerance 0.01*"]
    )  # fmt: skip


def test_xdist_gives_the_serial_results_and_writes_the_corpus_once(
    project: pytest.Pytester,
) -> None:
    project.makepyfile(test_props=PROPERTY)
    args = ["--enps-model", "m1.pep", "--enps-model", "m2.pep", "--hypothesis-profile", "few"]
    # in this process (the "few" profile keeps no database: nothing carries over between the
    # runs); the parallel run's workers are fresh processes, as xdist's always are
    serial = project.runpytest("--enps-builtin", "no", *args)
    serial_corpus = sorted(p.read_text() for p in (project.path / "enps-corpus").glob("*"))
    for p in (project.path / "enps-corpus").glob("*"):
        p.unlink()
    parallel = project.runpytest("--enps-builtin", "no", *args, "-n", "2")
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


def _badness(result: pytest.RunResult) -> list[float]:
    """The badness of each counterexample, in the order the failure lists them (only the
    failure's own lines: under CI=true pytest repeats the message in the short summary)."""
    return [
        float(line.split("(badness ")[1].split(")")[0])
        for line in result.stdout.lines
        if line.startswith("E ") and "(badness " in line
    ]


def test_search_as_a_test_reports_minimal_counterexamples_most_severe_first(
    project: pytest.Pytester,
) -> None:
    project.makepyfile(test_searched=SEARCHED)
    result = project.runpytest(
        "--enps-builtin",
        "no",
        "--enps-model",
        "m1.pep",
        "--enps-model",
        "m2.pep",
        "--enps-workers",
        "1",
        "-v",
    )
    result.assert_outcomes(passed=1, failed=1)
    result.stdout.fnmatch_lines(
        [
            "*test_no_road_breaks_it[[]m1[]] FAILED*",
            "*test_no_road_breaks_it[[]m2[]] PASSED*",
            "*search (nsga2, 20 evaluations, seed 0, *): * of * valid roads break "
            "test_no_road_breaks_it; "
            "* distinct counterexample*, most severe first:",
            "*1. (badness *) the failure above (minimised from search test *",
            "*(minimised from search test * in * steps, * runs: *",
        ]
    )
    badness = _badness(result)
    assert badness == sorted(badness, reverse=True)  # most severe first, by badness
    assert all(b >= 1 for b in badness)  # lane departures: failures' badness
    written = sorted((project.path / "enps-corpus").glob("test_searched--test_no_road_breaks_it"
                                                         "--m1--s*--*.json"))  # fmt: skip
    assert 1 <= len(written) <= 2
    files = [
        line.split("road file: ")[1]
        for line in result.stdout.lines
        if line.startswith("E ") and "road file: " in line
    ]
    assert len(files) == len(set(files)) == len(written) == len(badness)  # one entry per road
    # The seed each road failed at is in its name and in its replay command.
    for path in written:
        seed = path.name.split("--")[3].removeprefix("s")
        assert any(f"{path.name} --seed {seed}" in line for line in result.stdout.lines)
    # Next run: the corpus roads are replayed first (at their seeds), then the search.
    again = project.runpytest(
        "--enps-builtin", "no", "--enps-model", "m1.pep", "--enps-workers", "1"
    )
    again.assert_outcomes(failed=1)
    roads = "corpus road" if len(written) == 1 else "corpus roads"
    again.stdout.fnmatch_lines([f"*and {len(written)} of {len(written)} {roads} "
                                "replayed first;*", "*(corpus road, replayed first)*"])  # fmt: skip
    assert sorted((project.path / "enps-corpus").iterdir()) == written  # nothing new


PROPERTY_SEARCH = """
from pytest_enps.testing import assert_max_time, search_roads

@search_roads(budget=40, counterexamples=1)
def test_quick_enough(run):
    assert_max_time(run, 60.0)
"""


def test_search_checks_a_custom_property_on_every_road_it_evaluates(
    project: pytest.Pytester,
) -> None:
    # M2 keeps the lane everywhere, so only the property can fail; a cap of 60 s of simulated
    # time is broken by long roads, which the search must find among all its roads.
    project.makepyfile(test_time=PROPERTY_SEARCH)
    base = project.path / "tmp"
    result = project.runpytest("--enps-builtin", "no", "--enps-model", "m2.pep",
                               "--enps-workers", "1", "--basetemp", str(base))  # fmt: skip
    result.assert_outcomes(failed=1)
    line = next(x for x in result.stdout.lines if "valid roads break test_quick_enough" in x)
    found = re.search(r"\): (\d+) of (\d+) valid roads", line)
    assert found is not None
    broken, valid = int(found[1]), int(found[2])
    assert 1 < broken <= valid == 40  # every breaking road is counted, not only 12 of them
    result.stdout.fnmatch_lines(["*took * s of simulated time > 60.0 s*",
                                 "*1. (badness *) the failure above (minimised*"])  # fmt: skip
    summary = json.loads(next(base.glob("**/search/summary.json")).read_text())
    assert summary["failures"] == broken  # property failures are the search's failures


def test_search_uses_a_process_pool_outside_xdist(
    project: pytest.Pytester, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Under `-n 2` the outer worker's PYTEST_XDIST_WORKER would make the inner search serial.
    monkeypatch.delenv("PYTEST_XDIST_WORKER", raising=False)
    project.makepyfile(test_searched=SEARCHED)
    result = project.runpytest("--enps-builtin", "no", "--enps-model", "m1.pep",
                               "--enps-workers", "2", "-p", "no:cacheprovider")  # fmt: skip
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*search (nsga2, 20 evaluations, seed 0, process pool "
                                 "(2 workers)): *"])  # fmt: skip


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (
            'budget="fast"',
            "*budget=...): expected a whole number from 1 to 10000000 (evaluations) or one of "
            "quick, thorough, paper, got 'fast'",
        ),
        ("budget=0", "*budget=...): expected a whole number from 1 to*got '0'"),
        ('algorithm="genetic"', "*algorithm=...): expected one of nsga2, random, got 'genetic'"),
        ("counterexamples=0", "*counterexamples=...): expected a whole number ≥ 1, got 0"),
    ],
)
def test_bad_search_arguments_fail_when_the_decorator_is_applied(
    project: pytest.Pytester, arguments: str, message: str
) -> None:
    project.makepyfile(
        test_bad=f"""
from pytest_enps.testing import search_roads

@search_roads({arguments})
def test_it(run):
    pass
"""
    )
    result = project.runpytest("--enps-builtin", "no", "--enps-model", "m2.pep")
    result.assert_outcomes(errors=1)
    result.stdout.fnmatch_lines([f"E   pytest_enps.errors.EnpsInputError: @search_roads({message}"])


def test_a_malformed_corpus_file_is_a_usage_error_naming_it(project: pytest.Pytester) -> None:
    project.makepyfile(test_props=PROPERTY)
    corpus = project.mkdir("enps-corpus")
    (corpus / "test_props--test_keeps_lane--m1--s0--0123456789ab.json").write_text("{not json")
    for args in (["--enps-model", "m1.pep"], ["m1.pep"]):
        result = project.runpytest("--enps-builtin", "no", *args)
        assert result.ret == pytest.ExitCode.USAGE_ERROR
        result.stderr.fnmatch_lines(
            ["ERROR: pytest-enps: corpus file *enps-corpus/test_props--test_keeps_lane--m1--s0--"
             "0123456789ab.json*"]
        )  # fmt: skip
        assert "Traceback" not in result.stdout.str() + result.stderr.str()


GIVEN_WITH_SEED = """
from hypothesis import given, strategies as st
from pytest_enps.strategies import roads
from pytest_enps.testing import assert_keeps_lane

@given(road=roads(max_segments=3), seed=st.integers(0, 3))
def test_keeps_lane(drive, road, seed):
    assert_keeps_lane(drive(road, seed=seed))
"""


def test_given_with_other_strategies_warns_instead_of_breaking(project: pytest.Pytester) -> None:
    project.makepyfile(test_seeded=GIVEN_WITH_SEED)
    args = ["--enps-model", "m1.pep", "--hypothesis-profile", "few"]
    first = project.runpytest("--enps-builtin", "no", *args)
    first.assert_outcomes(failed=1)
    (road_file,) = (project.path / "enps-corpus").iterdir()
    again = project.runpytest(
        "--enps-builtin", "no", *args
    )  # was a permanent InvalidArgument error
    again.assert_outcomes(failed=1, warnings=1)
    again.stdout.fnmatch_lines(
        [f"*corpus road {road_file.name} not replayed: @given of test_keeps_lane has "
         "strategies besides road= (seed)*"]
    )  # fmt: skip


def test_suite_replays_a_corpus_road_at_its_seed_into_its_own_file(
    project: pytest.Pytester,
) -> None:
    from pytest_enps._plugin.driver import corpus_json
    from pytest_enps.roads import EPUCK, AmbieGenGenome

    road = AmbieGenGenome.from_lists([[2, 0.0, 37.0], [0, 9.0, 0.0], [0, 5.0, 0.0]]).decode(EPUCK)
    road_file = project.mkdir("enps-corpus") / "keeps_lane--m1--s7--0123456789ab.json"
    road_file.write_text(corpus_json(road))
    result = project.runpytest("m1.pep", "-k", "corpus")
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(
        [f"replay: enps drive m1.pep --road enps-corpus/{road_file.name} --seed 7",
         f"corpus road replayed {road_file} (model m1: FAIL: *"]
    )  # fmt: skip
    assert list(road_file.parent.iterdir()) == [road_file]  # no duplicate written


def test_same_named_tests_in_two_modules_keep_their_own_roads(project: pytest.Pytester) -> None:
    project.makepyfile(test_one=PROPERTY, test_two=PROPERTY)
    result = project.runpytest(
        "--enps-builtin", "no", "--enps-model", "m1.pep", "--hypothesis-profile", "few"
    )
    result.assert_outcomes(passed=2, failed=2)
    names = sorted(p.name.split("--")[0] for p in (project.path / "enps-corpus").iterdir())
    assert names == ["test_one", "test_two"]


def test_same_named_suites_get_their_own_ids_columns_and_database_keys(
    project: pytest.Pytester,
) -> None:
    for folder, model in (("a", "m1.pep"), ("b", "m2.pep")):  # b/m1.pep is really M2
        project.mkdir(folder)
        (project.path / folder / "m1.pep").write_text((project.path / model).read_text())
    project.makeconftest(
        PROFILES + "from hypothesis.database import DirectoryBasedExampleDatabase\n"
        'settings.register_profile("saved", max_examples=8, deadline=None,'
        ' database=DirectoryBasedExampleDatabase(".db"))\n'
    )
    # No fixed seed (Hypothesis saves nothing then): M1 fails on nearly every curved road, so
    # 8 random examples find a failure (M1 passed 2 of 13 roads in the paper's experiment).
    saved_profile = ["--hypothesis-profile", "saved", "-k", "hypothesis"]
    first = project.runpytest("a/m1.pep", *saved_profile)
    first.assert_outcomes(failed=1)
    saved = sorted(p for p in (project.path / ".db").rglob("*") if p.is_file())
    assert saved
    # M2 passes its own suite; with a shared key it used to replay and delete M1's failure.
    second = project.runpytest("b/m1.pep", *saved_profile)
    second.assert_outcomes(passed=1)
    assert all(p.is_file() for p in saved)
    # One session with both: ids a/m1 and b/m1, so their roads and report columns are apart
    # (run alone, each file's id is its stem, m1).
    shutil.rmtree(project.path / "enps-corpus")
    both = project.runpytest(
        "a/m1.pep", "b/m1.pep", "--hypothesis-profile", "few", "-k", "hypothesis", "-v"
    )
    both.assert_outcomes(passed=1, failed=1)
    both.stdout.fnmatch_lines(["*model a/m1: FAIL*"])
    index = (project.path / "reports" / "index.html").read_text()
    assert "a/m1" in index
    assert "b/m1" in index
    corpus = [p.name for p in (project.path / "enps-corpus").iterdir()]
    assert corpus
    assert all(name.startswith("keeps_lane--a-m1--") for name in corpus)


def test_weights_reach_the_drive_and_the_replay_command(project: pytest.Pytester) -> None:
    project.makepyfile(test_props=PROPERTY)
    (project.path / "still.txt").write_text("cruiseSpeed = 0.0\n")  # the robot never moves
    result = project.runpytest(
        "--enps-builtin",
        "no",
        "--enps-model",
        "m2.pep",
        "--enps-weights",
        "still.txt",
        "-k",
        "straight",
    )
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(
        ["failing road (the last one driven) -> *test_props--test_straight_clearance--m2--s0--*"
         " (model m2: FAIL: stuck*",
         "replay: pytest *--enps-model m2.pep --enps-weights still.txt --enps-seed 0",
         "drive alone: enps drive m2.pep --road enps-corpus/*.json --seed 0 --weights still.txt"]
    )  # fmt: skip


PLAIN = """
import pytest
from pytest_enps.roads import EPUCK, AmbieGenGenome
from pytest_enps.sim.episode import make_world

STRAIGHT = AmbieGenGenome.from_lists([[0, 30, 0], [0, 1, 0]]).decode(EPUCK)

def test_world_is_refused(drive):
    with pytest.raises(TypeError, match="drive\\\\(\\\\) takes a Road or Scenario, got World"):
        drive(make_world(STRAIGHT))

def test_world_options_replay_from_python(drive):
    run = drive(STRAIGHT, border_reflection=0.5)
    assert not run.passed or run.max_lateral > 1  # fails on purpose: shows the replay
"""


def test_drive_refuses_worlds_and_replays_world_options_from_python(
    project: pytest.Pytester, capsys: pytest.CaptureFixture[str]
) -> None:
    project.makepyfile(test_plain=PLAIN)
    result = project.runpytest("--enps-builtin", "no", "--enps-model", "m2.pep")
    result.assert_outcomes(passed=1, failed=1)
    result.stdout.fnmatch_lines(["replay: pytest 'test_plain.py::test_world_options*"])
    line = next(x for x in result.stdout.lines if x.startswith("drive alone: python -c"))
    command = shlex.split(line.removeprefix("drive alone: "))
    assert "border_reflection=0.5" in command[2]
    capsys.readouterr()
    exec(command[2], {})  # the printed command drives the same episode
    assert capsys.readouterr().out.strip() == "PASS"


TARGETS = """
import hypothesis

calls = {"target": 0, "note": 0}
real_target, real_note = hypothesis.target, hypothesis.note

def target(observation, *, label=""):
    calls["target"] += label == "enps badness"
    return real_target(observation, label=label)

def note(value):
    calls["note"] += "drive alone: enps drive" in str(value)
    return real_note(value)

hypothesis.target, hypothesis.note = target, note

def pytest_sessionfinish(session):
    print("CALLS", calls["target"], calls["note"])
"""


def test_drive_targets_badness_and_notes_the_replay_inside_hypothesis(
    project: pytest.Pytester, monkeypatch: pytest.MonkeyPatch
) -> None:
    project.makepyfile(test_props=PROPERTY)
    project.makeconftest(PROFILES + TARGETS)
    monkeypatch.setenv("CI", "true")  # Hypothesis's CI profile, as in CI
    args = ["--enps-model", "m2.pep", "-k", "keeps_lane", "-s", "-p", "no:cacheprovider"]
    result = project.runpytest_subprocess("--enps-builtin", "no", *args)
    result.assert_outcomes(passed=1)
    calls = next(x for x in result.stdout.lines if "CALLS" in x).split("CALLS")[1].split()
    assert int(calls[0]) >= 50  # every example (the CI profile's default: 100) targets...
    assert int(calls[1]) == int(calls[0])  # ... and notes its road and replay command


def test_ci_profile_gives_the_same_minimal_road_twice(
    project: pytest.Pytester, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("CI", "true")
    project.makepyfile(test_props=PROPERTY)
    # Hypothesis loads its "ci" profile when it is imported under CI=true; in this process it
    # was imported already, so the runs name the profile a fresh process would load
    args = ["--enps-model", "m1.pep", "-k", "keeps_lane", "-p", "no:cacheprovider",
            "--hypothesis-profile", "ci"]  # fmt: skip
    first = project.runpytest("--enps-builtin", "no", *args)
    first.assert_outcomes(failed=1)
    assert "HealthCheck" not in first.stdout.str()
    written = sorted((project.path / "enps-corpus").iterdir())
    shutil.rmtree(project.path / "enps-corpus")
    second = project.runpytest("--enps-builtin", "no", *args)
    assert _replay(second) == _replay(first)
    assert sorted((project.path / "enps-corpus").iterdir()) == written


SCENARIO = """
from pytest_enps.roads import Road
from pytest_enps.scenarios import Box, Scenario
from pytest_enps.testing import assert_reaches_end

def test_box_on_the_road(drive):
    road = Road.from_points([(0.2, 1.0), (0.6, 1.0)])
    assert_reaches_end(drive(Scenario(road, (Box(0.5, 0.0, 0.03, 0.02),))))
"""


def test_a_failing_scenario_goes_to_the_corpus_and_replays(
    project: pytest.Pytester, capsys: pytest.CaptureFixture[str]
) -> None:
    project.makepyfile(test_scenario=SCENARIO)
    result = project.runpytest("--enps-builtin", "no", "--enps-model", "m2.pep")
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(
        ["*FAIL: collision with an obstacle at 37 %*",
         "*road: 2 points, 0.40 m, * 1 obstacle; perturbations: none*"]
    )  # fmt: skip
    (written,) = (project.path / "enps-corpus").glob("test_scenario--test_box_on_the_road--*.json")
    assert json.loads(written.read_text())["format"] == "pytest-enps-scenario"
    line = next(x for x in result.stdout.lines if "enps drive m2.pep --road enps-corpus/" in x)
    capsys.readouterr()
    command = shlex.split(line[line.index("enps drive") :])[1:]
    assert main(command) == 1  # `enps drive` reads the scenario file
    assert capsys.readouterr().out.strip() == "FAIL: collision with an obstacle at 37 %"
