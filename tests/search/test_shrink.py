from __future__ import annotations

import pytest

from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import AmbieGenGenome, KappaGenome, Road
from pytest_enps.search import SyntheticEvaluator, minimise
from pytest_enps.search.objectives import failure_kind
from pytest_enps.search.shrink import simplifications

FAILS_ON_SHARP_TURNS = SyntheticEvaluator(threshold_deg=70.0)

#: Two straights, a sharp right, a gentle left and more straights: fails at the right turn.
FAILING = AmbieGenGenome.from_lists(
    [[0, 12, 0], [2, 0, 20], [0, 9, 0], [1, 0, 75], [0, 20, 0], [2, 0, 15], [0, 14, 0]]
).decode()


def _fails_the_same_way(road: Road, kind: str) -> bool:
    (episode,) = FAILS_ON_SHARP_TURNS.run([road], [0])
    return f"{episode.outcome}: {failure_kind(episode.description)}" == kind


def test_minimised_road_is_locally_minimal_and_simpler() -> None:
    assert FAILING.validity.valid
    result = minimise(FAILING, FAILS_ON_SHARP_TURNS)
    assert result.failure == "FAIL: drove off the road"
    assert result.road.validity.valid
    assert _fails_the_same_way(result.road, result.failure)
    assert result.after["segments"] < result.before["segments"]
    assert result.after["length"] < result.before["length"]
    assert result.after["total_turning_deg"] <= result.before["total_turning_deg"]
    steps = simplifications(result.road, result.genome, result.genes)
    assert steps, "there were steps to try"
    for name, candidate, _genes in steps:
        assert not _fails_the_same_way(candidate, result.failure), name


def test_minimiser_is_deterministic_and_counts_runs() -> None:
    first, second = minimise(FAILING, FAILS_ON_SHARP_TURNS), minimise(FAILING, FAILS_ON_SHARP_TURNS)
    assert first.genes == second.genes
    assert first.runs == second.runs
    assert first.runs > first.steps >= 1
    assert first.report()["trail"] == first.trail


def test_points_only_roads_are_minimised_too() -> None:
    road = Road.from_points(FAILING.points)
    result = minimise(road, FAILS_ON_SHARP_TURNS)
    assert result.genome == "points"
    assert len(result.road.points) < len(road.points)
    for name, candidate, _genes in simplifications(result.road, result.genome, result.genes):
        assert not _fails_the_same_way(candidate, result.failure), name


def test_kappa_roads_are_minimised_through_their_genome() -> None:
    road = KappaGenome.of([0.0, 0.04, 0.06, 0.06, 0.06, 0.02, 0, 0, -0.01, 0, 0, 0]).decode()
    assert road.validity.valid
    result = minimise(road, FAILS_ON_SHARP_TURNS)
    assert result.genome == "kappa"
    assert sum(abs(k) for k in result.genes) < sum(abs(k) for k in road.genome.kappas)
    for name, candidate, _genes in simplifications(result.road, result.genome, result.genes):
        assert not _fails_the_same_way(candidate, result.failure), name


def test_a_passing_road_is_an_error() -> None:
    straight = AmbieGenGenome.from_lists([[0, 25, 0], [0, 25, 0]]).decode()
    with pytest.raises(EnpsInputError, match="does not fail"):
        minimise(straight, FAILS_ON_SHARP_TURNS)
