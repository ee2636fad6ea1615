"""``enps report RUN_DIR... [--out DIR]``: the HTML report of ``enps search`` output folders."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from pytest_enps.cli._options import input_file, output_folder
from pytest_enps.errors import EnpsError, EnpsInputError

__all__ = ["register"]


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "report",
        help="write the HTML report of `enps search` output folders",
        description="Write DIR/index.html for one or several `enps search --out` folders (e.g. "
        "an NSGA-II and a random campaign of one model: their plots are compared).",
    )
    parser.add_argument(
        "runs", nargs="+", type=Path, metavar="RUN_DIR", help="an `enps search --out` folder"
    )
    parser.add_argument(
        "--out",
        type=output_folder,
        default=Path("reports"),
        metavar="DIR",
        help="report folder (default: reports)",
    )
    parser.add_argument(
        "--model",
        action="append",
        default=[],
        type=input_file,
        metavar="MODEL.pep",
        help="the campaigns' model, to drive their minimal counterexamples again and plot the "
        "runs (repeat for several models; default: the runs are not driven again)",
    )
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from pytest_enps.report import write_search_report
    from pytest_enps.report.files import check_folder, os_error_line

    check_folder(args.out)  # before any work: a file there would lose the report at the end
    models = {model.name: model for model in args.model}
    try:  # the campaigns and models are checked before anything is written
        index = write_search_report(args.out, args.runs, models=models)
    except EnpsError:
        raise
    except OSError as error:
        raise EnpsInputError(os_error_line(error, args.out)) from None
    print(f"wrote {index}")
    return 0
