"""The fast greedy repair gives, for every genome, the road the reference algorithm gives: the
same points, width, preset and genome (``tests/roads/greedy_reference.py`` keeps the first,
quadratic version)."""

from __future__ import annotations

import gc

import numpy as np
import pytest

from pytest_enps.roads import validity
from pytest_enps.roads.ambiegen import AmbieGenGenome, Move, State
from pytest_enps.roads.generate import random_ambiegen_genome
from pytest_enps.roads.preset import EPUCK, SBST, Preset
from pytest_enps.roads.repair import greedy_valid_road
from pytest_enps.roads.road import Road
from pytest_enps.roads.validity import (
    NOT_LONG_ENOUGH,
    Validity,
    _verdict,
    breaks_a_rule_besides_length,
    validate,
)
from tests.roads.greedy_reference import reference_greedy_valid_road

from .conftest import arc

PRESETS = [EPUCK, SBST]


def short_genome(rng: np.random.Generator) -> AmbieGenGenome:
    """0-9 moves, straights up to 60 units and turns of 0-89° (so that some roads leave the
    map, some fold, some are too sharp and some too short), now and then another geometry."""
    longest = int(rng.choice([30, 60]))
    states = []
    for move in rng.integers(0, 3, size=int(rng.integers(0, 10))):
        if move == Move.STRAIGHT:
            states.append(State(Move.STRAIGHT, float(rng.integers(0, longest))))
        else:
            states.append(State(Move(int(move)), 0.0, float(rng.integers(0, 90))))
    if rng.random() < 0.15:
        return AmbieGenGenome(tuple(states), turn_radius=8.0, vector_width=12.0, margin=10.0)
    return AmbieGenGenome(tuple(states))


def assert_same_road(fast: Road, reference: Road) -> None:
    assert fast.points == reference.points
    assert (fast.width, fast.preset) == (reference.width, reference.preset)
    assert fast.genome == reference.genome
    assert validate(fast) == validate(reference)


@pytest.mark.parametrize("preset", PRESETS, ids=lambda preset: preset.name)
def test_greedy_repair_matches_the_reference_on_seeded_random_genomes(preset: Preset) -> None:
    rng = np.random.default_rng(18)
    genomes = [short_genome(rng) for _ in range(70)]
    genomes += [random_ambiegen_genome(rng) for _ in range(2)]  # AmbieGen's own: 40 moves
    outcomes = set()
    for genome in genomes:
        fast = greedy_valid_road(genome, preset)
        assert_same_road(fast, reference_greedy_valid_road(genome, preset))
        outcomes.add(len(fast.genome.states) - len(genome.states) if fast.genome else None)
    # the sample reaches padding (longer genome), skipping genes and leaving the map (shorter)
    assert any(change > 0 for change in outcomes)
    assert any(change < 0 for change in outcomes)


EDGE_CASES = {
    "empty": [],
    "leaves the map on its first gene": [[0, 150, 0], [2, 0, 30]],
    "leaves the map on its last gene": [[0, 20, 0], [1, 0, 40], [0, 90, 0]],
    "every gene draws no road": [[0, 0, 0], [1, 0, 0], [2, 0, 0]],
    "too short": [[0, 5, 0]],
    "too short after a turn": [[2, 0, 30], [0, 6, 0]],
    "one move folds back": [[0, 20, 0], [1, 0, 85], [1, 0, 85], [1, 0, 85], [0, 10, 0]],
}


@pytest.mark.parametrize("preset", PRESETS, ids=lambda preset: preset.name)
@pytest.mark.parametrize("genes", EDGE_CASES.values(), ids=EDGE_CASES.keys())
def test_greedy_repair_matches_the_reference_on_edge_cases(
    genes: list[list[float]], preset: Preset
) -> None:
    genome = AmbieGenGenome.from_lists(genes)
    fast = greedy_valid_road(genome, preset)
    assert_same_road(fast, reference_greedy_valid_road(genome, preset))
    assert validate(fast).valid


def test_a_genome_leaving_the_map_at_once_gives_the_minimum_straight() -> None:
    road = greedy_valid_road(AmbieGenGenome.from_lists([[0, 150, 0], [2, 0, 30]]))
    assert road.genome is not None
    assert all(s.move is Move.STRAIGHT for s in road.genome.states)
    assert EPUCK.min_length < road.length < EPUCK.min_length + 3 * EPUCK.unit


@pytest.mark.parametrize("preset", PRESETS, ids=lambda preset: preset.name)
def test_the_cheap_first_question_agrees_with_the_full_verdict(preset: Preset) -> None:
    """Asked first (nothing cached), on the greedy's own trials: every prefix of random
    genomes with each gene doubled, as the greedy tries them."""
    rng = np.random.default_rng(7)
    asked = 0
    reasons = set()
    for _ in range(8):
        states = random_ambiegen_genome(rng, max_states=9).states
        for count in range(1, len(states) + 1):
            trial = AmbieGenGenome((*states[:count], states[count - 1]))
            road = trial.decode(preset)
            expected = _verdict(road).reason
            reasons.add(expected)
            assert breaks_a_rule_besides_length(road) is (expected not in (None, NOT_LONG_ENOUGH))
            asked += 1
    assert asked > 50
    assert len(reasons) >= 3


@pytest.mark.parametrize("preset", PRESETS, ids=lambda preset: preset.name)
@pytest.mark.parametrize(
    ("degrees", "radius", "breaks"),
    [(400.0, 30.0, True), (90.0, 30.0, False), (180.0, 3.0, True), (20.0, 30.0, False)],
    ids=["loop over itself", "wide bend", "hairpin", "short bend"],
)
def test_the_cheap_first_question_on_drawn_roads(
    preset: Preset, degrees: float, radius: float, breaks: bool
) -> None:
    """Arcs in AmbieGen units: a loop over itself (its spine is not simple, nothing else is
    wrong), a bend, a hairpin that folds, a bend too short (only the length rule broken)."""
    road = Road.from_points(arc(radius, degrees) * preset.unit, preset)
    assert breaks_a_rule_besides_length(road) is breaks
    assert (_verdict(road).reason not in (None, NOT_LONG_ENOUGH)) is breaks


def test_the_repaired_road_keeps_its_verdict_cached(monkeypatch: pytest.MonkeyPatch) -> None:
    """The campaign asks the verdict of every repaired road again (run it or not, its test
    document): the greedy's last trial's verdict is carried over to the road it returns."""
    genome = random_ambiegen_genome(np.random.default_rng(4))
    road = greedy_valid_road(genome)
    gc.collect()  # the trial road the verdict was found for is gone

    def judged_again(again: Road) -> Validity:
        raise AssertionError(f"verdict computed again for {again!r}")

    monkeypatch.setattr(validity, "_verdict", judged_again)
    assert validate(road).valid
