"""Where campaigns run: the ``--backend``/``--workers``/``--scheduler`` options shared by
``enps search`` and ``enps experiment``."""

from __future__ import annotations

import argparse
from typing import Any

from pytest_enps.cli._options import number, number_help, scheduler_address
from pytest_enps.errors import EnpsInputError
from pytest_enps.values import WORKERS

__all__ = ["add_backend_options", "backend_of"]


def add_backend_options(parser: Any) -> None:
    parser.add_argument(
        "--backend",
        choices=("serial", "process", "dask"),
        default=None,
        help="where the runs go: this process, a process pool, dask (default: dask with "
        "--scheduler or --workers alone, else a process pool)",
    )
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=number(WORKERS),
        default=None,
        metavar="N",
        help=number_help("worker processes (default: one per core)", WORKERS),
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDR",
        type=scheduler_address,
        help="dask scheduler, e.g. tcp://host:8786 (default: none, a local pool)",
    )


def backend_of(args: argparse.Namespace) -> str:
    """``--scheduler`` means dask; ``--workers N`` alone a dask LocalCluster; default a pool.

    Options that contradict each other are refused rather than one silently winning (a
    ``--backend serial --workers 8`` run would otherwise take 8 times longer than asked).
    """
    if args.scheduler is not None:
        if args.backend not in (None, "dask"):
            raise EnpsInputError(
                f"--scheduler runs the campaign on dask; it contradicts --backend {args.backend}"
            )
        return "dask"
    if args.backend == "serial" and args.workers is not None:
        raise EnpsInputError(
            "--backend serial runs in this process; --workers does not apply to it"
        )
    if args.backend:
        return str(args.backend)
    return "dask" if args.workers is not None else "process"
