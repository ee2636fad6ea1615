"""Assertion helpers for lane-keeping properties written as ordinary tests.

Each helper checks one thing about a :class:`~pytest_enps.sim.Run` and fails with a message
that says what happened, where on the road, and how to replay it::

    def test_keeps_lane(drive, road):
        run = drive(road)
        assert_keeps_lane(run)
        assert_min_clearance(run, 0.005)

Properties of your own can use every :class:`~pytest_enps.sim.Run` field (``progress``,
``max_oob``, ``min_clearance``, ``max_lateral``, ``sim_time``, ``poses``, ``wheels``, ...);
:func:`describe` gives the same failure context for your own ``assert`` messages.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass
from typing import TYPE_CHECKING

from pytest_enps._plugin.searching import search_roads
from pytest_enps.errors import EnpsError

if TYPE_CHECKING:
    from pytest_enps.sim import Run

__all__ = [
    "LaneKeepingError",
    "RunContext",
    "assert_keeps_lane",
    "assert_max_time",
    "assert_min_clearance",
    "assert_no_error",
    "assert_reaches_end",
    "describe",
    "replay_command",
    "search_roads",
]


@dataclass(frozen=True)
class RunContext:
    """What the ``drive`` fixture knows about a run: how to replay it, and its OOB tolerance."""

    replay: str
    oob_tolerance: float = 0.0


# Filled in by the `drive` fixture: runs are immutable values, so the context lives beside them.
_CONTEXT: weakref.WeakKeyDictionary[Run, RunContext] = weakref.WeakKeyDictionary()


class LaneKeepingError(EnpsError, AssertionError):
    """A lane-keeping property does not hold; the message gives the run's context."""


def replay_command(run: Run) -> str | None:
    """``enps drive ...`` reproducing ``run`` exactly, when the run came from ``drive``."""
    context = _CONTEXT.get(run)
    return context.replay if context else None


def remember(run: Run, context: RunContext) -> None:
    _CONTEXT[run] = context


def describe(run: Run) -> str:
    """Outcome, progress, where it went wrong and the replay command, on a few lines."""
    lines = [f"{run.outcome}: {run.description}" if run.description else run.outcome]
    lines.append(
        f"progress {run.progress:.0%} of {run.road_length:.2f} m in {run.sim_time:.1f} s "
        f"({run.steps} steps); max OOB {run.max_oob:.3g}, min clearance "
        f"{run.min_clearance * 1000:.1f} mm, max lateral offset {run.max_lateral * 1000:.1f} mm"
    )
    if len(run.poses):
        x, y, theta = (float(v) for v in run.poses[-1])
        lines.append(f"last pose x={x:.3f} m, y={y:.3f} m, heading {math.degrees(theta):.0f}°")
    command = replay_command(run)
    if command:
        lines.append(f"replay: {command}")
    return "\n".join(lines)


def _fail(what: str, run: Run) -> None:
    raise LaneKeepingError(f"{what}\n{describe(run)}")


def assert_no_error(run: Run) -> None:
    """The controller produced finite wheel speeds all along (outcome is not ERROR/INVALID)."""
    if run.outcome in ("ERROR", "INVALID"):
        _fail(f"the run did not complete normally ({run.outcome})", run)


def assert_keeps_lane(run: Run, *, tolerance: float | None = None) -> None:
    """The robot never left the road: the footprint's fraction outside stayed within
    ``tolerance`` (default: the tolerance the run was judged with, 0 unless configured)."""
    assert_no_error(run)
    context = _CONTEXT.get(run)
    limit = tolerance if tolerance is not None else (context.oob_tolerance if context else 0.0)
    left = run.outcome == "FAIL" and "off the road" in run.description
    if left or run.max_oob > limit:
        _fail(f"the robot left the lane (max OOB {run.max_oob:.3g} > {limit:.3g})", run)


def assert_reaches_end(run: Run) -> None:
    """The robot reached the end of the road (outcome PASS)."""
    if not run.passed:
        _fail("the robot did not reach the end of the road", run)


def assert_min_clearance(run: Run, metres: float) -> None:
    """The robot's body stayed at least ``metres`` from both road borders."""
    assert_no_error(run)
    if run.min_clearance < metres:
        _fail(f"clearance {run.min_clearance * 1000:.1f} mm < {metres * 1000:.1f} mm", run)


def assert_max_time(run: Run, seconds: float) -> None:
    """The episode ended within ``seconds`` of simulated time."""
    if run.sim_time > seconds:
        _fail(f"took {run.sim_time:.1f} s of simulated time > {seconds:.1f} s", run)
