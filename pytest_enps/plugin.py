"""The pytest plugin: ``pytest --enps-model m2.pep`` runs lane-keeping properties on a model.

Registered through the ``pytest11`` entry point.  Heavy imports (NumPy, shapely, DEAP) happen
inside fixtures and hooks that need them, never at import time, so ``pytest --help`` stays
fast for every project that has pytest-enps installed.
"""

from __future__ import annotations

from collections.abc import Generator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

from pytest_enps._plugin.corpus import (
    CorpusRoad,
    add_corpus_examples,
    read_corpus,
    write_corpus_file,
)
from pytest_enps._plugin.driver import Driver, DriveRecord, DriveState, test_prefix
from pytest_enps._plugin.reporting import ReportWriter, case_data, html_extras, report_dir
from pytest_enps._plugin.settings import EnpsSettings, add_options, read_settings
from pytest_enps.errors import EnpsError
from pytest_enps.psystem import Model

if TYPE_CHECKING:
    from pytest_enps._plugin.pepfile import PepFile

__all__ = ["CORPUS", "SETTINGS", "STATE"]

SETTINGS = pytest.StashKey[EnpsSettings]()
STATE = pytest.StashKey[DriveState]()
CORPUS = pytest.StashKey[list[CorpusRoad]]()


def pytest_addoption(parser: pytest.Parser) -> None:
    add_options(parser)


def pytest_configure(config: pytest.Config) -> None:
    # Models load here so a missing or malformed one stops the run as a usage error (exit 4)
    # with the parser's file:line:column message, before any test is collected.
    config.stash[SETTINGS] = read_settings(config)
    config.stash[STATE] = DriveState()
    if not hasattr(config, "workerinput"):
        config.pluginmanager.register(_CorpusWriter(config), "enps-corpus-writer")
        out = report_dir(config)
        if out is not None:
            explicit = config.stash[SETTINGS].report_given
            config.pluginmanager.register(ReportWriter(config, out, explicit), "enps-report")


def pytest_report_header(config: pytest.Config) -> list[str]:
    settings = config.stash.get(SETTINGS, None)
    if settings is None or not (settings.models or settings.suites):
        return []
    lines = []
    if settings.models:
        models = ", ".join(
            f"{ident} ({model.content_hash})"
            for ident, model in zip(settings.model_ids, settings.models, strict=True)
        )
        lines.append(f"enps: models {models}")
    if settings.suites:
        suites = ", ".join(f"{ident} ({digest})" for ident, digest in settings.suites.values())
        lines.append(f"enps: lane-keeping suites of {suites}")
    return [
        *lines,
        f"enps: seed {settings.seed}, search budget {settings.budget_name} "
        f"({settings.budget} evaluations), OOB tolerance {settings.oob_tolerance}",
    ]


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    if "enps_model" not in metafunc.fixturenames:
        return
    settings = metafunc.config.stash[SETTINGS]
    if not settings.models:
        return  # the fixture then skips with a hint
    # Session scope and indirect: one model object per session, so Hypothesis's
    # function_scoped_fixture health check stays quiet and database keys stay stable.
    metafunc.parametrize(
        "enps_model",
        list(settings.models),
        indirect=True,
        ids=list(settings.model_ids),
        scope="session",
    )


def pytest_collect_file(file_path: Path, parent: pytest.Collector) -> PepFile | None:
    """``pytest models/m2.pep``: a model file given on the command line is a test suite."""
    if file_path.suffix != ".pep":
        return None
    suite = parent.config.stash[SETTINGS].suites.get(file_path.resolve())
    if suite is None:
        return None
    from pytest_enps._plugin.pepfile import PepFile

    return PepFile.from_parent(parent, path=file_path, model_id=suite[0])


def corpus_dir(config: pytest.Config) -> Path:
    """``--enps-corpus`` (``enps_corpus``), or ``enps-corpus/`` beside the ini file."""
    return config.stash[SETTINGS].corpus


@pytest.hookimpl(tryfirst=True)
def pytest_collection(session: pytest.Session) -> None:
    """Read the corpus once, before collection (a malformed file is a usage error), when
    something may replay it: models to drive or ``.pep`` suites."""
    config = session.config
    settings = config.stash[SETTINGS]
    entries = read_corpus(settings.corpus) if settings.models or settings.suites else []
    config.stash[CORPUS] = entries
    if entries:
        from pytest_enps._plugin.driver import corpus_json

        state = config.stash[STATE]
        state.corpus.update(((e.prefix, corpus_json(e.road)), e) for e in entries)


def corpus_roads_of(config: pytest.Config, nodeid: str) -> list[CorpusRoad]:
    """The corpus roads the test ``nodeid`` found (on any model), in name order."""
    prefix = test_prefix(nodeid)
    return [e for e in config.stash.get(CORPUS, []) if e.prefix == prefix]


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        if isinstance(item, pytest.Function) and "drive" in item.fixturenames:
            add_corpus_examples(item, corpus_roads_of(config, item.nodeid))


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item: pytest.Item) -> Generator[None, None, None]:
    state = item.config.stash[STATE]
    state.current = item.nodeid
    try:
        return (yield)
    finally:
        state.current = None


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(
    item: pytest.Item, call: pytest.CallInfo[None]
) -> Generator[None, pytest.TestReport, pytest.TestReport]:
    report = yield
    model = model_of_item(item)
    if model is not None:  # how the report's writer knows a model's test (under xdist too)
        report.enps_model = model  # type: ignore[attr-defined]
    if call.when == "setup" and report.failed:
        _add_properties(item, report, _unrun_properties(item, "ERROR"))
    if call.when != "call":
        return report
    state = item.config.stash[STATE]
    records, runs, original = state.pop(item.nodeid)
    latest = state.latest.pop(item.nodeid, None)
    campaign = state.searches.pop(item.nodeid, None)
    if campaign is not None:  # a folder on this machine: xdist workers run locally
        report.enps_search = campaign  # type: ignore[attr-defined]
    if not records and latest is None:
        if report.failed:  # failed before it drove: still one model's failure in JUnit XML
            _add_properties(item, report, _unrun_properties(item, "FAIL"))
        return report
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
    if report.failed and records:
        failing = [(r, run) for r, run in zip(records, runs, strict=True) if r.outcome != "PASS"]
        failing = failing or list(zip(records, runs, strict=True))
        report.enps_roads = [[r.corpus_file, r.road_json] for r, _ in failing]  # type: ignore[attr-defined]
        cases = [case_data(r, run, original, state.shrinks.pop(r, None)) for r, run in failing]
        report.enps_cases = cases  # type: ignore[attr-defined]
        kind = _road_kind(item, campaign is not None)
        known = {str(e.path) for e in state.corpus.values()}
        for r, _ in failing:
            where = (
                " (already in the corpus)"
                if r.corpus_file in known and "corpus" not in kind
                else ""
            )
            report.sections.append(("pytest-enps", _failure_text(r, kind + where)))
        extras = html_extras(item.config, report.nodeid, cases)
        if extras:
            report.extras = [*getattr(report, "extras", []), *extras]  # type: ignore[attr-defined]
    return report


def _add_properties(
    item: pytest.Item, report: pytest.TestReport, properties: list[tuple[str, str]]
) -> None:
    report.user_properties += properties
    # JUnit XML writes the properties of the teardown report, made later from the item's list
    item.user_properties += properties


def _unrun_properties(item: pytest.Item, outcome: str) -> list[tuple[str, str]]:
    """JUnit properties of a model's test that failed before driving (``[]`` if it is not
    a test of a model)."""
    model = model_of_item(item)
    return [] if model is None else [("enps_model", model), ("enps_outcome", outcome)]


def model_of_item(item: pytest.Item) -> str | None:
    """The id of the model ``item`` tests: its ``enps_model`` parameter, or the ``.pep`` suite
    it belongs to; ``None`` for every other test, whatever its parameter ids look like."""
    suite_model = getattr(item, "model_id", None)
    if isinstance(suite_model, str):
        return suite_model
    callspec = getattr(item, "callspec", None)
    model = callspec.params.get("enps_model") if callspec is not None else None
    return None if model is None else _model_id(item.config.stash[SETTINGS], model)


def _model_id(settings: EnpsSettings, model: Model) -> str | None:
    """The id of one of the session's models (the very object the fixture hands out)."""
    for candidate, ident in zip(settings.models, settings.model_ids, strict=True):
        if candidate is model:
            return ident
    return None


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


def _failure_text(record: DriveRecord, kind: str) -> str:
    verdict = record.outcome + (f": {record.description}" if record.description else "")
    return (
        f"{kind} -> {record.corpus_file}\n"
        f"model {record.model_id}: {verdict} (progress {record.progress:.0%})\n"
        f"replay: {record.replay}"
    )


class _CorpusWriter:
    """Writes failing tests' last roads into the corpus; registered on the xdist controller
    (or a plain run) only, so workers never write shared files."""

    def __init__(self, config: pytest.Config) -> None:
        self.config = config
        self.written: list[tuple[str, str]] = []
        self.problems: list[str] = []  # files that could not be written (a full disk, say)

    def pytest_runtest_logreport(self, report: pytest.TestReport) -> None:
        if report.when != "call":
            return
        for path, road_json in getattr(report, "enps_roads", []):
            try:
                write_corpus_file(Path(path), road_json)
            except EnpsError as error:  # one line in the summary, not an INTERNALERROR
                self.problems.append(f"{report.nodeid}: corpus road not written: {error}")
                continue
            if (report.nodeid, path) not in self.written:
                self.written.append((report.nodeid, path))

    def pytest_terminal_summary(self, terminalreporter: Any) -> None:
        if not self.written and not self.problems:
            return
        terminalreporter.section("pytest-enps")
        for nodeid, path in self.written:
            terminalreporter.write_line(f"{nodeid}: minimal failing road written to {path}")
        for line in self.problems:
            terminalreporter.write_line(line, red=True)


@pytest.fixture(scope="session")
def enps_model(request: pytest.FixtureRequest) -> Model:
    """The model under test: each test using it runs once per ``--enps-model``."""
    if not hasattr(request, "param"):
        pytest.skip("no ENPS model given: pass --enps-model PATH or set enps_models in the ini")
    model: Model = request.param
    return model


@pytest.fixture(scope="session")
def enps_settings(request: pytest.FixtureRequest) -> EnpsSettings:
    """The resolved pytest-enps settings (options over ini keys over defaults)."""
    return request.config.stash[SETTINGS]


@pytest.fixture(scope="session")
def drive(request: pytest.FixtureRequest, enps_model: Model) -> Driver:
    """``drive(road) -> Run``: one closed-loop episode of the model under test on ``road``.

    Session-scoped (safe inside ``@given``); binding, weights, seed and OOB tolerance come from
    the options.  In a Hypothesis test it notes the road and the replay command, and targets
    the run's badness.
    """
    settings = request.config.stash[SETTINGS]
    model_id = _model_id(settings, enps_model)
    assert model_id is not None  # enps_model is parametrised with the session's models
    return Driver(
        enps_model, model_id, settings, request.config.stash[STATE], corpus_dir(request.config)
    )
