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


DESCRIPTION = "Test E-puck lane-keeping controllers written as ENPS models (.pep files)."
EXAMPLES = """\
examples:
  enps drive models/m1.pep --road road.json        one episode, judged: PASS or FAIL
  enps search models/m1.pep --out runs/m1          hunt failing roads (NSGA-II)
  enps report runs/m1 --out reports/m1             the HTML report of a search
  enps experiment --models models/m1.pep models/m2.pep --out reports/paper

'enps COMMAND --help' describes a command and its options."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        # A command group given without its command (`enps road`): its help, not argparse's
        # "arguments are required: road_command", which names an internal variable.
        for action in self._actions:
            if not isinstance(action, argparse._SubParsersAction) or action.dest not in message:
                continue
            if "required" in message:
                self.print_help(sys.stderr)
                choices = ", ".join(action.choices or ())
                self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: choose a command ({choices})\n")
            message = message.replace(action.dest, "COMMAND")  # an unknown command
        # argparse's own exit status for usage errors is 2 as well; keep its one-line style.
        self.exit(EXIT_BAD_INPUT, f"enps: error: {message}\n")

    def format_help(self) -> str:
        # Help texts come partly from docstrings: their reST literals (``x``) read as x.
        return super().format_help().replace("``", "")


class _OneLineEach(argparse.RawDescriptionHelpFormatter):
    """Each command and its summary on one line, at 100 columns whatever the terminal."""

    def __init__(self, prog: str) -> None:
        super().__init__(prog, max_help_position=30, width=100)

    def add_argument(self, action: argparse.Action) -> None:
        super().add_argument(action)
        # argparse measures the command names one indent short of where it prints them,
        # so the longest (experiment) would get its summary on a line of its own
        self._action_max_length += self._indent_increment


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="enps", description=DESCRIPTION, epilog=EXAMPLES,
                     formatter_class=_OneLineEach)  # fmt: skip
    parser.add_argument("--version", action="version", version=f"pytest-enps {__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=_Parser,
                                       metavar="COMMAND", title="commands")  # fmt: skip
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
    parser = build_parser()
    if not args_list:  # bare `enps`: what it can do, not a usage error
        parser.print_help()
        return 0
    args = parser.parse_args(args_list)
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
