from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pytest_enps.psystem import load
from pytest_enps.sim import Limits, Obstacle, World, drive
from pytest_enps.sim.batch import drive_many
from pytest_enps.sim.shapes import straight_spine, world_from_spine
from tests.sim.roads import curved_roads


def _same(a, b) -> None:  # type: ignore[no-untyped-def]
    assert (a.outcome, a.description, a.steps) == (b.outcome, b.description, b.steps)
    assert np.array_equal(a.poses, b.poses)
    assert np.array_equal(a.sensors, b.sensors)
    assert np.array_equal(a.wheels, b.wheels, equal_nan=True)
    assert a.min_clearance == b.min_clearance
    assert a.max_oob == b.max_oob


@pytest.mark.parametrize("name", ["m1.pep", "m2.pep"])
def test_lockstep_equals_single_runs(name: str, bend: World, straight: World) -> None:
    model = load(Path(__file__).parents[2] / "models" / name)
    worlds = [bend, straight, *curved_roads(3, seed=11)]
    seeds = [0, 1, 2, 3, 4]
    many = drive_many(worlds, model, seeds=seeds)
    for world, seed, run in zip(worlds, seeds, many, strict=True):
        _same(drive(world, model, seed=seed), run)


def test_lockstep_obstacles_tolerance_and_variables(m2: Path) -> None:
    blocked = world_from_spine(straight_spine(0.6), obstacles=[Obstacle(0.4, 0.05, 0.01, 0.03)])
    worlds = [blocked, world_from_spine(straight_spine(0.3))]
    limits = Limits(oob_tolerance=0.3, record_variables=True, noise=False)
    model = load(m2)
    many = drive_many(worlds, model, seeds=5, limits=limits)
    for world, run in zip(worlds, many, strict=True):
        single = drive(world, model, seed=5, limits=limits)
        _same(single, run)
        assert single.variables is not None
        assert run.variables is not None
        assert np.array_equal(single.variables["lw"], run.variables["lw"])
