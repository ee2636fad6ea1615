"""Where campaigns run: the ``--backend``/``--workers``/``--scheduler`` options shared by
``enps search`` and ``enps experiment``."""

from __future__ import annotations

import argparse
from typing import Any

__all__ = ["add_backend_options", "backend_of"]


def add_backend_options(parser: Any) -> None:
    parser.add_argument("--backend", choices=("serial", "process", "dask"), default=None)
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, metavar="N")
    where.add_argument("--scheduler", metavar="ADDR", help="dask scheduler, e.g. tcp://host:8786")


def backend_of(args: argparse.Namespace) -> str:
    """``--scheduler`` means dask; ``--workers N`` alone a dask LocalCluster; default a pool."""
    if args.scheduler:
        return "dask"
    if args.backend:
        return str(args.backend)
    return "dask" if args.workers else "process"
