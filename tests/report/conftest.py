"""Shared inputs: a few roads driven by both paper models, and two tiny search campaigns of M1
(NSGA-II with one minimised counterexample, and random search).

The plugin tests run pytest in-process (pytester), which unloads the modules an inner run
imported first; extension modules cannot be loaded twice, so what inner runs need is imported
here, in the outer process (as in ``tests/plugin/conftest.py``)."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import matplotlib.backends.backend_agg
import matplotlib.backends.backend_svg  # noqa: F401
import numpy.fft  # noqa: F401
import pytest
import scipy.interpolate
import scipy.spatial  # noqa: F401
from hypothesis import settings

import pytest_enps.report
import pytest_enps.sim.batch
import pytest_enps.strategies  # noqa: F401
from pytest_enps.roads import Road
from pytest_enps.search import SearchConfig, SimEvaluator, search
from pytest_enps.search.executors import SerialExecutor
from pytest_enps.sim import Run, drive
from pytest_enps.sim.shapes import curved_roads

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


@pytest.fixture(autouse=True)
def _restore_hypothesis_profile() -> Iterator[None]:
    """In-process runs load Hypothesis profiles globally: put the outer one back after each."""
    outer = settings._current_profile  # type: ignore[attr-defined]
    yield
    settings.load_profile(outer)
