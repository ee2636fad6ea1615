"""The pytest plugin: ``pytest --enps-model m2.pep`` runs lane-keeping properties on a model.

Registered through the ``pytest11`` entry point.  Heavy imports (NumPy, shapely, DEAP) happen
inside fixtures, never at import time, so ``pytest --help`` stays fast for every project.
"""

from __future__ import annotations

import pytest

from pytest_enps._plugin.settings import EnpsSettings, add_options, read_settings
from pytest_enps.psystem import Model

__all__ = ["SETTINGS"]

SETTINGS = pytest.StashKey[EnpsSettings]()


def pytest_addoption(parser: pytest.Parser) -> None:
    add_options(parser)


def pytest_configure(config: pytest.Config) -> None:
    # Models load here so a missing or malformed one stops the run as a usage error (exit 4)
    # with the parser's file:line:column message, before any test is collected.
    config.stash[SETTINGS] = read_settings(config)
    config.addinivalue_line(
        "markers", "enps_search(budget=None): hunt failing roads for this property (pytest-enps)"
    )


def pytest_report_header(config: pytest.Config) -> list[str]:
    settings = config.stash.get(SETTINGS, None)
    if settings is None or not settings.models:
        return []
    models = ", ".join(
        f"{ident} ({model.content_hash})"
        for ident, model in zip(settings.model_ids, settings.models, strict=True)
    )
    return [
        f"enps: models {models}",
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
