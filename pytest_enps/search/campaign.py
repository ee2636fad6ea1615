"""A search campaign: NSGA-II (DEAP) or random search over road genomes, with budgets,
per-generation checkpoints and the output files.

NSGA-II follows DEAP's own loop (``examples/ga/nsga2.py``) with AmbieGen's settings (sbst.md
§4.2): ``selTournamentDCD`` picks parents, pairs cross with ``crossover_rate``, each child mutates
with ``mutation_rate``, children that duplicate the population or each other are bred again
(AmbieGen's duplicate elimination), and ``selNSGA2`` keeps the best ``population`` of parents
and children.  Generation 0 is the random initial population, so 100 × 75 is 7,500 evaluations.
Random search draws ``population`` fresh genomes per generation with the same budgets, seeds
and outputs.

Novelty is a road's distance to its neighbours in the archive of every road run so far; the
survivors' novelty is re-scored each generation before selection (:func:`_refresh_novelty`).

*Random immigrants* (Grefenstette 1992): by default half of each NSGA-II generation's children
are fresh random genomes instead of variations (``SearchConfig.immigrants``).  Novelty is a
moving target (every road run lowers its neighbours' novelty), and variation alone only ever
explores around the survivors: AmbieGen's plain NSGA-II (``immigrants=0``) finds worse roads
than random search but its roads cluster, so on a controller that never fails (M2, whose
badness spans 0.82-0.85) its hypervolume merely ties random search's.  With immigrants the
selection still climbs badness from the bred half while the other half keeps probing the
whole genome space, and where the survivors cluster a fresh road is new.  At the paper's budget
this raises M1's hypervolume and distinct failures over plain NSGA-II's, at no cost in time;
M2's hypervolume against random search stays a tie either way (``docs/results.md``,
``bench/bench_search.py compare``).

Determinism: one ``random.Random(seed)`` drives every choice (DEAP's tournament, which reads the
global ``random`` module, borrows that stream's state and hands it back); simulator seeds come
from test numbers; novelty is computed per generation in test order.  The checkpoint holds the
population (with crowding distances), the archive, the stream state and every counter, so a
resumed campaign continues exactly where the killed one stopped.
"""

from __future__ import annotations

import hashlib
import math
import random
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ThreadPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from deap import base, tools

from pytest_enps.errors import EnpsInputError
from pytest_enps.search.checkpoint import CHECKPOINT_VERSION
from pytest_enps.search.evaluation import (
    BatchTask,
    Evaluation,
    Evaluator,
    SimEvaluator,
    evaluate_batch,
    sim_seed,
)
from pytest_enps.search.executors import Executor, SerialExecutor
from pytest_enps.search.genomes import Genes, GenomeKind, genome_kind
from pytest_enps.search.nsga2 import select_nsga2
from pytest_enps.search.objectives import (
    DISTINCT_DISTANCE,
    INVALID_FITNESS,
    Archive,
    descriptor_distance,
    hypervolume_2d,
    nondominated,
)
from pytest_enps.search.outputs import (
    SUMMARY,
    check_out_folder,
    check_tests_present,
    drop_tests_from,
    generation_writer,
    load_checkpoint,
    save_checkpoint,
    write_json,
    write_stats,
)
from pytest_enps.search.scenario_genome import parse_parts, search_kind

__all__ = [
    "ALGORITHMS",
    "NOVELTY_BASES",
    "Individual",
    "RoadFitness",
    "SearchConfig",
    "SearchResult",
    "search",
]

ALGORITHMS = ("nsga2", "random")
#: What a road's novelty is measured against: every road run so far, or the population it
#: joins (its generation's other roads and the generation before: NSGA-II's parents, random
#: search's previous draws), as AmbieGen does.
NOVELTY_BASES = ("archive", "population")


class RoadFitness(base.Fitness):  # type: ignore[misc]
    """(badness, novelty), both maximised.  A plain module-level class (no ``deap.creator``),
    so individuals pickle by reference on every backend."""

    weights = (1.0, 1.0)


class Individual(list):  # type: ignore[type-arg]
    """A genome's genes plus its fitness and the number of the test that evaluated it."""

    def __init__(
        self,
        genes: Sequence[Any] = (),
        test_id: int = 0,
        descriptor: tuple[float, ...] = (),
        nearest: tuple[float, ...] = (),
    ) -> None:
        super().__init__(genes)
        self.fitness = RoadFitness()
        self.test_id = test_id
        self.descriptor = descriptor  # () for an invalid road
        self.nearest = nearest  # its smallest distances to the archive, kept current


@dataclass(frozen=True)
class SearchConfig:
    """A campaign's settings; defaults are AmbieGen's paper configuration (100 × 75, mutation
    0.4, crossover 1.0, children whose state novelty to the population or to each other is
    below ``duplicate_threshold`` = 0.2 dropped and bred again), plus ``immigrants``: the share
    of each NSGA-II generation's children that are fresh random genomes (0 is AmbieGen's plain
    NSGA-II; the module docstring says why the default is 0.5).  ``generations`` counts
    generation 0; ``None`` means 75 unless another budget is given.  Budgets combine: the
    campaign stops at the first one reached."""

    algorithm: str = "nsga2"
    population: int = 100
    generations: int | None = None
    budget_evals: int | None = None
    time_budget: float | None = None
    seed: int = 0
    mutation_rate: float = 0.4
    crossover_rate: float = 1.0
    genome: str = "ambiegen"
    preset: str = "epuck"
    repair: bool = True
    minimise: int = 0
    duplicate_threshold: float = 0.2
    immigrants: float = 0.5
    novelty: str = "archive"
    scenario: str = ""

    def __post_init__(self) -> None:
        if self.algorithm not in ALGORITHMS:
            raise EnpsInputError(f"unknown algorithm {self.algorithm!r} (known: nsga2, random)")
        if self.population < 4 or self.population % 4:
            raise EnpsInputError(
                f"population must be a positive multiple of 4 (NSGA-II's tournament), "
                f"got {self.population}"
            )
        for name in ("generations", "budget_evals", "time_budget"):
            value = getattr(self, name)
            # NaN passes a plain `<= 0` and never ends a campaign; infinity would end it only
            # at the first write of summary.json (strict JSON), after all the work.
            if value is not None and not (math.isfinite(value) and value > 0):
                raise EnpsInputError(
                    f"{name.replace('_', '-')} must be positive and finite, got {value}"
                )
        if self.seed < 0:  # simulator seeds are a SeedSequence of the campaign seed
            raise EnpsInputError(f"seed must be ≥ 0, got {self.seed}")
        for name in ("mutation_rate", "crossover_rate"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise EnpsInputError(f"{name.replace('_', '-')} must be in [0, 1]")
        if self.minimise < 0:
            raise EnpsInputError("minimise must be ≥ 0")
        if not 0.0 <= self.duplicate_threshold < 1.0:
            raise EnpsInputError(
                f"duplicate threshold must be in [0, 1), got {self.duplicate_threshold}"
            )
        if not 0.0 <= self.immigrants < 1.0:
            raise EnpsInputError(f"immigrants must be in [0, 1), got {self.immigrants}")
        if self.novelty not in NOVELTY_BASES:
            raise EnpsInputError(
                f"unknown novelty basis {self.novelty!r} (known: {', '.join(NOVELTY_BASES)})"
            )
        genome_kind(self.genome)
        # canonical ("faults,obstacles" and "obstacles,faults" are one campaign's setting)
        object.__setattr__(self, "scenario", parse_parts(self.scenario))

    @property
    def kind(self) -> GenomeKind:
        """The genome searched: the road genome, or the scenario genome over it."""
        kind: GenomeKind = search_kind(self.genome, self.scenario)
        return kind

    def as_dict(self) -> dict[str, Any]:
        """The settings as written to the summary and the checkpoint; a roads-only campaign
        has no ``scenario`` key, so its files are those of the versions before scenarios."""
        data = asdict(self)
        if not self.scenario:
            data.pop("scenario")
        return data

    @property
    def generation_limit(self) -> int | None:
        if self.generations is not None:
            return self.generations
        return None if self.budget_evals or self.time_budget else 75

    def resumable_fields(self) -> dict[str, Any]:
        """Everything that must match for ``--resume`` (the budgets may be extended)."""
        data = self.as_dict()
        for name in ("generations", "budget_evals", "time_budget", "minimise"):
            data.pop(name)
        return data


@dataclass
class SearchResult:
    """What :func:`search` returns: the summary written to ``summary.json`` and where."""

    out: Path
    summary: dict[str, Any]
    population: list[Individual] = field(default_factory=list)


@contextmanager
def _deap_random(rng: random.Random) -> Iterator[None]:
    """Let DEAP's global-``random`` operators draw from ``rng``'s stream, then restore."""
    saved = random.getstate()
    random.setstate(rng.getstate())
    try:
        yield
    finally:
        rng.setstate(random.getstate())
        random.setstate(saved)


def _fresh_state(config: SearchConfig, evaluator: Evaluator) -> dict[str, Any]:
    return {
        "version": CHECKPOINT_VERSION,
        "config": config.resumable_fields(),
        "evaluator": evaluator.label,
        "judge": _judge(evaluator),
        "rng": random.Random(config.seed).getstate(),
        "generation": 0,
        "next_test_id": 1,
        "population": [],
        "archive": [],
        "records": [],
        "stats": [],
        "hypervolume": [],
        "best_badness": [],
        "elapsed": 0.0,
        "time_generation": 0.0,
        "time_execution": 0.0,
        "first_failure_seconds": None,
    }


_Saved = tuple[Genes, tuple[float, float], int, float, tuple[float, ...], tuple[float, ...]]


def _individuals(saved: list[_Saved]) -> list[Individual]:
    population = []
    for genes, values, test_id, crowding, descriptor, nearest in saved:
        individual = Individual(genes, test_id, descriptor, nearest)
        individual.fitness.values = values
        individual.fitness.crowding_dist = crowding
        population.append(individual)
    return population


def _saved(population: list[Individual]) -> list[_Saved]:
    return [
        (
            list(ind),
            tuple(ind.fitness.values),
            ind.test_id,
            getattr(ind.fitness, "crowding_dist", 0.0),
            ind.descriptor,
            ind.nearest,
        )
        for ind in population
    ]


MAX_BREEDING_ROUNDS = 100
"""As pymoo's mating: variation (and the drawing of immigrants) is repeated until a generation
has ``population`` children that duplicate nobody, or this many rounds have passed (then it has
fewer)."""


def _children(
    population: list[Individual], config: SearchConfig, rng: random.Random
) -> list[Genes]:
    """One generation's children: NSGA-II's variation (DCD tournament, paired crossover,
    mutation) for all but :attr:`SearchConfig.immigrants` of them, then that share of fresh
    random genomes.  AmbieGen's duplicate elimination applies to both: a child too close to a
    member of the population, or to a child already kept, is dropped and drawn again."""
    kind = config.kind
    seen = kind.duplicate_index([list(ind) for ind in population], config.duplicate_threshold)
    wanted = len(population)
    bred = wanted - round(config.immigrants * wanted)
    kept: list[Genes] = []

    def keep(child: Genes) -> None:
        if not seen.duplicates(child):
            kept.append(child)
            seen.add(child)

    for _ in range(MAX_BREEDING_ROUNDS):
        for child in _variation(population, config, rng, kind):
            if len(kept) == bred:
                break
            keep(child)
        if len(kept) == bred:
            break
    for _ in range(MAX_BREEDING_ROUNDS):
        for _ in range(wanted - len(kept)):
            keep(kind.random(rng))
        if len(kept) == wanted:
            break
    return kept


def _variation(
    population: list[Individual], config: SearchConfig, rng: random.Random, kind: GenomeKind
) -> list[Genes]:
    with _deap_random(rng):
        parents = tools.selTournamentDCD(population, len(population))
    genes = [list(parent) for parent in parents]
    for i in range(0, len(genes) - 1, 2):
        if rng.random() < config.crossover_rate:
            genes[i], genes[i + 1] = kind.crossover(genes[i], genes[i + 1], rng)
    for i in range(len(genes)):
        if rng.random() < config.mutation_rate:
            genes[i] = kind.mutate(genes[i], rng)
    return genes


CHUNKS_PER_WORKER = 4
"""A generation is cut into this many batches per worker: an episode's cost is its own steps
(the compiled loop), so several smaller batches let a worker that drew short roads take the
next batch while the other finishes, instead of both waiting for the longer half."""


def _split(items: list[Any], parts: int) -> list[list[Any]]:
    """Contiguous, nearly equal chunks, in order (how a generation is cut cannot change an
    evaluation: each one's randomness is fixed by its test number)."""
    parts = max(1, min(parts, len(items)))
    size, extra = divmod(len(items), parts)
    chunks, start = [], 0
    for index in range(parts):
        end = start + size + (1 if index < extra else 0)
        chunks.append(items[start:end])
        start = end
    return chunks


def _remaining(config: SearchConfig, state: dict[str, Any]) -> int | None:
    if config.budget_evals is None:
        return None
    used: int = state["next_test_id"] - 1
    return config.budget_evals - used


def _budget_spent(config: SearchConfig, state: dict[str, Any]) -> bool:
    limit = config.generation_limit
    if limit is not None and state["generation"] >= limit:
        return True
    remaining = _remaining(config, state)
    if remaining is not None and remaining <= 0:
        return True
    return config.time_budget is not None and state["elapsed"] >= config.time_budget


def _cannot_breed(config: SearchConfig, state: dict[str, Any]) -> bool:
    """NSGA-II after a generation 0 cut short by ``budget_evals``: too few parents to breed."""
    population = state["population"]
    return (
        config.algorithm == "nsga2"
        and state["generation"] > 0
        and (len(population) < config.population or len(population) % 4 != 0)
    )


def _finished(config: SearchConfig, state: dict[str, Any]) -> bool:
    return _budget_spent(config, state) or _cannot_breed(config, state)


def _stats_row(state: dict[str, Any]) -> dict[str, Any]:
    records = state["records"]
    outcomes = [r["outcome"] for r in records]
    return {
        "generation": state["generation"] - 1,
        "test_generated": len(records),
        "test_valid": sum(r["valid"] for r in records),
        "test_invalid": outcomes.count("INVALID"),
        "test_passed": outcomes.count("PASS"),
        "test_failed": outcomes.count("FAIL"),
        "test_in_error": outcomes.count("ERROR"),
        "real_time_generation": round(state["time_generation"], 3),
        "real_time_execution": round(state["time_execution"], 3),
        "simulated_time_execution": round(sum(r["sim_time"] for r in records), 3),
    }


def _points(records: list[dict[str, Any]]) -> list[tuple[float, float]]:
    return [(r["badness"], r["novelty"]) for r in records if r["valid"]]


def _run_generation(
    config: SearchConfig,
    state: dict[str, Any],
    evaluator: Evaluator,
    executor: Executor,
    documents: list[tuple[int, Any]],
    rng: random.Random,
) -> list[Evaluation]:
    """One generation: evaluate, score, select; its test documents go to ``documents``."""
    started = time.perf_counter()
    kind = config.kind
    population = _individuals(state["population"])
    if config.algorithm == "random" or state["generation"] == 0:
        candidates = [kind.random(rng) for _ in range(config.population)]
    else:
        candidates = _children(population, config, rng)
    remaining = _remaining(config, state)
    if remaining is not None:
        candidates = candidates[:remaining]
    first = state["next_test_id"]
    items = [
        (first + offset, genes, sim_seed(config.seed, first + offset))
        for offset, genes in enumerate(candidates)
    ]
    tasks = [
        BatchTask(
            config.genome, config.preset, config.repair, evaluator, tuple(chunk), config.scenario
        )
        for chunk in _split(items, executor.workers * CHUNKS_PER_WORKER)
    ]
    varied = time.perf_counter()
    results = [evaluation for batch in executor.map(evaluate_batch, tasks) for evaluation in batch]
    executed = time.perf_counter()
    if [r.test_id for r in results] != [item[0] for item in items]:
        raise RuntimeError("executor returned evaluations out of order or incomplete")

    archive = Archive(state["archive"])
    valid = [r for r in results if r.valid]
    batch = [r.descriptor for r in valid]
    parents = [ind.descriptor for ind in population if ind.descriptor]
    basis = archive if config.novelty == "archive" else Archive(parents)
    scores, nearest = basis.novelty_and_nearest(batch)
    novelty = dict(zip((r.test_id for r in valid), scores, strict=True))
    nearest_of = dict(zip((r.test_id for r in valid), nearest, strict=True))
    archive.extend(batch)
    children = []
    for result in results:
        individual = Individual(
            result.genes, result.test_id, result.descriptor, nearest_of.get(result.test_id, ())
        )
        score = novelty.get(result.test_id)
        values = INVALID_FITNESS if score is None else (result.badness, score)
        individual.fitness.values = values
        children.append(individual)
        state["records"].append(
            {
                "test_id": result.test_id,
                "outcome": result.outcome,
                "description": result.description,
                "valid": result.valid,
                "repaired": result.repaired,
                "badness": values[0],
                "novelty": values[1],
                "sim_time": result.episode.sim_time if result.episode else 0.0,
                "descriptor": result.descriptor if result.failed else None,
            }
        )
        document = dict(result.document)
        document["novelty"] = values[1]
        document["generation"] = state["generation"]
        documents.append((result.test_id, document))
    if config.algorithm == "nsga2" and config.novelty == "archive":
        _refresh_novelty(population, archive, batch)
    elif config.algorithm == "nsga2":  # against the pool selection chooses from, as children are
        pool_basis = Archive([*parents, *batch])
        alive = [ind for ind in population if ind.descriptor]
        for individual, score in zip(
            alive, pool_basis.novelty_of_members([ind.descriptor for ind in alive]), strict=True
        ):
            individual.fitness.values = (individual.fitness.values[0], score)
    if config.algorithm == "nsga2":
        pool = population + children
        population = select_nsga2(pool, min(config.population, len(pool)))
    elif config.novelty == "population":
        # random search's "parents" are its previous generation: each road is then compared
        # with as many others (parents and its own generation) as an NSGA-II child is
        population = children
    state["population"] = _saved(population)
    state["archive"] = archive.descriptors
    state["next_test_id"] = first + len(items)
    state["generation"] += 1
    finished = time.perf_counter()
    state["time_generation"] += (varied - started) + (finished - executed)
    state["time_execution"] += executed - varied
    state["elapsed"] += finished - started
    if state["first_failure_seconds"] is None and any(r.failed for r in results):
        state["first_failure_seconds"] = state["elapsed"]
    points = _points(state["records"])
    state["hypervolume"].append(hypervolume_2d(points))
    state["best_badness"].append(max((p[0] for p in points), default=INVALID_FITNESS[0]))
    state["stats"].append(_stats_row(state))
    return results


def _refresh_novelty(
    population: list[Individual], archive: Archive, batch: list[tuple[float, ...]]
) -> None:
    """Re-score the survivors' novelty against the archive as it is now.

    A road's novelty at birth only falls as the archive fills, so without this the first
    generation's roads (born into an empty archive) keep the best novelty for ever, hold most
    of the population's first front and starve the search of room to climb badness.  AmbieGen
    likewise measures novelty against the current population.  The test files and the
    hypervolume keep each road's novelty at birth.  Each survivor keeps its smallest distances
    and merges in this generation's ``batch`` only (what :meth:`.Archive.novelty_of_members`
    would find in the whole archive, without its cost growing with the archive).
    """
    alive = [ind for ind in population if ind.descriptor]
    updated = archive.update_nearest(
        [ind.descriptor for ind in alive], [ind.nearest for ind in alive], batch
    )
    for individual, nearest in zip(alive, updated, strict=True):
        individual.nearest = nearest
        individual.fitness.values = (
            individual.fitness.values[0],
            archive.novelty_of_nearest(nearest),
        )


def distinct_failures(records: Sequence[dict[str, Any]]) -> list[int]:
    """Test numbers of the failures that are not near-copies of an earlier failure (heading
    profiles closer than :data:`DISTINCT_DISTANCE`), in test order."""
    kept: list[dict[str, Any]] = []
    for record in records:
        if record["outcome"] != "FAIL" or record["descriptor"] is None:
            continue
        if all(
            descriptor_distance(record["descriptor"], other["descriptor"]) > DISTINCT_DISTANCE
            for other in kept
        ):
            kept.append(record)
    return [record["test_id"] for record in kept]


def _evaluator_settings(evaluator: Evaluator) -> dict[str, Any]:
    """How a :class:`SimEvaluator` judged (model hash, binding, weights, OOB tolerance, noise):
    what a report needs to drive a campaign's roads again to the same verdicts."""
    if not isinstance(evaluator, SimEvaluator):
        return {}
    return {
        "model_path": evaluator.model_path,
        "content_sha256": evaluator.content_sha256,
        "binding_path": evaluator.binding_path,
        "weights_path": evaluator.weights_path,
        "oob_tolerance": evaluator.oob_tolerance,
        "noise": evaluator.noise,
    }


def _digest(path: str | None) -> str | None:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest() if path else None


def _judge(evaluator: Evaluator) -> dict[str, Any]:
    """What decides a :class:`SimEvaluator`'s verdicts, by content rather than by path (a
    campaign may be resumed from another folder): a resumed campaign judged otherwise would
    mix two oracles' verdicts in one set of tests."""
    if not isinstance(evaluator, SimEvaluator):
        return {}
    return {
        "model": evaluator.content_sha256,
        "binding": _digest(evaluator.binding_path),
        "weights": _digest(evaluator.weights_path),
        "oob_tolerance": evaluator.oob_tolerance,
        "noise": evaluator.noise,
        "depth_horizon": evaluator.depth_horizon,
    }


def _differences(saved: dict[str, Any], now: dict[str, Any]) -> str:
    """``"seed 3, not 4; ..."`` for the keys whose values differ."""
    keys = [key for key in {**saved, **now} if saved.get(key) != now.get(key)]
    return "; ".join(f"{key} {saved.get(key)!r}, not {now.get(key)!r}" for key in keys)


def _check_resumable(
    out: Path, state: dict[str, Any], config: SearchConfig, evaluator: Evaluator
) -> None:
    """A one-line error, naming what differs, unless ``state`` continues this campaign."""
    saved = {"novelty": "archive", **state["config"]}  # checkpoints from before the setting
    if saved != config.resumable_fields():
        differ = _differences(saved, config.resumable_fields())
        raise EnpsInputError(f"{out}: the checkpoint was made with other settings ({differ})")
    if state["evaluator"] != evaluator.label:
        raise EnpsInputError(
            f"{out}: the checkpoint is of {state['evaluator']}, not {evaluator.label}"
        )
    judge = _judge(evaluator)
    if state.get("judge", judge) != judge:  # checkpoints before the judge was kept: unchecked
        differ = _differences(state["judge"], judge)
        raise EnpsInputError(f"{out}: the checkpoint's tests were judged otherwise ({differ})")
    if _cannot_breed(config, state) and not _budget_spent(config, state):
        raise EnpsInputError(
            f"{out}: cannot extend this campaign: its generation 0 was cut to "
            f"{len(state['population'])} roads by its evaluation budget, too few for NSGA-II "
            f"to breed a population of {config.population}"
        )


def _summary(config: SearchConfig, state: dict[str, Any], evaluator: Evaluator) -> dict[str, Any]:
    records = state["records"]
    failures = [r for r in records if r["outcome"] == "FAIL"]
    valid = [r for r in records if r["valid"]]
    front = [valid[i] for i in nondominated(_points(records))]
    first_failure = failures[0]["test_id"] if failures else None
    return {
        "algorithm": config.algorithm,
        "evaluator": evaluator.label,
        "config": config.as_dict(),
        "evaluator_settings": _evaluator_settings(evaluator),
        "generations": state["generation"],
        "evaluations": len(records),
        "valid": len(valid),
        "invalid": sum(not r["valid"] for r in records),
        "repaired": sum(r["repaired"] for r in records),
        "passed": sum(r["outcome"] == "PASS" for r in records),
        "failures": len(failures),
        "errors": sum(r["outcome"] == "ERROR" for r in records),
        "distinct_failures": len(distinct := distinct_failures(records)),
        "distinct_failure_tests": distinct,
        "evaluations_to_first_failure": first_failure,
        "best_badness": max((r["badness"] for r in valid), default=None),
        "hypervolume": state["hypervolume"],
        "final_hypervolume": state["hypervolume"][-1] if state["hypervolume"] else 0.0,
        "best_badness_per_generation": state["best_badness"],
        "pareto_front": [
            {
                "test_id": r["test_id"],
                "badness": r["badness"],
                "novelty": r["novelty"],
                "outcome": r["outcome"],
            }
            for r in front
        ],
        "timing": {
            "elapsed_seconds": round(state["elapsed"], 3),
            "time_to_first_failure_seconds": state["first_failure_seconds"],
            "real_time_generation": round(state["time_generation"], 3),
            "real_time_execution": round(state["time_execution"], 3),
        },
    }


def _generations(
    config: SearchConfig, state: dict[str, Any], evaluator: Evaluator, executor: Executor,
    out: Path, rng: random.Random, on_generation: Callable[[dict[str, Any]], None] | None,
) -> None:  # fmt: skip
    """Run the generations left.  A generation's files (a hundred fsynced test files take
    ~0.4 s here, while every worker would wait) are written by one writer thread while the
    next generation runs; each waits for the one before it, so they land in order, a write
    that fails stops the campaign at the end of the following generation, and a stopped
    campaign (Ctrl-C, an error) first lets the last one finish: its checkpoint then counts
    exactly the tests on disk.  With ``on_generation`` (which is promised the files are
    there) each generation's files are written before it is called."""
    pending: Future[None] | None = None
    with ThreadPoolExecutor(1, thread_name_prefix="enps-campaign-files") as writer:
        try:
            while not _finished(config, state):
                documents: list[tuple[int, Any]] = []
                _run_generation(config, state, evaluator, executor, documents, rng)
                state["rng"] = rng.getstate()
                write = generation_writer(out, documents, state)
                if pending is not None:
                    pending.result()  # the previous generation's files, or its error
                    pending = None
                if on_generation is None:
                    pending = writer.submit(write)
                else:
                    write()
                    on_generation(state)
            if pending is not None:
                pending.result()
                pending = None
        finally:
            if pending is not None:  # stopped early: the files of the last generation first
                wait([pending])


def search(
    config: SearchConfig,
    evaluator: Evaluator,
    out: str | Path,
    *,
    executor: Executor | None = None,
    resume: bool = False,
    on_generation: Callable[[dict[str, Any]], None] | None = None,
) -> SearchResult:
    """Run (or, with ``resume``, continue) a campaign writing its files to ``out``.

    ``on_generation`` is called with the state after each checkpoint (progress bars, tests that
    kill a campaign mid-way).
    """
    out = Path(out)
    check_out_folder(out, resume)  # before any work: a used folder would mix two campaigns
    state = load_checkpoint(out) if resume else None
    if state is not None:
        _check_resumable(out, state, config, evaluator)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise EnpsInputError(f"{out}: cannot create the folder ({error.strerror})") from None
    executor = executor or SerialExecutor()
    if state is None:
        state = _fresh_state(config, evaluator)
        # Saved before any work, so a campaign stopped at any moment (even in generation 0,
        # which may already have written some test files) can be resumed.
        save_checkpoint(out, state)
    else:
        check_tests_present(out, state["next_test_id"] - 1)
        drop_tests_from(out, state["next_test_id"])
    rng = random.Random()
    rng.setstate(state["rng"])
    _generations(config, state, evaluator, executor, out, rng, on_generation)
    summary = _summary(config, state, evaluator)
    if config.minimise:
        from pytest_enps.search.shrink_scenario import minimise_failures

        summary["counterexamples"] = minimise_failures(
            out, state["records"], summary["distinct_failure_tests"], config, evaluator
        )
    write_stats(out, state["stats"])
    write_json(out / SUMMARY, summary)
    return SearchResult(out, summary, _individuals(state["population"]))
