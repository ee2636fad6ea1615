"""``enps experiment``: the paper's experiment — search, pick diverse roads, drive every model on
each, and write the report with the Figure-1-style grid and a pass-rate table per model."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path
from typing import Any

from pytest_enps.cli._backend import add_backend_options, backend_of
from pytest_enps.cli._options import (
    add_oob_tolerance,
    input_file,
    number,
    number_help,
    output_folder,
)
from pytest_enps.cli.search import GENERATIONS, POPULATION
from pytest_enps.errors import EnpsError, EnpsInputError
from pytest_enps.values import SEED, Whole

__all__ = ["register"]

#: Roads an experiment drives every model on: each is a page of the report.
PICKS = Whole(1, 1_000)


def register(subparsers: Any) -> None:
    from pytest_enps.search.experiment import PRESETS

    presets = ", ".join(f"{name} {pop}×{gens}" for name, (pop, gens) in PRESETS.items())
    parser = subparsers.add_parser(
        "experiment", help="reproduce the paper's experiment as a report (search, pick, drive)"
    )
    parser.add_argument(
        "--models",
        nargs="+",
        required=True,
        metavar="MODEL.pep",
        type=input_file,
        help="the controllers to compare",
    )
    parser.add_argument(
        "--out", required=True, metavar="DIR", type=output_folder, help="report folder"
    )
    parser.add_argument(
        "--seed",
        type=number(SEED),
        default=0,
        metavar="N",
        help=number_help("seed of the searches and the drives", SEED),
    )
    parser.add_argument(
        "--preset",
        default="quick",
        help=f"search size, population × generations ({presets})",
    )
    parser.add_argument(
        "--population",
        type=number(POPULATION),
        default=None,
        metavar="P",
        help=number_help("a multiple of 4", POPULATION) + " (default: the preset's)",
    )
    parser.add_argument(
        "--generations",
        type=number(GENERATIONS),
        default=None,
        metavar="G",
        help=number_help("generations", GENERATIONS) + " (default: the preset's)",
    )
    parser.add_argument(
        "--roads",
        type=number(PICKS),
        default=12,
        metavar="N",
        help=number_help("diverse roads to pick (plus a straight one)", PICKS),
    )
    add_oob_tolerance(parser)
    add_backend_options(parser)
    parser.set_defaults(handler=run)


def model_labels(paths: list[str]) -> dict[str, Path]:
    """``models/m1.pep`` → ``m1``; two models with one file name would share a label."""
    labels: dict[str, Path] = {}
    for raw in paths:
        path = Path(raw)
        if path.stem in labels:
            raise EnpsInputError(
                f"two models are both called {path.stem!r}: {labels[path.stem]}, {path}"
            )
        labels[path.stem] = path
    return labels


def _command(args: argparse.Namespace) -> str:
    """The command that reproduces this report (defaults spelt out)."""
    words = ["enps", "experiment", "--models", *map(str, args.models), "--out", str(args.out)]
    words += ["--seed", str(args.seed), "--preset", args.preset, "--roads", str(args.roads)]
    for name in ("population", "generations"):
        if getattr(args, name) is not None:
            words += [f"--{name}", str(getattr(args, name))]
    if args.oob_tolerance:
        words += ["--oob-tolerance", str(args.oob_tolerance)]
    return shlex.join(words)


def run(args: argparse.Namespace) -> int:
    from pytest_enps.search.experiment import ExperimentConfig

    config = ExperimentConfig(
        models=model_labels(args.models),
        out=Path(args.out),
        seed=args.seed,
        preset=args.preset,
        population=args.population,
        generations=args.generations,
        roads=args.roads,
        backend=backend_of(args),
        workers=args.workers,
        scheduler=args.scheduler,
        oob_tolerance=args.oob_tolerance,
    )
    try:
        return _run(args, config)
    except EnpsError:
        raise
    except OSError as error:  # a folder that went away or filled up while the work ran
        from pytest_enps.report.files import os_error_line

        raise EnpsInputError(os_error_line(error, config.out)) from None


def _run(args: argparse.Namespace, config: Any) -> int:
    from pytest_enps.report import write_experiment_report
    from pytest_enps.search.experiment import CURVED_TURNING_DEG, run_experiment, write_summary

    result = run_experiment(config, log=lambda line: print(line, file=sys.stderr))
    write_summary(result, config.out)
    rates = result.meta["pass_rates"]
    meta = {k: v for k, v in result.meta.items() if k != "pass_rates"}  # the page has its table
    meta["duration"] = result.timing["elapsed_seconds"]  # on the generated line
    meta[f"curved roads passed (≥ {CURVED_TURNING_DEG:g}° turning)"] = ", ".join(
        f"{label} {row['curved_passed']}/{row['curved_roads']}" for label, row in rates.items()
    )
    meta["straight control"] = ", ".join(
        f"{label} {row['control']}" for label, row in rates.items()
    )
    meta["command"] = _command(args)
    index = write_experiment_report(
        config.out,
        roads=[(pick.label, pick.road) for pick in result.picks],
        runs=result.runs,
        models=dict(config.models),
        meta=meta,
        searches=result.searches,
        oob_tolerance=config.oob_tolerance,
    )
    for label, row in rates.items():
        print(
            f"{label}: passed {row['passed']}/{row['roads']} roads, "
            f"{row['curved_passed']}/{row['curved_roads']} curved (≥ {CURVED_TURNING_DEG:g}° "
            f"total turning), straight {row['control']}"
        )
    print(f"report → {index}")
    return 0
