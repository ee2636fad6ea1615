"""Plain decimal numbers in the user's text files: ``12``, ``-0.5``, ``3.``, ``.25``, ``1e-05``.

Python's ``float()`` and ``int()`` also read ``1_0`` (as 10), Arabic-Indic or full-width
digits, surrounding spaces, ``nan`` and ``infinity``.  In a weights or point file each of those
is a typo or a copy-paste accident more likely than a number, and the authors' tools (C,
Webots, PeP's Python 2 branch) read none of them the same way, so only ASCII decimal notation
is accepted here, every value finite.
"""

from __future__ import annotations

import math
import re

__all__ = ["PLAIN_DECIMAL", "plain_float"]

#: An optional sign, ASCII digits with an optional decimal point, an optional exponent: the
#: notation ``repr(float)`` writes (so every file we write reads back).
PLAIN_DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)


def plain_float(text: str) -> float:
    """``text`` as a finite float, or :class:`ValueError` with a short reason."""
    if PLAIN_DECIMAL.fullmatch(text) is None:
        raise ValueError("not a plain decimal number")
    value = float(text)
    if not math.isfinite(value):
        raise ValueError("beyond the float range")
    return value
