"""Trace files: one row per step, as the reference traces and PeP's own ``--csv`` write them.

``csv`` (default): header ``step,<variables>,<enzymes>``, row 0 the initial values, row k the
values after step k, floats written with ``repr`` (shortest round-trip form).
``pep``: PeP's layout byte for byte: a title line, ``", "`` separators, an empty column between
variables and enzymes, the initial state labelled 1 (so step 1 appears twice), values written
with ``str`` so PeP's ints stay ints.
"""

from __future__ import annotations

import csv
from collections.abc import Iterable, Sequence
from typing import Literal, TextIO

__all__ = ["Format", "TraceWriter", "read_trace"]

Format = Literal["csv", "pep"]
Number = int | float
_PEP_TITLE = "PeP csv output. Format = STEP_NR VARIABLE_COLUMNS EMPTY_COLUMN ENZYME_COLUMNS"


class TraceWriter:
    """Writes rows as they come, so a run that fails half-way keeps every completed step."""

    def __init__(
        self,
        out: TextIO,
        variables: Sequence[str],
        enzymes: Sequence[str],
        fmt: Format = "csv",
        *,
        instance_column: bool = False,
    ) -> None:
        self.out = out
        self.fmt = fmt
        self.n_vars = len(variables)
        self.instance_column = instance_column
        if fmt == "pep":
            out.write(_PEP_TITLE + "\n")
            out.write(self._pep_line("step", list(variables), list(enzymes)))
        else:
            lead = ["instance", "step"] if instance_column else ["step"]
            out.write(",".join([*lead, *variables, *enzymes]) + "\n")

    def _pep_line(self, step: str, variables: list[str], enzymes: list[str]) -> str:
        return ", ".join([step, *variables]) + ", ," + ", ".join(enzymes) + "\n"

    def row(self, step: int, values: Iterable[Number], instance: int | None = None) -> None:
        vals = list(values)
        if self.fmt == "pep":
            label = str(max(step, 1))  # PeP labels the initial state 1
            self.out.write(
                self._pep_line(
                    label,
                    [str(v) for v in vals[: self.n_vars]],
                    [str(v) for v in vals[self.n_vars :]],
                )
            )
            return
        lead = [str(instance), str(step)] if self.instance_column else [str(step)]
        self.out.write(",".join([*lead, *(repr(float(v)) for v in vals)]) + "\n")


def read_trace(path: str) -> tuple[list[str], list[list[float]]]:
    """Read a ``csv``-format trace: (column names without ``step``, rows of floats)."""
    with open(path, newline="") as handle:
        rows = list(csv.reader(handle))
    header, body = rows[0], rows[1:]
    return header[1:], [[float(x) for x in row[1:]] for row in body]
