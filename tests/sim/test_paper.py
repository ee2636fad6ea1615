"""The paper's result: Model 1 leaves curved roads, Model 2 keeps them; both drive straight."""

from __future__ import annotations

from pathlib import Path

from pytest_enps.psystem import load
from pytest_enps.sim import World, drive
from pytest_enps.sim.batch import drive_many
from pytest_enps.sim.shapes import curved_roads

MODELS = Path(__file__).parents[2] / "models"


def test_model_1_fails_and_model_2_keeps_curved_ambiegen_roads() -> None:
    roads = curved_roads(30, seed=2023)
    one = drive_many(roads, load(MODELS / "m1.pep"), seeds=list(range(30)))
    two = drive_many(roads, load(MODELS / "m2.pep"), seeds=list(range(30)))
    assert sum(run.passed for run in one) <= 0.20 * len(roads)
    assert sum(run.passed for run in two) >= 0.80 * len(roads)


def test_both_models_pass_a_straight_road(straight: World) -> None:
    for name in ("m1.pep", "m2.pep"):
        assert drive(straight, MODELS / name, seed=9).passed
