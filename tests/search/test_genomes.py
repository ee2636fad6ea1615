from __future__ import annotations

import pickle
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import validate
from pytest_enps.search import AMBIEGEN, KAPPA, Individual, SearchConfig, genome_kind
from pytest_enps.search.campaign import _children
from pytest_enps.search.genomes import AmbieGenKind, Genes, StateIndex, state_novelty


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
        assert validate(road).valid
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
        ({"duplicate_threshold": 1.0}, "duplicate threshold"),
        ({"immigrants": 1.0}, "immigrants"),
        ({"immigrants": -0.1}, "immigrants"),
        ({"novelty": "suite"}, "unknown novelty basis 'suite' \\(known: archive, population\\)"),
        ({"time_budget": float("nan")}, "time-budget must be positive and finite, got nan"),
        ({"time_budget": float("inf")}, "time-budget must be positive and finite, got inf"),
        ({"seed": -1}, "seed must be ≥ 0, got -1"),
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


_STATES = st.lists(
    st.one_of(
        st.tuples(st.just(0), st.integers(5, 30).map(float), st.just(0.0)),
        st.tuples(st.sampled_from([1, 2]), st.just(0.0), st.integers(10, 80).map(float)),
    ).map(list),
    max_size=8,
)


def test_state_novelty_by_hand() -> None:
    a = [[0, 10.0, 0.0], [1, 0.0, 40.0], [2, 0.0, 30.0]]
    b = [[0, 14.0, 0.0], [1, 0.0, 46.0], [2, 0.0, 30.0], [0, 5.0, 0.0]]
    # shared: position 0 (|Δlength| 4 <= 5) and 2 (same angle); position 1 is 6° apart
    assert state_novelty(a, b) == 1 - 2 / (3 + 4 - 2)
    assert state_novelty(a, a) == 0.0
    assert state_novelty([], []) == 0.0


@settings(max_examples=200, deadline=None)
@given(_STATES, st.lists(_STATES, max_size=6), st.sampled_from([0.0, 0.1, 0.2, 0.5]))
def test_the_index_finds_exactly_the_pairwise_duplicates(
    child: list[list[float]], others: list[list[list[float]]], threshold: float
) -> None:
    index = StateIndex(others[:3], threshold)
    for other in others[3:]:
        index.add(other)  # rows added later, some wider than the first ones
    expected = any(child == o or state_novelty(child, o) < threshold for o in others)
    assert index.duplicates(child) == expected


def _converged_population(rng: random.Random) -> list[Individual]:
    bases = [AMBIEGEN.random(rng) for _ in range(4)]  # a converged population: 4 roads, 5 each
    population = []
    for i in range(20):
        individual = Individual([list(state) for state in bases[i % 4]], test_id=i)
        individual.fitness.values = (rng.random(), rng.random())
        individual.fitness.crowding_dist = rng.random()
        population.append(individual)
    return population


@pytest.mark.parametrize(("share", "immigrants"), [(0.0, 0), (0.25, 5), (0.5, 10), (0.9, 18)])
def test_a_share_of_the_children_are_random_immigrants(
    monkeypatch: pytest.MonkeyPatch, share: float, immigrants: int
) -> None:
    population = _converged_population(random.Random(4))
    drawn: list[Genes] = []
    draw = AmbieGenKind.random

    def spy(self: AmbieGenKind, rng: random.Random) -> Genes:
        genes = draw(self, rng)
        drawn.append([list(state) for state in genes])
        return genes

    monkeypatch.setattr(AmbieGenKind, "random", spy)
    children = _children(population, SearchConfig(population=20, immigrants=share),
                         random.Random(1))  # fmt: skip
    assert len(children) == 20
    # bred first, then the immigrants: fresh draws of the genome's sampler, none of them bred
    assert children[20 - immigrants :] == drawn[:immigrants]
    assert not any(child in drawn for child in children[: 20 - immigrants])


def test_a_generation_has_no_duplicates_of_its_parents_or_of_each_other() -> None:
    population = _converged_population(random.Random(4))
    config = SearchConfig(population=20)
    children = _children(population, config, random.Random(1))
    assert 0 < len(children) <= 20
    parents = [list(p) for p in population]
    for i, child in enumerate(children):
        for other in parents + children[:i]:
            assert state_novelty(child, other) >= 0.2
    assert _children(population, config, random.Random(1)) == children  # seeded
    # with the threshold at 0 only equal genes go: near-duplicates stay
    loose = _children(population, SearchConfig(population=20, duplicate_threshold=0.0),
                      random.Random(1))  # fmt: skip
    near = [c for i, c in enumerate(loose) if any(
        state_novelty(c, o) < 0.2 for o in parents + loose[:i])]  # fmt: skip
    assert near
    assert all(c not in parents for c in loose)
