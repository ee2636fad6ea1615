"""The compiled loop on scenarios: obstacles and every perturbation give the reference
episode's floats, steps, verdict, reason and progress (the same exact-equality policy as for
plain roads in test_compiled.py), and contact is decided where the reference decides it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pytest_enps.psystem import Model, load, loads
from pytest_enps.roads import Road
from pytest_enps.scenarios import Box, Cylinder, Perturbations, Scenario
from pytest_enps.sim import Binding, Limits, World, _compiled, drive
from pytest_enps.sim.batch import drive_many
from pytest_enps.sim.world import world_of
from tests.sim.conftest import same_run

MODELS = Path(__file__).parents[2] / "models"
ROAD = Road.from_points([(0.2, 1.0), (0.6, 1.0)])
"""0.4 m straight along y = 1: the shortest valid road, a reference episode ~0.1 s."""
BODY = 0.037


@pytest.fixture(scope="module")
def models() -> dict[str, Model]:
    return {name: load(MODELS / f"{name}.pep") for name in ("m1", "m2")}


_same = same_run


def _check(scenario: Scenario, model: Model, seed: int = 3, limits: Limits | None = None):  # type: ignore[no-untyped-def]
    """The compiled run (alone and batched) of ``scenario``, checked against the reference."""
    world = world_of(scenario)
    assert isinstance(world, World)
    assert _compiled.covers(world, Binding())
    reference = drive(scenario, model, seed=seed, limits=limits, compiled=False)
    compiled = _compiled.drive_one(world, model, Binding(), seed, limits or Limits())
    assert compiled is not None
    _same(compiled, reference)
    (batched,) = drive_many([scenario], model, seeds=[seed], limits=limits)
    _same(batched, reference)
    return compiled


OBSTACLES = {
    "box ahead": (Box(0.5, 0.0, 0.03, 0.02),),
    "cylinder ahead": (Cylinder(0.5, 0.0, 0.01),),
    "rotated box": (Box(0.5, 0.03, 0.03, 0.02, angle=0.7),),
    "box at the road edge": (Box(0.6, 0.08, 0.03, 0.02),),
    "dark cylinder at the edge": (Cylinder(0.55, -0.075, 0.012, reflection=0.3),),
}


@pytest.mark.parametrize("name", ["m1", "m2"])
@pytest.mark.parametrize("where", list(OBSTACLES))
def test_obstacles_run_as_on_the_reference(where: str, name: str, models: dict[str, Model]) -> None:
    run = _check(Scenario(ROAD, OBSTACLES[where]), models[name])
    if where.endswith("ahead"):  # in the lane: both models hit it
        assert run.description.startswith("collision with an obstacle at ")


PERTURBATIONS: dict[str, dict[str, object]] = {
    "noise scale": {"noise_scale": 3.0},
    "no noise": {"noise_scale": 0.0},
    "dead sensor": {"stuck_sensor": "ps1"},
    "stuck sensor": {"stuck_sensor": "ps0", "stuck_value": 500.0},
    "gain and bias": {"sensor_gain": 1.6, "sensor_bias": -30.0},
    "bias to the floor": {"sensor_bias": -4095.0},
    "weak left wheel": {"left_gain": 0.8},
    "strong right wheel at the limit": {"right_gain": 2.0, "cruise_speed": 4.0},
    "cruise speed": {"cruise_speed": 2.5},
    "start offset and heading": {"start_offset": 0.03, "start_heading": -0.4},
    "white borders": {"border_reflection": 1.0},
    "narrow road": {"road_width": 0.12},
}


@pytest.mark.parametrize("change", list(PERTURBATIONS))
def test_each_perturbation_alone_runs_as_on_the_reference(
    change: str, models: dict[str, Model]
) -> None:
    # the models alternate, so that each meets perturbations that matter to it
    name = "m2" if list(PERTURBATIONS).index(change) % 2 else "m1"
    _check(Scenario(ROAD, perturbations=Perturbations(**PERTURBATIONS[change])), models[name])  # type: ignore[arg-type]


@pytest.mark.parametrize("name", ["m1", "m2"])
def test_obstacles_and_faults_combined_run_as_on_the_reference(
    name: str, models: dict[str, Model]
) -> None:
    faults = Perturbations(
        noise_scale=2.0, right_gain=0.9, sensor_gain=0.8, sensor_bias=5.0, stuck_sensor="ps5",
        stuck_value=80.0, border_reflection=0.6, road_width=0.15, cruise_speed=1.5,
        start_offset=-0.01, start_heading=0.1,
    )  # fmt: skip
    obstacles = (Box(0.7, -0.05, angle=0.3), Cylinder(0.4, 0.06, 0.01))
    run = _check(Scenario(ROAD, obstacles, faults), models[name], seed=11)
    assert run.sensors[:, 5].tolist() == [80.0] * run.steps


def test_a_long_faulty_episode_draws_its_noise_blocks_as_the_reference(
    models: dict[str, Model],
) -> None:
    """Past 2,048 steps the loop asks Python for more noise, scaled as the reference's."""
    long = Road.from_points([(0.2, 1.0), (1.6, 1.0)])
    slow = Perturbations(cruise_speed=0.6, noise_scale=1.5, left_gain=0.97)
    run = _check(Scenario(long, perturbations=slow), models["m2"], seed=2)
    assert run.steps > _compiled.NOISE_CHUNK


# A controller that drives straight along the spine (y = 1 exactly: equal wheels never
# turn), whatever it senses: contact then depends on the geometry alone.
STRAIGHT = loads(
    "straight = { H = {a, b}; structure = [a [b ]b ]a;"
    " a = { var = {s1, lw}; pr = {2 + 0 * s1 + 0 * lw -> 1|lw}; var0 = (0, 0); };"
    " b = { var = {rw}; pr = {2 + 0 * rw -> 1|rw}; var0 = (0); }; }"
)
STRAIGHT_BINDING = Binding(sensors=(("s1", "ps7"),), constants={})


def _beside(obstacle: Box | Cylinder, scenario: Scenario | None = None,
            limits: Limits | None = None):  # type: ignore[no-untyped-def]  # fmt: skip
    """The straight driver past ``obstacle`` (or in ``scenario``), compiled = reference."""
    scenario = scenario or Scenario(ROAD, (obstacle,))
    limits = limits or Limits(noise=False)
    world = world_of(scenario)
    assert isinstance(world, World)
    reference = drive(scenario, STRAIGHT, binding=STRAIGHT_BINDING, limits=limits, compiled=False)
    compiled = _compiled.drive_one(world, STRAIGHT, STRAIGHT_BINDING, 0, limits)
    assert compiled is not None
    _same(compiled, reference)
    return compiled


def _on_a_pose() -> float:
    """Where along :data:`ROAD` (a fraction) the straight driver's centre stands at a step
    near the middle: an obstacle centred there is nearest to the body at that step."""
    plain = drive(ROAD, STRAIGHT, binding=STRAIGHT_BINDING, limits=Limits(noise=False))
    x = float(plain.poses[np.argmin(np.abs(plain.poses[:, 0] - 0.4)), 0])
    return (x - 0.2) / 0.4


@pytest.mark.parametrize(
    ("gap", "hits"),
    [(-1e-9, True), (1e-9, False), (2e-6, False), (-2e-6, True)],
    ids=["touching by 1 nm", "missing by 1 nm", "missing by 2 µm", "touching by 2 µm"],
)
@pytest.mark.parametrize("kind", ["box", "cylinder"])
def test_touching_and_just_missing_an_obstacle_beside_the_path(
    kind: str, gap: float, hits: bool
) -> None:
    """The body passes an obstacle whose near side is ``gap`` beyond its radius: inside the
    loop's 1 µm band pymunk decides, outside it the loop's own distance test."""
    half = 0.01
    offset = BODY + half + gap
    if kind == "box":  # its flat side passes alongside: the gap is the nearest approach
        obstacle: Box | Cylinder = Box(0.5, offset, 0.03, 2 * half)
    else:
        obstacle = Cylinder(_on_a_pose(), offset, half)
    run = _beside(obstacle)
    assert run.description.startswith("collision") is hits
    if not hits:
        assert run.passed


def test_a_box_met_corner_first_collides_where_the_reference_does() -> None:
    """A box turned 45° beside the path: the body meets its corner, not a side."""
    corner = 0.015 * np.sqrt(2.0)  # the half diagonal of a 3 cm square
    for gap, hits in ((-1e-9, True), (1e-9, False)):
        run = _beside(Box(_on_a_pose(), BODY + corner + gap, 0.03, 0.03, angle=np.pi / 4))
        assert run.description.startswith("collision") is hits


def test_the_contact_band_is_asked_of_pymunk_only_near_an_obstacle(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Far from every obstacle the loop never leaves for pymunk; grazing one by 1 nm it
    asks on each step alongside, and only there."""
    asked: list[tuple[float, float]] = []
    collides = World.collides

    def counting(self: World, x: float, y: float) -> bool:
        asked.append((x, y))
        return collides(self, x, y)

    monkeypatch.setattr(World, "collides", counting)

    def compiled(gap: float) -> None:
        world = world_of(Scenario(ROAD, (Box(0.5, BODY + 0.01 + gap, 0.03, 0.02),)))
        assert isinstance(world, World)
        _compiled.drive_one(world, STRAIGHT, STRAIGHT_BINDING, 0, Limits(noise=False))

    compiled(2e-6)
    assert asked == []
    compiled(1e-9)
    xs = [x for x, _ in asked]
    assert 0 < len(xs) < 160  # the steps alongside the 3 cm box (0.64 mm a step), no others
    assert all(abs(x - 0.4) <= 0.015 + BODY for x in xs)


def test_drive_many_routes_faults_of_a_model_the_loop_cannot_run_to_the_reference() -> None:
    """A model the tables do not cover (sin) goes to the lockstep, but a faulty world of it
    to the reference episode: the lockstep applies no faults."""
    model = loads(
        "wave = { H = {a, b}; structure = [a [b ]b ]a;"
        " a = { var = {s1, lw}; pr = {1 + 0.001 * sin(s1) + 0 * lw -> 1|lw}; var0 = (0, 0); };"
        " b = { var = {rw}; pr = {1 + 0 * rw -> 1|rw}; var0 = (0); }; }"
    )
    assert _compiled.plan(model) is None
    weak = Scenario(ROAD, perturbations=Perturbations(left_gain=0.9))
    limits = Limits(noise=False)
    runs = drive_many([weak, ROAD], model, binding=STRAIGHT_BINDING, seeds=[1, 2], limits=limits)
    for scenario, seed, run in zip((weak, ROAD), (1, 2), runs, strict=True):
        alone = drive(scenario, model, binding=STRAIGHT_BINDING, seed=seed, limits=limits,
                      compiled=False)  # fmt: skip
        _same(run, alone)
    assert tuple(runs[0].wheels[0]) == (0.9, 1.0)


def test_a_collision_while_over_the_border_is_judged_after_the_oob_fraction() -> None:
    """The straight driver, turned towards the left border, crosses it (half the body may be
    off) and meets a box standing on it: the collision step is one that waited for shapely's
    OOB fraction first."""
    box = Box(0.75, 0.09, 0.03, 0.02)
    turned = Scenario(ROAD, (box,), Perturbations(start_offset=0.04, start_heading=0.1))
    compiled = _beside(box, turned, Limits(noise=False, oob_tolerance=0.5))
    assert compiled.description.startswith("collision with an obstacle at ")
    assert compiled.oob[-1] > 0.0
