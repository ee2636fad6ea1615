"""The files a campaign leaves in ``--out DIR`` (SBST names where SBST has one) and its
checkpoint.

``test.NNNN.json`` per evaluated test, ``generation_stats.csv`` (one row per generation, the
pipeline's columns after a ``generation`` column), ``summary.json`` and ``checkpoint.pkl``.
Every file is written to a temporary name and renamed, so a killed campaign never leaves a
half-written file behind for ``--resume`` to trip over.
"""

from __future__ import annotations

import csv
import io
import json
import pickle
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsInputError
from pytest_enps.files import atomic_write

__all__ = [
    "CHECKPOINT",
    "COUNTEREXAMPLES",
    "STATS",
    "STATS_COLUMNS",
    "SUMMARY",
    "campaign_files",
    "check_out_folder",
    "drop_tests_from",
    "load_checkpoint",
    "save_checkpoint",
    "test_path",
    "write_json",
    "write_stats",
]

CHECKPOINT = "checkpoint.pkl"
SUMMARY = "summary.json"
STATS = "generation_stats.csv"
#: The minimised failures' folder (``min.NNNN.json``).
COUNTEREXAMPLES = "counterexamples"
#: ``TestGenerationStatistic.as_csv`` of the SBST pipeline (sbst.md §3.4).
STATS_COLUMNS = (
    "test_generated",
    "test_valid",
    "test_invalid",
    "test_passed",
    "test_failed",
    "test_in_error",
    "real_time_generation",
    "real_time_execution",
    "simulated_time_execution",
)


def test_path(out: Path, test_id: int) -> Path:
    return out / f"test.{test_id:04d}.json"


def write_json(path: Path, document: Any, *, indent: int | None = 2) -> None:
    """Write ``document`` as strict JSON (test files pass ``indent=None``: thousands of them)."""
    text = json.dumps(document, indent=indent, allow_nan=False)
    atomic_write(path, (text + "\n").encode())


def write_stats(out: Path, rows: Sequence[Mapping[str, Any]]) -> None:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, ["generation", *STATS_COLUMNS], lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    atomic_write(out / STATS, buffer.getvalue().encode())


def save_checkpoint(out: Path, state: Mapping[str, Any]) -> None:
    atomic_write(out / CHECKPOINT, pickle.dumps(dict(state), protocol=pickle.HIGHEST_PROTOCOL))


def load_checkpoint(out: Path) -> dict[str, Any] | None:
    """The saved state, ``None`` without a checkpoint; a one-line error for an unreadable one."""
    path = out / CHECKPOINT
    if not path.is_file():
        return None
    try:
        with path.open("rb") as handle:
            state = pickle.load(handle)
    # A damaged pickle can fail in almost any way (truncated: UnpicklingError or EOFError;
    # other bytes: ValueError, KeyError, ...): each means the same thing here.
    except Exception as error:
        reason = str(error).splitlines()[0] if str(error) else "no detail"
        raise EnpsInputError(
            f"{path}: not a readable checkpoint ({type(error).__name__}: {reason})"
        ) from None
    if not isinstance(state, dict) or "version" not in state:
        raise EnpsInputError(f"{path}: not a campaign checkpoint")
    return state


def campaign_files(out: Path) -> list[str]:
    """The files of a campaign already in ``out`` (a fresh campaign there would mix its
    tests with theirs: summaries, plots and reports read every ``test.*.json``)."""
    names = [SUMMARY, STATS, CHECKPOINT, COUNTEREXAMPLES]
    found = [name for name in names if (out / name).exists()]
    tests = sum(1 for _ in out.glob("test.*.json"))
    return found + ([f"{tests} test.*.json files"] if tests else [])


def check_out_folder(out: Path, resume: bool) -> None:
    """Refuse (before any work) a file, or a folder of another campaign unless resuming it."""
    if out.exists() and not out.is_dir():
        raise EnpsInputError(f"{out}: not a folder")
    if not out.is_dir():
        return
    found = campaign_files(out)
    if not found:
        return
    if not resume:
        raise EnpsInputError(
            f"{out}: holds another campaign ({', '.join(found)}); "
            "resume it (--resume) or choose an empty folder"
        )
    if not (out / CHECKPOINT).is_file():
        raise EnpsInputError(
            f"{out}: holds a campaign ({', '.join(found)}) but no {CHECKPOINT} to resume from"
        )


_TEST_NAME = re.compile(r"test\.(\d+)\.json")


def drop_tests_from(out: Path, first: int) -> None:
    """Delete the test files numbered ``first`` or more: a generation killed before its
    checkpoint may have written some of them, and a resumed campaign that stops earlier (a
    smaller budget) would otherwise leave them beside a summary that does not count them."""
    for path in out.glob("test.*.json"):
        match = _TEST_NAME.fullmatch(path.name)
        if match and int(match.group(1)) >= first:
            path.unlink()
