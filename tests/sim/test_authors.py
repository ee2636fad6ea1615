"""The authors' own model files and weights run unchanged and agree with models/m1, m2."""

from __future__ import annotations

from pathlib import Path

import pytest

from pytest_enps.sim import Binding, World, drive


@pytest.mark.parametrize("number", [1, 2])
def test_authors_models_give_the_same_verdicts(
    shared_dir: Path, bend: World, straight: World, number: int
) -> None:
    authors = shared_dir / "reference/authors"
    binding = Binding().with_weights(authors / "Weights.txt")
    ours = Path(__file__).parents[2] / "models" / f"m{number}.pep"
    for world in (bend, straight):
        theirs = drive(world, authors / f"Model {number}.pep", binding=binding, seed=5)
        mine = drive(world, ours, seed=5)
        assert (theirs.outcome, theirs.steps) == (mine.outcome, mine.steps)
        assert theirs.poses == pytest.approx(mine.poses, abs=1e-9)


@pytest.mark.parametrize("number", [1, 2])
def test_authors_models_agree_on_curved_roads(shared_dir: Path, number: int) -> None:
    from pytest_enps.sim.batch import drive_many
    from pytest_enps.sim.shapes import curved_roads

    authors = shared_dir / "reference/authors"
    binding = Binding().with_weights(authors / "Weights.txt")
    roads = curved_roads(6, seed=99)
    ours = Path(__file__).parents[2] / "models" / f"m{number}.pep"
    theirs = drive_many(roads, authors / f"Model {number}.pep", binding=binding, seeds=3)
    mine = drive_many(roads, ours, seeds=3)
    assert [(r.outcome, r.steps) for r in theirs] == [(r.outcome, r.steps) for r in mine]


@pytest.mark.parametrize("name", ["m1.pep", "m2.pep"])
def test_models_load_without_warnings(name: str) -> None:
    from pytest_enps.psystem import load

    model = load(Path(__file__).parents[2] / "models" / name)
    assert model.warnings == ()
    assert {"s1", "s6", "lw", "rw", "cruiseSpeed", "weightLeft1"} <= set(model.variable_names)
