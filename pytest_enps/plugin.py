"""The pytest plugin: ``pytest --enps-model m2.pep`` runs lane-keeping properties on a model.

Registered through the ``pytest11`` entry point.  This module holds the hooks and fixtures
only; the machinery is in ``pytest_enps._plugin`` (which never imports this module).  Heavy
imports (NumPy, shapely, DEAP) happen inside fixtures and hooks that need them, never at import
time, so ``pytest --help`` stays fast for every project that has pytest-enps installed.
"""

from __future__ import annotations

import functools
from collections.abc import Generator
from pathlib import Path
from typing import TYPE_CHECKING

import pytest

from pytest_enps._plugin.corpus import add_corpus_examples, read_corpus
from pytest_enps._plugin.driver import Driver, DriveState
from pytest_enps._plugin.outcomes import (
    NO_MODEL,
    CorpusWriter,
    SkipCounter,
    attach_outcome,
    attach_unrun,
)
from pytest_enps._plugin.reporting import ReportWriter, report_dir
from pytest_enps._plugin.session import (
    CORPUS,
    SETTINGS,
    STATE,
    corpus_dir,
    corpus_roads_of,
    model_id_of,
    model_of_item,
    rerun_command,
    suite_for,
)
from pytest_enps._plugin.settings import EnpsSettings, add_options, read_settings
from pytest_enps.psystem import Model

if TYPE_CHECKING:
    from pytest_enps._plugin.pepfile import PepFile

__all__: list[str] = []  # hooks and fixtures only: pytest finds them by name


def pytest_addoption(parser: pytest.Parser) -> None:
    add_options(parser)


def pytest_configure(config: pytest.Config) -> None:
    # Models load here so a missing or malformed one stops the run as a usage error (exit 4)
    # with the parser's file:line:column message, before any test is collected.
    settings = read_settings(config)
    config.stash[SETTINGS] = settings
    config.stash[STATE] = DriveState(rerun=functools.partial(rerun_command, config))
    wanting = settings.require_model and not (settings.models or settings.suites)
    if wanting and not config.option.help:
        raise pytest.UsageError(f"pytest-enps: --enps-require-model: {NO_MODEL}")
    if settings.builtin and not settings.paths_named:
        # Collected like `pytest MODEL.pep`: the suite's items are ordinary items, and a file
        # that is also below the collected folders is collected once (pytest drops duplicates).
        named = {Path(arg).resolve() for arg in config.args}
        config.args += [str(p) for p in settings.suites if p not in named]
    if not hasattr(config, "workerinput"):
        config.pluginmanager.register(CorpusWriter(config), "enps-corpus-writer")
        config.pluginmanager.register(SkipCounter(), "enps-skip-counter")
        out = report_dir(config)
        if out is not None:
            config.pluginmanager.register(
                ReportWriter(config, out, settings.report_given), "enps-report"
            )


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
    """A model's built-in suite: ``pytest --enps-model m2.pep``, ``pytest m2.pep``, or a
    ``.pep`` file below a folder named on the command line (``pytest models/``)."""
    if file_path.suffix != ".pep":
        return None
    model_id = suite_for(parent.config, file_path)
    if model_id is None:
        return None
    from pytest_enps._plugin.pepfile import PepFile

    return PepFile.from_parent(parent, path=file_path, model_id=model_id)


@pytest.hookimpl(tryfirst=True)
def pytest_collection(session: pytest.Session) -> None:
    """Read the corpus once, before collection (a malformed file is a usage error), when
    something may replay it: models to drive or ``.pep`` suites."""
    config = session.config
    settings = config.stash[SETTINGS]
    # a folder named on the command line may hold .pep suites
    wanted = settings.models or settings.suites or (settings.paths_named and settings.collect_pep)
    entries = read_corpus(settings.corpus) if wanted else []
    config.stash[CORPUS] = entries
    if entries:
        from pytest_enps._plugin.driver import corpus_json

        state = config.stash[STATE]
        state.corpus.update(((e.prefix, corpus_json(e.road)), e) for e in entries)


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
        attach_unrun(item, report, "ERROR")
    if call.when == "call":
        attach_outcome(item, call, report)
    return report


@pytest.fixture(scope="session")
def enps_model(request: pytest.FixtureRequest) -> Model:
    """The model under test: each test using it runs once per ``--enps-model``."""
    if not hasattr(request, "param"):
        pytest.skip(NO_MODEL)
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
    model_id = model_id_of(settings, enps_model)
    assert model_id is not None  # enps_model is parametrised with the session's models
    return Driver(
        enps_model, model_id, settings, request.config.stash[STATE], corpus_dir(request.config)
    )
