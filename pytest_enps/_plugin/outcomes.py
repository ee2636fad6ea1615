"""What a lane-keeping test's report carries, and the failure texts of the terminal.

The hook module (``plugin.py``) calls :func:`attach_outcome` from ``pytest_runtest_makereport``:
JUnit properties per model, and for a failing test its failing roads (written to the corpus by
:class:`CorpusWriter`), the report's case data, the ``pytest-enps`` section with each road's
verdict and the command replaying that failure, and pytest-html extras.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from pytest_enps._plugin.corpus import write_corpus_file
from pytest_enps._plugin.driver import DriveRecord
from pytest_enps._plugin.reporting import case_data, closest_data, html_extras
from pytest_enps._plugin.session import STATE, model_of_item, rerun_command
from pytest_enps.errors import EnpsError

__all__ = [
    "NO_MODEL",
    "CorpusWriter",
    "SkipCounter",
    "attach_outcome",
    "attach_unrun",
]

# The skip reason of a test needing a model when none was given (counted in the summary).
NO_MODEL = "no model given (--enps-model or ini enps_models)"


def attach_unrun(item: pytest.Item, report: pytest.TestReport, outcome: str) -> None:
    """JUnit properties of a model's test that failed before driving (none for other tests)."""
    model = model_of_item(item)
    if model is not None:
        _add_properties(item, report, [("enps_model", model), ("enps_outcome", outcome)])


def attach_outcome(
    item: pytest.Item, call: pytest.CallInfo[None], report: pytest.TestReport
) -> None:
    """Everything a test's call report says about its drives (nothing for other tests)."""
    state = item.config.stash[STATE]
    records, runs, original = state.pop(item.nodeid)
    latest = state.latest.pop(item.nodeid, None)
    closest = state.closest.pop(item.nodeid, None)
    campaign = state.searches.pop(item.nodeid, None)
    messages = state.messages.pop(item.nodeid, {})
    if campaign is not None:  # a folder on this machine: xdist workers run locally
        report.enps_search = campaign  # type: ignore[attr-defined]
    if not records and latest is None:
        if report.failed:  # failed before it drove: still one model's failure in JUnit XML
            attach_unrun(item, report, "FAIL")
        return
    record = records[-1] if records else latest
    assert record is not None
    # Plain data only: under xdist the report travels to the controller as a dict.
    properties = [
        ("enps_model", record.model_id),
        ("enps_outcome", record.outcome),
        ("enps_progress", f"{record.progress:.4f}"),
    ]
    if report.failed and records:  # only then is the road written to the corpus
        properties.append(("enps_road_file", record.corpus_file))
    _add_properties(item, report, properties)
    report.enps_model_path = record.model_path  # type: ignore[attr-defined]
    if report.passed and closest is not None:
        report.enps_closest = closest_data(*closest)  # type: ignore[attr-defined]
    if not (report.failed and records):
        return
    failing = [(r, run) for r, run in zip(records, runs, strict=True) if r.outcome != "PASS"]
    failing = failing or list(zip(records, runs, strict=True))
    if messages:  # a search names the roads breaking the property: exactly those
        failing = [(r, run) for r, run in zip(records, runs, strict=True) if r in messages]
    report.enps_roads = [[r.corpus_file, r.road_json] for r, _ in failing]  # type: ignore[attr-defined]
    failure = _failure_of(call)
    location = _location(item)
    cases = []
    for r, run in failing:
        case = case_data(r, run, original, state.shrinks.pop(r, None))
        case["property"] = messages.get(r) or _first_line(call)
        case["failure"] = failure
        case["location"] = location
        cases.append(case)
    report.enps_cases = cases  # type: ignore[attr-defined]
    kind = _road_kind(item, campaign is not None)
    known = {str(e.path) for e in state.corpus.values()}
    rerun = rerun_command(item.config, item.nodeid)
    shown = report.longreprtext
    texts = [_failure_text(r, kind, r.corpus_file in known, rerun, shown) for r, _ in failing]
    report.sections.append(("pytest-enps", "\n".join(texts)))
    extras = html_extras(item.config, report.nodeid, cases)
    if extras:
        report.extras = [*getattr(report, "extras", []), *extras]  # type: ignore[attr-defined]


def _add_properties(
    item: pytest.Item, report: pytest.TestReport, properties: list[tuple[str, str]]
) -> None:
    report.user_properties += properties
    # JUnit XML writes the properties of the teardown report, made later from the item's list
    item.user_properties += properties


def _failure_of(call: pytest.CallInfo[None]) -> str:
    """pytest's text of the exception that failed the test (``AssertionError: ...`` with
    pytest's assertion explanation), without Hypothesis's notes (the report shows those)."""
    excinfo = call.excinfo
    if excinfo is None:
        return "failed"
    error = excinfo.value
    text = str(error).strip() or type(error).__name__
    name = type(error).__name__
    return text if text.startswith(name) else f"{name}: {text}"


def _first_line(call: pytest.CallInfo[None]) -> str:
    """What the test's property said: its exception's first line, without the type."""
    error = call.excinfo.value if call.excinfo is not None else None
    lines = str(error).strip().splitlines() if error is not None else []
    return lines[0] if lines else type(error).__name__


def _location(item: pytest.Item) -> str:
    """``test_lane.py:12``: where the test is defined (``reportinfo`` counts lines from 0)."""
    path, line, _ = item.reportinfo()
    where = item.config.invocation_params.dir
    try:
        shown = Path(path).resolve().relative_to(where.resolve()).as_posix()
    except ValueError:
        shown = str(path)
    return shown if line is None else f"{shown}:{line + 1}"


def _road_kind(item: pytest.Item, searched: bool) -> str:
    """What the failing roads of ``item`` are: minimised (Hypothesis shrinks, the search
    minimises), a corpus road replayed as it is, or a plain test's last road, as it was."""
    from pytest_enps._plugin.pepfile import CorpusReplay, KeepsLane, NoFailingRoad

    if isinstance(item, CorpusReplay):
        return "corpus road (replayed, not shrunk again)"
    hypothesis = getattr(getattr(item, "obj", None), "hypothesis", None) is not None
    if searched or hypothesis or isinstance(item, KeepsLane | NoFailingRoad):
        return "minimal failing road"
    return "failing road (the last one driven)"


def _failure_text(
    record: DriveRecord, kind: str, replayed: bool, rerun: str | None, shown: str
) -> str:
    """Where a failing road went and its verdict, on one line, then the command reproducing
    the failure unless the failure's own text (``shown``) has it already."""
    verdict = record.outcome + (f": {record.description}" if record.description else "")
    if replayed:  # a corpus road that failed again: its own file, nothing new written
        kind = kind.replace(" (replayed, not shrunk again)", "")
        where = f"replayed {record.corpus_file}"
    else:
        where = f"-> {record.corpus_file}"
    lines = [f"{kind} {where} (model {record.model_id}: {verdict})"]
    replay = [f"replay: {rerun}", f"drive alone: {record.replay}"] if rerun else [
        f"replay: {record.replay}"
    ]  # fmt: skip
    if replay[0] not in shown:
        lines += replay
    return "\n".join(lines)


class CorpusWriter:
    """Writes failing tests' last roads into the corpus; registered on the xdist controller
    (or a plain run) only, so workers never write shared files."""

    def __init__(self, config: pytest.Config) -> None:
        self.config = config
        self.written: list[tuple[str, str, bool]] = []  # (test, file, newly written)
        self.problems: list[str] = []  # files that could not be written (a full disk, say)

    def pytest_runtest_logreport(self, report: pytest.TestReport) -> None:
        if report.when != "call":
            return
        for path, road_json in getattr(report, "enps_roads", []):
            try:
                new = write_corpus_file(Path(path), road_json)
            except EnpsError as error:  # one line in the summary, not an INTERNALERROR
                self.problems.append(f"{report.nodeid}: corpus road not written: {error}")
                continue
            if not any(w[:2] == (report.nodeid, path) for w in self.written):
                self.written.append((report.nodeid, path, new))

    def pytest_terminal_summary(self, terminalreporter: Any) -> None:
        if not self.written and not self.problems:
            return
        terminalreporter.section("pytest-enps")
        for nodeid, path, new in self.written:
            what = "failing road written to" if new else "failed again: replayed"
            terminalreporter.write_line(f"{nodeid}: {what} {path}")
        for line in self.problems:
            terminalreporter.write_line(line, red=True)


class SkipCounter:
    """Counts the tests skipped for want of a model, for one summary line a CI log shows
    without ``-rs``; registered on the xdist controller (or a plain run) only."""

    def __init__(self) -> None:
        self.skipped = 0

    def pytest_runtest_logreport(self, report: pytest.TestReport) -> None:
        if report.skipped and report.when == "setup" and NO_MODEL in str(report.longrepr):
            self.skipped += 1

    def pytest_terminal_summary(self, terminalreporter: Any) -> None:
        if self.skipped:
            tests = "test" if self.skipped == 1 else "tests"
            terminalreporter.write_line(f"enps: {self.skipped} {tests} skipped: {NO_MODEL}")
