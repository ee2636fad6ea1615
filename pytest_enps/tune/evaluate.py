"""Driving candidate constants on a suite: one task is some candidates × some roads, run on
any executor of :mod:`pytest_enps.search.executors`.

A worker builds a road's world once (about 30 ms, as long as a short episode) and keeps it
under the road's key, so a generation's tasks cost only their episodes; every episode is
:func:`~pytest_enps.sim.batch.drive_many`'s compiled loop, with the candidate's constants set
through the binding.  What comes back is a few plain numbers per episode
(:class:`Outcome`), combined into a candidate's objectives in the campaign's process.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsInputError
from pytest_enps.sim.bindings import Binding
from pytest_enps.sim.episode import Limits
from pytest_enps.tune.suite import SuiteRoad

__all__ = ["Model", "Outcome", "RoadRef", "TuneTask", "evaluate_task", "split_tasks"]

#: Worlds a worker keeps (a training suite, a held-out suite and the search's new failures
#: fit; a world is a few hundred kB).
_WORLD_CACHE = 600
_WORLDS: dict[str, Any] = {}
_MODELS: dict[tuple[str, str], Any] = {}


@dataclass(frozen=True)
class Outcome:
    """One episode, as the objectives need it (metres, seconds)."""

    outcome: str
    badness: float
    sim_time: float
    time_limit: float
    min_clearance: float

    @property
    def passed(self) -> bool:
        return self.outcome == "PASS"


@dataclass(frozen=True)
class Model:
    """A model file by path and content hash: each worker loads it once and checks it is the
    same file the run started with."""

    path: str
    sha256: str

    @classmethod
    def of(cls, path: str | Path) -> Model:
        file = Path(path)
        return cls(str(file.resolve()), hashlib.sha256(file.read_bytes()).hexdigest())

    def load(self) -> Any:
        key = (self.path, self.sha256)
        if key not in _MODELS:
            from pytest_enps.psystem import load

            path = Path(self.path)
            if hashlib.sha256(path.read_bytes()).hexdigest() != self.sha256:
                raise EnpsInputError(f"{path}: changed since the tuning run started")
            _MODELS[key] = load(path)
        return _MODELS[key]


@dataclass(frozen=True)
class TuneTask:
    """Candidates (constant values over the binding's) × roads, driven on one worker."""

    model: Model
    binding: Binding
    limits: Limits
    candidates: tuple[Mapping[str, float], ...]
    roads: tuple[RoadRef, ...]


@dataclass(frozen=True)
class RoadRef:
    """A suite road as a task carries it: its key and seed, and the few numbers that rebuild
    it on a worker that has not built its world yet (a whole :class:`Road` pickles to ~50 kB,
    which would cost a sixth of a task's time)."""

    key: str
    seed: int
    preset: str
    width: float
    points: tuple[tuple[float, float], ...]

    @classmethod
    def of(cls, entry: SuiteRoad) -> RoadRef:
        road = entry.road
        points = tuple((float(x), float(y)) for x, y in road.points)
        return cls(entry.key, entry.seed, road.preset.name, float(road.width), points)


def split_tasks(
    model: Model, binding: Binding, limits: Limits, candidates: Sequence[Mapping[str, float]],
    suite: Sequence[SuiteRoad], parts: int,
) -> list[TuneTask]:  # fmt: skip
    """About ``parts`` tasks covering every (candidate, road) pair: one candidate each when
    there are enough of them (a worker then keeps the suite's worlds), else each candidate's
    roads cut in contiguous chunks."""
    per_candidate = max(1, -(-parts // max(len(candidates), 1)))
    size = -(-len(suite) // per_candidate)
    refs = [RoadRef.of(entry) for entry in suite]
    tasks = []
    for values in candidates:
        for start in range(0, len(suite), size):
            chunk = tuple(refs[start : start + size])
            tasks.append(TuneTask(model, binding, limits, (dict(values),), chunk))
    return tasks


def evaluate_task(task: TuneTask) -> tuple[list[list[Outcome]], float]:
    """Per candidate, per road (in task order): the episode's :class:`Outcome`; and the CPU
    seconds the worker spent (a run's CPU time is the sum over its tasks)."""
    import time

    from pytest_enps.search.objectives import run_badness
    from pytest_enps.sim.batch import drive_many

    started = time.process_time()
    model = task.model.load()
    worlds = [_world(entry) for entry in task.roads]
    seeds = [entry.seed for entry in task.roads]
    results = []
    for values in task.candidates:
        binding = replace(task.binding, constants={**task.binding.constants, **values})
        runs = drive_many(worlds, model, binding=binding, seeds=seeds, limits=task.limits)
        results.append([
            Outcome(run.outcome, run_badness(run), float(run.sim_time),
                    task.limits.time_limit(float(run.road_length)), float(run.min_clearance))
            for run in runs
        ])  # fmt: skip
    return results, time.process_time() - started


def _world(ref: RoadRef) -> Any:
    from pytest_enps.roads import Road, preset_named
    from pytest_enps.sim.episode import make_world

    world = _WORLDS.get(ref.key)
    if world is None:
        road = Road.from_points(list(ref.points), preset_named(ref.preset), ref.width)
        made = make_world(road)
        # an invalid road goes in as it is: drive_many reports it (INVALID, a failure here)
        world = road if isinstance(made, str) else made
        if len(_WORLDS) >= _WORLD_CACHE:
            _WORLDS.pop(next(iter(_WORLDS)))
        _WORLDS[ref.key] = world
    return world
