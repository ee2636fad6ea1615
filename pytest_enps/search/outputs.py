"""The files a campaign leaves in ``--out DIR`` (SBST names where SBST has one) and its
checkpoint.

``test.NNNN.json`` per evaluated test, ``generation_stats.csv`` (one row per generation, the
pipeline's columns after a ``generation`` column), ``summary.json`` and ``checkpoint.json``
(plain data: :mod:`.checkpoint`).  Every file is written to a temporary name and renamed, so a
killed campaign never leaves a half-written file behind for ``--resume`` to trip over; and
``--resume`` checks that every test file the checkpoint counts is there and whole before it
continues (a campaign cannot re-create a lost one: its road is not in the checkpoint).
"""

from __future__ import annotations

import csv
import io
import json
import re
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsError, EnpsInputError
from pytest_enps.files import atomic_write, read_input_text
from pytest_enps.jsonfiles import write_json
from pytest_enps.search.checkpoint import (
    decode_checkpoint,
    encode_checkpoint,
    legacy_checkpoint_line,
)

__all__ = [
    "CHECKPOINT",
    "COUNTEREXAMPLES",
    "LEGACY_CHECKPOINT",
    "STATS",
    "STATS_COLUMNS",
    "SUMMARY",
    "campaign_files",
    "check_out_folder",
    "check_tests_present",
    "drop_tests_from",
    "generation_writer",
    "load_checkpoint",
    "save_checkpoint",
    "test_path",
    "write_json",
    "write_stats",
]

CHECKPOINT = "checkpoint.json"
#: The pickle checkpoint older versions wrote: refused, never read (it could run code).
LEGACY_CHECKPOINT = "checkpoint.pkl"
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


def generation_writer(
    out: Path, documents: Sequence[tuple[int, Any]], state: Mapping[str, Any]
) -> Callable[[], None]:
    """The files a generation leaves, in the order a resume relies on (its tests, the stats,
    then the checkpoint that counts them), as one call that another thread may make while
    the next generation runs: the state is encoded now, as it is at this generation's end."""
    checkpoint = encode_checkpoint(state)
    rows = list(state["stats"])

    def write() -> None:
        for test_id, document in documents:
            write_json(test_path(out, test_id), document, indent=None)
        write_stats(out, rows)
        atomic_write(out / CHECKPOINT, checkpoint)

    return write


def write_stats(out: Path, rows: Sequence[Mapping[str, Any]]) -> None:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, ["generation", *STATS_COLUMNS], lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    atomic_write(out / STATS, buffer.getvalue().encode())


def save_checkpoint(out: Path, state: Mapping[str, Any]) -> None:
    atomic_write(out / CHECKPOINT, encode_checkpoint(state))


def load_checkpoint(out: Path) -> dict[str, Any] | None:
    """The saved state, ``None`` without a checkpoint; a one-line error for an unreadable one
    or for an old pickle checkpoint (never unpickled)."""
    path = out / CHECKPOINT
    if not path.is_file():
        if (out / LEGACY_CHECKPOINT).exists():
            raise EnpsInputError(legacy_checkpoint_line(out / LEGACY_CHECKPOINT))
        return None
    return decode_checkpoint(path)


def campaign_files(out: Path) -> list[str]:
    """The files of a campaign already in ``out`` (a fresh campaign there would mix its
    tests with theirs: summaries, plots and reports read every ``test.*.json``)."""
    names = [SUMMARY, STATS, CHECKPOINT, LEGACY_CHECKPOINT, COUNTEREXAMPLES]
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
        if (out / LEGACY_CHECKPOINT).exists():
            raise EnpsInputError(legacy_checkpoint_line(out / LEGACY_CHECKPOINT))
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


def check_tests_present(out: Path, count: int) -> None:
    """Refuse to resume unless ``test.0001.json`` .. ``test.{count}.json`` are all there and
    readable JSON objects: the summary, the report and the minimiser read them, and a
    campaign cannot write a lost one again (its road is not in the checkpoint)."""
    for test_id in range(1, count + 1):
        path = test_path(out, test_id)
        try:
            document = json.loads(read_input_text(path))
        except EnpsError as error:  # missing, a folder, not UTF-8, ...
            raise EnpsInputError(f"{error}; {_resume_needs(count)}") from None
        except (ValueError, RecursionError):
            raise EnpsInputError(f"{path}: damaged (not JSON); {_resume_needs(count)}") from None
        if not isinstance(document, dict):
            raise EnpsInputError(f"{path}: damaged (not a test); {_resume_needs(count)}")


def _resume_needs(count: int) -> str:
    return (
        f"--resume needs the {count} tests the checkpoint counts: restore the file, "
        "or start the campaign again in an empty folder"
    )
