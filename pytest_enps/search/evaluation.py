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

from pytest_enps.errors import EnpsFileNotFoundError, EnpsInputError
from pytest_enps.roads import Road, preset_named, road_features, validate
from pytest_enps.scenarios import Scenario, validate_scenario
from pytest_enps.search.genomes import Genes
from pytest_enps.search.objectives import badness, descriptor, lack_of_clearance, scenario_lack
from pytest_enps.search.scenario_genome import search_kind

__all__ = [
    "DEPTH_HORIZON",
    "SYNTHETIC_ASYMMETRY",
    "SYNTHETIC_PATH",
    "BatchTask",
    "Episode",
    "Evaluation",
    "Evaluator",
    "SimEvaluator",
    "SyntheticEvaluator",
    "episode_badness",
    "evaluate_batch",
    "sim_seed",
]

#: Seconds a failing episode is simulated past the verdict to measure how far off the road it
#: goes.  On 40 random roads M1's depth after 3 s ranges over 0–0.43 of the footprint and is a
#: property of the road (correlation 0.97 across simulator seeds); after 5 s (0–0.83, 0.90) and
#: 10 s (0–1, 0.76) it is noisier and saturates at the whole footprint, which leaves the search
#: nothing to climb among the deepest failures.
DEPTH_HORIZON = 3.0
#: The probe's OOB tolerance: keep driving until (almost) the whole footprint is off the road.
_PROBE_TOLERANCE = 0.999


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
    depth: float = 0.0  # OOB fraction reached: max_oob, or its maximum over the depth probe
    mean_lack: float | None = None  # time-averaged lack of clearance (objectives.lack_of_clearance)
    scenario_lack: float | None = None  # a scenario's run: objectives.scenario_lack (else None)


def episode_badness(episode: Episode) -> float:
    """The :func:`~.objectives.badness` of an episode, with its depth and mean lack."""
    return badness(
        episode.outcome,
        episode.progress,
        max(episode.depth, episode.max_oob),
        episode.min_clearance,
        episode.free_clearance,
        episode.mean_lack,
        episode.scenario_lack,
    )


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

    A run that fails by leaving the road is driven again, ``depth_horizon`` simulated seconds
    past its verdict and with the whole footprint allowed off the road, only to measure how far
    off it goes (:attr:`Episode.depth`); its verdict and every other metric are the first
    run's.  Episodes do not depend on the rest of their lockstep batch, so the re-run repeats
    the first run exactly up to the verdict.  ``depth_horizon=0`` skips the probe.
    """

    model_path: str
    content_sha256: str
    binding_path: str | None = None
    oob_tolerance: float = 0.0
    noise: bool = True
    weights_path: str | None = None
    depth_horizon: float = DEPTH_HORIZON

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
                # an input error (one line, from any worker): one campaign judges one model
                raise EnpsInputError(f"{path}: changed since the campaign started")
            _MODELS[key] = load(path)
        return _MODELS[key]

    def run(self, roads: Sequence[Road], seeds: Sequence[int]) -> list[Episode]:
        from pytest_enps.robot.epuck import EPUCK as ROBOT
        from pytest_enps.sim import Binding, Limits, read_binding
        from pytest_enps.sim.batch import drive_many
        from pytest_enps.sim.episode import make_world

        if not roads:
            return []
        # Worlds built once (~16 ms a road, over half of a short M1 episode) serve the verdict and
        # the probe; an invalid road goes in as it is, for drive_many to report.
        worlds = [w if not isinstance(w := make_world(road), str) else road for road in roads]
        binding = read_binding(self.binding_path) if self.binding_path else Binding()
        if self.weights_path:
            binding = binding.with_weights(self.weights_path)
        limits = Limits(oob_tolerance=self.oob_tolerance, noise=self.noise)
        model = self._model()
        runs = drive_many(worlds, model, binding=binding, seeds=list(seeds), limits=limits)
        depths = self._depths(worlds, seeds, runs, model, binding)
        episodes = []
        for item, world, run, depth in zip(roads, worlds, runs, depths, strict=True):
            theta = np.unwrap(run.poses[:, 2]) if run.steps else np.zeros(1)
            omega = np.diff(theta) / run.time_step if run.steps else np.zeros(1)
            lateral = np.abs(run.lateral) if len(run.lateral) else np.zeros(1)
            free = float(run.road_width / 2 - ROBOT.body_radius)
            episodes.append(
                Episode(
                    outcome=run.outcome,
                    description=run.description,
                    progress=float(run.progress),
                    max_oob=float(run.max_oob),
                    min_clearance=float(run.min_clearance),
                    free_clearance=free,
                    max_lateral=float(run.max_lateral),
                    mean_lateral=float(np.mean(lateral)),
                    std_steering=float(np.std(omega)) if len(omega) else 0.0,
                    steps=int(run.steps),
                    sim_time=float(run.sim_time),
                    depth=depth,
                    mean_lack=lack_of_clearance(
                        run.lateral, float(run.road_width) / 2, ROBOT.body_radius
                    ),
                    scenario_lack=self._scenario_lack(item, world, run, limits, free),
                )
            )
        return episodes

    @staticmethod
    def _scenario_lack(item: Any, world: Any, run: Any, limits: Any, free: float) -> float | None:
        """A scenario's :func:`~.objectives.scenario_lack` (None for a plain road: road
        campaigns score as before)."""
        from pytest_enps.robot.epuck import EPUCK as ROBOT
        from pytest_enps.sim.world import World

        if not isinstance(item, Scenario) or not isinstance(world, World) or not run.steps:
            return None
        footprints = [ob.footprint() for ob in world.obstacles]
        time_used = float(run.sim_time) / limits.time_limit(float(run.road_length))
        return scenario_lack(run.poses[:, :2], footprints, ROBOT.body_radius, free, time_used)

    def _depths(
        self, worlds: Sequence[Any], seeds: Sequence[int], runs: Sequence[Any], model: Any,
        binding: Any,
    ) -> list[float]:  # fmt: skip
        """Per run, the largest OOB fraction within ``depth_horizon`` after its verdict (its
        own ``max_oob`` if it did not leave the road or there is no probe)."""
        from pytest_enps.sim import Limits
        from pytest_enps.sim.batch import drive_many

        depths = [float(run.max_oob) for run in runs]
        left = [
            i for i, run in enumerate(runs)
            if run.outcome == "FAIL" and run.steps and float(run.oob[-1]) > self.oob_tolerance
        ]  # fmt: skip
        if self.depth_horizon <= 0 or not left:
            return depths
        dt = float(runs[left[0]].time_step)
        horizon = math.ceil(self.depth_horizon / dt - 1e-9)
        # Probed in groups of similar verdict times, each with one time limit long enough for
        # its latest verdict (a robot back on the road drives on to that limit); each depth is
        # read in its own window, so how runs are grouped cannot change it.
        for group in _by_verdict_time([int(runs[i].steps) for i in left], horizon):
            chosen = [left[g] for g in group]
            until = (max(int(runs[i].steps) for i in chosen) + horizon + 1) * dt
            probe = Limits(
                oob_tolerance=_PROBE_TOLERANCE, noise=self.noise, min_time_limit=until,
                seconds_per_metre=0.0,
            )  # fmt: skip
            again = drive_many(
                [worlds[i] for i in chosen], model, binding=binding,
                seeds=[seeds[i] for i in chosen], limits=probe,
            )  # fmt: skip
            for i, run in zip(chosen, again, strict=True):
                verdict = int(runs[i].steps)
                window = run.oob[verdict : verdict + horizon + 1]
                depths[i] = float(max(depths[i], float(np.max(window)) if len(window) else 0.0))
        return depths


def _by_verdict_time(steps: Sequence[int], horizon: int) -> list[list[int]]:
    """Indices of ``steps`` grouped by value: a group spans at most a quarter more steps than
    its earliest verdict plus the horizon, so few probe runs drive far past their window."""
    order = sorted(range(len(steps)), key=lambda i: (steps[i], i))
    groups: list[list[int]] = []
    limit = -1.0
    for index in order:
        if steps[index] > limit:
            groups.append([])
            limit = 1.25 * steps[index] + horizon
        groups[-1].append(index)
    return groups


@dataclass(frozen=True)
class SyntheticEvaluator:
    """A deterministic stand-in for the closed loop, for testing the search machinery.

    The "robot" leaves the road at the first place where the road turns by more than
    ``threshold_deg`` within ``window`` metres of spine; passing roads score their sharpest
    such turn as lost clearance.  ``delay`` seconds per road imitate simulation cost.  On a
    scenario it drives the perturbed road, and before that place it collides with the first
    obstacle reaching into its path (closer than :data:`SYNTHETIC_PATH` m to the spine) and
    times out at the start when its wheels differ in gain by more than
    :data:`SYNTHETIC_ASYMMETRY`.
    """

    threshold_deg: float = 120.0
    window: float = 0.5
    delay: float = 0.0

    @property
    def label(self) -> str:
        return f"synthetic({self.threshold_deg:g}°/{self.window:g} m)"

    def run(self, roads: Sequence[Road], seeds: Sequence[int]) -> list[Episode]:
        episodes = []
        for item in roads:
            if self.delay:
                time.sleep(self.delay)
            road = item.driven_road if isinstance(item, Scenario) else item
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
            stop = _synthetic_stop(item, length, arc, first_fail)
            if stop is not None:
                progress, description = stop
                halfway = float(free) / 2
                episodes.append(
                    Episode("FAIL", description, progress, 0.0, 0.0, float(free), float(free),
                            halfway, 0.0, len(points), length / 0.02)
                )  # fmt: skip
                continue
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
                    depth=float(oob),
                )
            )
        return episodes


#: The synthetic robot's half path (m from the spine; the E-puck's body radius).
SYNTHETIC_PATH = 0.037
#: The wheel gain difference past which the synthetic robot cannot drive.
SYNTHETIC_ASYMMETRY = 0.3


def _synthetic_stop(
    item: Any, length: float, arc: Any, first_fail: int | None
) -> tuple[float, str] | None:
    """Where and why the synthetic robot stops on a scenario before its road's failure."""
    if not isinstance(item, Scenario):
        return None
    p = item.perturbations
    if abs(p.left_gain - p.right_gain) > SYNTHETIC_ASYMMETRY:
        return 0.0, "timeout at 0 % (synthetic: wheels too unequal)"
    limit = float(arc[first_fail]) / length if first_fail is not None else 1.0
    hits = sorted(ob.at for ob in item.obstacles if abs(ob.offset) - ob.across < SYNTHETIC_PATH)
    if hits and hits[0] <= limit:
        return hits[0], f"collision with an obstacle at {100 * hits[0]:.0f} %"
    return None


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
    scenario: str = ""  # the scenario parts searched besides the road ("": roads only)


def _document(
    item: Any,
    test_id: int,
    outcome: str,
    description: str,
    genes: Genes,
    kind: str,
    episode: Episode | None,
    score: float,
    seed: int,
) -> dict[str, Any]:
    """The test's SBST document; a scenario's road genes go in ``genome`` (so the road reads
    back as any campaign's), its obstacles and perturbations in the SBST extension field (so
    ``enps drive`` and ``enps shrink`` read the scenario) and its other genes in
    ``scenario_genes``."""
    from pytest_enps.roads.formats.sbst import EXTENSION, sbst_document

    scenario = item if isinstance(item, Scenario) else None
    road = item.road if scenario is not None else item
    features = dict(road_features(road))
    if episode is not None:
        features.update(
            MEAN_LP=episode.mean_lateral, MAX_LP=episode.max_lateral, STD_SA=episode.std_steering
        )
    document = sbst_document(road, test_id, outcome, description, _finite(features))
    if scenario is None:
        document["genome"] = {"type": kind, "genes": genes}
    else:
        from pytest_enps.scenarios.io import extension_document

        document["genome"] = {"type": kind.split("+")[0], "genes": genes[0]}
        document["scenario_genes"] = {"parts": kind.split("+")[1:], "obstacles": genes[1],
                                      "faults": genes[2]}  # fmt: skip
        document[EXTENSION] = extension_document(scenario)
    document["badness"] = score
    document["sim_seed"] = seed
    if episode is not None:
        document["execution_summary"] = _finite(
            {
                "progress": episode.progress,
                "max_oob": episode.max_oob,
                "depth": episode.depth,
                "mean_lack": episode.mean_lack,
                **(
                    {}
                    if episode.scenario_lack is None
                    else {"scenario_lack": episode.scenario_lack}
                ),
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
    kind: Any = search_kind(task.kind, task.scenario)
    # a scenario is valid when its road is and its obstacles leave a way through
    check: Any = validate_scenario if task.scenario else validate
    describe: Any = kind.descriptor if task.scenario else descriptor
    preset = preset_named(task.preset)
    prepared: list[tuple[int, Genes, int, Any, bool]] = []
    for test_id, genes, seed in task.items:
        road = kind.decode(genes, preset)
        repaired = False
        if not check(road).valid and task.repair:
            road, repaired = kind.repair(genes, preset), True
        prepared.append((test_id, kind.genes_of(road), seed, road, repaired))
    runnable = [entry for entry in prepared if check(entry[3]).valid]
    episodes = task.evaluator.run([e[3] for e in runnable], [e[2] for e in runnable])
    by_id = {entry[0]: episode for entry, episode in zip(runnable, episodes, strict=True)}
    results = []
    for test_id, genes, seed, road, repaired in prepared:
        validity = check(road)
        episode = by_id.get(test_id)
        if episode is None:
            outcome, description = "INVALID", validity.reason or "invalid"
            score = badness("INVALID", 0.0, 0.0, 0.0, 0.0)
        else:
            outcome, description = episode.outcome, episode.description
            score = episode_badness(episode)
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
                descriptor=describe(road) if validity.valid else (),
                episode=episode,
                document=_document(
                    road, test_id, outcome, description, genes, kind.name, episode, score, seed
                ),
            )
        )
    elapsed = (time.perf_counter() - started) / max(len(results), 1)
    return [replace(result, worker_seconds=elapsed) for result in results]
