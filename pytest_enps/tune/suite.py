"""Suites of scenarios a tuning run measures: roads, each with the simulator seed it is driven
at and where it came from.

The training suite joins a model's corpus failures, an ``enps search`` campaign's distinct
failures and random valid curved roads; the held-out suite is random roads from another seed,
never seen while tuning, so over-fitting shows.  Every road carries its own seed (a corpus or
campaign road the seed it failed at), so a suite's verdicts do not depend on its order or on
how it is cut into batches.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import Road

__all__ = [
    "HELD_OUT_STREAM",
    "SuiteRoad",
    "campaign_suite",
    "random_suite",
    "suite_from_data",
    "suite_to_data",
]

#: The held-out suite's roads and seeds come from the run's seed in this stream, the training
#: suite's random roads from stream 0: two different suites for every seed.
HELD_OUT_STREAM = 1


@dataclass(frozen=True)
class SuiteRoad:
    """A road, the simulator seed it is driven at, and where it came from (a file, a stream)."""

    road: Road
    seed: int
    source: str

    @property
    def key(self) -> str:
        """The road's and seed's content hash: workers cache a road's world under it."""
        return _key(self.road, self.seed)


def _key(road: Road, seed: int) -> str:
    points = json.dumps([list(p) for p in road.points])
    text = f"{road.preset.name}|{road.width!r}|{points}|{seed}"
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def random_suite(count: int, seed: int, stream: int = 0) -> list[SuiteRoad]:
    """``count`` random valid curved roads (90° of turning or more, as the issue's held-out
    suite asks), road and simulator seeds both fixed by ``(seed, stream)``."""
    import numpy as np

    from pytest_enps.search.evaluation import sim_seed
    from pytest_enps.sim.shapes import curved_roads

    road_seed = int(np.random.SeedSequence([seed, stream]).generate_state(1)[0])
    roads = curved_roads(count, seed=road_seed) if count else []
    label = "held-out" if stream == HELD_OUT_STREAM else "random"
    return [
        SuiteRoad(road, sim_seed(road_seed, i), f"{label} road {i} (seed {seed})")
        for i, road in enumerate(roads)
    ]


def campaign_suite(folder: Path, limit: int) -> list[SuiteRoad]:
    """The distinct failures of an ``enps search`` campaign in ``folder`` (most severe first,
    at most ``limit``), each at the simulator seed it failed at."""
    from pytest_enps.search.outputs import SUMMARY, test_path
    from pytest_enps.search.shrink import road_of_document

    summary = _json(folder / SUMMARY, f"{folder}: not an enps search campaign folder")
    distinct = summary.get("distinct_failure_tests") if isinstance(summary, dict) else None
    if not isinstance(distinct, list) or not all(isinstance(t, int) for t in distinct):
        raise EnpsInputError(f"{folder / SUMMARY}: no 'distinct_failure_tests' list")
    found = []
    for test_id in distinct:
        path = test_path(folder, test_id)
        document = _json(path, f"{path}: missing (listed in {SUMMARY})")
        seed = document.get("sim_seed") if isinstance(document, dict) else None
        if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
            raise EnpsInputError(f"{path}: no simulator seed ('sim_seed')")
        badness = document.get("badness")
        severity = float(badness) if isinstance(badness, int | float) else 0.0
        found.append((-severity, test_id, SuiteRoad(road_of_document(document), seed, str(path))))
    return [entry[2] for entry in sorted(found, key=lambda e: (e[0], e[1]))[:limit]]


def _json(path: Path, missing: str) -> Any:
    if not path.is_file():
        raise EnpsInputError(missing)
    from pytest_enps.files import read_input_text

    try:
        return json.loads(read_input_text(path))
    except json.JSONDecodeError as error:
        raise EnpsInputError(f"{path}: not JSON ({error})") from None


def suite_to_data(suite: Sequence[SuiteRoad]) -> list[dict[str, Any]]:
    """A suite as plain JSON data (each road as the project's road document)."""
    from pytest_enps.roads.formats.project import project_document

    return [{"road": project_document(e.road), "seed": e.seed, "source": e.source} for e in suite]


def suite_from_data(data: Any, where: Path) -> list[SuiteRoad]:
    """:func:`suite_to_data`'s inverse; ``where`` names the file in a one-line error."""
    from pytest_enps.errors import EnpsError
    from pytest_enps.roads.formats.project import project_road

    if not isinstance(data, list):
        raise EnpsInputError(f"{where}: a suite must be a list")
    suite = []
    for number, entry in enumerate(data):
        if not (isinstance(entry, dict) and isinstance(entry.get("seed"), int)
                and isinstance(entry.get("source"), str)):  # fmt: skip
            raise EnpsInputError(f"{where}: suite entry {number} is not a road with a seed")
        try:
            road = project_road(where, entry.get("road"), None, 1.0)
        except EnpsError as error:
            raise EnpsInputError(f"{where}: suite entry {number}: {error}") from None
        suite.append(SuiteRoad(road, entry["seed"], entry["source"]))
    return suite
