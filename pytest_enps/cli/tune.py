"""``enps tune``: tune a model's constants (default: its binding's weights and cruise speed)
from its test results, on the same backends as ``enps search``.

Every argument, the model, binding, weights, parameters and suites are checked before any
episode runs; a bad one is a one-line error (exit status 2).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from pytest_enps.cli import EXIT_INTERRUPTED
from pytest_enps.cli._backend import add_backend_options, backend_of
from pytest_enps.cli._options import (
    add_binding,
    add_oob_tolerance,
    input_file,
    number,
    number_help,
    output_folder,
)
from pytest_enps.cli.search import POPULATION
from pytest_enps.errors import EnpsInputError, is_interrupt
from pytest_enps.values import EVALUATIONS, RATE, SEED, Whole

ROUNDS = Whole(1, 1_000)
SUITE = Whole(0, 100_000)
GRID = Whole(0, 1_000)

__all__ = ["register"]


def register(subparsers: Any) -> None:
    from pytest_enps.tune.config import DEFAULT_BUDGET
    from pytest_enps.tune.objectives import OBJECTIVES

    parser = subparsers.add_parser(
        "tune", help="tune a model's constants (weights, cruise speed) from its test results"
    )
    parser.add_argument("model", metavar="MODEL.pep", type=input_file,
                        help="the controller whose constants are tuned")  # fmt: skip
    parser.add_argument("--out", required=True, metavar="DIR", type=output_folder,
                        help="the run's folder")  # fmt: skip
    parser.add_argument("--weights", metavar="W.txt", type=input_file,
                        help="starting constants (default: the binding's)")  # fmt: skip
    add_binding(parser)
    parser.add_argument(
        "--params", nargs="+", metavar="NAME=LO:HI",
        help="constants to tune and their ranges (default: every constant the binding sets, "
        "from 0 to 5 times its value)",
    )  # fmt: skip
    parser.add_argument(
        "--objectives", nargs="+", default=["badness"], metavar="NAME",
        help=f"of {', '.join(OBJECTIVES)}; one: CMA-ES, several: NSGA-II (default: badness)",
    )  # fmt: skip
    parser.add_argument(
        "--budget", type=number(EVALUATIONS), default=DEFAULT_BUDGET, metavar="N",
        help=number_help("candidate evaluations per round", EVALUATIONS),
    )  # fmt: skip
    parser.add_argument(
        "--population", type=number(POPULATION), default=None, metavar="P",
        help=number_help("candidates per generation (default 12 CMA-ES, 24 NSGA-II)", POPULATION),
    )  # fmt: skip
    parser.add_argument("--seed", type=number(SEED), default=0, metavar="N",
                        help=number_help("tuning and suite seed", SEED))  # fmt: skip
    parser.add_argument("--rounds", type=number(ROUNDS), default=1, metavar="K",
                        help=number_help("tune-then-search rounds", ROUNDS))  # fmt: skip
    parser.add_argument(
        "--search-budget", type=number(EVALUATIONS), default=200, metavar="N",
        help=number_help("roads each round's search tries", EVALUATIONS),
    )  # fmt: skip
    parser.add_argument(
        "--train-random", type=number(SUITE), default=40, metavar="N",
        help=number_help("random curved roads in the training suite", SUITE),
    )  # fmt: skip
    parser.add_argument(
        "--held-out", type=number(SUITE), default=200, metavar="N",
        help=number_help("random curved roads in the held-out suite", SUITE),
    )  # fmt: skip
    parser.add_argument(
        "--corpus", metavar="DIR", default=None,
        help="failing roads of this model to train on (default: enps-corpus/ if it exists)",
    )  # fmt: skip
    parser.add_argument(
        "--campaign", action="append", default=[], metavar="DIR",
        help="an enps search folder whose distinct failures join the training suite "
        "(repeatable; default: none)",
    )  # fmt: skip
    parser.add_argument(
        "--sigma", type=number(RATE), default=0.3, metavar="S",
        help=number_help("CMA-ES's initial step, a share of each range", RATE),
    )  # fmt: skip
    add_oob_tolerance(parser)
    parser.add_argument("--grid", type=number(GRID), default=8, metavar="K",
                        help=number_help("held-out roads in the report's grid", GRID))  # fmt: skip
    add_backend_options(parser)
    parser.add_argument("--resume", action="store_true", help="continue from DIR/checkpoint.json")
    parser.set_defaults(handler=run)


def corpus_roads(folder: Path, model: Path, explicit: bool) -> list[Any]:
    """The corpus files of ``model`` (by the corpus name's model id: the model's file stem)
    with the seeds they failed at; a file that is not a corpus road is a one-line error."""
    from pytest_enps._plugin.corpus import parse_corpus_name
    from pytest_enps.roads import read_road
    from pytest_enps.tune import SuiteRoad

    if not folder.is_dir():
        if explicit:
            raise EnpsInputError(f"--corpus {folder}: not a folder")
        return []
    found = []
    for path in sorted(folder.glob("*.json")):
        parsed = parse_corpus_name(path.stem)
        if parsed is None:
            raise EnpsInputError(
                f"{path}: not a corpus file name (<test>--<model>--s<seed>--<hash>.json)"
            )
        if parsed[1] == model.stem:
            found.append(SuiteRoad(read_road(path), parsed[2] or 0, str(path)))
    return found


def run(args: argparse.Namespace) -> int:
    from pytest_enps.search import make_executor
    from pytest_enps.tune import TuneConfig, parse_parameter, tune

    if not args.out:
        raise EnpsInputError("--out: an empty path (give the run's folder)")
    config = TuneConfig(
        objectives=tuple(args.objectives),
        budget=args.budget,
        population=args.population,
        seed=args.seed,
        rounds=args.rounds,
        search_budget=args.search_budget,
        train_random=args.train_random,
        held_out=args.held_out,
        sigma=args.sigma,
        oob_tolerance=args.oob_tolerance,
        grid=args.grid,
    )
    parameters = [parse_parameter(text) for text in args.params] if args.params else None
    corpus = corpus_roads(Path(args.corpus or "enps-corpus"), Path(args.model), bool(args.corpus))
    backend = backend_of(args)

    def start_executor() -> Any:  # started once every input is checked, not before
        return make_executor(backend, args.workers, args.scheduler)

    try:
        result = tune(
            args.model,
            Path(args.out),
            config=config,
            parameters=parameters,
            binding=args.binding,
            weights=args.weights,
            corpus=corpus,
            campaigns=args.campaign,
            executor=start_executor,
            resume=args.resume,
            on_generation=_progress if sys.stderr.isatty() else None,
        )
    except (KeyboardInterrupt, SystemError) as error:
        if not is_interrupt(error):
            raise
        print(
            f"enps: interrupted; run the same command with --resume to continue from "
            f"{Path(args.out) / 'checkpoint.json'}",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    held = result.summary["held_out"]
    before, after = held["original"], held["tuned"]
    timing = result.summary["timing"]
    print(
        f"{result.summary['algorithm']} on {Path(args.model).name}: held-out "
        f"{before['passed']}/{held['roads']} → {after['passed']}/{held['roads']} passed, "
        f"mean time {before['time']:.1f} → {after['time']:.1f} s, "
        f"{len(result.summary['rounds'])} round(s), {timing['wall_seconds']:.0f} s "
        f"({timing['cpu_seconds']:.0f} s CPU) → {result.weights}"
    )
    return 0


def _progress(update: dict[str, Any]) -> None:
    best = update["best"]
    print(
        f"\rround {update['round']}: {update['evaluations']}/{update['total']} candidates, "
        f"best passes {best['passed']}/{best['roads']} (badness {best['badness']:.3f})",
        end="" if update["evaluations"] < update["total"] else "\n",
        file=sys.stderr,
    )
