from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pytest_enps.robot import EPUCK, arc_step, twist
from pytest_enps.robot.kinematics import arc_step_many, check_time_step

speeds = st.floats(-6.28, 6.28, allow_nan=False)


def test_twist_of_the_epuck() -> None:
    assert twist(6.28, 6.28) == pytest.approx((0.1256, 0.0))
    v, omega = twist(-1.0, 1.0)
    assert v == 0.0
    assert omega == pytest.approx(2 * 0.02 / 0.052)


def test_straight_and_spin_in_place() -> None:
    x, y, c, s = arc_step(0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.032)
    assert (x, y, c, s) == pytest.approx((0.02 * 0.032, 0.0, 1.0, 0.0))
    x, y, c, s = arc_step(0.0, 0.0, 1.0, 0.0, -1.0, 1.0, 0.032)
    angle = 2 * 0.02 / 0.052 * 0.032
    assert (x, y) == pytest.approx((0.0, 0.0))
    assert (c, s) == pytest.approx((math.cos(angle), math.sin(angle)), abs=1e-15)


@given(speeds, speeds, st.floats(-math.pi, math.pi))
def test_arc_matches_the_closed_form(left: float, right: float, theta: float) -> None:
    v, omega = twist(left, right)
    dt = EPUCK.time_step
    x, y, c, s = arc_step(0.0, 0.0, math.cos(theta), math.sin(theta), left, right, dt)
    if abs(omega) > 1e-9:
        ex = v / omega * (math.sin(theta + omega * dt) - math.sin(theta))
        ey = -v / omega * (math.cos(theta + omega * dt) - math.cos(theta))
    else:
        ex, ey = v * dt * math.cos(theta), v * dt * math.sin(theta)
    assert (x, y) == pytest.approx((ex, ey), abs=1e-12)
    assert math.atan2(s, c) == pytest.approx(
        math.atan2(math.sin(theta + omega * dt), math.cos(theta + omega * dt)), abs=1e-12
    )


@given(st.lists(st.tuples(speeds, speeds), min_size=1, max_size=20))
def test_floats_and_arrays_give_identical_bits(commands: list[tuple[float, float]]) -> None:
    pose = (0.1, -0.2, 1.0, 0.0)
    poses = tuple(np.array([v]) for v in pose)
    for left, right in commands:
        pose = arc_step(*pose, left, right, 0.032)
        poses = arc_step(*poses, np.array([left]), np.array([right]), 0.032)
    assert [float(p[0]) for p in poses] == list(pose)


@given(st.lists(st.tuples(speeds, speeds), min_size=1, max_size=6))
def test_the_batch_arc_gives_the_scalar_bits(robots: list[tuple[float, float]]) -> None:
    x, y, c, s = 0.3, -0.1, math.cos(0.7), math.sin(0.7)
    batch = arc_step_many(
        *(np.full(len(robots), v) for v in (x, y, c, s)), np.array(robots).T, 0.032
    )
    for i, (left, right) in enumerate(robots):
        assert [float(p[i]) for p in batch] == list(arc_step(x, y, c, s, left, right, 0.032))


def test_too_long_time_steps_are_refused() -> None:
    check_time_step(EPUCK, 0.032)
    with pytest.raises(ValueError, match="time step"):
        check_time_step(EPUCK, 1.0)
