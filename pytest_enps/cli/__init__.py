"""The ``enps`` command.  Thin: each subcommand parses arguments and calls one package.

Subcommands live in their own modules (``pytest_enps/cli/<name>.py``), each exposing
``register(subparsers)``; every such module in this package is registered, in name order.
Every error the package raises on purpose becomes one line on stderr and exit status 2; Ctrl-C
becomes one line (``enps: interrupted``; ``enps search`` says how to resume) and status 130.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Sequence

from pytest_enps import __version__
from pytest_enps.errors import EnpsError, EnpsInputError, EnpsRuntimeError

__all__ = ["main"]

EXIT_BAD_INPUT = 2
EXIT_RUNTIME_ERROR = 1  # the model itself failed while running
EXIT_INTERRUPTED = 130  # 128 + SIGINT, what a shell reports for a job stopped by Ctrl-C


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        # argparse's own exit status for usage errors is 2 as well; keep its one-line style.
        self.exit(EXIT_BAD_INPUT, f"enps: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="enps", description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--version", action="version", version=f"pytest-enps {__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda info: info.name):
        if not info.name.startswith("_"):
            importlib.import_module(f"{__name__}.{info.name}").register(subparsers)
    return parser


def _pep_style(argv: list[str]) -> list[str]:
    """``enps MODEL.pep -n 5`` (PeP's own calling convention) means ``enps run MODEL.pep -n 5``."""
    if argv and argv[0].endswith(".pep"):
        return ["run", *argv]
    return argv


def main(argv: Sequence[str] | None = None) -> int:
    args_list = _pep_style(list(sys.argv[1:] if argv is None else argv))
    args = build_parser().parse_args(args_list)
    try:
        status: int = args.handler(args)
    except EnpsInputError as error:
        print(f"enps: {error.one_line}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except EnpsRuntimeError as error:
        print(f"enps: {error.one_line}", file=sys.stderr)
        return EXIT_RUNTIME_ERROR
    except EnpsError as error:
        print(f"enps: {error}".splitlines()[0], file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:  # `enps run ... | head` is fine
        return 0
    except KeyboardInterrupt:  # Ctrl-C: the handlers' `finally` blocks have closed executors
        print("enps: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    return status


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
