"""The oracle's numerical floor: a graze of floating-point size is not a lane departure, on
every path (single, compiled, numpy lockstep), and just above the floor it is one."""

from __future__ import annotations

import math

import pytest

from pytest_enps.psystem import loads
from pytest_enps.sim import Binding, Run, _compiled, drive, drive_many
from pytest_enps.sim.episode import OOB_FLOOR, _segment_fraction
from pytest_enps.sim.shapes import straight_spine, world_from_spine

RADIUS = 0.037  # the e-puck's body radius
# Both wheels at 3 rad/s for ever (one program: their sum shared equally back), so the robot
# drives straight along the spine and its clearance is the same (half the width minus its
# radius) at every step; one program, no random choice, so the compiled loop covers it.  It
# reads one sensor (a binding must bind one) into a variable no program uses.
STRAIGHT = loads(
    "m = { H = {s}; structure = [s ]s; s = { var = {lw, rw, s1}; "
    "pr = {lw + rw -> 1|lw + 1|rw}; var0 = (3, 3, 0); }; }"
)
ONE_UNUSED_SENSOR = Binding(sensors=(("s1", "ps0"),), constants={})


def _floor_depth() -> float:
    """The crossing depth (m) whose circular segment is exactly the floor's share."""
    low, high = 0.0, 1e-3
    for _ in range(100):
        middle = (low + high) / 2
        low, high = (middle, high) if _segment_fraction(middle) <= OOB_FLOOR else (low, middle)
    return low * RADIUS


def test_the_straight_driver_runs_on_the_compiled_loop_too() -> None:
    world = world_from_spine(straight_spine(0.2))
    assert _compiled.covers(world, ONE_UNUSED_SENSOR)
    assert _compiled.plan(STRAIGHT) is not None


def _every_path(depth: float) -> list[Run]:
    world = world_from_spine(straight_spine(0.2), width=2 * (RADIUS - depth))
    return [
        drive(world, STRAIGHT, binding=ONE_UNUSED_SENSOR, compiled=False),
        drive(world, STRAIGHT, binding=ONE_UNUSED_SENSOR),
        *drive_many([world], STRAIGHT, binding=ONE_UNUSED_SENSOR, compiled=False, tail=0),
    ]


def test_the_floor_is_a_graze_of_about_50_nanometres() -> None:
    assert 4e-8 < _floor_depth() < 6e-8
    assert _segment_fraction(0.0) == 0.0
    assert _segment_fraction(1.0) == pytest.approx(0.5)  # half the disc beyond its diameter
    assert _segment_fraction(2.0) == 1.0


@pytest.mark.parametrize("share", [0.98, 1.02])
def test_a_graze_just_under_the_floor_passes_and_just_over_it_fails_on_every_path(
    share: float,
) -> None:
    depth = _floor_depth() * share
    runs = _every_path(depth)
    for run in runs:
        assert run.min_clearance == pytest.approx(-depth, rel=1e-6)
    verdicts = {(run.outcome, run.description, run.max_oob) for run in runs}
    assert len(verdicts) == 1, verdicts  # identical on every path
    ((outcome, description, max_oob),) = verdicts
    if share < 1:
        assert (outcome, max_oob) == ("PASS", 0.0)
    else:
        assert outcome == "FAIL"
        assert description.startswith("drove off the road")
        # the share off the road is the segment beyond the border (the 128-gon misses it)
        assert max_oob == pytest.approx(OOB_FLOOR * share**1.5, rel=0.01)


def test_a_real_crossing_reports_its_share_not_a_marker() -> None:
    depth = 5e-6  # 5 µm: well inside the 128-gon's blind spot, far above the floor
    (run, *_) = _every_path(depth)
    expected = _segment_fraction(depth / RADIUS)
    assert run.outcome == "FAIL"
    assert run.max_oob == pytest.approx(expected, rel=1e-6)
    assert expected > 100 * OOB_FLOOR
    assert not math.isclose(run.max_oob, 1e-12)
