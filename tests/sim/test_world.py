"""The world's sensing: hand-computed ray distances beside a straight border."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pytest_enps.robot import IR_LOOKUP_TABLE
from pytest_enps.sim import Obstacle
from pytest_enps.sim.shapes import straight_spine, world_from_spine

TABLE = np.array(IR_LOOKUP_TABLE)
COS_PITCH = math.cos(0.16)  # rays climb 9.17°: along the ray a wall is 1/cos further away


def lut(d: float) -> float:
    """The Webots lookup table, linearly interpolated (independently of the package)."""
    return float(np.interp(d, TABLE[:, 0], TABLE[:, 1]))


@pytest.fixture(scope="module")
def white_world():  # type: ignore[no-untyped-def]
    return world_from_spine(straight_spine(1.0), border_reflection=1.0)


def test_start_pose_is_one_radius_along_the_spine(white_world) -> None:  # type: ignore[no-untyped-def]
    assert white_world.start_pose() == pytest.approx((0.037, 0.0, 1.0, 0.0))


def test_readings_beside_the_left_border(white_world) -> None:  # type: ignore[no-untyped-def]
    # Robot at (0.5, 0.054) heading +x; the left border is the line y = 0.095.
    readings = white_world.sense(0.5, 0.054, 1.0, 0.0, None)
    # ps5 sits at (0, 0.031) pointing straight left: gap 0.095 - 0.085 = 0.010 m.
    assert readings[5] == pytest.approx(lut(0.010 / COS_PITCH))
    # ps6 at (0.022, 0.025), heading 45.79°: gap 0.016 m, ray 0.016 / sin(45.79°) = 0.02232 m.
    assert readings[6] == pytest.approx(lut(0.016 / math.sin(math.radians(45.79)) / COS_PITCH))
    # ps4 at (-0.030, 0.015), heading 151.22°: gap 0.026 m, ray 0.05401 m.
    assert readings[4] == pytest.approx(lut(0.026 / math.sin(math.radians(151.22)) / COS_PITCH))
    # ps7 (heading 17.14°) needs 0.031 / sin(17.14°) = 0.105 m: out of range; the right side
    # sensors are 0.118 m or more from the right border.
    for index in (7, 0, 1, 2, 3):
        assert readings[index] == pytest.approx(67.19)


def test_dark_borders_shrink_the_range() -> None:
    world = world_from_spine(straight_spine(1.0))  # default f = 0.25
    readings = world.sense(0.5, 0.054, 1.0, 0.0, None)
    assert readings[5] == pytest.approx(lut(0.010 / COS_PITCH / 0.25))
    assert readings[6] == pytest.approx(67.19)  # 0.0223 / 0.25 is past the 0.07 m range


def test_heading_rotates_the_sensor_ring(white_world) -> None:  # type: ignore[no-untyped-def]
    # Facing -x at (0.5, -0.054): the left border is now on the robot's right side.
    readings = white_world.sense(0.5, 0.054, -1.0, 0.0, None)
    assert readings[2] == pytest.approx(lut(0.010 / COS_PITCH))
    assert readings[5] == pytest.approx(67.19)


def test_obstacles_are_seen_and_collide() -> None:
    box = Obstacle(x=0.6, y=0.0, length=0.01, width=0.1)  # faces at x = 0.595 and 0.605
    world = world_from_spine(straight_spine(1.0), obstacles=[box])
    readings = world.sense(0.5, 0.0, 1.0, 0.0, None)
    # ps0 at (0.030, -0.010), heading -17.23°: hits x = 0.595 after 0.065 / cos(17.23°).
    gap = (0.595 - 0.530) / math.cos(math.radians(17.23))
    assert readings[0] == pytest.approx(lut(gap / COS_PITCH))
    assert not world.collides(0.5, 0.0)
    assert world.collides(0.56, 0.0)


def test_footprint_fraction_outside(white_world) -> None:  # type: ignore[no-untyped-def]
    assert white_world.oob_fraction(0.5, 0.0) == 0.0
    assert white_world.oob_fraction(0.5, 0.095) == pytest.approx(0.5, abs=1e-3)
    assert white_world.oob_fraction(0.5, 0.5) == 1.0


def test_lookup_table_and_ray_pitch_are_parameters() -> None:
    from pytest_enps.robot import EPuck

    table = ((0.0, 1000.0, 0.0), (0.02, 500.0, 0.0), (0.1, 0.0, 0.0))
    robot = EPuck(ir_pitch=0.0, lookup_table=table)
    world = world_from_spine(straight_spine(1.0), border_reflection=1.0, robot=robot)
    readings = world.sense(0.5, 0.054, 1.0, 0.0, None)
    assert readings[5] == pytest.approx(1000.0 - 0.010 / 0.02 * 500.0)  # flat ray, 0.010 m
    ray6 = 0.016 / math.sin(math.radians(45.79))  # 0.0223 m: between the 0.02 and 0.1 rows
    assert readings[6] == pytest.approx(500.0 * (1 - (ray6 - 0.02) / 0.08))
    assert readings[7] == 0.0  # 0.105 m: past this table's 0.1 m range
