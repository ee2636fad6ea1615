"""Shared inputs: a few roads driven by both paper models, and two tiny search campaigns of M1
(NSGA-II with one minimised counterexample, and random search).

The plugin tests run pytest in-process (pytester): :mod:`tests.inprocess` pre-imports what the
inner runs need and restores the Hypothesis profile after each."""

from __future__ import annotations

from pathlib import Path

import pytest

from pytest_enps.roads import Road
from pytest_enps.search import SearchConfig, SimEvaluator, search
from pytest_enps.search.executors import SerialExecutor
from pytest_enps.sim import Run, drive
from pytest_enps.sim.shapes import curved_roads
from tests.inprocess import project, restore_hypothesis_profile  # noqa: F401

MODELS = Path(__file__).parents[2] / "models"


@pytest.fixture(scope="session")
def models() -> dict[str, Path]:
    return {"m1": MODELS / "m1.pep", "m2": MODELS / "m2.pep"}


@pytest.fixture(scope="session")
def roads() -> list[tuple[str, Road]]:
    return [(f"curved {i + 1}", road) for i, road in enumerate(curved_roads(2))]


@pytest.fixture(scope="session")
def runs(roads: list[tuple[str, Road]], models: dict[str, Path]) -> dict[str, list[Run]]:
    return {label: [drive(road, path) for _, road in roads] for label, path in models.items()}


@pytest.fixture(scope="session")
def campaigns(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    evaluator = SimEvaluator.for_model(MODELS / "m1.pep")
    folders = {}
    for algorithm, minimise in (("nsga2", 1), ("random", 0)):
        out = tmp_path_factory.mktemp(algorithm)
        config = SearchConfig(algorithm=algorithm, population=4, budget_evals=8, seed=1,
                              minimise=minimise)  # fmt: skip
        search(config, evaluator, out, executor=SerialExecutor())
        folders[algorithm] = out
    return folders
