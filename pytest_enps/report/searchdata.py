"""An ``enps search`` output folder read back: summary, per-generation statistics, tests.

Every field a report reads is checked here, naming the file and the key, so a damaged or
hand-edited folder is one line of error rather than a traceback from deep in a plot.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsError, EnpsInputError
from pytest_enps.files import read_input_text
from pytest_enps.report.page import plural

__all__ = ["PROPERTY_FILE", "PropertyCounts", "SearchRun", "load_search_run", "read_json"]

PROPERTY_FILE = "property.json"
"""Written by ``@search_roads`` beside the campaign's files: what the property said."""


@dataclass(frozen=True)
class PropertyCounts:
    """A property search's own counts (``@search_roads``): the roads breaking the test's
    property, apart from the runs that did not pass.  The campaign's ``failures`` count both
    (a road breaking the property is a failure for the search's fitness, and so is a lane
    departure that keeps it), so the report and the test's message read these instead."""

    name: str  # the property: the test's name
    checked: int  # valid roads driven and given to the property
    breaking: tuple[int, ...]  # test ids of the roads breaking it, in test order
    distinct: tuple[int, ...]  # of those, the ones that are no near-copy of an earlier one
    departed: int  # runs that did not pass (left the lane, stuck, out of time, error)
    departed_breaking: int  # of those, the ones breaking the property too

    def breaks(self) -> str:
        """``12 of 200 valid roads break test_x``."""
        verb = "breaks" if len(self.breaking) == 1 else "break"
        return f"{len(self.breaking)} of {plural(self.checked, 'valid road')} {verb} {self.name}"

    def departures(self) -> str:
        """``lane departures apart: 5 of the 200 runs did not pass, 3 of them breaking it too``."""
        return (
            f"lane departures apart: {self.departed} of the {plural(self.checked, 'run')} did "
            f"not pass, {self.departed_breaking} of them breaking it too"
        )

    def to_document(self) -> dict[str, Any]:
        return {"property": self.name, "checked": self.checked, "breaking": list(self.breaking),
                "distinct": list(self.distinct), "departed": self.departed,
                "departed_breaking": self.departed_breaking}  # fmt: skip


def _property_counts(path: Path, document: Any) -> PropertyCounts:
    """``property.json`` checked key by key; a one-line error naming the file and key."""
    if not isinstance(document, dict):
        raise EnpsInputError(f"{path}: not a property search's counts (a JSON object)")
    checks: tuple[tuple[str, Callable[[Any], bool], str], ...] = (
              ("property", _is_text, "a string"),
              ("checked", _is_count, "a count"), ("departed", _is_count, "a count"),
              ("departed_breaking", _is_count, "a count"),
              ("breaking", _is_ids, "a list of test ids"),
              ("distinct", _is_ids, "a list of test ids"))  # fmt: skip
    for key, check, expected in checks:
        if key not in document:
            raise EnpsInputError(f"{path}: no {key!r}: not a property search's counts")
        if not check(document[key]):
            raise EnpsInputError(
                f"{path}: {key!r} should be {expected}, got {_shown(document[key])}"
            )
    return PropertyCounts(
        document["property"], document["checked"], tuple(document["breaking"]),
        tuple(document["distinct"]), document["departed"], document["departed_breaking"],
    )  # fmt: skip


def _is_text(value: Any) -> bool:
    return isinstance(value, str)


def _is_ids(value: Any) -> bool:
    return isinstance(value, list) and all(map(_is_count, value))


@dataclass(frozen=True)
class SearchRun:
    """One campaign: its folder, ``summary.json``, ``generation_stats.csv`` rows and every
    ``test.NNNN.json`` document in test order."""

    folder: Path
    summary: dict[str, Any]
    stats: list[dict[str, str]]
    tests: list[dict[str, Any]]
    name: str | None = None  # shown instead of the folder's name
    property_counts: PropertyCounts | None = None  # a property search's own counts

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

    @property
    def evaluator_settings(self) -> dict[str, Any]:
        """How the campaign's evaluator judged (OOB tolerance, binding…); empty for campaigns
        written before the summary recorded it, or by other evaluators."""
        settings = self.summary.get("evaluator_settings")
        return settings if isinstance(settings, dict) else {}

    @property
    def failures(self) -> Any:
        """The failures the report counts: the roads breaking the property of a property
        search, else the summary's (None when it has none)."""
        if self.property_counts is not None:
            return len(self.property_counts.breaking)
        return self.summary.get("failures")

    @property
    def distinct_count(self) -> Any:
        """How many of :attr:`failures` are distinct (None when the summary does not say)."""
        if self.property_counts is not None:
            return len(self.property_counts.distinct)
        return self.summary.get("distinct_failures")

    @property
    def distinct_failure_tests(self) -> list[int]:
        if self.property_counts is not None:
            return list(self.property_counts.distinct)
        return list(self.summary.get("distinct_failure_tests") or [])

    def failure_ids(self) -> list[int]:
        return [int(t["id"]) for t in self.tests if t.get("test_outcome") == "FAIL"]


def read_json(path: Path) -> Any:
    """A campaign file's JSON (through the one checked reader: regular files, size cap), or a
    one-line error naming it: damaged, too deep, or a number Python cannot hold."""
    try:
        return json.loads(read_input_text(path))
    except EnpsError as error:
        raise EnpsInputError(str(error).splitlines()[0]) from None
    except RecursionError:
        raise EnpsInputError(f"{path}: not a readable JSON file (nested too deeply)") from None
    except ValueError as error:  # JSONDecodeError; an integer of over 4,300 digits
        reason = str(error).splitlines()[0]
        raise EnpsInputError(f"{path}: not a readable JSON file ({reason})") from None


def _is_count(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


# the summary's keys by type; each may be absent (older or smaller campaigns) or null
_COUNTS = ("evaluations", "failures", "distinct_failures", "errors", "invalid")
_NUMBERS = ("best_badness", "final_hypervolume")
_NUMBER_LISTS = ("hypervolume", "best_badness_per_generation")


def _check_summary(path: Path, summary: Any) -> dict[str, Any]:
    if not isinstance(summary, dict) or "evaluations" not in summary:
        raise EnpsInputError(f"{path}: not an `enps search` summary")

    def bad(key: str, expected: str) -> EnpsInputError:
        return EnpsInputError(f"{path}: {key!r} should be {expected}, got {summary[key]!r}")

    for key in _COUNTS:
        if summary.get(key) is not None and not _is_count(summary[key]):
            raise bad(key, "a count")
    if summary["evaluations"] == 0:
        raise EnpsInputError(f"{path}: the campaign evaluated no test; nothing to report")
    for key in _NUMBERS:
        if summary.get(key) is not None and not _is_number(summary[key]):
            raise bad(key, "a finite number")
    for key in _NUMBER_LISTS:
        value = summary.get(key)
        if value is not None and not (
            isinstance(value, list) and all(v is None or _is_number(v) for v in value)
        ):
            raise bad(key, "a list of numbers")
    ids = summary.get("distinct_failure_tests")
    if ids is not None and not (isinstance(ids, list) and all(map(_is_count, ids))):
        raise bad("distinct_failure_tests", "a list of test ids")
    front = summary.get("pareto_front")
    if front is not None and not (
        isinstance(front, list)
        and all(isinstance(p, dict) and _is_number(p.get("badness"))
                and _is_number(p.get("novelty")) for p in front)
    ):  # fmt: skip
        raise bad("pareto_front", "a list of {test_id, badness, novelty, outcome}")
    entries = summary.get("counterexamples")
    if entries is not None and not (
        isinstance(entries, list)
        and all(isinstance(e, dict) and _is_count(e.get("test_id")) for e in entries)
    ):
        raise bad("counterexamples", "a list of entries with a test_id")
    for index, entry in enumerate(entries or []):
        _check_counterexample(path, index, entry)
    for key in ("config", "timing", "evaluator_settings"):
        if summary.get(key) is not None and not isinstance(summary[key], dict):
            raise bad(key, "an object")
    return summary


def _check_counterexample(path: Path, index: int, entry: dict[str, Any]) -> None:
    """The keys of a ``counterexamples`` entry the report reads (each may be absent)."""
    checks = (("seed", _is_count, "a simulator seed (a whole number ≥ 0)"),
              ("runs", _is_count, "a count"),
              ("failure", lambda v: isinstance(v, str), "a string"),
              ("description", lambda v: isinstance(v, str), "a string"),
              ("trail", lambda v: isinstance(v, list) and all(isinstance(s, str) for s in v),
               "a list of step names"))  # fmt: skip
    for key, check, expected in checks:
        if key in entry and not check(entry[key]):
            raise EnpsInputError(
                f"{path}: 'counterexamples[{index}].{key}' should be {expected}, "
                f"got {_shown(entry[key])}"
            )


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _check_test(path: Path, document: Any) -> dict[str, Any]:
    if not isinstance(document, dict) or "id" not in document:
        raise EnpsInputError(f"{path}: not an SBST test document (no 'id')")
    checks = (("id", _is_count, "a test id"), ("badness", _is_number, "a finite number"),
              ("novelty", _is_number, "a finite number"),
              ("features", lambda v: isinstance(v, dict), "an object"),
              ("test_outcome", lambda v: isinstance(v, str), "a string"))  # fmt: skip
    for key, check, expected in checks:
        if key in document and document[key] is not None and not check(document[key]):
            raise EnpsInputError(f"{path}: {key!r} should be {expected}, got {document[key]!r}")
    return document


def load_search_run(folder: str | Path, name: str | None = None) -> SearchRun:
    """Read ``folder``; an :class:`EnpsInputError` naming the file when it is no search output."""
    folder = Path(folder)
    summary_path = folder / "summary.json"
    if not folder.is_dir():
        raise EnpsInputError(f"{folder}: no such folder (expected an `enps search --out` folder)")
    if not summary_path.is_file():
        raise EnpsInputError(f"{folder}: no summary.json: not an `enps search --out` folder")
    summary = _check_summary(summary_path, read_json(summary_path))
    stats: list[dict[str, str]] = []
    stats_path = folder / "generation_stats.csv"
    if stats_path.is_file():
        try:
            stats = list(csv.DictReader(io.StringIO(read_input_text(stats_path), newline="")))
        except csv.Error as error:
            raise EnpsInputError(f"{stats_path}: not a readable CSV file ({error})") from None
        except EnpsError as error:
            raise EnpsInputError(str(error).splitlines()[0]) from None
    tests = [_check_test(path, read_json(path)) for path in sorted(folder.glob("test.*.json"))]
    if len(tests) != summary["evaluations"]:
        raise EnpsInputError(
            f"{folder}: summary.json counts {summary['evaluations']} evaluations but the folder "
            f"holds {len(tests)} test.*.json files (another campaign's files mixed in?)"
        )
    tests.sort(key=lambda t: int(t["id"]))
    counts_path = folder / PROPERTY_FILE
    counts = None
    if counts_path.is_file():
        counts = _property_counts(counts_path, read_json(counts_path))
    return SearchRun(folder, summary, stats, tests, name, counts)
