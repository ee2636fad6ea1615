from __future__ import annotations

import pickle
import random

import pytest

from pytest_enps.errors import EnpsInputError
from pytest_enps.search import AMBIEGEN, KAPPA, Individual, SearchConfig, genome_kind


@pytest.mark.parametrize("kind", [AMBIEGEN, KAPPA])
def test_operators_are_deterministic_in_the_stream(kind) -> None:  # type: ignore[no-untyped-def]
    def draw(seed: int) -> list[object]:
        rng = random.Random(seed)
        a, b = kind.random(rng), kind.random(rng)
        children = kind.crossover(a, b, rng)
        return [a, b, *children, kind.mutate(a, rng)]

    assert draw(5) == draw(5)
    assert draw(5) != draw(6)


def test_ambiegen_crossover_is_one_point_on_state_lists() -> None:
    a = [[0, 5.0, 0.0]] * 4
    b = [[1, 0.0, 30.0]] * 6
    c, d = AMBIEGEN.crossover(a, b, random.Random(1))
    cut = next(i for i, s in enumerate(c) if s[0] == 1)
    assert c == a[:cut] + b[cut:]
    assert d == b[:cut] + a[cut:]
    assert 1 <= cut <= 3
    short = [[0, 5.0, 0.0]] * 2
    assert AMBIEGEN.crossover(short, b, random.Random(1)) == (short, b)


def test_ambiegen_mutation_stays_in_ambiegen_ranges() -> None:
    rng = random.Random(2)
    genes = AMBIEGEN.random(rng)
    for _ in range(200):
        genes = AMBIEGEN.mutate(genes, rng)
        for move, length, angle in genes:
            assert move in (0, 1, 2)
            if move == 0:
                assert 5 <= length < 30
                assert angle == 0
            else:
                assert 10 <= angle < 80
                assert length == 0


def test_kappa_mutation_respects_the_global_bound() -> None:
    rng = random.Random(3)
    genes = KAPPA.random(rng)
    for _ in range(200):
        genes = KAPPA.mutate(genes, rng)
    assert all(abs(k) <= KAPPA.global_bound for k in genes)


def test_repair_gives_a_valid_road_and_its_genes() -> None:
    rng = random.Random(7)
    for _ in range(5):
        road = AMBIEGEN.repair(AMBIEGEN.random(rng))
        assert road.validity.valid
        assert AMBIEGEN.decode(AMBIEGEN.genes_of(road)) == road


def test_individuals_pickle_by_reference() -> None:
    individual = Individual([[0, 10.0, 0.0]], test_id=3)
    individual.fitness.values = (1.5, 0.25)
    copy = pickle.loads(pickle.dumps(individual))
    assert copy == individual
    assert copy.test_id == 3
    assert copy.fitness.values == (1.5, 0.25)
    assert type(copy.fitness).__module__ == "pytest_enps.search.campaign"


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"population": 10}, "multiple of 4"),
        ({"population": 0}, "multiple of 4"),
        ({"algorithm": "pso"}, "unknown algorithm"),
        ({"genome": "bezier"}, "unknown genome"),
        ({"budget_evals": 0}, "budget-evals"),
        ({"mutation_rate": 1.5}, "mutation-rate"),
    ],
)
def test_bad_settings_are_one_line_errors(options: dict[str, object], message: str) -> None:
    with pytest.raises(EnpsInputError, match=message) as error:
        SearchConfig(**options)  # type: ignore[arg-type]
    assert "\n" not in error.value.one_line


def test_genome_kind_lookup() -> None:
    assert genome_kind("kappa") is KAPPA
    with pytest.raises(EnpsInputError):
        genome_kind("nope")
