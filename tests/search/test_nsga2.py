"""The array NSGA-II selection is DEAP's ``selNSGA2``: the same survivors in the same order with
the same crowding distances, ties, repeated fitnesses and invalid roads included."""

from __future__ import annotations

import copy
import math
import random

import pytest
from deap import tools

from pytest_enps.search.campaign import Individual
from pytest_enps.search.nsga2 import select_nsga2, sort_nondominated
from pytest_enps.search.objectives import INVALID_FITNESS


def pool(rng: random.Random, size: int, levels: int) -> list[Individual]:
    """``size`` individuals whose badness and novelty take ``levels`` values each (few levels:
    many ties and repeated fitnesses), a fifth of them invalid roads."""
    individuals = []
    for test_id in range(1, size + 1):
        individual = Individual([[0, 5.0, 0.0]], test_id)
        if rng.random() < 0.2:
            individual.fitness.values = INVALID_FITNESS
        else:
            individual.fitness.values = (
                1 + rng.randrange(levels) / levels,
                rng.randrange(levels) / levels,
            )
        individuals.append(individual)
    return individuals


def chosen(individuals: list[Individual]) -> list[tuple[int, float]]:
    return [(ind.test_id, ind.fitness.crowding_dist) for ind in individuals]


@pytest.mark.parametrize("levels", [3, 12, 1000])
def test_selection_is_deaps_to_the_last_tie(levels: int) -> None:
    rng = random.Random(levels)
    for _ in range(25):
        size = rng.choice([8, 40, 200])
        everyone = pool(rng, size, levels)
        k = rng.choice([size // 2, size, 1, size - 1])
        ours = copy.deepcopy(everyone)
        expected = chosen(tools.selNSGA2(everyone, k))
        assert chosen(select_nsga2(ours, k)) == expected


def test_fronts_are_deaps_in_order() -> None:
    rng = random.Random(3)
    everyone = pool(rng, 60, 6)
    ours = [[ind.test_id for ind in front] for front in sort_nondominated(everyone, 60)]
    theirs = [[ind.test_id for ind in front] for front in tools.sortNondominated(everyone, 60)]
    assert ours == theirs
    assert len(ours) > 3  # the peeling itself is exercised, not only the first front


def test_infinite_crowding_and_an_empty_selection() -> None:
    everyone = pool(random.Random(1), 10, 4)
    assert sort_nondominated(everyone, 0) == []
    survivors = select_nsga2(everyone, 4)
    assert len(survivors) == 4
    assert any(math.isinf(ind.fitness.crowding_dist) for ind in survivors)
