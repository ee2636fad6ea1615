"""Option values as the user types them: numbers and dask addresses, read one way for the
``enps`` command and the pytest plugin alike.

Only plain decimal numbers are accepted: ASCII digits, an optional sign, for real numbers a
decimal point and an exponent.  Python's own ``int()``/``float()`` would also take ``1_0``
(ten), Unicode digits (``٣``), surrounding blanks (``" 5"``), ``nan`` and ``inf``: each is a
typo or a paste accident far more often than it is meant, so each is refused.  Every number
has a stated range (:class:`Whole`, :class:`Real`), shown in the options' help, so that
``--enps-workers 10**21`` or a budget of ``10**30`` is refused at once, not after it has
started a campaign that never ends.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from pytest_enps.errors import EnpsInputError
from pytest_enps.numbers import PLAIN_DECIMAL

__all__ = [
    "EVALUATIONS",
    "FRACTION",
    "MAX_SEED",
    "RATE",
    "SEED",
    "WORKERS",
    "Real",
    "Whole",
    "check_scheduler_address",
    "shown",
]

_WHOLE = re.compile(r"[+-]?[0-9]+")
# far longer than any number in range; checked before the pattern, so a megabyte of digits
# costs nothing (and never reaches int()'s 4,300-digit limit)
_MAX_NUMBER_CHARS = 40

#: Simulator and search seeds: 32 bits, the range of the seeds campaigns derive per test.
MAX_SEED = 2**32 - 1


def shown(text: str, limit: int = 40) -> str:
    """``text`` quoted for a one-line message, cut to ``limit`` characters."""
    return repr(text if len(text) <= limit else text[:limit] + "…")


@dataclass(frozen=True)
class Whole:
    """A whole number from ``minimum`` to ``maximum`` (both included)."""

    minimum: int
    maximum: int

    def describe(self) -> str:
        return f"a whole number from {self.minimum} to {self.maximum}"

    def range_text(self) -> str:
        """The range as the help shows it: ``0-4294967295``."""
        return f"{self.minimum}-{self.maximum}"

    def parse(self, text: str) -> int:
        """The number ``text`` spells, or an :class:`EnpsInputError` saying what is expected."""
        if len(text) <= _MAX_NUMBER_CHARS and _WHOLE.fullmatch(text):
            value = int(text)
            if self.minimum <= value <= self.maximum:
                return value
        raise EnpsInputError(f"expected {self.describe()}, got {shown(text)}")


@dataclass(frozen=True)
class Real:
    """A finite decimal number from ``minimum`` to ``maximum``; ``open_maximum`` leaves the
    maximum itself out (a tolerance of 1 would let the whole robot leave the road)."""

    minimum: float
    maximum: float
    open_maximum: bool = False

    def describe(self) -> str:
        closing = ")" if self.open_maximum else "]"
        return f"a decimal number in [{self.minimum:g}, {self.maximum:g}{closing}"

    def range_text(self) -> str:
        return f"[{self.minimum:g}, {self.maximum:g}{')' if self.open_maximum else ']'}"

    def parse(self, text: str) -> float:
        if len(text) <= _MAX_NUMBER_CHARS and PLAIN_DECIMAL.fullmatch(text):
            value = float(text)
            above = value >= self.maximum if self.open_maximum else value > self.maximum
            if math.isfinite(value) and value >= self.minimum and not above:
                return value
        raise EnpsInputError(f"expected {self.describe()}, got {shown(text)}")


SEED = Whole(0, MAX_SEED)
#: More worker processes than any machine or dask cluster this runs on is a typo.
WORKERS = Whole(1, 1024)
#: Closed-loop evaluations of one search: the paper's campaign is 7,500; ten million take
#: weeks of CPU, so anything above is a typo, not a plan.
EVALUATIONS = Whole(1, 10_000_000)
#: The share of the robot allowed off the road.
FRACTION = Real(0.0, 1.0, open_maximum=True)
#: Probabilities (mutation, crossover).
RATE = Real(0.0, 1.0)

_SCHEDULER = re.compile(
    r"(?:(?P<protocol>[a-z]+)://)?"
    r"(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9](?:[A-Za-z0-9.-]{0,252}[A-Za-z0-9])?)"
    r":(?P<port>[0-9]{1,5})"
)
_PROTOCOLS = ("tcp", "tls", "ws", "wss", "ucx")


def check_scheduler_address(text: str) -> str:
    """``text`` when it has the form of a dask scheduler address (``[tcp://]host:port``; tls,
    ws, wss and ucx too), else a one-line :class:`EnpsInputError`.  Only the form is checked:
    whether a scheduler answers there is known when the first search connects."""
    match = _SCHEDULER.fullmatch(text)
    protocol = match and (match["protocol"] or "tcp")
    if match is None or protocol not in _PROTOCOLS or not 1 <= int(match["port"]) <= 65535:
        raise EnpsInputError(
            f"expected a dask scheduler address such as tcp://host:8786 (protocols "
            f"{', '.join(_PROTOCOLS)}; a port from 1 to 65535), got {shown(text)}"
        )
    return text
