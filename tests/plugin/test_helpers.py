"""The assertion helpers of ``pytest_enps.testing`` on real runs: what they accept, what they
reject and what their failure messages say."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from pytest_enps._plugin.assertions import remember
from pytest_enps.psystem import load
from pytest_enps.roads import EPUCK, AmbieGenGenome
from pytest_enps.sim import Limits, Run, drive
from pytest_enps.testing import (
    LaneKeepingError,
    RunContext,
    ThresholdError,
    assert_keeps_lane,
    assert_max_time,
    assert_min_clearance,
    assert_no_error,
    assert_reaches_end,
    describe,
)

MODELS = Path(__file__).parents[2] / "models"
STRAIGHT = AmbieGenGenome.from_lists([[0, 30, 0], [0, 1, 0]]).decode(EPUCK)
CURVE = AmbieGenGenome.from_lists([[2, 0.0, 37.0], [0, 9.0, 0.0], [0, 5.0, 0.0]]).decode(EPUCK)


@pytest.fixture(scope="module")
def m1_on_curve() -> Run:
    run = drive(CURVE, load(MODELS / "m1.pep"))
    remember(run, RunContext("enps drive m1.pep --road r.json --seed 0", 0.0, "road: curve", CURVE))
    return run


@pytest.fixture(scope="module")
def m2_on_straight() -> Run:
    run = drive(STRAIGHT, load(MODELS / "m2.pep"))
    remember(run, RunContext("enps drive m2.pep --road s.json --seed 0", 0.0, "road: straight",
                             STRAIGHT))  # fmt: skip
    return run


def test_a_passing_run_passes_every_helper(m2_on_straight: Run) -> None:
    assert_no_error(m2_on_straight)
    assert_keeps_lane(m2_on_straight)
    assert_reaches_end(m2_on_straight)
    assert_min_clearance(m2_on_straight, 0.001)
    assert_max_time(m2_on_straight, m2_on_straight.sim_time)


def test_a_lane_departure_fails_with_outcome_road_and_replay(m1_on_curve: Run) -> None:
    with pytest.raises(LaneKeepingError) as failure:
        assert_keeps_lane(m1_on_curve)
    lines = str(failure.value).splitlines()
    assert lines[0].startswith("the robot left the lane (max OOB ")
    assert lines[0].endswith(" > tolerance 0)")
    assert lines[1].startswith("FAIL: drove off the road at ")
    assert "road: curve" in lines
    assert lines[-1] == "replay: enps drive m1.pep --road r.json --seed 0"
    with pytest.raises(LaneKeepingError, match="did not reach the end of the road"):
        assert_reaches_end(m1_on_curve)


def test_a_larger_tolerance_than_the_run_was_judged_with_is_an_error(m1_on_curve: Run) -> None:
    # The run stopped where it first touched outside at tolerance 0: what came after is unknown,
    # so neither "passes" nor "max OOB 0.000145 > 0.5" would be true.
    with pytest.raises(ThresholdError, match=r"tolerance 0.5 is above the 0 this run was judged"):
        assert_keeps_lane(m1_on_curve, tolerance=0.5)
    with pytest.raises(LaneKeepingError, match=r"> tolerance 1e-06"):
        assert_keeps_lane(m1_on_curve, tolerance=1e-6)


@pytest.mark.parametrize("bad", [math.nan, -0.1, math.inf])
def test_thresholds_that_cannot_be_compared_are_rejected(m2_on_straight: Run, bad: float) -> None:
    with pytest.raises(ThresholdError, match="must be a finite number"):
        assert_keeps_lane(m2_on_straight, tolerance=bad)
    with pytest.raises(ThresholdError, match="must be a finite number"):
        assert_max_time(m2_on_straight, bad)
    if math.isnan(bad) or math.isinf(bad):
        with pytest.raises(ThresholdError, match="must be a finite number"):
            assert_min_clearance(m2_on_straight, bad)


def test_clearance_failures_say_where_the_robot_came_closest(m2_on_straight: Run) -> None:
    with pytest.raises(LaneKeepingError) as failure:
        assert_min_clearance(m2_on_straight, 0.5)
    first = str(failure.value).splitlines()[0]
    assert first.startswith(f"clearance {m2_on_straight.min_clearance * 1000:.1f} mm < 500.0 mm")
    assert "closest to the border at " in first
    assert "% of the road (t=" in first


def test_max_time_fails_past_the_limit_only(m2_on_straight: Run) -> None:
    with pytest.raises(LaneKeepingError, match=r"took .* s of simulated time > "):
        assert_max_time(m2_on_straight, m2_on_straight.sim_time - 0.1)


def test_no_error_fails_on_an_invalid_run() -> None:
    from pytest_enps.roads import Road

    # Far too short for the preset: the run is INVALID, never driven.
    tiny = Road.from_points([(1.0, 1.0), (1.01, 1.0), (1.02, 1.0)], EPUCK)
    run = drive(tiny, load(MODELS / "m2.pep"), limits=Limits())
    assert run.outcome == "INVALID"
    with pytest.raises(LaneKeepingError, match=r"did not complete normally \(INVALID\)"):
        assert_no_error(run)


def test_a_pass_explains_why_its_progress_is_below_100_percent(m2_on_straight: Run) -> None:
    text = describe(m2_on_straight)
    assert text.startswith("PASS")
    assert "(the goal line: two body radii before the end)" in text


def test_a_runs_repr_is_one_short_line_of_its_verdict_and_figures(
    m1_on_curve: Run, m2_on_straight: Run
) -> None:
    # tracebacks and Hypothesis explanations print runs: no arrays, whatever the run's length
    assert m2_on_straight.steps > 100
    shown = repr(m2_on_straight)
    assert shown.startswith("Run('PASS', ")
    assert f"{m2_on_straight.steps} steps, progress {m2_on_straight.progress:.1%}" in shown
    assert f"seed {m2_on_straight.seed})" in shown
    failed = repr(m1_on_curve)
    assert failed.startswith("Run('FAIL: drove off the road at ")
    assert f"min clearance {m1_on_curve.min_clearance * 1000:.1f} mm" in failed
    long = Run(**{**vars(m1_on_curve), "description": "x" * 500})
    for text in (shown, failed, repr(long)):
        assert "\n" not in text
        assert "array" not in text
        assert len(text) <= 220
    assert "Run('FAIL: " + "x" * 73 + "…', " in repr(long)  # the verdict cut at 80 characters


def test_counts_in_messages_are_singular_at_one_and_plural_at_two(m2_on_straight: Run) -> None:
    from dataclasses import replace

    from pytest_enps._plugin.driver import _summary
    from pytest_enps.report.searchdata import PropertyCounts

    two = AmbieGenGenome.from_lists([[2, 0.0, 37.0], [0, 9.0, 0.0], [1, 0.0, 40.0], [0, 5, 0]])
    assert ", 1 turn, total turning " in _summary(CURVE)
    assert ", 2 turns, total turning " in _summary(two.decode(EPUCK))
    assert ", 0 turns, " in _summary(STRAIGHT)
    assert " (1 step); " in describe(replace(m2_on_straight, steps=1))
    assert " (2 steps); " in describe(replace(m2_on_straight, steps=2))
    one = PropertyCounts("test_x", 1, (3,), (3,), 1, 1)
    assert one.breaks() == "1 of 1 valid road breaks test_x"
    assert one.departures() == "lane departures apart: 1 of the 1 run did not pass, 1 of them "\
        "breaking it too"  # fmt: skip
    from pytest_enps.search.executors import ProcessExecutor

    for workers, label in ((1, "process pool (1 worker)"), (2, "process pool (2 workers)")):
        pool = ProcessExecutor(workers)  # starts no process until it is given work
        assert pool.label == label
        pool.close()
    many = PropertyCounts("test_x", 2, (3, 4), (3,), 2, 0)
    assert many.breaks() == "2 of 2 valid roads break test_x"
    assert many.departures().startswith("lane departures apart: 2 of the 2 runs did not pass")
