"""CMA-ES and NSGA-II in the unit cube: they optimise, and their JSON state resumes exactly."""

from __future__ import annotations

import json

import numpy as np

from pytest_enps.tune.objectives import Figures, front
from pytest_enps.tune.optimisers import CmaEs, Nsga2, optimiser_from_state

TARGET = np.array([0.2, 0.7, 0.4])


def _sphere(point: list[float]) -> list[float]:
    return [float(np.sum((np.array(point) - TARGET) ** 2))]


def _run(optimiser: CmaEs | Nsga2, generations: int, f: object) -> list[list[float]]:
    seen = []
    for _ in range(generations):
        points = optimiser.ask()
        values = [f(p) for p in points]  # type: ignore[operator]
        optimiser.tell(points, values)
        seen += values
    return seen


def test_cma_es_finds_the_minimum_of_a_sphere() -> None:
    optimiser = CmaEs([0.9, 0.1, 0.9], 0.3, 8, seed=1)
    values = _run(optimiser, 40, _sphere)
    assert min(v[0] for v in values) < 1e-6
    assert np.allclose(optimiser.centroid, TARGET, atol=1e-3)


def test_cma_es_state_is_json_and_resumes_exactly() -> None:
    whole = CmaEs([0.5, 0.5, 0.5], 0.3, 6, seed=4)
    _run(whole, 3, _sphere)
    cut = CmaEs([0.5, 0.5, 0.5], 0.3, 6, seed=4)
    _run(cut, 2, _sphere)
    resumed = optimiser_from_state(json.loads(json.dumps(cut.state())))
    _run(resumed, 1, _sphere)
    assert resumed.state() == whole.state()
    assert resumed.ask() == whole.ask()


def test_the_same_seed_gives_the_same_samples_and_another_seed_others() -> None:
    assert CmaEs([0.5] * 3, 0.3, 6, seed=2).ask() == CmaEs([0.5] * 3, 0.3, 6, seed=2).ask()
    assert CmaEs([0.5] * 3, 0.3, 6, seed=2).ask() != CmaEs([0.5] * 3, 0.3, 6, seed=3).ask()


def _two(point: list[float]) -> list[float]:
    """Schaffer's problem on the first coordinate: the front is x in [0, 1] of (x², (x−1)²)."""
    x = point[0]
    return [x * x + 0.1 * point[1], (x - 1) ** 2 + 0.1 * point[1]]


def test_nsga2_spreads_over_the_front_and_resumes_exactly() -> None:
    optimiser = Nsga2([0.5, 0.5], 12, seed=0)
    _run(optimiser, 2, _two)
    copy = optimiser_from_state(json.loads(json.dumps(optimiser.state())))
    _run(optimiser, 28, _two)
    _run(copy, 28, _two)
    assert copy.state() == optimiser.state()
    members = optimiser.state()["members"]
    xs = sorted(p[0] for p, _ in members)
    costs = sorted(p[1] for p, _ in members)  # the second coordinate only costs
    assert costs[len(costs) // 2] < 0.01
    assert costs[-1] < 0.1
    assert xs[0] < 0.1
    assert xs[-1] > 0.9
    results = [Figures(1, 1, v[0], v[1], 0.0) for _, v in members]
    assert len(front(results, ["badness", "time"])) >= 10


def test_nsga2_starts_from_the_given_point() -> None:
    assert Nsga2([0.25, 0.75], 8, seed=0).ask()[0] == [0.25, 0.75]
