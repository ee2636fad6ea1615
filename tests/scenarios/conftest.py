from __future__ import annotations

from pathlib import Path

import pytest

from pytest_enps.psystem import Model, load
from pytest_enps.roads import Road
from pytest_enps.sim import Limits

MODELS = Path(__file__).parents[2] / "models"
QUIET = Limits(noise=False)
"""Noise off: an effect shows in one cheap episode, not a statistic."""


@pytest.fixture(scope="session")
def m2() -> Model:
    return load(MODELS / "m2.pep")


@pytest.fixture(scope="session")
def straight() -> Road:
    """0.4 m straight, the shortest valid road: a reference M2 episode costs ~0.1 s."""
    return Road.from_points([(0.2, 1.0), (0.6, 1.0)])
