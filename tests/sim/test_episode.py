from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import pytest

from pytest_enps.sim import Limits, Obstacle, World, drive
from pytest_enps.sim.run import EXECUTION_DATA_FIELDS
from pytest_enps.sim.shapes import straight_spine, world_from_spine
from tests.sim.conftest import Constant


@pytest.fixture(autouse=True, params=["compiled", "python"])
def single_path(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    """Every episode test runs on both single paths: the compiled loop ``drive`` uses for a
    model, and its plain-Python reference loop (the compiled one switched off)."""
    if request.param == "python":
        monkeypatch.setenv("ENPS_COMPILED", "0")
    return str(request.param)


def test_both_models_pass_a_straight_road(straight: World, m1: Path, m2: Path) -> None:
    for model in (m1, m2):
        run = drive(straight, model, seed=3)
        assert run.outcome == "PASS", run
        assert run.progress == pytest.approx(1 - 0.074, abs=0.002)
        assert run.max_oob == 0.0
        assert run.max_lateral < 1e-9


def test_model_1_leaves_a_tight_bend_model_2_keeps_it(bend: World, m1: Path, m2: Path) -> None:
    one = drive(bend, m1, seed=0)
    assert one.outcome == "FAIL"
    assert one.description.startswith("drove off the road at ")
    assert one.max_oob > 0.0
    assert one.min_clearance < 0.0
    two = drive(bend, m2, seed=0)
    assert two.outcome == "PASS", two
    assert two.min_clearance > 0.0


def test_run_records_and_serialises(bend: World, m2: Path, tmp_path: Path) -> None:
    run = drive(bend, m2, seed=1, limits=Limits(record_variables=True))
    assert run.poses.shape == (run.steps + 1, 3)
    assert run.gps.shape == (run.steps + 1, 2)
    assert run.sensors.shape == (run.steps, 8)
    assert run.wheels.shape == (run.steps, 2)
    assert run.variables is not None
    assert len(run.variables["lw"]) == run.steps
    assert run.sim_time == pytest.approx(run.steps * 0.032)
    # GPS sits 9.5 mm behind the axle centre
    dx, dy = run.poses[5, :2] - run.gps[5]
    assert math.hypot(dx, dy) == pytest.approx(0.0095)
    data = json.loads(run.to_json(tmp_path / "run.json"))
    for key in ("outcome", "description", "progress", "max_oob", "steps", "sim_time"):
        assert key in data
    assert len(data["trajectory"]) == run.steps + 1
    assert data["trajectory_columns"] == ["t", "x", "y", "theta", "gps_x", "gps_y"]
    records = run.execution_data()
    assert len(records) == run.steps + 1
    assert len(records[0]) == len(EXECUTION_DATA_FIELDS)


def test_same_seed_same_run_and_noise_can_be_switched_off(bend: World, m2: Path) -> None:
    # 8 s of driving (250 steps, into the bend) show both: cheaper than the whole bend
    short = Limits(seconds_per_metre=0.0, min_time_limit=8.0)
    a, b = drive(bend, m2, seed=7, limits=short), drive(bend, m2, seed=7, limits=short)
    assert a.steps == 250
    assert (a.poses == b.poses).all()
    quiet = drive(bend, m2, seed=7, limits=replace(short, noise=False))
    assert set(quiet.sensors[:20].ravel()) == {67.19}


def test_non_finite_speed_is_an_error_naming_variable_and_step(straight: World) -> None:
    run = drive(straight, Constant(math.nan, 1.0))
    assert run.outcome == "ERROR"
    assert run.description == "non-finite speed lw = nan at step 1"


def test_standing_still_is_stuck(straight: World) -> None:
    run = drive(straight, Constant(0.0, 0.0))
    assert run.outcome == "FAIL"
    assert run.description == "stuck at 4 %: no progress for 60 s"
    assert run.sim_time == pytest.approx(60.0, abs=0.04)


def test_slow_progress_times_out(straight: World) -> None:
    run = drive(straight, Constant(1.0, 1.0), limits=Limits(seconds_per_metre=10, min_time_limit=0))
    assert run.outcome == "FAIL"
    assert run.description.startswith("timeout at ")
    assert run.sim_time == pytest.approx(10 * straight.spine.length, abs=0.04)


def test_wheel_speeds_are_clamped(straight: World) -> None:
    run = drive(straight, Constant(100.0, 100.0))
    assert run.outcome == "PASS"
    assert run.wheels.max() == 6.28


def test_collision_with_an_obstacle_ends_the_run() -> None:
    world = world_from_spine(straight_spine(1.0), obstacles=[Obstacle(0.5, 0.0, 0.01, 0.1)])
    run = drive(world, Constant(2.0, 2.0))
    assert run.outcome == "FAIL"
    assert run.description.startswith("collision with an obstacle at ")
    assert run.poses[-1, 0] == pytest.approx(0.5 - 0.005 - 0.037, abs=0.002)


def test_oob_tolerance_lets_the_body_overhang(straight: World) -> None:
    veer = Constant(1.0, 1.05)  # drifts left
    strict = drive(straight, veer)
    loose = drive(straight, veer, limits=Limits(oob_tolerance=0.5))
    assert strict.outcome == loose.outcome == "FAIL"
    assert strict.max_oob < 0.05
    assert 0.5 < loose.max_oob < 0.6
    assert loose.steps > strict.steps
    with pytest.raises(ValueError, match="OOB tolerance"):
        Limits(oob_tolerance=1.5)


def test_invalid_roads_never_run(m2: Path) -> None:
    from pytest_enps.roads import Road

    loop = Road.from_points([(1, 1), (2, 1), (2, 1.5), (1.5, 0.5)])
    run = drive(loop, m2)
    assert run.outcome == "INVALID"
    assert run.description == "The road is self-intersecting"
    assert run.steps == 0
    assert drive(Road.from_points([(1, 1), (1.5, 1), (2, 1)]), m2).passed


def test_spine_tracking_keeps_up_with_a_fast_robot_on_a_dense_spine() -> None:
    dense = world_from_spine(straight_spine(0.5, step=0.0005))
    assert dense.track_window >= 9  # 4 mm per step at full speed over 0.5 mm segments
    run = drive(dense, Constant(6.28, 6.28))
    assert run.outcome == "PASS"
    assert run.max_lateral < 1e-12


def test_error_and_invalid_runs_serialise(straight: World, m2: Path) -> None:
    from pytest_enps.roads import Road

    error = drive(straight, Constant(math.nan, 1.0))
    data = json.loads(error.to_json())
    assert data["wheels"][-1] == [None, None]
    assert len(error.execution_data()) == error.steps + 1
    invalid = drive(Road.from_points([(1, 1), (2, 1), (2, 1.5), (1.5, 0.5)]), m2)
    data = json.loads(invalid.to_json())
    assert data["outcome"] == "INVALID"
    assert data["trajectory"] == []
    assert invalid.execution_data() == []
