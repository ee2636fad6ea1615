"""The worker's road cache: scenarios on the same road genes share one decoded road, and
nothing a campaign records changes with it."""

from __future__ import annotations

import random
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

from pytest_enps.roads import EPUCK, Road
from pytest_enps.search import AMBIEGEN, SimEvaluator
from pytest_enps.search.evaluation import BatchTask, evaluate_batch, sim_seed
from pytest_enps.search.scenario_genome import ROAD_CACHE, RoadCache, ScenarioKind

KIND = ScenarioKind(AMBIEGEN, ("obstacles", "faults"))
MODELS = Path(__file__).parents[2] / "models"


@dataclass
class _Counting:
    """A road kind that counts its decodings and repairs."""

    calls: list[tuple[str, str]] = field(default_factory=list)
    name: str = "counting"

    def decode(self, genes: Any, preset: Any) -> Road:
        self.calls.append(("decode", repr(genes)))
        return AMBIEGEN.decode(genes, preset)

    def repair(self, genes: Any, preset: Any) -> Road:
        self.calls.append(("repair", repr(genes)))
        return AMBIEGEN.repair(genes, preset)


def test_the_cache_decodes_each_road_once_keeps_decoded_and_repaired_apart_and_is_bounded() -> None:
    kind: Any = _Counting()
    cache = RoadCache(maxsize=2)
    a, b, c = ([[0, 25.0 + i, 0.0], [0, 25.0, 0.0]] for i in range(3))
    first = cache.road(kind, a, EPUCK, repaired=False)
    assert cache.road(kind, [list(s) for s in a], EPUCK, repaired=False) is first
    assert kind.calls == [("decode", repr(a))]
    cache.road(kind, a, EPUCK, repaired=True)  # the repair is another entry
    assert kind.calls[-1] == ("repair", repr(a))
    cache.road(kind, b, EPUCK, repaired=False)  # evicts the least recently used: a, decoded
    cache.road(kind, a, EPUCK, repaired=True)
    assert len(kind.calls) == 3
    cache.road(kind, a, EPUCK, repaired=False)
    assert kind.calls[-1] == ("decode", repr(a))
    assert len(kind.calls) == 4
    assert len(cache) == 2
    off = RoadCache(maxsize=0)
    off.road(kind, c, EPUCK, repaired=False)
    off.road(kind, c, EPUCK, repaired=False)
    assert kind.calls[-2:] == [("decode", repr(c))] * 2


def _sharing_roads() -> list[Any]:
    """Scenario genomes, three on each of two roads (one of them needing the road repair)."""
    rng = random.Random(4)
    genomes = []
    for road in ([[0, 25.0, 0.0], [2, 0.0, 40.0], [0, 20.0, 0.0]], [[1, 0.0, 200.0]] * 4):
        for _ in range(3):
            genes = KIND.random(rng)
            genomes.append([road, genes[1], genes[2]])
    return genomes


def test_a_batch_with_the_cache_is_the_batch_without_it(monkeypatch: pytest.MonkeyPatch) -> None:
    evaluator = SimEvaluator.for_model(MODELS / "m2.pep")
    genomes = _sharing_roads()
    items = tuple((i, g, sim_seed(3, i)) for i, g in enumerate(genomes))
    task = BatchTask("ambiegen", "epuck", True, evaluator, items, scenario="obstacles,faults")
    ROAD_CACHE.clear()
    cached = evaluate_batch(task)
    assert any(e.repaired for e in cached)
    assert len(ROAD_CACHE) == 3  # two roads decoded, one of them repaired
    monkeypatch.setattr(ROAD_CACHE, "maxsize", 0)
    ROAD_CACHE.clear()
    fresh = evaluate_batch(task)
    assert cached == fresh  # every episode's floats, verdicts, descriptors and documents
