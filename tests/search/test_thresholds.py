"""Every threshold of the search at its boundary: duplicate elimination's novelty threshold and
state tolerances, the distinct-failure distance, and the minimiser keeping the failure kind."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest

from pytest_enps.roads import AmbieGenGenome, Road
from pytest_enps.search import SyntheticEvaluator, minimise
from pytest_enps.search.campaign import distinct_failures
from pytest_enps.search.evaluation import Episode
from pytest_enps.search.genomes import ExactIndex, StateIndex, state_novelty
from pytest_enps.search.objectives import DISTINCT_DISTANCE, failure_kind
from pytest_enps.search.shrink import simplifications

STRAIGHTS = [[0, 10.0 + 2 * i, 0.0] for i in range(8)]


def _sharing(count: int, shared: int) -> tuple[list[Any], list[Any]]:
    """Two state lists of ``count`` straights whose first ``shared`` positions match."""
    a = STRAIGHTS[:count]
    b = [list(s) for s in a]
    for state in b[shared:]:
        state[1] += 6.0  # beyond the 5-unit length tolerance
    return a, b


@pytest.mark.parametrize(
    ("count", "shared", "novelty"),
    [(3, 2, 0.5), (7, 6, 0.25)],  # 1 − 2/4 and 1 − 6/8: exact in binary floating point
)
def test_a_child_exactly_at_the_duplicate_threshold_is_kept(
    count: int, shared: int, novelty: float
) -> None:
    parent, child = _sharing(count, shared)
    assert state_novelty(parent, child) == novelty
    # below the threshold is a duplicate: at it, not; a hair above it, it is one
    assert not StateIndex([parent], threshold=novelty).duplicates(child)
    assert StateIndex([parent], threshold=float(np.nextafter(novelty, 1.0))).duplicates(child)
    assert not StateIndex([parent], threshold=float(np.nextafter(novelty, 0.0))).duplicates(child)


@pytest.mark.parametrize(("move", "value"), [(0, 1), (1, 2), (2, 2)])
def test_a_state_within_the_tolerance_is_shared_and_beyond_it_is_not(move: int, value: int) -> None:
    state = [move, 10.0, 0.0] if move == 0 else [move, 0.0, 40.0]
    at, beyond = list(state), list(state)
    at[value] += 5.0
    beyond[value] = float(np.nextafter(at[value], np.inf))  # the next float past it
    assert state_novelty([state], [at]) == 0.0  # the same state, within tolerance
    assert state_novelty([state], [beyond]) == 1.0
    index = StateIndex([[state]], threshold=0.5)
    assert index.duplicates([at])
    assert not index.duplicates([beyond])


def test_threshold_zero_drops_only_equal_genes() -> None:
    parent, child = _sharing(3, 3)
    index = StateIndex([parent], threshold=0.0)
    assert index.duplicates([list(s) for s in parent])
    child[0][1] += 1.0  # within the tolerance, but not equal
    assert not index.duplicates(child)
    exact = ExactIndex([[0.01, 0.02]])
    assert exact.duplicates([0.01, 0.02])
    assert not exact.duplicates([0.01, 0.020000001])


def _failure(test_id: int, descriptor: list[float]) -> dict[str, Any]:
    return {"test_id": test_id, "outcome": "FAIL", "descriptor": tuple(descriptor)}


def test_failures_closer_than_the_distinct_distance_are_the_same_failure() -> None:
    # distance = mean wrapped heading gap; no float offset gives exactly 0.1 after the
    # wrapping arithmetic, so the boundary is bracketed a nanometre of heading either side
    base = [0.0] * 48
    inside = [DISTINCT_DISTANCE - 1e-9] * 48
    outside = [DISTINCT_DISTANCE + 1e-9] * 48
    assert distinct_failures([_failure(1, base), _failure(2, inside)]) == [1]
    assert distinct_failures([_failure(1, base), _failure(2, outside)]) == [1, 2]
    # the wrap: a heading 2 (2π) further on is the same heading
    assert distinct_failures([_failure(1, base), _failure(2, [2.0 + 1e-3] * 48)]) == [1]
    error = {"test_id": 3, "outcome": "ERROR", "descriptor": tuple([0.9] * 48)}
    assert distinct_failures([_failure(1, base), error]) == [1]  # only FAILs count


@dataclass(frozen=True)
class _OtherWayWhenShort:
    """Fails on sharp turns as :class:`SyntheticEvaluator`; roads shorter than ``shorter_than``
    fail another way (``kind``) instead, as a simpler road may: an obstacle hit, an ERROR."""

    shorter_than: float
    outcome: str
    description: str
    inner: SyntheticEvaluator = field(default_factory=lambda: SyntheticEvaluator(70.0))

    @property
    def label(self) -> str:
        return "other-way-when-short"

    def run(self, roads: Any, seeds: Any) -> list[Episode]:
        episodes = self.inner.run(roads, seeds)
        return [
            Episode(self.outcome, self.description, *_rest(e))
            if e.outcome == "FAIL" and road.length < self.shorter_than else e
            for road, e in zip(roads, episodes, strict=True)
        ]  # fmt: skip


def _rest(episode: Episode) -> tuple[Any, ...]:
    fields = episode.__dataclass_fields__
    return tuple(getattr(episode, name) for name in list(fields)[2:])


FAILING = AmbieGenGenome.from_lists(
    [[0, 12, 0], [2, 0, 20], [0, 9, 0], [1, 0, 75], [0, 20, 0], [2, 0, 15], [0, 14, 0]]
).decode()


@pytest.mark.parametrize(
    ("outcome", "description"),
    [("FAIL", "collision with an obstacle at 40 %"), ("ERROR", "non-finite speed lw = nan")],
    ids=["other-fail-kind", "error"],
)
def test_the_minimiser_never_accepts_a_simpler_road_that_fails_another_way(
    outcome: str, description: str
) -> None:
    plain = minimise(FAILING, SyntheticEvaluator(threshold_deg=70.0))
    floor = (plain.road.length + FAILING.length) / 2  # the plain result is shorter than this
    evaluator = _OtherWayWhenShort(floor, outcome, description)
    result = minimise(FAILING, evaluator)
    assert result.failure == "FAIL: drove off the road"
    assert result.road.length >= floor
    assert result.episode.description.startswith("drove off the road")
    steps = simplifications(result.road, result.genome, result.genes)
    episodes = evaluator.run([road for _, road, _ in steps], [0] * len(steps))
    kinds = {(e.outcome, failure_kind(e.description)) for e in episodes}
    assert ("FAIL", "drove off the road") not in kinds  # locally minimal
    assert (outcome, failure_kind(description)) in kinds  # and the other way was on offer


def test_the_plain_result_is_shorter_than_the_floor() -> None:
    # the premise of the test above: without the other failure the minimiser goes further
    plain = minimise(FAILING, SyntheticEvaluator(threshold_deg=70.0))
    assert plain.road.length < FAILING.length
    assert isinstance(plain.road, Road)
