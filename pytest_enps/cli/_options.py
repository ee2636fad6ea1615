"""How every ``enps`` option is parsed and described: the one place that turns a bad value
into a one-line usage error (exit status 2) before any work starts.

Subcommands declare their arguments with the types here: :func:`number` (plain decimal
numbers in a stated range, read by :mod:`pytest_enps.values` as the plugin reads its own),
:func:`input_file` (a regular, readable file of at most 64 MiB: a FIFO, a device or a folder
is refused without being opened), :func:`output_file` and :func:`output_folder` (a path that
can be created).  :class:`Parser` prints a usage error as one line and :class:`HelpFormatter`
ends every option's help with its default.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import sys
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any, NoReturn

from pytest_enps.errors import EnpsError
from pytest_enps.files import check_input_file, check_output_path
from pytest_enps.values import FRACTION, Real, Whole, check_scheduler_address

__all__ = [
    "EXIT_BAD_INPUT",
    "ArgumentType",
    "HelpFormatter",
    "Parser",
    "all_or_nothing",
    "input_file",
    "number",
    "number_help",
    "one_line",
    "output_file",
    "output_folder",
    "print_error",
    "scheduler_address",
]

EXIT_BAD_INPUT = 2
#: The longest message printed: a 10 MB option value must not become a 10 MB error line.
MAX_MESSAGE_CHARS = 300

# argparse says "argument --seed: <message>" (for a positional, its metavar): the option is
# kept, a positional's name dropped when the message names its file anyway
_ARGUMENT = re.compile(r"argument (\S+): (.*)", re.DOTALL)


def one_line(message: str) -> str:
    """``message``'s first line, cut to :data:`MAX_MESSAGE_CHARS` characters."""
    lines = message.strip().splitlines() or [""]
    line = lines[0]
    return line if len(line) <= MAX_MESSAGE_CHARS else line[: MAX_MESSAGE_CHARS - 1] + "…"


class Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (``enps: --seed: expected ...``),
    exit status 2, without the usage block argparse prints first; help ends with defaults."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        # A command group given without its command (`enps road`): its help, not argparse's
        # "arguments are required: road_command", which names an internal variable.
        for action in self._actions:
            if not isinstance(action, argparse._SubParsersAction):
                continue
            listed = "{" + ",".join(action.choices or ()) + "}"  # argparse's name without a dest
            if action.dest not in message and listed not in message:
                continue
            if "required" in message:
                self.print_help(sys.stderr)
                choices = ", ".join(action.choices or ())
                self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: choose a command ({choices})\n")
            message = message.replace(action.dest, "COMMAND").replace(listed, "COMMAND")
        match = _ARGUMENT.fullmatch(message)
        if match:
            name, rest = match.groups()
            message = rest if not name.startswith("-") else f"{name}: {rest}"
        self.exit(EXIT_BAD_INPUT, f"enps: {one_line(message)}\n")

    def format_help(self) -> str:
        # Help texts come partly from docstrings: their reST literals (``x``) read as x.
        return super().format_help().replace("``", "")


class HelpFormatter(argparse.HelpFormatter):
    """Each option's help ends with its default (``(default: 0)``, ``(default: off)`` for a
    flag) unless the text already says what it is or the option is required."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if "default" in text or action.default is argparse.SUPPRESS or not action.option_strings:
            return text
        if action.required:
            return f"{text} (required)"
        if action.nargs == 0:  # a flag: store_true and kin
            return f"{text} (default: off)"
        if action.default is None or action.default == []:
            return text  # the text must say what happens without it; a test checks
        return f"{text} (default: %(default)s)"


class ArgumentType:
    """A check as an argparse ``type``: its one-line error becomes argparse's message.

    ``kind`` (``number``, ``input_file``, ...) and ``spec`` (a number's range) say what the
    option takes, for the help and for the tests that walk every option with bad values."""

    def __init__(
        self, kind: str, check: Callable[[str], Any], spec: Whole | Real | None = None
    ) -> None:
        self.kind = self.__name__ = kind
        self.spec = spec
        self._check = check

    def __call__(self, text: str) -> Any:
        try:
            return self._check(text)
        except EnpsError as error:
            raise argparse.ArgumentTypeError(one_line(str(error))) from None


def number(spec: Whole | Real) -> ArgumentType:
    """The ``type`` of a numeric option: a plain decimal number within ``spec``'s range."""
    return ArgumentType("number", spec.parse, spec)


def number_help(text: str, spec: Whole | Real) -> str:
    """``text`` with the accepted range appended: ``random seed (0-4294967295)``."""
    return f"{text} ({spec.range_text()})"


def _output_folder(text: str) -> Path:
    return check_output_path(text, folder=True)


input_file = ArgumentType("input_file", check_input_file)
output_file = ArgumentType("output_file", check_output_path)
output_folder = ArgumentType("output_folder", _output_folder)
scheduler_address = ArgumentType("scheduler_address", check_scheduler_address)


def add_model_options(parser: Any, *, binding: bool = True) -> None:
    """The options every subcommand that drives a controller shares: ``MODEL.pep``,
    ``--binding`` (when it takes one) and ``--oob-tolerance``."""
    parser.add_argument("model", metavar="MODEL.pep", type=input_file, help="the controller")
    if binding:
        add_binding(parser)
    add_oob_tolerance(parser)


def add_binding(parser: Any) -> None:
    """``--binding B.toml``: the sensor and motor wiring (default: ``MODEL.toml`` beside the
    model, if present)."""
    parser.add_argument("--binding", metavar="B.toml", type=input_file,
                        help="TOML binding (default: MODEL.toml if present)")  # fmt: skip


def add_oob_tolerance(parser: Any) -> None:
    parser.add_argument(
        "--oob-tolerance", type=number(FRACTION), default=0.0, metavar="T",
        help=number_help("share of the robot allowed off the road", FRACTION),
    )  # fmt: skip


@contextmanager
def all_or_nothing(paths: Iterable[Path], folder: Path | None = None) -> Iterator[None]:
    """Outputs of one command: when the block fails (a full disk at the third of five files,
    Ctrl-C), the files of ``paths`` it created are removed again, and ``folder`` too when the
    block created it, so a failed command leaves no half set of files behind.  (Each file is
    written atomically already; a file that existed before is left as the block left it.)"""
    new = [path for path in paths if not os.path.lexists(path)]
    made_folder = folder is not None and not os.path.lexists(folder)
    try:
        yield
    except BaseException:
        for path in new:
            with suppress(OSError):
                path.unlink()
        if made_folder and folder is not None:
            shutil.rmtree(folder, ignore_errors=True)
        raise


def print_error(message: str) -> None:
    """``enps: message`` on stderr, as one line."""
    print(f"enps: {one_line(message)}", file=sys.stderr)
