from __future__ import annotations

from pathlib import Path

import pytest

from pytest_enps.search import SearchConfig, SyntheticEvaluator

MODELS = Path(__file__).parents[2] / "models"


@pytest.fixture
def synthetic() -> SyntheticEvaluator:
    """Fails roads turning more than 70° within half a metre: about half of random roads."""
    return SyntheticEvaluator(threshold_deg=70.0)


@pytest.fixture
def small() -> SearchConfig:
    return SearchConfig(population=12, generations=4, seed=3)
