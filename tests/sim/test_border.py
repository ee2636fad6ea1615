"""The oracle at a border, on every episode path (single, compiled, lockstep, compiled batch).

A controller that drives dead straight (equal constant wheel speeds, no noise) runs along a road
whose spine jogs sideways, so that on the second straight its body passes the right border at a
chosen clearance: just inside (+1 µm) passes, touching (clearance 0 to rounding) passes, just
outside (−1 µm, far beyond any floor for rounding noise) fails.  Turned so that the border
faces the middle of an edge of the polygonised body disc, the overlap shows no area at all:
the exact distance alone must say the robot left the road (the floor that turns a touch the
polygon misses into an OOB fraction > 0, kept in three copies: single, compiled, lockstep)."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from pytest_enps.psystem import load
from pytest_enps.robot.epuck import EPUCK as ROBOT
from pytest_enps.sim import Binding, Limits, Run, World, _compiled, drive
from pytest_enps.sim.batch import drive_many
from pytest_enps.sim.shapes import world_from_spine

WIDTH = 0.25
#: Two membranes, one program each: both wheels get 2 every step, whatever the sensors say.
STRAIGHT_AHEAD = (
    "ahead = { H = {a, b}; structure = [a [b ]b ]a;"
    " a = { var = {s1, lw}; pr = {2 + 0 * s1 + 0 * lw -> 1|lw}; var0 = (0, 0); };"
    " b = { var = {s2, rw}; pr = {2 + 0 * s2 + 0 * rw -> 1|rw}; var0 = (0, 0); }; }"
)
BINDING = Binding(sensors=(("s1", "ps7"), ("s2", "ps0")), constants={})
#: A road direction in which the border faces the middle of an edge of the polygonised body
#: disc (``World.oob_fraction``: 128 sides, so any odd multiple of π/128), chosen so that the
#: polygon overlap at the first pose over the border is exactly 0.0, not 1e-16 of rounding.
FACING_AN_EDGE = 3 * math.pi / 128

Path_ = Callable[[World, Path], Run]
PATHS: dict[str, Path_] = {
    "single": lambda w, m: drive(w, m, binding=BINDING, limits=Limits(noise=False),
                                 compiled=False),
    "compiled": lambda w, m: drive(w, m, binding=BINDING, limits=Limits(noise=False)),
    "lockstep": lambda w, m: drive_many([w], m, binding=BINDING, limits=Limits(noise=False),
                                        compiled=False)[0],
    "compiled-batch": lambda w, m: drive_many([w], m, binding=BINDING,
                                              limits=Limits(noise=False))[0],
}  # fmt: skip


@pytest.fixture(scope="module")
def ahead(tmp_path_factory: pytest.TempPathFactory) -> Path:
    model = tmp_path_factory.mktemp("border") / "ahead.pep"
    model.write_text(STRAIGHT_AHEAD)
    assert _compiled.plan(load(model)) is not None  # so "compiled" is the compiled loop
    return model


def grazing_world(clearance: float, angle: float = 0.0) -> World:
    """Straight along +x, a jog of 0.2 m, straight again ``half − r − clearance`` to the
    left: the robot, going on along y = 0, passes the right border at ``clearance``."""
    jog = WIDTH / 2 - ROBOT.body_radius - clearance
    first = np.linspace(0.0, 0.3, 76)
    second = np.linspace(0.5, 1.2, 176)
    spine = np.vstack([
        np.column_stack([first, np.zeros_like(first)]),
        np.column_stack([second, np.full_like(second, jog)]),
    ])  # fmt: skip
    turn = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    return world_from_spine(spine @ turn.T, width=WIDTH)


@pytest.mark.parametrize("path", list(PATHS))
@pytest.mark.parametrize(
    ("clearance", "angle"),
    [(1e-6, 0.0), (0.0, 0.0), (1e-6, FACING_AN_EDGE)],
    ids=["inside", "touching", "inside-facing-an-edge"],
)
def test_a_robot_that_stays_on_the_road_or_touches_its_border_passes(
    ahead: Path, path: str, clearance: float, angle: float
) -> None:
    run = PATHS[path](grazing_world(clearance, angle), ahead)
    assert (run.outcome, run.description) == ("PASS", "reached the end of the road")
    assert run.min_clearance == pytest.approx(clearance, abs=1e-12)  # it did graze the border
    assert run.max_oob == 0.0


@pytest.mark.parametrize("path", list(PATHS))
@pytest.mark.parametrize("angle", [0.0, FACING_AN_EDGE], ids=["at-a-vertex", "facing-an-edge"])
def test_a_robot_a_micrometre_over_the_border_fails(ahead: Path, path: str, angle: float) -> None:
    world = grazing_world(-1e-6, angle)
    run = PATHS[path](world, ahead)
    assert run.outcome == "FAIL"
    assert run.description.startswith("drove off the road at ")
    assert run.min_clearance == pytest.approx(-1e-6, abs=1e-12)
    assert run.max_oob > 0.0
    # judged at its first pose over the border, not at a later one the polygon happens to see
    clearances = [_clearance(world, float(x), float(y)) for x, y in run.poses[:, :2]]
    assert clearances[-1] == pytest.approx(-1e-6, abs=1e-12)
    assert min(clearances[:-1]) > -1e-7


def _clearance(world: World, x: float, y: float) -> float:
    near = world.nearby(x, y)
    if not near:
        return math.inf
    border, _ = world.nearby_one(x, y, near)
    return float(border - ROBOT.body_radius)


def test_facing_an_edge_the_polygon_shows_no_overlap(ahead: Path) -> None:
    # the premise of the facing-an-edge case: at the pose where the robot is judged off the
    # road only the exact distance sees the touch; the polygon's overlap is exactly nothing
    world = grazing_world(-1e-6, FACING_AN_EDGE)
    run = PATHS["single"](world, ahead)
    x, y = (float(v) for v in run.poses[-1][:2])
    border, _ = world.nearby_one(x, y, world.nearby(x, y))
    assert border - ROBOT.body_radius == pytest.approx(-1e-6, abs=1e-12)
    assert world.oob_fraction(x, y) == 0.0
