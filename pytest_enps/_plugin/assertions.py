"""The assertion helpers (public, and documented, as :mod:`pytest_enps.testing`) and the run
context the ``drive`` fixture leaves beside each run for their messages: what happened, where
on the road, and the command replaying it."""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from pytest_enps.errors import EnpsError

if TYPE_CHECKING:
    from pytest_enps.roads import Road
    from pytest_enps.sim import Run

__all__ = [
    "LaneKeepingError",
    "RunContext",
    "ThresholdError",
    "assert_keeps_lane",
    "assert_max_time",
    "assert_min_clearance",
    "assert_no_error",
    "assert_reaches_end",
    "describe",
    "remember",
    "replay_command",
    "replay_lines",
]


@dataclass(frozen=True)
class RunContext:
    """What the ``drive`` fixture knows about a run: how to replay it (empty: no command yet),
    its OOB tolerance, a one-line summary of its road, the road itself (to say where) and the
    test re-run that reproduces a failure of the test's own property."""

    replay: str
    oob_tolerance: float = 0.0
    road_summary: str = ""
    road: Road | None = None
    # the pytest command re-running the test that drove it (empty: a built-in suite's test,
    # whose lane property `enps drive` reproduces, or a run outside any test)
    rerun: str = ""


# Filled in by the `drive` fixture: runs are immutable values, so the context lives beside them.
_CONTEXT: weakref.WeakKeyDictionary[Run, RunContext] = weakref.WeakKeyDictionary()


class LaneKeepingError(EnpsError, AssertionError):
    """A lane-keeping property does not hold; the message gives the run's context."""


class ThresholdError(EnpsError, ValueError):
    """An assertion helper was given a threshold it cannot compare with (NaN, negative...)."""


def replay_command(run: Run) -> str | None:
    """``enps drive ...`` reproducing ``run`` exactly, when the run came from ``drive``."""
    context = _CONTEXT.get(run)
    return context.replay if context and context.replay else None


def remember(run: Run, context: RunContext) -> None:
    _CONTEXT[run] = context


def describe(run: Run) -> str:
    """Outcome, progress, where it went wrong, the road and the replay command, on a few
    lines."""
    context = _CONTEXT.get(run)
    from pytest_enps.report.page import plural

    lines = [f"{run.outcome}: {run.description}" if run.description else run.outcome]
    # A PASS ends at the goal line, two body radii before the road's end, so its progress
    # is below 100 % on purpose: say so rather than look like a contradiction.
    goal = " (the goal line: two body radii before the end)" if run.passed else ""
    lines.append(
        f"progress {run.progress:.0%} of {run.road_length:.2f} m{goal} in {run.sim_time:.1f} s "
        f"({plural(run.steps, 'step')}); max OOB {run.max_oob:.3g}, min clearance "
        f"{run.min_clearance * 1000:.1f} mm, max lateral offset {run.max_lateral * 1000:.1f} mm"
    )
    if len(run.poses):
        x, y, theta = (float(v) for v in run.poses[-1])
        lines.append(f"last pose x={x:.3f} m, y={y:.3f} m, heading {math.degrees(theta):.0f}°")
    if context and context.road_summary:
        lines.append(context.road_summary)
    if context is not None and (context.replay or context.rerun):
        lines.append(replay_lines(context))
    return "\n".join(lines)


def replay_lines(context: RunContext) -> str:
    """``replay: ...``: the command reproducing the failure of the test that drove the run (a
    pytest re-run, which replays the road from the corpus first, when the test is one of
    yours: its own property may fail on a drive that passes), then the drive alone."""
    if not context.rerun:
        return f"replay: {context.replay}"
    drive_only = f"\ndrive alone: {context.replay}" if context.replay else ""
    return f"replay: {context.rerun}{drive_only}"


def _closest_to_border(run: Run) -> str:
    """Where the robot came closest to a border: share of the road (when the run came from
    ``drive``), time and position."""
    if not len(run.lateral):
        return "at the start"
    step = int(np.argmax(np.abs(run.lateral)))
    x, y = (float(v) for v in run.poses[min(step, len(run.poses) - 1), :2])
    where = f"t={step * run.time_step:.2f} s, x={x:.3f} m, y={y:.3f} m"
    context = _CONTEXT.get(run)
    if context is not None and context.road is not None and run.road_length > 0:
        along = float(context.road.locate((x, y))[0][0])
        return f"at {along / run.road_length:.0%} of the road ({where})"
    return f"at {where}"


def _check_threshold(name: str, value: float, least: float = 0.0) -> None:
    if not isinstance(value, int | float) or not math.isfinite(value) or value < least:
        raise ThresholdError(f"{name} must be a finite number ≥ {least:g}, got {value!r}")


def _fail(what: str, run: Run) -> None:
    __tracebackhide__ = True
    raise LaneKeepingError(f"{what}\n{describe(run)}")


def assert_no_error(run: Run) -> None:
    """The controller produced finite wheel speeds all along (outcome is not ERROR/INVALID)."""
    __tracebackhide__ = True
    if run.outcome in ("ERROR", "INVALID"):
        _fail(f"the run did not complete normally ({run.outcome})", run)


def assert_keeps_lane(run: Run, *, tolerance: float | None = None) -> None:
    """The robot never left the road: the footprint's fraction outside stayed within
    ``tolerance`` (default: the tolerance the run was judged with, 0 unless configured).

    A run judged with a smaller tolerance stops where it first went beyond that one, so a
    larger ``tolerance`` here cannot know what would have followed: that is an error, not a
    pass (drive it with ``--enps-oob-tolerance`` instead)."""
    __tracebackhide__ = True
    assert_no_error(run)
    context = _CONTEXT.get(run)
    judged = context.oob_tolerance if context else 0.0
    limit = judged if tolerance is None else tolerance
    _check_threshold("tolerance", limit)
    if run.max_oob > limit:
        _fail(f"the robot left the lane (max OOB {run.max_oob:.3g} > tolerance {limit:.3g})", run)
    if run.outcome == "FAIL" and "off the road" in run.description:
        if limit > judged:
            raise ThresholdError(
                f"tolerance {limit:g} is above the {judged:g} this run was judged with: it "
                "stopped when it left the road; pass --enps-oob-tolerance to drive it that way"
            )
        _fail(f"the robot left the lane (judged with tolerance {judged:g})", run)


def assert_reaches_end(run: Run) -> None:
    """The robot reached the end of the road (outcome PASS)."""
    __tracebackhide__ = True
    if not run.passed:
        _fail("the robot did not reach the end of the road", run)


def assert_min_clearance(run: Run, metres: float) -> None:
    """The robot's body stayed at least ``metres`` from both road borders."""
    __tracebackhide__ = True
    _check_threshold("clearance", metres, least=-math.inf)
    assert_no_error(run)
    if run.min_clearance < metres:
        _fail(
            f"clearance {run.min_clearance * 1000:.1f} mm < {metres * 1000:.1f} mm, "
            f"closest to the border {_closest_to_border(run)}",
            run,
        )


def assert_max_time(run: Run, seconds: float) -> None:
    """The episode ended within ``seconds`` of simulated time."""
    __tracebackhide__ = True
    _check_threshold("seconds", seconds)
    if run.sim_time > seconds:
        _fail(f"took {run.sim_time:.1f} s of simulated time > {seconds:.1f} s", run)
