"""An ``enps search`` output folder read back: summary, per-generation statistics, tests."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsInputError

__all__ = ["SearchRun", "load_search_run"]


@dataclass(frozen=True)
class SearchRun:
    """One campaign: its folder, ``summary.json``, ``generation_stats.csv`` rows and every
    ``test.NNNN.json`` document in test order."""

    folder: Path
    summary: dict[str, Any]
    stats: list[dict[str, str]]
    tests: list[dict[str, Any]]
    name: str | None = None  # shown instead of the folder's name

    @property
    def algorithm(self) -> str:
        return str(self.summary.get("algorithm", "?"))

    @property
    def model(self) -> str:
        return str(self.summary.get("evaluator", "?"))

    @property
    def label(self) -> str:
        """``nsga2 on m1.pep (folder)``: unique enough to tell campaigns apart in a legend."""
        return f"{self.algorithm} on {self.model} ({self.name or self.folder.name})"

    def failure_ids(self) -> list[int]:
        return [int(t["id"]) for t in self.tests if t.get("test_outcome") == "FAIL"]


def _json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise EnpsInputError(
            f"{path}: not a readable JSON file ({error})".splitlines()[0]
        ) from None


def load_search_run(folder: str | Path, name: str | None = None) -> SearchRun:
    """Read ``folder``; an :class:`EnpsInputError` naming the file when it is no search output."""
    folder = Path(folder)
    summary_path = folder / "summary.json"
    if not folder.is_dir():
        raise EnpsInputError(f"{folder}: no such folder (expected an `enps search --out` folder)")
    if not summary_path.is_file():
        raise EnpsInputError(f"{folder}: no summary.json: not an `enps search --out` folder")
    summary = _json(summary_path)
    if not isinstance(summary, dict) or "evaluations" not in summary:
        raise EnpsInputError(f"{summary_path}: not an `enps search` summary")
    stats: list[dict[str, str]] = []
    stats_path = folder / "generation_stats.csv"
    if stats_path.is_file():
        with stats_path.open(encoding="utf-8", newline="") as handle:
            stats = list(csv.DictReader(handle))
    tests = []
    for path in sorted(folder.glob("test.*.json")):
        document = _json(path)
        if not isinstance(document, dict) or "id" not in document:
            raise EnpsInputError(f"{path}: not an SBST test document (no 'id')")
        tests.append(document)
    tests.sort(key=lambda t: int(t["id"]))
    return SearchRun(folder, summary, stats, tests, name)
