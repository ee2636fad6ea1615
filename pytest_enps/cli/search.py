"""``enps search``: hunt failing roads for a ``.pep`` controller with NSGA-II or random search.

Every argument is checked (population, model, binding, scheduler) before any work starts, and a
bad one is a one-line error.  ``--workers N`` alone means a dask ``LocalCluster`` of N workers;
``--backend process --workers N`` a process pool of N; the default is a process pool with one
worker per core.
"""

from __future__ import annotations

import argparse
import sys
from contextlib import suppress
from pathlib import Path
from typing import Any

from pytest_enps.cli import EXIT_INTERRUPTED
from pytest_enps.cli._backend import add_backend_options, backend_of
from pytest_enps.cli._options import (
    ArgumentType,
    add_model_options,
    number,
    number_help,
    output_folder,
)
from pytest_enps.errors import EnpsInputError, EnpsOutputError, is_interrupt
from pytest_enps.values import EVALUATIONS, FRACTION, RATE, SEED, Real, Whole

__all__ = ["GENERATIONS", "MINIMISE", "POPULATION", "SECONDS", "register"]

# Sizes past these are typos: the paper's campaign is 100 × 75 (7,500 evaluations), and
# EVALUATIONS bounds any budget at ten million.
POPULATION = Whole(4, 100_000)
GENERATIONS = Whole(1, 1_000_000)
MINIMISE = Whole(0, 1_000)
#: A time budget: a millisecond to a year of wall time.
SECONDS = Real(0.001, 365 * 24 * 3600.0)


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "search", help="search for roads the controller fails on (NSGA-II or random search)"
    )
    add_model_options(parser)
    parser.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        type=output_folder,
        help="the campaign's folder (its tests, summary)",
    )
    parser.add_argument(
        "--algorithm", choices=("nsga2", "random"), default="nsga2", help="default: %(default)s"
    )
    parser.add_argument(
        "--population",
        type=number(POPULATION),
        default=100,
        metavar="P",
        help=number_help("a multiple of 4", POPULATION) + " (default %(default)s)",
    )
    parser.add_argument(
        "--generations",
        type=number(GENERATIONS),
        default=None,
        metavar="G",
        help=number_help("including generation 0", GENERATIONS)
        + " (default 75 unless another budget is given)",
    )
    parser.add_argument(
        "--budget-evals",
        type=number(EVALUATIONS),
        default=None,
        metavar="N",
        help=number_help("stop after N evaluations", EVALUATIONS) + " (default: no such limit)",
    )
    parser.add_argument(
        "--time-budget",
        type=number(SECONDS),
        default=None,
        metavar="S",
        help=number_help("stop after the generation that passes S wall seconds", SECONDS)
        + " (default: no such limit)",
    )
    parser.add_argument(
        "--seed", type=number(SEED), default=0, metavar="N", help=number_help("campaign seed", SEED)
    )
    parser.add_argument(
        "--genome", choices=("ambiegen", "kappa"), default="ambiegen", help="default: %(default)s"
    )
    parser.add_argument(
        "--scenario",
        type=ArgumentType("scenario_parts", _scenario_parts),
        default=None,
        metavar="PARTS",
        help="also search scenario parts besides the road, comma-separated: obstacles (up to "
        "3 boxes or cylinders), faults (every perturbation, each off by default), and "
        "realistic for plausible ranges (obstacles beside the lane, faults at a healthy "
        "robot's magnitudes); default: roads only",
    )
    parser.add_argument(
        "--mutation-rate",
        type=number(RATE),
        default=0.4,
        metavar="R",
        help=number_help("probability that a child is mutated", RATE),
    )
    parser.add_argument(
        "--crossover-rate",
        type=number(RATE),
        default=1.0,
        metavar="R",
        help=number_help("probability that two parents are crossed", RATE),
    )
    parser.add_argument(
        "--duplicate-threshold",
        type=number(FRACTION),
        default=0.2,
        metavar="D",
        help="AmbieGen's duplicate elimination: children whose state novelty to the population "
        "or to each other is below D are bred again (0: only equal genes; a number in "
        "[0, 1); default %(default)s)",
    )
    parser.add_argument(
        "--immigrants",
        type=number(FRACTION),
        default=0.5,
        metavar="F",
        help="share of each NSGA-II generation's children that are fresh random roads "
        "(0: AmbieGen's plain NSGA-II; a number in [0, 1); default %(default)s)",
    )
    parser.add_argument(
        "--novelty",
        choices=("archive", "population"),
        default="archive",
        help="what a road's novelty is measured against: every road run so far, or the "
        "population it joins, as AmbieGen does (default: %(default)s)",
    )
    parser.add_argument(
        "--invalid",
        choices=("repair", "dominate"),
        default="repair",
        help="repair invalid roads, or give them a dominated fitness without running them "
        "(default: %(default)s)",
    )
    parser.add_argument(
        "--minimise",
        type=number(MINIMISE),
        default=3,
        metavar="K",
        help=number_help("minimise the K worst distinct failures", MINIMISE)
        + " (default %(default)s)",
    )
    add_backend_options(parser)
    parser.add_argument("--resume", action="store_true", help="continue from DIR/checkpoint.json")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from pytest_enps.search import SearchConfig, SimEvaluator, make_executor, search

    if not args.out:
        raise EnpsInputError("--out: an empty path (give the campaign's folder)")
    config = SearchConfig(
        algorithm=args.algorithm,
        population=args.population,
        generations=args.generations,
        budget_evals=args.budget_evals,
        time_budget=args.time_budget,
        seed=args.seed,
        mutation_rate=args.mutation_rate,
        crossover_rate=args.crossover_rate,
        duplicate_threshold=args.duplicate_threshold,
        immigrants=args.immigrants,
        novelty=args.novelty,
        genome=args.genome,
        repair=args.invalid == "repair",
        minimise=args.minimise,
        scenario=args.scenario or "",
    )
    evaluator = SimEvaluator.for_model(args.model, args.binding, oob_tolerance=args.oob_tolerance)
    executor = make_executor(backend_of(args), args.workers, args.scheduler)
    progress = _Progress(config, sys.stderr.isatty())
    made = not Path(args.out).exists()
    try:
        result = search(
            config,
            evaluator,
            Path(args.out),
            executor=executor,
            resume=args.resume,
            on_generation=progress,
        )
    except (KeyboardInterrupt, SystemError) as error:
        if not is_interrupt(error):
            raise
        progress.close()
        print(f"enps: interrupted; {_where(Path(args.out))}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except EnpsOutputError:  # a full disk before the first checkpoint: no empty folder left
        if made:
            with suppress(OSError):
                Path(args.out).rmdir()  # only if empty: a checkpoint written is resumable
        raise
    finally:
        progress.close()
        executor.close()
    summary = result.summary
    best = summary["best_badness"]
    searched = f" (roads, {config.scenario.replace(',', ', ')})" if config.scenario else ""
    print(
        f"{summary['algorithm']} on {summary['evaluator']}{searched}: "
        f"{summary['evaluations']} tests, "
        f"{summary['failures']} failures ({summary['distinct_failures']} distinct), "
        f"best badness {'none (no valid road)' if best is None else f'{best:.4f}'}, "
        f"hypervolume {summary['final_hypervolume']:.4f}, "
        f"{summary['timing']['elapsed_seconds']:.1f} s → {result.out}"
    )
    return 0


class _Progress:
    """On a terminal, a tqdm bar on stderr advanced once per generation.  It is drawn at the
    first finished generation, not before: the campaign's own checks (the folder, the
    checkpoint) come first, and their one-line error must not follow a drawn bar."""

    def __init__(self, config: Any, show: bool) -> None:
        self._show = show
        self._bar: Any = None
        self._seen = 0
        limit = config.generation_limit
        totals = [config.budget_evals, config.population * limit if limit else None]
        # budgets combine (the first reached stops): the smallest known one is the end
        self._total = min((t for t in totals if t is not None), default=None)

    def __call__(self, state: dict[str, Any]) -> None:
        if not self._show:
            return
        done = len(state["records"])
        if self._bar is None:
            from tqdm import tqdm

            self._bar = tqdm(total=self._total, unit="test", file=sys.stderr, dynamic_ncols=True)
        self._bar.update(done - self._seen)
        self._seen = done
        failures = sum(r["outcome"] == "FAIL" for r in state["records"])
        self._bar.set_postfix(generation=state["generation"], failures=failures)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def _scenario_parts(text: str) -> str:
    """``--scenario``'s value in canonical order (a one-line error for an unknown part)."""
    from pytest_enps.search.scenario_genome import parse_parts

    if not text.strip():
        raise EnpsInputError("expected obstacles, faults or obstacles,faults, got ''")
    return parse_parts(text)


def _where(out: Path) -> str:
    """Where an interrupted campaign stands (as its checkpoint says), and how to continue."""
    from pytest_enps.search.outputs import CHECKPOINT, load_checkpoint

    try:
        state = load_checkpoint(out)
    except EnpsInputError:
        state = None
    if state is None:
        return "no checkpoint was written; run the same command again"
    generation, tests = state["generation"], state["next_test_id"] - 1
    held = f"generations 0-{generation - 1} ({tests} tests)" if generation else "no generation yet"
    return f"{out / CHECKPOINT} holds {held}; run the same command with --resume to continue"
