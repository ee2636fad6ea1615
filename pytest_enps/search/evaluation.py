"""Evaluating genomes: decode, repair or reject, run the valid roads in one lockstep batch.

An evaluation is shipped to a worker as one :class:`BatchTask` (many genomes) and comes back as
plain :class:`Evaluation` values, so any executor (serial, process pool, dask) can carry it and
the batched simulator is used on every worker.  The closed loop is behind the small
:class:`Evaluator` protocol: :class:`SimEvaluator` drives the E-puck with a ``.pep`` model;
:class:`SyntheticEvaluator` is a cheap deterministic stand-in for testing the search machinery.
"""

from __future__ import annotations

import hashlib
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from pytest_enps.errors import EnpsFileNotFoundError
from pytest_enps.roads import Road, preset_named
from pytest_enps.search.genomes import Genes, genome_kind
from pytest_enps.search.objectives import badness, descriptor

__all__ = [
    "BatchTask",
    "Episode",
    "Evaluation",
    "Evaluator",
    "SimEvaluator",
    "SyntheticEvaluator",
    "evaluate_batch",
    "sim_seed",
]


def sim_seed(campaign_seed: int, test_id: int) -> int:
    """The simulator seed of test ``test_id``: fixed by the campaign seed and the test's number,
    never by which worker or batch ran it."""
    return int(np.random.SeedSequence([campaign_seed, test_id]).generate_state(1)[0])


@dataclass(frozen=True)
class Episode:
    """What the search keeps of one closed-loop run (metres, seconds; plain data)."""

    outcome: str
    description: str
    progress: float
    max_oob: float
    min_clearance: float
    free_clearance: float
    max_lateral: float
    mean_lateral: float
    std_steering: float
    steps: int
    sim_time: float


class Evaluator(Protocol):
    """Runs roads in one batch; must pickle (it travels to the workers)."""

    def run(self, roads: Sequence[Road], seeds: Sequence[int]) -> list[Episode]: ...

    @property
    def label(self) -> str: ...


_MODELS: dict[tuple[str, str], Any] = {}


@dataclass(frozen=True)
class SimEvaluator:
    """The real closed loop: :func:`pytest_enps.sim.batch.drive_many` on a ``.pep`` model.

    Carries the model's path and content hash, not the model: each worker loads it once and
    checks it is the same file the campaign started with.
    """

    model_path: str
    content_sha256: str
    binding_path: str | None = None
    oob_tolerance: float = 0.0
    noise: bool = True
    weights_path: str | None = None

    @classmethod
    def for_model(
        cls,
        path: str | Path,
        binding: str | Path | None = None,
        *,
        oob_tolerance: float = 0.0,
        weights: str | Path | None = None,
    ) -> SimEvaluator:
        """Check the model (binding, weights) load here, before any work is sent anywhere."""
        from pytest_enps.psystem import load
        from pytest_enps.sim import read_binding, read_weights

        model_path = Path(path)
        if not model_path.is_file():
            raise EnpsFileNotFoundError(str(model_path))
        load(model_path)
        default_binding = model_path.with_suffix(".toml")
        chosen = (
            Path(binding) if binding else (default_binding if default_binding.is_file() else None)
        )
        if chosen is not None:
            read_binding(chosen)
        if weights is not None:
            read_weights(weights)
        digest = hashlib.sha256(model_path.read_bytes()).hexdigest()
        return cls(
            str(model_path.resolve()),
            digest,
            str(chosen) if chosen else None,
            oob_tolerance,
            weights_path=str(weights) if weights else None,
        )

    @property
    def label(self) -> str:
        return Path(self.model_path).name

    def _model(self) -> Any:
        key = (self.model_path, self.content_sha256)
        if key not in _MODELS:
            from pytest_enps.psystem import load

            path = Path(self.model_path)
            if hashlib.sha256(path.read_bytes()).hexdigest() != self.content_sha256:
                raise RuntimeError(f"{path} changed since the campaign started")
            _MODELS[key] = load(path)
        return _MODELS[key]

    def run(self, roads: Sequence[Road], seeds: Sequence[int]) -> list[Episode]:
        from pytest_enps.robot.epuck import EPUCK as ROBOT
        from pytest_enps.sim import Binding, Limits, read_binding
        from pytest_enps.sim.batch import drive_many

        if not roads:
            return []
        binding = read_binding(self.binding_path) if self.binding_path else Binding()
        if self.weights_path:
            binding = binding.with_weights(self.weights_path)
        limits = Limits(oob_tolerance=self.oob_tolerance, noise=self.noise)
        runs = drive_many(
            list(roads), self._model(), binding=binding, seeds=list(seeds), limits=limits
        )
        episodes = []
        for run in runs:
            theta = np.unwrap(run.poses[:, 2]) if run.steps else np.zeros(1)
            omega = np.diff(theta) / run.time_step if run.steps else np.zeros(1)
            lateral = np.abs(run.lateral) if len(run.lateral) else np.zeros(1)
            episodes.append(
                Episode(
                    outcome=run.outcome,
                    description=run.description,
                    progress=float(run.progress),
                    max_oob=float(run.max_oob),
                    min_clearance=float(run.min_clearance),
                    free_clearance=float(run.road_width / 2 - ROBOT.body_radius),
                    max_lateral=float(run.max_lateral),
                    mean_lateral=float(np.mean(lateral)),
                    std_steering=float(np.std(omega)) if len(omega) else 0.0,
                    steps=int(run.steps),
                    sim_time=float(run.sim_time),
                )
            )
        return episodes


@dataclass(frozen=True)
class SyntheticEvaluator:
    """A deterministic stand-in for the closed loop, for testing the search machinery.

    The "robot" leaves the road at the first place where the road turns by more than
    ``threshold_deg`` within ``window`` metres of spine; passing roads score their sharpest
    such turn as lost clearance.  ``delay`` seconds per road imitate simulation cost.
    """

    threshold_deg: float = 120.0
    window: float = 0.5
    delay: float = 0.0

    @property
    def label(self) -> str:
        return f"synthetic({self.threshold_deg:g}°/{self.window:g} m)"

    def run(self, roads: Sequence[Road], seeds: Sequence[int]) -> list[Episode]:
        episodes = []
        for road in roads:
            if self.delay:
                time.sleep(self.delay)
            points = np.asarray(road.unit_spine_points, dtype=np.float64)
            step = np.diff(points, axis=0)
            lengths = np.hypot(step[:, 0], step[:, 1])
            heading = np.degrees(np.unwrap(np.arctan2(step[:, 1], step[:, 0])))
            arc = np.concatenate([[0.0], np.cumsum(lengths)])
            worst, first_fail = 0.0, None
            for index in range(len(heading)):
                end = np.searchsorted(arc, arc[index] + self.window, side="right") - 1
                end = min(max(end, index), len(heading) - 1)
                turn = abs(heading[end] - heading[index])
                worst = max(worst, turn)
                if first_fail is None and turn > self.threshold_deg:
                    first_fail = index
            length = float(arc[-1]) or 1.0
            free = road.width / 2
            if first_fail is not None:
                progress = float(arc[first_fail]) / length
                oob = min((worst - self.threshold_deg) / 180.0, 1.0)
                outcome = "FAIL"
                description = f"drove off the road at {100 * progress:.0f} %"
                clearance = -oob * free
            else:
                progress, oob, outcome = 1.0, 0.0, "PASS"
                description = "reached the end of the road"
                clearance = free * (1.0 - worst / self.threshold_deg)
            episodes.append(
                Episode(
                    outcome,
                    description,
                    float(progress),
                    float(oob),
                    float(clearance),
                    float(free),
                    float(free - clearance),
                    float(free - clearance) / 2,
                    float(worst) / 100.0,
                    len(points),
                    length / 0.02,
                )
            )
        return episodes


@dataclass(frozen=True)
class Evaluation:
    """One test of a campaign, as it came back from a worker (plain, picklable data)."""

    test_id: int
    genes: Genes
    repaired: bool
    valid: bool
    validation_message: str
    outcome: str
    description: str
    badness: float
    descriptor: tuple[float, ...]
    episode: Episode | None
    document: dict[str, Any]
    worker_seconds: float = field(default=0.0, compare=False)

    @property
    def failed(self) -> bool:
        return self.outcome == "FAIL"


@dataclass(frozen=True)
class BatchTask:
    """Genomes to evaluate together: ``items`` are ``(test_id, genes, sim_seed)``."""

    kind: str
    preset: str
    repair: bool
    evaluator: Evaluator
    items: tuple[tuple[int, Genes, int], ...]


def _document(
    road: Road,
    test_id: int,
    outcome: str,
    description: str,
    genes: Genes,
    kind: str,
    episode: Episode | None,
    score: float,
    seed: int,
) -> dict[str, Any]:
    from pytest_enps.roads.formats.sbst import sbst_document

    features = dict(road.features())
    if episode is not None:
        features.update(
            MEAN_LP=episode.mean_lateral, MAX_LP=episode.max_lateral, STD_SA=episode.std_steering
        )
    document = sbst_document(road, test_id, outcome, description, _finite(features))
    document["genome"] = {"type": kind, "genes": genes}
    document["badness"] = score
    document["sim_seed"] = seed
    if episode is not None:
        document["execution_summary"] = _finite(
            {
                "progress": episode.progress,
                "max_oob": episode.max_oob,
                "min_clearance": episode.min_clearance,
                "max_lateral": episode.max_lateral,
                "steps": episode.steps,
                "sim_time": episode.sim_time,
            }
        )
    return document


def _finite(value: Any) -> Any:
    """JSON-safe copy: non-finite floats become ``None``."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value


def evaluate_batch(task: BatchTask) -> list[Evaluation]:
    """Decode every genome, repair (or reject) the invalid ones, and run the valid roads of
    the batch together.  Runs on a worker; returns in ``task.items`` order."""
    started = time.perf_counter()
    kind = genome_kind(task.kind)
    preset = preset_named(task.preset)
    prepared: list[tuple[int, Genes, int, Road, bool]] = []
    for test_id, genes, seed in task.items:
        road = kind.decode(genes, preset)
        repaired = False
        if not road.validity.valid and task.repair:
            road, repaired = kind.repair(genes, preset), True
        prepared.append((test_id, kind.genes_of(road), seed, road, repaired))
    runnable = [entry for entry in prepared if entry[3].validity.valid]
    episodes = task.evaluator.run([e[3] for e in runnable], [e[2] for e in runnable])
    by_id = {entry[0]: episode for entry, episode in zip(runnable, episodes, strict=True)}
    results = []
    for test_id, genes, seed, road, repaired in prepared:
        validity = road.validity
        episode = by_id.get(test_id)
        if episode is None:
            outcome, description = "INVALID", validity.reason or "invalid"
            score = badness("INVALID", 0.0, 0.0, 0.0, 0.0)
        else:
            outcome, description = episode.outcome, episode.description
            score = badness(
                outcome, episode.progress, episode.max_oob, episode.min_clearance,
                episode.free_clearance,
            )  # fmt: skip
        results.append(
            Evaluation(
                test_id=test_id,
                genes=genes,
                repaired=repaired,
                valid=validity.valid,
                validation_message=validity.reason or "",
                outcome=outcome,
                description=description,
                badness=score,
                descriptor=descriptor(road) if validity.valid else (),
                episode=episode,
                document=_document(
                    road, test_id, outcome, description, genes, task.kind, episode, score, seed
                ),
            )
        )
    elapsed = (time.perf_counter() - started) / max(len(results), 1)
    return [replace(result, worker_seconds=elapsed) for result in results]
