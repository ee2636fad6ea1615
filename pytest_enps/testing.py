"""Assertion helpers and search-based tests for lane-keeping properties of your own.

Each helper checks one thing about a :class:`~pytest_enps.sim.Run` and fails with a message
that says what happened, where on the road, and how to replay it::

    def test_keeps_lane(drive, road):
        run = drive(road)
        assert_keeps_lane(run)
        assert_min_clearance(run, 0.005)

Properties of your own can use every :class:`~pytest_enps.sim.Run` field (``progress``,
``max_oob``, ``min_clearance``, ``max_lateral``, ``sim_time``, ``poses``, ``wheels``, ...);
:func:`describe` gives the same failure context for your own ``assert`` messages, and
:func:`search_roads` turns a property of a run into a search-based test.

This module is the public face of the helpers; they live in ``pytest_enps._plugin`` with the
rest of the plugin's machinery (which uses them), so the imports go one way only.
"""

from __future__ import annotations

from pytest_enps._plugin.assertions import (
    LaneKeepingError,
    RunContext,
    ThresholdError,
    assert_keeps_lane,
    assert_max_time,
    assert_min_clearance,
    assert_no_error,
    assert_reaches_end,
    describe,
    replay_command,
)
from pytest_enps._plugin.searching import search_roads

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
    "replay_command",
    "search_roads",
]

# Tracebacks and help() name them where users import them from.
for _public in (LaneKeepingError, RunContext, ThresholdError):
    _public.__module__ = __name__
del _public
