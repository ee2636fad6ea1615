"""Walking the ``enps`` parser: every subcommand and option, and bad values for each.

Shared by ``tests/cli/test_options.py`` (help text, one bad value per kind) and
``tests/adversarial/test_options_mutated.py`` (many mutated values).  Nothing here knows the
subcommands by name: a new subcommand is walked as soon as it is registered.
"""

from __future__ import annotations

import argparse
import os
import signal
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from types import FrameType

import pytest

from pytest_enps.cli import build_parser, main
from pytest_enps.cli._options import ArgumentType
from pytest_enps.values import Real, Whole

__all__ = [
    "Invocation",
    "Option",
    "bad_files",
    "deadline",
    "invoke",
    "number_mutations",
    "options",
    "subcommands",
]


@dataclass(frozen=True)
class Option:
    """One argument of one subcommand: ``command`` (``["road", "plot"]``), its action."""

    command: tuple[str, ...]
    action: argparse.Action

    @property
    def flag(self) -> str | None:
        """The option's longest spelling, None for a positional."""
        strings = self.action.option_strings
        return max(strings, key=len) if strings else None

    @property
    def kind(self) -> str | None:
        kind = getattr(self.action.type, "kind", None)
        return kind if isinstance(kind, str) else None

    @property
    def spec(self) -> Whole | Real | None:
        return self.action.type.spec if isinstance(self.action.type, ArgumentType) else None

    def argv(self, value: str) -> list[str]:
        """The command line giving ``value`` to this argument (``--opt=value`` so a value
        that starts with ``-`` stays a value)."""
        if self.flag is None:
            return [*self.command, "--", value]
        return [*self.command, f"{self.flag}={value}"]

    def __str__(self) -> str:
        name = self.flag or self.action.metavar or self.action.dest
        return f"enps {' '.join(self.command)} {name}"


def subcommands(
    parser: argparse.ArgumentParser | None = None, prefix: tuple[str, ...] = ()
) -> Iterator[tuple[tuple[str, ...], argparse.ArgumentParser]]:
    """Every leaf subcommand (``("road", "plot")``) with its parser."""
    parser = parser or build_parser()
    groups = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not groups:
        yield prefix, parser
    for group in groups:
        for name, child in group.choices.items():
            yield from subcommands(child, (*prefix, name))


def options() -> list[Option]:
    """Every argument of every subcommand, help and version excepted."""
    found = []
    for command, parser in subcommands():
        for action in parser._actions:
            if isinstance(action, argparse._HelpAction | argparse._VersionAction):
                continue
            found.append(Option(command, action))
    return found


def number_mutations(spec: Whole | Real) -> list[str]:
    """Values a careless hand or a paste produces from a good number, each one refused:
    separators, blanks, other scripts' digits, Python syntax, out of range, not finite."""
    good = str(spec.minimum if isinstance(spec, Whole) else spec.maximum / 2)
    digit = good[0]
    mutated = [
        f"{good[0]}_{good}",  # 1_0: int() takes it
        f" {good}",
        f"{good} ",
        f"{good}\n",
        good.replace(digit, chr(0x0660 + int(digit))),  # Arabic-Indic digits
        good.replace(digit, chr(0xFF10 + int(digit))),  # full-width digits
        good.replace(digit, chr(0x0966 + int(digit))),  # Devanagari digits
        f"0x{good}",
        "10**21",
        str(int(spec.maximum) * 10 + 1),
        "9" * 400,  # far past any range, and past the float range
        "1" + "0" * 5000,  # past int()'s 4,300-digit limit
        "nan",
        "inf",
        "-inf",
        "1e999",
        "",
        "x",
        f"{good},0",  # a decimal comma
        f"1 {good}",  # a thousands blank
        f"\u2212{good}",  # a typographic minus
        f"\t{good}",
        "0b1",
        "1__0",
        f"{good}{good}".replace(digit, chr(0x0660 + int(digit))),
        "٣",
        str(spec.minimum - 1) if isinstance(spec, Whole) else f"{spec.minimum - 1:g}",
    ]
    if isinstance(spec, Whole):
        mutated += [f"{good}.0", f"{good}e0", f"{spec.maximum + 1}"]
    elif spec.open_maximum:
        mutated.append(f"{spec.maximum:g}")  # the open end itself
    else:
        mutated.append(f"{spec.maximum * 1.5:g}")
    return mutated


def bad_files(tmp: Path, kind: str) -> dict[str, str]:
    """Paths an input or output option must refuse, made in ``tmp``, by what they are."""
    fifo, folder, plain = tmp / "pipe.pep", tmp / "folder", tmp / "plain.txt"
    if not fifo.exists():
        os.mkfifo(fifo)
    folder.mkdir(exist_ok=True)
    plain.write_text("x\n")
    long_name = str(tmp / ("n" * 300))
    if kind == "input_file":
        return {"fifo": str(fifo), "device": "/dev/zero", "folder": str(folder), "missing":
                str(tmp / "absent.pep"), "empty path": "", "long name": long_name,
                "nul": "a\0b"}  # fmt: skip
    if kind == "output_file":
        return {"folder": str(folder), "under a file": str(plain / "x.json"), "empty path": "",
                "long name": long_name}  # fmt: skip
    return {"a file": str(plain), "under a file": str(plain / "sub"), "empty path": "",
            "long name": long_name}  # fmt: skip


@dataclass(frozen=True)
class Invocation:
    status: int
    out: str
    err: str


class HangError(Exception):
    """A case that ran past its deadline."""


@contextmanager
def deadline(seconds: float) -> Iterator[None]:
    """Raise :class:`HangError` in the main thread after ``seconds`` (a blocked ``open`` of a
    FIFO is interrupted too): a case that would hang fails instead."""

    def expire(signum: int, frame: FrameType | None) -> None:
        raise HangError(f"still running after {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def invoke(argv: list[str], capsys: pytest.CaptureFixture[str], seconds: float = 10) -> Invocation:
    """``enps argv`` in this process, under a deadline; its status and output."""
    capsys.readouterr()
    with deadline(seconds):
        status = main(argv)
    captured = capsys.readouterr()
    return Invocation(status, captured.out, captured.err)
