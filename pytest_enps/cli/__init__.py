"""The ``enps`` command.  Thin: each subcommand parses arguments and calls one package.

Subcommands live in their own modules (``pytest_enps/cli/<name>.py``), each exposing
``register(subparsers)``; every such module in this package is registered, in name order.
Every error the package raises on purpose becomes one line on stderr and exit status 2; Ctrl-C
becomes one line (``enps: interrupted``; ``enps search`` says how to resume) and status 130.
"""

from __future__ import annotations

import argparse
import functools
import importlib
import pkgutil
import sys
from collections.abc import Sequence

from pytest_enps import __version__
from pytest_enps.cli._options import EXIT_BAD_INPUT, HelpFormatter, Parser, print_error
from pytest_enps.errors import EnpsError, EnpsRuntimeError, is_interrupt
from pytest_enps.files import os_error_line

__all__ = ["EXIT_BAD_INPUT", "EXIT_INTERRUPTED", "EXIT_RUNTIME_ERROR", "build_parser", "main"]

EXIT_RUNTIME_ERROR = 1  # the model itself failed while running
EXIT_INTERRUPTED = 130  # 128 + SIGINT, what a shell reports for a job stopped by Ctrl-C


DESCRIPTION = "Test E-puck lane-keeping controllers written as ENPS models (.pep files)."
EXAMPLES = """\
examples:
  enps drive models/m1.pep --road road.json        one episode, judged: PASS or FAIL
  enps search models/m1.pep --out runs/m1          hunt failing roads (NSGA-II)
  enps report runs/m1 --out reports/m1             the HTML report of a search
  enps experiment --models models/m1.pep models/m2.pep --out reports/paper
  enps envelope models/m2.pep --x radius --y angle --out reports/env   where it breaks

'enps COMMAND --help' describes a command and its options."""


class _OneLineEach(argparse.RawDescriptionHelpFormatter, HelpFormatter):
    """Each command and its summary on one line, at 100 columns whatever the terminal."""

    def __init__(self, prog: str) -> None:
        super().__init__(prog, max_help_position=30, width=100)

    def add_argument(self, action: argparse.Action) -> None:
        super().add_argument(action)
        # argparse measures the command names one indent short of where it prints them,
        # so the longest (experiment) would get its summary on a line of its own
        self._action_max_length += self._indent_increment


def _commands() -> list[str]:
    return sorted(i.name for i in pkgutil.iter_modules(__path__) if not i.name.startswith("_"))


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The whole parser, or with ``only`` that one command's (same options and messages):
    a command's module imports what its options need, and ``enps run`` need not pay for
    ``enps search``'s imports at every start."""
    parser = Parser(prog="enps", description=DESCRIPTION, epilog=EXAMPLES,
                    formatter_class=_OneLineEach)  # fmt: skip
    parser.add_argument("--version", action="version", version=f"pytest-enps {__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=Parser,
                                       metavar="COMMAND", title="commands")  # fmt: skip
    for name in [only] if only is not None else _commands():
        importlib.import_module(f"{__name__}.{name}").register(subparsers)
    return parser


@functools.cache
def _parser(command: str | None = None) -> argparse.ArgumentParser:
    # built once per process: parsing keeps no state in the parser, and a test calling
    # main() hundreds of times would otherwise spend most of its time building it
    return build_parser(command if command in _commands() else None)


def _pep_style(argv: list[str]) -> list[str]:
    """``enps MODEL.pep -n 5`` (PeP's own calling convention) means ``enps run MODEL.pep -n 5``."""
    if argv and argv[0].endswith(".pep"):
        return ["run", *argv]
    return argv


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``enps`` with ``argv``; every expected failure becomes one line here.

    Bad input (an option, a file: :class:`~pytest_enps.errors.EnpsError`) is ``enps: FILE:
    message`` and exit status 2; a model failing while it runs is status 1; a file the system
    refuses (a full disk, permissions) is one line naming it, status 2.
    """
    args_list = _pep_style(list(sys.argv[1:] if argv is None else argv))
    if not args_list:  # bare `enps`: what it can do, not a usage error
        _parser().print_help()
        return 0
    try:
        try:
            args = _parser(args_list[0]).parse_args(args_list)
        except SystemExit as stop:  # a usage error (printed) or --help: its status, returned
            return stop.code if isinstance(stop.code, int) else EXIT_BAD_INPUT
        status: int = args.handler(args)
    except EnpsRuntimeError as error:
        print_error(error.one_line)
        return EXIT_RUNTIME_ERROR
    except EnpsError as error:
        print_error(getattr(error, "one_line", str(error)))
        return EXIT_BAD_INPUT
    except BrokenPipeError:  # `enps run ... | head` is fine
        return 0
    except OSError as error:  # a file the system refused, read or written outside files.py
        print_error(os_error_line(error, "enps"))
        return EXIT_BAD_INPUT
    except (KeyboardInterrupt, SystemError) as error:  # Ctrl-C, perhaps wrapped by numba:
        if not is_interrupt(error):  # the handlers' `finally` blocks have closed executors
            raise
        print("enps: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    return status


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
