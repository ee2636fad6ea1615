from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pytest_enps.psystem import load
from pytest_enps.sim import Limits, Obstacle, World, drive
from pytest_enps.sim.batch import drive_many
from pytest_enps.sim.shapes import curved_roads, straight_spine, world_from_spine


@pytest.fixture(scope="module", params=[True, False], ids=["compiled", "numpy-lockstep"])
def compiled(request: pytest.FixtureRequest) -> bool:
    """Every batch test runs on both batch paths: the compiled loop and the numpy lockstep."""
    return bool(request.param)


def _same(a, b) -> None:  # type: ignore[no-untyped-def]
    assert (a.outcome, a.description, a.steps) == (b.outcome, b.description, b.steps)
    assert np.array_equal(a.poses, b.poses)
    assert np.array_equal(a.sensors, b.sensors)
    assert np.array_equal(a.wheels, b.wheels, equal_nan=True)
    assert a.min_clearance == b.min_clearance
    assert a.max_oob == b.max_oob


@pytest.mark.parametrize("name", ["m1.pep", "m2.pep"])
@pytest.mark.parametrize(
    ("compiled", "tail"),
    [(True, 0), (False, 0), (False, 2), (False, 5)],  # lockstep: alone, the last two handed
    ids=["compiled", "lockstep", "lockstep-tail-2", "lockstep-tail-5"],  # over, all at step 1
)
def test_batches_equal_single_runs(
    name: str, tail: int, bend: World, straight: World, compiled: bool
) -> None:
    model = load(Path(__file__).parents[2] / "models" / name)
    worlds = [bend, straight, *_CURVED]
    seeds = [0, 1, 2, 3, 4]
    many = drive_many(worlds, model, seeds=seeds, tail=tail, compiled=compiled)
    for i, (world, seed, run) in enumerate(zip(worlds, seeds, many, strict=True)):
        key = (name, i, seed)  # the reference runs, shared by the four batch paths
        if key not in _SINGLE:
            _SINGLE[key] = drive(world, model, seed=seed, compiled=False)
        _same(_SINGLE[key], run)


_CURVED = curved_roads(3, seed=11)
_SINGLE: dict[tuple[str, int, int], object] = {}


def test_handover_resumes_mid_episode_with_noise_blocks_and_variables(
    m2: Path, compiled: bool
) -> None:
    """Handed over at step 300, past a noise-block boundary (256), recording variables."""
    model = load(m2)
    short, long = world_from_spine(straight_spine(0.55)), world_from_spine(straight_spine(1.2))
    limits = Limits(record_variables=True)
    lockstep = drive_many(
        [short, long], model, seeds=[3, 4], limits=limits, tail=0, compiled=compiled
    )
    mixed = drive_many([short, long], model, seeds=[3, 4], limits=limits, tail=1, compiled=compiled)
    assert 256 < lockstep[0].steps < lockstep[1].steps
    for world, seed, a, b in zip([short, long], [3, 4], lockstep, mixed, strict=True):
        single = drive(world, model, seed=seed, limits=limits, compiled=False)
        for run in (a, b):
            _same(single, run)
            assert single.variables is not None
            assert run.variables is not None
            for name, values in single.variables.items():
                assert np.array_equal(values, run.variables[name]), name


def test_lockstep_obstacles_tolerance_and_variables(m2: Path, compiled: bool) -> None:
    blocked = world_from_spine(straight_spine(0.6), obstacles=[Obstacle(0.4, 0.05, 0.01, 0.03)])
    dense = world_from_spine(straight_spine(0.3, step=0.0005))  # a wider tracking window
    worlds = [blocked, dense, world_from_spine(straight_spine(0.3))]
    limits = Limits(oob_tolerance=0.3, record_variables=True, noise=False)
    model = load(m2)
    for tail in (0, 3):
        many = drive_many(worlds, model, seeds=5, limits=limits, tail=tail, compiled=compiled)
        _same_as_single(worlds, many, model, limits)


def _same_as_single(worlds, many, model, limits) -> None:  # type: ignore[no-untyped-def]
    for world, run in zip(worlds, many, strict=True):
        single = drive(world, model, seed=5, limits=limits, compiled=False)
        _same(single, run)
        assert single.variables is not None
        assert run.variables is not None
        assert np.array_equal(single.variables["lw"], run.variables["lw"])


def test_invalid_roads_in_a_batch_are_reported_in_place(
    straight: World, m1: Path, compiled: bool
) -> None:
    from pytest_enps.roads import Road

    loop = Road.from_points([(1, 1), (2, 1), (2, 1.5), (1.5, 0.5)])
    runs = drive_many([loop, straight], m1, seeds=[0, 1], compiled=compiled)
    assert [run.outcome for run in runs] == ["INVALID", "PASS"]
    _same(runs[1], drive(straight, m1, seed=1, compiled=False))


@settings(max_examples=3, deadline=None)
@given(
    st.lists(st.integers(0, 2**16), min_size=1, max_size=3),
    st.floats(0.25, 0.6),
    st.floats(1.0, 3.0),
    st.integers(0, 3),
)
def test_lockstep_equals_single_runs_on_random_bends(
    compiled: bool, seeds: list[int], radius: float, angle: float, tail: int
) -> None:
    from pytest_enps.sim.shapes import arc_spine

    model = load(Path(__file__).parents[2] / "models" / "m2.pep")
    worlds = [world_from_spine(arc_spine(radius + 0.05 * i, angle)) for i in range(len(seeds))]
    for world, seed, run in zip(
        worlds,
        seeds,
        drive_many(worlds, model, seeds=seeds, tail=tail, compiled=compiled),
        strict=True,
    ):
        _same(drive(world, model, seed=seed, compiled=False), run)


def test_lockstep_error_names_the_failing_program(
    tmp_path: Path, straight: World, compiled: bool
) -> None:
    from pytest_enps.sim import Binding

    model = tmp_path / "inf.pep"
    model.write_text(
        "inf = { H = {a}; structure = [a ]a; a = { var = {s1, lw, rw};"
        " pr = {1 / s1 + 0 * (lw + rw) -> 1|lw}; var0 = (0, 0, 0); }; }"
    )
    binding = Binding(sensors=(("s1", "ps7"),), constants={})
    (run,) = drive_many([straight], model, binding=binding, compiled=compiled)
    assert run.outcome == "ERROR"
    assert run.description == (
        "division by zero in membrane `a` program 1 `1 / s1 + 0 * (lw + rw) -> 1|lw` at step 1"
        f" ({model}:1:68)"
    )
    _same(run, drive(straight, model, binding=binding, compiled=False))


def test_lockstep_with_the_motors_swapped(
    m2: Path, bend: World, straight: World, compiled: bool
) -> None:
    """Speeds read from rows that are not in (left, right) order: the general path."""
    from pytest_enps.sim import Binding

    swapped = Binding(left="rw", right="lw")
    model = load(m2)
    worlds = [bend, straight]
    many = drive_many(worlds, model, binding=swapped, seeds=[1, 2], tail=0, compiled=compiled)
    for world, seed, run in zip(worlds, [1, 2], many, strict=True):
        _same(drive(world, model, binding=swapped, seed=seed, compiled=False), run)
    assert many[0].outcome == "FAIL"  # steering the wrong way
