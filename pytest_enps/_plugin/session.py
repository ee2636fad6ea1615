"""The session's shared plugin state: stash keys and the lookups every part of the plugin needs.

``plugin.py`` (the hooks) fills these in; the machinery in ``_plugin/`` reads them from here, so
no module below the hook module imports it (the layering is one way: hooks → machinery).
"""

from __future__ import annotations

import shlex
from pathlib import Path
from typing import TYPE_CHECKING

import pytest

from pytest_enps._plugin.corpus import CorpusRoad
from pytest_enps._plugin.driver import DriveState, short_path, test_prefix
from pytest_enps._plugin.settings import DEFAULT_BUDGET, EnpsSettings, default_base

if TYPE_CHECKING:
    from pytest_enps.psystem import Model

__all__ = [
    "CORPUS",
    "SETTINGS",
    "STATE",
    "corpus_dir",
    "corpus_roads_of",
    "model_id_of",
    "model_of_item",
    "rerun_command",
    "suite_for",
]

SETTINGS = pytest.StashKey[EnpsSettings]()
STATE = pytest.StashKey[DriveState]()
CORPUS = pytest.StashKey[list[CorpusRoad]]()


def corpus_dir(config: pytest.Config) -> Path:
    """``--enps-corpus`` (``enps_corpus``), or ``enps-corpus/`` beside the ini file."""
    return config.stash[SETTINGS].corpus


def corpus_roads_of(config: pytest.Config, nodeid: str) -> list[CorpusRoad]:
    """The corpus roads the test ``nodeid`` found (on any model), in name order."""
    prefix = test_prefix(nodeid)
    return [e for e in config.stash.get(CORPUS, []) if e.prefix == prefix]


def model_of_item(item: pytest.Item) -> str | None:
    """The id of the model ``item`` tests: its ``enps_model`` parameter, or the ``.pep`` suite
    it belongs to; ``None`` for every other test, whatever its parameter ids look like."""
    suite_model = getattr(item, "model_id", None)
    if isinstance(suite_model, str):
        return suite_model
    callspec = getattr(item, "callspec", None)
    model = callspec.params.get("enps_model") if callspec is not None else None
    return None if model is None else model_id_of(item.config.stash[SETTINGS], model)


def model_id_of(settings: EnpsSettings, model: Model) -> str | None:
    """The id of one of the session's models (the very object the fixture hands out)."""
    for candidate, ident in zip(settings.models, settings.model_ids, strict=True):
        if candidate is model:
            return ident
    return None


def suite_for(config: pytest.Config, path: Path) -> str | None:
    """The model id of the built-in suite ``pytest`` collects from the ``.pep`` file ``path``,
    or None when it collects none there: a file on the command line or given as
    ``--enps-model`` is one; a file found below a folder named on the command line is one too
    (``pytest models/``) unless ``enps_collect_pep`` is off, with the id of the same file given
    as ``--enps-model``, or its stem, or where that is taken its path from the root (the same
    on every xdist worker: they collect in the same order)."""
    import hashlib

    settings = config.stash[SETTINGS]
    resolved = path.resolve()
    known = settings.suites.get(resolved)
    if known is not None:
        return known[0]
    if not (settings.collect_pep and settings.paths_named):
        return None
    given = {Path(m.path).resolve(): i for m, i in zip(settings.models, settings.model_ids,
                                                       strict=True)}  # fmt: skip
    taken = {ident for ident, _ in settings.suites.values()}
    taken |= {i for p, i in given.items() if p != resolved}
    ident = given.get(resolved, path.stem)
    if ident in taken:
        try:
            ident = resolved.relative_to(config.rootpath.resolve()).with_suffix("").as_posix()
        except ValueError:  # below a folder outside the root directory
            ident = resolved.with_suffix("").as_posix()
    settings.suites[resolved] = (ident, hashlib.sha256(path.read_bytes()).hexdigest()[:12])
    return ident


def rerun_command(config: pytest.Config, nodeid: str) -> str | None:
    """The command re-running the test ``nodeid`` with every option its drives depend on (all
    the models, in order, so the ids are the same; weights, binding, seed, OOB tolerance,
    search budget, corpus), which replays its failing road from the corpus first and so fails
    the same way; None for the built-in suite, whose ``enps drive`` replays the verdict."""
    path, sep, rest = nodeid.partition("::")
    if path.endswith(".pep"):
        return None
    settings = config.stash[SETTINGS]
    words = ["pytest", short_path(config.rootpath / path) + sep + rest]
    for model in settings.models:
        words += ["--enps-model", short_path(Path(model.path))]
    for option, value in (("--enps-weights", settings.weights),
                          ("--enps-binding", settings.binding)):  # fmt: skip
        if value is not None:
            words += [option, short_path(value)]
    words += ["--enps-seed", str(settings.seed)]
    if settings.oob_tolerance:
        words += ["--enps-oob-tolerance", repr(settings.oob_tolerance)]
    if settings.budget_name != DEFAULT_BUDGET:
        words += ["--enps-search-budget", settings.budget_name]
    if settings.corpus.resolve() != (default_base(config) / "enps-corpus").resolve():
        words += ["--enps-corpus", short_path(settings.corpus)]
    return shlex.join(words)
