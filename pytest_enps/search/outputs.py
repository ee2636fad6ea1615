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
import os
import pickle
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = [
    "CHECKPOINT",
    "COUNTEREXAMPLES",
    "STATS",
    "STATS_COLUMNS",
    "SUMMARY",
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


def _atomic_write(path: Path, data: bytes) -> None:
    partial = path.with_name(f".{path.name}.partial")
    partial.write_bytes(data)
    os.replace(partial, path)


def test_path(out: Path, test_id: int) -> Path:
    return out / f"test.{test_id:04d}.json"


def write_json(path: Path, document: Any, *, indent: int | None = 2) -> None:
    """Write ``document`` as strict JSON (test files pass ``indent=None``: thousands of them)."""
    text = json.dumps(document, indent=indent, allow_nan=False)
    _atomic_write(path, (text + "\n").encode())


def write_stats(out: Path, rows: Sequence[Mapping[str, Any]]) -> None:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, ["generation", *STATS_COLUMNS], lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    _atomic_write(out / STATS, buffer.getvalue().encode())


def save_checkpoint(out: Path, state: Mapping[str, Any]) -> None:
    _atomic_write(out / CHECKPOINT, pickle.dumps(dict(state), protocol=pickle.HIGHEST_PROTOCOL))


def load_checkpoint(out: Path) -> dict[str, Any] | None:
    path = out / CHECKPOINT
    if not path.is_file():
        return None
    with path.open("rb") as handle:
        state: dict[str, Any] = pickle.load(handle)
    return state
