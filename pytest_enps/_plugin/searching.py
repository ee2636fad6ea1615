"""Search as a test: ``@search_roads`` runs NSGA-II over roads with the test body as the property.

The decorated function is a property of one closed-loop run::

    @search_roads(budget="quick")
    def test_no_road_makes_it_leave(run):
        assert_keeps_lane(run)

For each model, the search (the configured backend and budget) evaluates roads in batches with
the batched simulator; the most suspicious roads (failures first, then by badness) are driven
again here and given to the property; every road that breaks it is minimised (a simplest road
that still breaks it, locally minimal) and the test fails with the minimal counterexamples,
most severe first, each with its replay command.  They also go into the corpus.
"""

from __future__ import annotations

import functools
import inspect
import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pytest_enps._plugin.settings import BUDGET_PRESETS, EnpsSettings

if TYPE_CHECKING:
    from pytest_enps._plugin.driver import Driver, DriveRecord
    from pytest_enps.psystem import Model
    from pytest_enps.roads import Road
    from pytest_enps.sim import Run

__all__ = ["hunt", "search_roads"]

Property = Callable[["Run"], object]


def search_roads(
    budget: int | str | None = None,
    *,
    algorithm: str = "nsga2",
    candidates: int = 12,
    counterexamples: int = 3,
) -> Callable[[Property], Callable[..., None]]:
    """Turn a property of a :class:`~pytest_enps.sim.Run` into a search-based test.

    ``budget``: evaluations, or a preset name (``quick``, ``thorough``, ``paper``); default
    ``--enps-search-budget``.  ``candidates``: how many of the search's most suspicious roads
    are checked against the property; ``counterexamples``: how many failing roads are
    minimised and reported.
    """

    def decorate(prop: Property) -> Callable[..., None]:
        @functools.wraps(prop)
        def test(enps_model: Model, drive: Driver, enps_settings: EnpsSettings,
                 tmp_path: Path) -> None:  # fmt: skip
            failures = hunt(
                prop, enps_model, drive, enps_settings, tmp_path, budget=budget,
                algorithm=algorithm, candidates=candidates, counterexamples=counterexamples,
            )  # fmt: skip
            if failures:
                from pytest_enps.testing import LaneKeepingError

                raise LaneKeepingError(failures)

        parameters = [
            inspect.Parameter(name, inspect.Parameter.POSITIONAL_OR_KEYWORD)
            for name in ("enps_model", "drive", "enps_settings", "tmp_path")
        ]
        test.__signature__ = inspect.Signature(parameters)  # type: ignore[attr-defined]
        del test.__wrapped__  # pytest must see the fixtures above, not the property's `run`
        return test

    return decorate


def _budget(budget: int | str | None, settings: EnpsSettings) -> int:
    if budget is None:
        return settings.budget
    if isinstance(budget, str):
        return BUDGET_PRESETS[budget]
    return int(budget)


def _breaks(prop: Property, run: Run) -> str | None:
    """The property's failure message for ``run``, or None when it holds."""
    try:
        prop(run)
    except AssertionError as error:
        return str(error) or type(error).__name__
    return None


def hunt(
    prop: Property,
    model: Model,
    drive: Driver,
    settings: EnpsSettings,
    work: Path,
    *,
    budget: int | str | None = None,
    algorithm: str = "nsga2",
    candidates: int = 12,
    counterexamples: int = 3,
) -> str | None:
    """Search, check, minimise; the failure report, or None when no road breaks ``prop``."""
    from pytest_enps._plugin.driver import corpus_json
    from pytest_enps.search import SearchConfig, SimEvaluator, make_executor, search
    from pytest_enps.search.objectives import run_badness
    from pytest_enps.search.shrink import minimise_by, road_of_document

    evaluations = _budget(budget, settings)
    population = max(4, min(100, (evaluations // 5) // 4 * 4))
    config = SearchConfig(algorithm=algorithm, population=population, budget_evals=evaluations,
                          seed=settings.seed)  # fmt: skip
    evaluator = SimEvaluator.for_model(
        model.path, settings.binding, oob_tolerance=settings.oob_tolerance,
        weights=settings.weights,
    )  # fmt: skip
    # Inside a pytest-xdist worker the cores are already busy: search serially there.
    in_xdist = "PYTEST_XDIST_WORKER" in os.environ
    backend = "serial" if in_xdist and not settings.scheduler else "process"
    executor = make_executor(backend, settings.workers, settings.scheduler)
    out = work / "search"
    try:
        search(config, evaluator, out, executor=executor)
    finally:
        close = getattr(executor, "close", None)
        if callable(close):
            close()
    drive.state.searches[drive.state.current or "road"] = str(out)  # the report's search part

    documents = [json.loads(p.read_text()) for p in sorted(out.glob("test.*.json"))]
    documents = [d for d in documents if d.get("test_outcome") != "INVALID"]
    documents.sort(key=lambda d: (d.get("test_outcome") == "PASS", -float(d.get("badness", 0))))
    broken: list[tuple[Road, int]] = []
    for document in documents[:candidates]:
        road, seed = road_of_document(document), int(document.get("sim_seed", settings.seed))
        if _breaks(prop, drive(road, seed=seed)) is not None:
            broken.append((road, seed))
        if len(broken) == counterexamples:
            break
    if not broken:
        return None

    found: list[tuple[float, Run, str, DriveRecord]] = []
    for road, seed in broken:

        def still_breaks(roads: Any, seed: int = seed) -> list[bool]:
            return [_breaks(prop, drive(r, seed=seed)) is not None for r in roads]

        minimal, _genes, trail, runs, _ = minimise_by(road, still_breaks)
        run = drive(minimal, seed=seed)  # the last drive: its record is the counterexample
        message = _breaks(prop, run) or "the property fails"
        record = drive.last_record
        assert record is not None
        if any(item[3].corpus_file == record.corpus_file for item in found):
            continue  # two failing roads shrank to one minimal road: report it once
        drive.state.shrinks[record] = (corpus_json(road), list(trail))  # the report's history
        found.append((run_badness(run), run, f"{message}\n(minimised in {len(trail)} steps, "
                                           f"{runs} runs: {', '.join(trail) or 'already minimal'})",
                      record))  # fmt: skip
    found.sort(key=lambda item: -item[0])
    kept = list(reversed(found))
    drive.keep([item[3] for item in kept], [item[1] for item in kept])  # corpus + report
    lines = [
        f"search ({algorithm}, {evaluations} evaluations, seed {settings.seed}) found "
        f"{len(broken)} road(s) breaking the property; {len(found)} distinct minimal "
        "counterexample(s), most severe first:"
    ]
    for number, (_, _run, message, record) in enumerate(found, start=1):
        lines.append(f"\n{number}. {message}\n   road file: {record.corpus_file}")
    return "\n".join(lines)
