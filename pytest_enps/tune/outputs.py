"""The files a tuning run leaves in ``--out DIR``: ``Weights.txt`` (the authors' format),
``front.json`` and ``front.csv``, ``tune.json`` (the rounds and the held-out figures) and
``checkpoint.json``, each written atomically.  The checkpoint is JSON data: loading it runs
no code."""

from __future__ import annotations

import csv
import io
import json
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsInputError
from pytest_enps.files import atomic_write, read_input_text
from pytest_enps.jsonfiles import write_json

__all__ = [
    "CHECKPOINT",
    "FRONT_CSV",
    "FRONT_JSON",
    "HELD_OUT_FAILURES",
    "MAX_LISTED",
    "SUMMARY",
    "WEIGHTS",
    "check_out",
    "load_checkpoint",
    "number_text",
    "save_checkpoint",
    "weights_text",
    "write_front",
    "write_json",
]

WEIGHTS = "Weights.txt"
FRONT_JSON = "front.json"
FRONT_CSV = "front.csv"
SUMMARY = "tune.json"
CHECKPOINT = "checkpoint.json"
#: The held-out roads the tuned constants fail (the first :data:`MAX_LISTED`), as road files.
HELD_OUT_FAILURES = "held-out-failures"
MAX_LISTED = 20
_OWN = (WEIGHTS, FRONT_JSON, FRONT_CSV, SUMMARY, CHECKPOINT, HELD_OUT_FAILURES)


def number_text(value: float) -> str:
    """``6`` for an integral value (as the authors write them), else the shortest repr that
    reads back to the same float."""
    return str(int(value)) if value.is_integer() and abs(value) < 1e15 else repr(value)


def weights_text(inputs: Sequence[str], constants: Mapping[str, float]) -> str:
    """The authors' ``Weights.txt``: a line naming the inputs, one naming each family of
    constants (``weightLeft1, …, weightLeft6``), then ``name = value`` per constant.  Only the
    ``=`` lines carry values (:func:`~pytest_enps.sim.bindings.read_weights` skips the others)."""
    families: dict[str, list[str]] = {}
    for name in constants:
        families.setdefault(re.sub(r"\d+$", "", name), []).append(name)
    lines = [", ".join(inputs)] if inputs else []
    lines += [", ".join(names) for names in families.values() if len(names) > 1]
    lines += [f"{name} = {number_text(float(value))}" for name, value in constants.items()]
    return "\n".join(lines) + "\n"


def write_front(out: Path, rows: Sequence[Mapping[str, Any]], names: Sequence[str]) -> None:
    """``front.json`` (the rows as they are) and ``front.csv`` (one column per figure and per
    parameter)."""
    write_json(out / FRONT_JSON, list(rows))
    figures = ["recommended", "pass_rate", "badness", "time", "clearance"]
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["candidate", *figures, *names])
    for row in rows:
        train = row["train"]
        writer.writerow([
            row["candidate"], int(row["recommended"]),
            *(number_text(float(train[f])) for f in figures[1:]),
            *(number_text(float(row["constants"][n])) for n in names),
        ])  # fmt: skip
    atomic_write(out / FRONT_CSV, buffer.getvalue())


def save_checkpoint(out: Path, state: Mapping[str, Any]) -> None:
    write_json(out / CHECKPOINT, dict(state))


def load_checkpoint(out: Path) -> dict[str, Any] | None:
    """The saved state (``None`` without one); a damaged file is a one-line error."""
    path = out / CHECKPOINT
    if not path.is_file():
        return None
    try:
        state = json.loads(read_input_text(path), parse_constant=_no_constant)
    except json.JSONDecodeError as error:
        raise EnpsInputError(f"{path}: not a readable checkpoint ({error})") from None
    if not isinstance(state, dict) or state.get("kind") != "enps-tune":
        raise EnpsInputError(f"{path}: not an enps tune checkpoint")
    return state


def _no_constant(name: str) -> float:
    # a JSONDecodeError, so it is reported as the file's (one line, with its position)
    raise json.JSONDecodeError(f"{name} is not a number JSON allows", name, 0)


def check_out(out: Path, resume: bool) -> None:
    """Refuse (before any work) a file, or a folder of another run unless resuming it."""
    if out.exists() and not out.is_dir():
        raise EnpsInputError(f"{out}: not a folder")
    found = [name for name in _OWN if (out / name).exists()] if out.is_dir() else []
    if found and not resume:
        raise EnpsInputError(
            f"{out}: holds another tuning run ({', '.join(found)}); "
            "resume it (--resume) or choose an empty folder"
        )
    if resume and found and not (out / CHECKPOINT).is_file():
        raise EnpsInputError(f"{out}: holds a tuning run but no {CHECKPOINT} to resume from")
