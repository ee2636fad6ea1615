"""Search for failing roads: NSGA-II (DEAP) and random search, objectives and archive,
executors (serial, process pool, dask.distributed) and the minimiser of counterexamples.

Heavy optional pieces (dask, the simulator) are imported only when used.
"""

from pytest_enps.search.campaign import (
    ALGORITHMS,
    NOVELTY_BASES,
    Individual,
    RoadFitness,
    SearchConfig,
    SearchResult,
    distinct_failures,
    search,
)
from pytest_enps.search.evaluation import (
    BatchTask,
    Episode,
    Evaluation,
    Evaluator,
    SimEvaluator,
    SyntheticEvaluator,
    evaluate_batch,
    sim_seed,
)
from pytest_enps.search.executors import (
    DaskExecutor,
    Executor,
    ProcessExecutor,
    SerialExecutor,
    make_executor,
)
from pytest_enps.search.genomes import AMBIEGEN, GENOME_KINDS, KAPPA, GenomeKind, genome_kind
from pytest_enps.search.objectives import Archive, badness, descriptor, hypervolume_2d
from pytest_enps.search.shrink import Minimised, minimise

__all__ = [
    "ALGORITHMS",
    "AMBIEGEN",
    "GENOME_KINDS",
    "KAPPA",
    "NOVELTY_BASES",
    "Archive",
    "BatchTask",
    "DaskExecutor",
    "Episode",
    "Evaluation",
    "Evaluator",
    "Executor",
    "GenomeKind",
    "Individual",
    "Minimised",
    "ProcessExecutor",
    "RoadFitness",
    "SearchConfig",
    "SearchResult",
    "SerialExecutor",
    "SimEvaluator",
    "SyntheticEvaluator",
    "badness",
    "descriptor",
    "distinct_failures",
    "evaluate_batch",
    "genome_kind",
    "hypervolume_2d",
    "make_executor",
    "minimise",
    "search",
    "sim_seed",
]
