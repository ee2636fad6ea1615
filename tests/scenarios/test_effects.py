"""Every perturbation and obstacle changes the episode as documented (reference path, noise
off unless noise is the point: one short M2 episode each)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pytest_enps.psystem import Model
from pytest_enps.roads import Road
from pytest_enps.scenarios import Box, Cylinder, Perturbations, Scenario
from pytest_enps.sim import Limits, World, drive, drive_many
from pytest_enps.sim._compiled import covers
from pytest_enps.sim.bindings import Binding
from tests.scenarios.conftest import QUIET


def _drive(straight: Road, m2: Model, limits: Limits = QUIET, obstacles=(), **changes: object):  # type: ignore[no-untyped-def]
    scenario = Scenario(straight, tuple(obstacles), Perturbations(**changes))  # type: ignore[arg-type]
    return drive(scenario, m2, limits=limits, compiled=False)


def test_a_plain_scenario_drives_exactly_as_its_road(straight: Road, m2: Model) -> None:
    a = drive(straight, m2, seed=3, compiled=False)
    b = drive(Scenario(straight), m2, seed=3, compiled=False)
    assert a.outcome == b.outcome == "PASS"
    assert np.array_equal(a.poses, b.poses)
    assert np.array_equal(a.sensors, b.sensors)


def test_a_weak_left_wheel_turns_the_robot_left(straight: Road, m2: Model) -> None:
    healthy = _drive(straight, m2)
    weak = _drive(straight, m2, left_gain=0.8)
    # the wheels turn at their gains: 0.8 × the commanded 1 rad/s cruise
    assert tuple(weak.wheels[0]) == (0.8, 1.0)
    assert tuple(healthy.wheels[0]) == (1.0, 1.0)
    turn = weak.poses[1, 2] - healthy.poses[1, 2]
    assert turn == pytest.approx(0.2 * 0.02 / 0.052 * 0.032, rel=1e-6)  # ω = r (vr − vl) / axle
    right = _drive(straight, m2, right_gain=0.8)
    assert tuple(right.wheels[0]) == (1.0, 0.8)
    assert right.poses[1, 2] - healthy.poses[1, 2] == pytest.approx(-turn, rel=1e-6)


def test_wheel_gains_stay_within_the_motors_limit(straight: Road, m2: Model) -> None:
    run = _drive(straight, m2, cruise_speed=6.0, left_gain=2.0)
    assert tuple(run.wheels[0]) == (6.28, 6.0)


def test_the_cruise_speed_is_the_models_constant(straight: Road, m2: Model) -> None:
    run = _drive(straight, m2, cruise_speed=2.5)
    assert tuple(run.wheels[0]) == (2.5, 2.5)
    assert run.passed
    assert run.steps < _drive(straight, m2).steps / 2


def test_a_dead_sensor_reads_0_and_a_stuck_one_its_value(straight: Road, m2: Model) -> None:
    dead = _drive(straight, m2, stuck_sensor="ps2")
    assert np.all(dead.sensors[:, 2] == 0.0)
    assert np.all(dead.sensors[:, 3] > 0.0)
    stuck = _drive(straight, m2, stuck_sensor="ps0", stuck_value=500.0)
    assert np.all(stuck.sensors[:, 0] == 500.0)
    # M2 reads ps0 (front right) at 500 as a wall 2 cm ahead: it turns away for ever
    assert stuck.outcome == "FAIL"
    assert stuck.description.startswith("stuck")


def test_gain_and_bias_scale_and_shift_every_reading(straight: Road, m2: Model) -> None:
    healthy = _drive(straight, m2).sensors[0]
    gained = _drive(straight, m2, sensor_gain=2.0, sensor_bias=-10.0).sensors[0]
    assert gained == pytest.approx(np.clip(2.0 * healthy - 10.0, 0.0, 4095.0), rel=1e-12)
    floored = _drive(straight, m2, sensor_bias=-4095.0).sensors[0]
    assert np.all(floored == 0.0)


def test_the_noise_scale_scales_the_noise(straight: Road, m2: Model) -> None:
    noisy = Limits(noise=True)
    quiet = _drive(straight, m2).sensors[0]
    once = _drive(straight, m2, noisy).sensors[0] - quiet
    twice = _drive(straight, m2, noisy, noise_scale=2.0).sensors[0] - quiet
    assert np.all(once != 0.0)
    assert twice == pytest.approx(2.0 * once, rel=1e-9)
    assert np.array_equal(_drive(straight, m2, noisy, noise_scale=0.0).sensors[0], quiet)


def test_the_start_pose_is_offset_and_turned(straight: Road, m2: Model) -> None:
    run = _drive(straight, m2, start_offset=0.03, start_heading=-0.4)
    x, y, heading = run.poses[0]
    assert (x, y) == pytest.approx((0.237, 1.03))
    assert heading == pytest.approx(-0.4)
    assert run.lateral[0] == pytest.approx(0.03)
    # left of a road heading north is west
    north = Road.from_points([(1.0, 0.2), (1.0, 0.6)])
    x, y, heading = _drive(north, m2, start_offset=0.03, start_heading=0.2).poses[0]
    assert (x, y) == pytest.approx((0.97, 0.237))
    assert heading == pytest.approx(math.pi / 2 + 0.2)


def test_the_border_reflection_changes_what_the_side_sensors_read(
    straight: Road, m2: Model
) -> None:
    world = World.from_scenario(
        Scenario(straight, perturbations=Perturbations(border_reflection=1.0))
    )
    assert np.all(world.segments.reflection[: len(world.segments)] == 1.0)
    near = dict(start_offset=0.05)
    dark = _drive(straight, m2, **near).sensors[0]
    white = _drive(straight, m2, border_reflection=1.0, **near).sensors[0]
    assert white[5] > dark[5]  # ps5 looks left at the near border


def test_the_road_width_perturbation_narrows_the_road(straight: Road, m2: Model) -> None:
    run = _drive(straight, m2, road_width=0.1)
    assert run.road_width == 0.1
    assert run.passed
    assert run.min_clearance == pytest.approx(0.05 - 0.037)


@pytest.mark.parametrize(
    ("obstacle", "half"), [(Box(0.5, 0.0, 0.03, 0.02), 0.015), (Cylinder(0.5, 0.0, 0.01), 0.01)]
)
def test_touching_an_obstacle_is_a_collision_fail(
    straight: Road, m2: Model, obstacle: Box | Cylinder, half: float
) -> None:
    run = _drive(straight, m2, obstacles=[obstacle])
    x, y = run.poses[-1, :2]
    assert run.outcome == "FAIL"
    assert run.description == f"collision with an obstacle at {100 * (x - 0.2) / 0.4:.0f} %"
    solid = obstacle.solid(straight)
    # it stopped at the first step its body touched the solid (``half`` from its centre ahead)
    step = 0.02 * 0.032
    assert 0.037 + half - step < math.hypot(x - solid.x, y - solid.y) <= 0.037 + half


def test_obstacles_are_seen_by_their_own_reflection(straight: Road) -> None:
    def front(reflection: float, kind: type[Box] | type[Cylinder] = Box) -> list[float]:
        size = {"length": 0.02, "width": 0.06} if kind is Box else {"radius": 0.03}
        world = World.from_scenario(
            Scenario(straight, (kind(0.5, 0.0, **size, reflection=reflection),))
        )  # type: ignore[arg-type]
        # the front sensors 1.5 cm short of the solid's near face, heading at it
        face = 0.4 - (0.01 if kind is Box else 0.03)
        readings = world.sense(face - 0.045, 1.0, 1.0, 0.0, None)
        return [float(readings[0]), float(readings[7])]

    white, dark = front(1.0), front(0.3)
    assert white[0] > dark[0] > 67.19
    assert white[1] > dark[1] > 67.19
    assert min(front(1.0, Cylinder)) > 67.19
    assert front(1.0) == pytest.approx(front(1.0)[::-1], rel=1e-2)  # symmetric sensors


def test_drive_many_runs_perturbed_scenarios_on_the_reference_path(
    straight: Road, m2: Model
) -> None:
    weak = Scenario(straight, perturbations=Perturbations(left_gain=0.8))
    offset = Scenario(straight, perturbations=Perturbations(start_offset=0.02))
    runs = drive_many([weak, offset, straight], m2, limits=QUIET, compiled=False)
    for scenario, run in zip((weak, offset, straight), runs, strict=True):
        alone = drive(scenario, m2, limits=QUIET, compiled=False)
        assert np.array_equal(run.poses, alone.poses)
        assert run.outcome == alone.outcome
    assert tuple(runs[0].wheels[0]) == (0.8, 1.0)


def test_the_compiled_loop_covers_every_scenario_world(straight: Road) -> None:
    binding = Binding()

    def world(**changes: object) -> World:
        return World.from_scenario(Scenario(straight, perturbations=Perturbations(**changes)))  # type: ignore[arg-type]

    assert covers(world(), binding)
    geometry = {"start_offset": 0.01, "border_reflection": 0.5, "road_width": 0.15}
    for change in ({"left_gain": 0.9}, {"noise_scale": 2.0}, {"stuck_sensor": "ps1"},
                   {"sensor_gain": 1.1}, {"sensor_bias": 1.0}, {"cruise_speed": 2.0},
                   geometry):  # fmt: skip
        assert covers(world(**change), binding), change
    boxed = World.from_scenario(Scenario(straight, (Box(0.5, 0.0), Cylinder(0.7, 0.05))))
    assert covers(boxed, binding)
    # the lockstep still applies no faults: drive_many sends those worlds to the reference
    assert world(left_gain=0.9).needs_reference
    assert not boxed.needs_reference


def test_both_sensing_paths_apply_the_faults_alike(straight: Road) -> None:
    faults = Perturbations(noise_scale=3.0, sensor_gain=1.5, sensor_bias=-20.0, stuck_sensor="ps6",
                           stuck_value=321.0)  # fmt: skip
    world = World.from_scenario(Scenario(straight, (Box(0.5, 0.0),), faults))
    noise = np.linspace(-1.0, 1.0, 8)
    x, y = 0.35, 1.0
    near = world.nearby(x, y)
    seen = world.nearby_one(x, y, near)[1]
    one = world.sense_one(x, y, 1.0, 0.0, noise.tolist(), seen)
    many = world.sense(x, y, 1.0, 0.0, noise)
    assert one == pytest.approx(many.tolist(), rel=1e-12)
    assert one[6] == 321.0
    healthy = World.from_scenario(Scenario(straight, (Box(0.5, 0.0),)))
    plain = healthy.sense(x, y, 1.0, 0.0, 3.0 * noise)
    assert many[0] == pytest.approx(max(1.5 * plain[0] - 20.0, 0.0), rel=1e-12)
