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
