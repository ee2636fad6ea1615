from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pytest_enps.sim import World
from pytest_enps.sim.shapes import arc_spine, straight_spine, world_from_spine

MODELS = Path(__file__).parents[2] / "models"


@pytest.fixture(scope="session")
def straight() -> World:
    return world_from_spine(straight_spine(1.0))


@pytest.fixture(scope="session")
def bend() -> World:
    """A 0.1 m lead-in, then a left half circle of radius 0.3 m: Model 1 leaves it."""
    return world_from_spine(arc_spine(0.3, np.pi))


@pytest.fixture(scope="session")
def m1() -> Path:
    return MODELS / "m1.pep"


@pytest.fixture(scope="session")
def m2() -> Path:
    return MODELS / "m2.pep"


class Constant:
    """A stand-in controller: fixed wheel speeds, whatever it senses."""

    def __init__(self, left: float, right: float) -> None:
        self.values: dict[str, float] = {}
        self.left, self.right = left, right

    def set(self, name: str, value: float) -> None:
        self.values[name] = value

    def get(self, name: str) -> float:
        return {"lw": self.left, "rw": self.right}.get(name, self.values.get(name, 0.0))

    def step(self) -> None:
        pass


def same_run(a, b) -> None:  # type: ignore[no-untyped-def]
    """Two runs are the same: verdict, steps, every trace float and the summary metrics (the
    compiled loop's policy against the reference episode: exact equality)."""
    assert (a.outcome, a.description, a.steps) == (b.outcome, b.description, b.steps)
    for field in ("poses", "gps", "lateral", "oob", "sensors"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field
    assert np.array_equal(a.wheels, b.wheels, equal_nan=True)
    assert (a.min_clearance, a.max_oob, a.progress) == (b.min_clearance, b.max_oob, b.progress)
