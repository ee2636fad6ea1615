"""The scenario minimiser: drop, shrink, square and move obstacles, reset and ease the
perturbations, then simplify the road; the result is locally minimal."""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from pathlib import Path

import pytest

from pytest_enps.cli import main
from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import Road
from pytest_enps.scenarios import (
    Box,
    Cylinder,
    Perturbations,
    Scenario,
    read_scenario,
    validate_scenario,
    write_scenario,
)
from pytest_enps.search import SimEvaluator
from pytest_enps.search.shrink_scenario import (
    minimise_scenario,
    minimise_scenario_by,
    scenario_steps,
)
from tests.scenarios.conftest import MODELS

BENT = Road.from_points([(0.2, 1.0), (0.5, 1.0), (0.8, 1.1), (1.0, 1.1)])

Oracle = Callable[[Scenario], bool]


def _batch(oracle: Oracle) -> Callable[[Sequence[Scenario]], list[bool]]:
    return lambda scenarios: [oracle(s) for s in scenarios]


def _wide_box(s: Scenario) -> bool:
    return any(isinstance(ob, Box) and ob.width >= 0.012 for ob in s.obstacles)


def _weak_left(s: Scenario) -> bool:
    return s.perturbations.left_gain <= 0.85


def _assert_locally_minimal(result: Scenario, oracle: Oracle) -> None:
    steps = scenario_steps(result)
    assert steps  # there were steps to try: the road's own at least
    assert [name for name, candidate in steps if oracle(candidate)] == []


START = Scenario(
    BENT,
    (Cylinder(0.25, 0.06, 0.015), Box(0.5, 0.02, 0.04, 0.03, 0.4), Box(0.75, -0.05, 0.02, 0.02)),
    Perturbations(left_gain=0.7, sensor_bias=50.0, stuck_sensor="ps3", stuck_value=900.0),
)


def test_the_start_is_a_valid_failing_scenario() -> None:
    assert validate_scenario(START).valid
    assert _weak_left(START)
    assert _wide_box(START)


def test_a_fault_alone_shrinks_to_its_boundary_on_the_simplest_road() -> None:
    oracle = lambda s: _weak_left(s) or _wide_box(s)  # noqa: E731
    assert oracle(START)
    result, trail, runs, _ = minimise_scenario_by(START, _batch(oracle))
    assert result.obstacles == ()
    assert result.perturbations == Perturbations(left_gain=0.85)
    assert len(result.road.points) < len(BENT.points)
    assert trail[:3] == ["drop obstacle 0", "drop obstacle 0", "drop obstacle 0"]
    assert runs >= len(trail)
    _assert_locally_minimal(result, oracle)


def test_an_obstacle_shrinks_to_the_smallest_square_box_at_the_border() -> None:
    assert _wide_box(START)
    result, trail, _, _ = minimise_scenario_by(START, _batch(_wide_box))
    (box,) = result.obstacles
    assert isinstance(box, Box)
    assert (box.length, box.width, box.angle) == (0.001, 0.012, 0.0)
    assert result.perturbations == Perturbations()
    assert "move obstacle 0 to 0 m from its border" in trail
    assert abs(box.offset) == pytest.approx(result.road.width / 2 - 0.006)  # at the border
    _assert_locally_minimal(result, _wide_box)


def test_every_step_is_valid_and_strictly_simpler() -> None:
    steps = scenario_steps(START)
    names = [name for name, _ in steps]
    assert names[:3] == ["drop obstacle 0", "drop obstacle 1", "drop obstacle 2"]
    assert "reset stuck_sensor" in names
    assert "reset stuck_value" not in names  # goes with its sensor
    assert "halve left_gain to 0.85" in names
    assert "ease left_gain to 0.71" in names
    assert any(name.startswith("road: ") for name in names)
    reset = dict(steps)["reset stuck_sensor"]
    assert reset.perturbations.stuck_sensor is None
    assert reset.perturbations.stuck_value == 0.0


def test_a_blocking_step_is_never_tried() -> None:
    # the cylinder 1 mm from the road's right border: moving it onto the border is the only
    # move, and wider boxes on the other side would block the corridor
    near = Scenario(BENT, (Box(0.5, 0.0, 0.02, 0.021),))
    for _name, candidate in scenario_steps(near):
        assert candidate.obstacles == () or candidate.obstacles[0].width <= 0.021


def test_a_passing_or_invalid_scenario_is_refused(straight: Road) -> None:
    evaluator = SimEvaluator.for_model(MODELS / "m2.pep")
    with pytest.raises(EnpsInputError, match="does not fail at simulator seed 0"):
        # (perturbed: the reference episode, no compiled loop to load for one run)
        minimise_scenario(
            Scenario(straight, perturbations=Perturbations(noise_scale=0.5)), evaluator
        )
    blocked = Scenario(straight, (Box(0.5, 0.0, 0.03, 0.15),))
    with pytest.raises(EnpsInputError, match="the scenario is invalid"):
        minimise_scenario(blocked, evaluator)


def test_enps_shrink_minimises_a_scenario_file_with_m2(
    straight: Road, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    start = Scenario(straight, perturbations=Perturbations(stuck_sensor="ps0", stuck_value=120.0))
    path = write_scenario(start, tmp_path / "stuck.json")
    out = tmp_path / "min.json"
    status = main(["shrink", str(MODELS / "m2.pep"), "--road", str(path), "--out", str(out)])
    line = capsys.readouterr().out.strip()
    assert status == 0
    assert line.startswith("FAIL: stuck: 0 → 0 obstacles, 2 → 2 perturbations ")
    assert "(stuck_sensor=ps0, stuck_value=110)" in line
    document = json.loads(out.read_text())
    assert document["test_outcome"] == "FAIL"
    assert document["sim_seed"] == 0
    assert document["minimised"]["trail"] == ["ease stuck_value to 110"]
    assert read_scenario(out).perturbations == Perturbations(stuck_sensor="ps0", stuck_value=110.0)
