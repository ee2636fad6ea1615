"""Search as a test: ``@search_roads`` runs NSGA-II over roads with the test body as the property.

The decorated function is a property of one closed-loop run::

    @search_roads(budget="quick")
    def test_no_road_makes_it_leave(run):
        assert_keeps_lane(run)

For each model, the test's corpus roads are replayed first (at their seeds, not minimised
again); then the search (the configured backend and budget) evaluates roads in batches, and
every road it evaluates is driven again here, in one batch per generation, and given to the
property.  A road breaking the property counts as a failure for the search's fitness (its
badness is raised to at least 1, a failure's), so the search climbs towards the property's
failures, not only lane departures.  The most severe breaking roads are minimised (a simplest
road that still breaks it, locally minimal) and the test fails with the true number of
breaking roads and the minimal counterexamples, most severe first, each with its replay
command.  They also go into the corpus.
"""

from __future__ import annotations

import functools
import inspect
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from pytest_enps._plugin.settings import EnpsSettings, budget_of
from pytest_enps.errors import EnpsInputError

if TYPE_CHECKING:
    from pytest_enps._plugin.corpus import CorpusRoad
    from pytest_enps._plugin.driver import Driver, DriveRecord
    from pytest_enps.report.searchdata import PropertyCounts
    from pytest_enps.roads import Road
    from pytest_enps.search import Evaluation, Executor
    from pytest_enps.sim import Run

__all__ = ["Found", "hunt", "search_roads"]

Property = Callable[["Run"], object]
T = TypeVar("T")
R = TypeVar("R")
_ALGORITHMS = ("nsga2", "random")  # pytest_enps.search.ALGORITHMS, without importing DEAP here


def search_roads(
    budget: int | str | None = None,
    *,
    algorithm: str = "nsga2",
    candidates: int = 12,
    counterexamples: int = 3,
) -> Callable[[Property], Callable[..., None]]:
    """Turn a property of a :class:`~pytest_enps.sim.Run` into a search-based test.

    ``budget``: evaluations, or a preset name (``quick``, ``thorough``, ``paper``); default
    ``--enps-search-budget``.  ``algorithm``: ``nsga2`` or ``random``.  The property is checked
    on every road the search evaluates; the breaking ones are minimised, most severe first,
    until ``counterexamples`` distinct minimal roads are found (two may shrink to one) or
    ``candidates`` roads were minimised.  Bad arguments are an
    :class:`~pytest_enps.errors.EnpsInputError` when the decorator is applied.
    """
    if budget is not None:
        try:
            budget_of(budget)
        except EnpsInputError as error:
            raise EnpsInputError(f"@search_roads(budget=...): {error.message}") from None
    if algorithm not in _ALGORITHMS:
        raise EnpsInputError(
            f"@search_roads(algorithm=...): expected one of {', '.join(_ALGORITHMS)}, "
            f"got {algorithm!r}"
        )
    for name, value in (("candidates", candidates), ("counterexamples", counterexamples)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise EnpsInputError(
                f"@search_roads({name}=...): expected a whole number ≥ 1, got {value!r}"
            )

    def decorate(prop: Property) -> Callable[..., None]:
        if not callable(prop):
            raise EnpsInputError(f"@search_roads decorates a function, got {prop!r}")

        @functools.wraps(prop)
        def test(request: Any, drive: Driver, enps_settings: EnpsSettings,
                 tmp_path: Path) -> None:  # fmt: skip
            __tracebackhide__ = True  # the traceback shows the property's failing line
            from pytest_enps._plugin.session import corpus_roads_of

            replay = corpus_roads_of(request.config, request.node.nodeid)
            found = hunt(prop, drive, enps_settings, tmp_path, budget=budget,
                         algorithm=algorithm, candidates=candidates,
                         counterexamples=counterexamples, replay=replay,
                         name=getattr(prop, "__name__", "the property"))  # fmt: skip
            if found is None:
                return
            try:  # the most severe counterexample once more: the property fails in its code
                prop(found.worst)
            except AssertionError as error:
                error.add_note(found.note)
                raise
            from pytest_enps._plugin.assertions import LaneKeepingError

            raise LaneKeepingError(found.text)  # it held this time: the search's word stands

        # pytest must see these fixtures (drive brings enps_model, so the test runs once per
        # model), not the property's `run`
        parameters = [
            inspect.Parameter(name, inspect.Parameter.POSITIONAL_OR_KEYWORD)
            for name in ("request", "drive", "enps_settings", "tmp_path")
        ]
        test.__signature__ = inspect.Signature(parameters)  # type: ignore[attr-defined]
        del test.__wrapped__
        return test

    return decorate


@dataclass(frozen=True)
class Found:
    """A search's failure: its report, the most severe counterexample's run, and the report
    as a note to the property's own failure on that run."""

    text: str
    worst: Run
    note: str  # the text without the first counterexample's message (raised with it)


def _breaks(prop: Property, run: Run) -> str | None:
    """The property's failure message for ``run``, or None when it holds."""
    try:
        prop(run)
    except AssertionError as error:
        return str(error) or type(error).__name__
    return None


@dataclass(frozen=True)
class _Breaking:
    """A road of the campaign that breaks the property."""

    test_id: int
    road: Road
    seed: int
    badness: float  # as the search saw it (at least 1)
    run_badness: float  # the run's own (below 1 for a run that kept the lane): breaks ties
    descriptor: tuple[float, ...]  # the road's heading profile: tells near-copies apart


class _PropertyCheck:
    """An executor around the campaign's: every generation's evaluations come back through
    here (in this process) and each valid road is driven again in one batch and given to the
    property.  A breaking road becomes a failure for the search: outcome ``FAIL`` (with the
    property's message when the run itself passed) and badness at least 1.  The search itself
    is untouched: this only rewrites the plain results it is handed."""

    def __init__(self, inner: Executor, prop: Property, drive: Driver) -> None:
        self.inner = inner
        self.prop = prop
        self.drive = drive
        self.breaking: list[_Breaking] = []
        self.checked = 0
        self.departed = 0  # runs that did not pass (left the lane, stuck, timeout, error)
        self.departed_breaking = 0  # those of them that break the property too

    @property
    def workers(self) -> int:
        return self.inner.workers

    @property
    def label(self) -> str:
        return self.inner.label

    def close(self) -> None:
        self.inner.close()

    def map(self, fn: Callable[[T], R], batches: Sequence[T]) -> list[R]:
        results = self.inner.map(fn, batches)
        return [self._check(batch) for batch in results]  # type: ignore[arg-type]

    def _check(self, evaluations: list[Evaluation]) -> Any:
        from pytest_enps.search.shrink import road_of_document

        valid = [e for e in evaluations if e.valid]
        roads = [road_of_document(e.document) for e in valid]
        seeds = [int(e.document["sim_seed"]) for e in valid]
        runs = self.drive.drive_many(roads, seeds)
        self.checked += len(valid)
        changed: dict[int, Evaluation] = {}
        for evaluation, road, seed, run in zip(valid, roads, seeds, runs, strict=True):
            if run.outcome != evaluation.outcome:  # the same episode, or the report would lie
                raise RuntimeError(
                    f"test {evaluation.test_id}: {run.outcome} here but {evaluation.outcome} on "
                    "the search's worker; the model, binding or tolerance differ"
                )
            message = _breaks(self.prop, run)
            self.departed += not run.passed
            if message is None:
                continue
            self.departed_breaking += not run.passed
            badness = max(evaluation.badness, 1.0)
            self.breaking.append(_Breaking(evaluation.test_id, road, seed, badness,
                                           evaluation.badness, evaluation.descriptor))  # fmt: skip
            outcome, description = evaluation.outcome, evaluation.description
            if outcome == "PASS":
                outcome = "FAIL"
                description = f"property broken: {message.splitlines()[0]}"
            document = {**evaluation.document, "test_outcome": outcome,
                        "description": description, "badness": badness,
                        "property": message.splitlines()[0]}  # fmt: skip
            changed[evaluation.test_id] = replace(
                evaluation, outcome=outcome, description=description, badness=badness,
                document=document,
            )  # fmt: skip
        return [changed.get(e.test_id, e) for e in evaluations]

    def counts(self, name: str) -> PropertyCounts:
        """What the property said over the campaign: the report's and the message's counts
        (distinct breaking roads by the search's own rule for distinct failures)."""
        from pytest_enps.report.searchdata import PropertyCounts
        from pytest_enps.search import distinct_failures

        breaking = sorted(self.breaking, key=lambda b: b.test_id)
        records = [{"outcome": "FAIL", "descriptor": b.descriptor or None, "test_id": b.test_id}
                   for b in breaking]  # fmt: skip
        return PropertyCounts(
            name, self.checked, tuple(b.test_id for b in breaking),
            tuple(distinct_failures(records)), self.departed, self.departed_breaking,
        )  # fmt: skip


def _search(
    prop: Property, drive: Driver, settings: EnpsSettings, out: Path, evaluations: int,
    algorithm: str,
) -> _PropertyCheck:  # fmt: skip
    """Run the campaign into ``out`` with the property checked on every road."""
    from pytest_enps.search import SearchConfig, SimEvaluator, make_executor, search

    population = max(4, min(100, (evaluations // 5) // 4 * 4))
    config = SearchConfig(algorithm=algorithm, population=population, budget_evals=evaluations,
                          seed=settings.seed)  # fmt: skip
    evaluator = SimEvaluator.for_model(
        drive.model.path, settings.binding, oob_tolerance=settings.oob_tolerance,
        weights=settings.weights,
    )  # fmt: skip
    # Inside a pytest-xdist worker the cores are already busy: search serially there.
    in_xdist = "PYTEST_XDIST_WORKER" in os.environ
    backend = "serial" if in_xdist and not settings.scheduler else "process"
    check = _PropertyCheck(make_executor(backend, settings.workers, settings.scheduler), prop,
                           drive)  # fmt: skip
    try:
        search(config, evaluator, out, executor=check)
    finally:
        check.close()
    return check


def _minimise(
    prop: Property, drive: Driver, road: Road, seed: int
) -> tuple[Run, str, DriveRecord, list[str], int]:
    """The simplest road still breaking ``prop`` at ``seed``: (run, message, record, trail,
    runs); the last drive is the counterexample's, so its record is the road to keep."""
    from pytest_enps.search.shrink import minimise_by

    def still_breaks(roads: Any) -> list[bool]:
        runs = drive.drive_many(list(roads), [seed] * len(roads))
        return [_breaks(prop, run) is not None for run in runs]

    minimal, _genes, trail, runs, _ = minimise_by(road, still_breaks)
    run = drive(minimal, seed=seed)
    record = drive.last_record
    assert record is not None
    return run, _breaks(prop, run) or "the property fails", record, list(trail), runs


def hunt(
    prop: Property,
    drive: Driver,
    settings: EnpsSettings,
    work: Path,
    *,
    budget: int | str | None = None,
    algorithm: str = "nsga2",
    candidates: int = 12,
    counterexamples: int = 3,
    replay: Sequence[CorpusRoad] = (),
    name: str = "the property",
) -> Found | None:
    """Replay, search, check, minimise; the failure, or None when no road breaks ``prop``
    (called ``name`` in the report: the test's name)."""
    __tracebackhide__ = True
    from pytest_enps._plugin.driver import corpus_json
    from pytest_enps.search.objectives import run_badness

    evaluations = settings.budget if budget is None else budget_of(budget)[0]
    found: list[tuple[float, Run, str, DriveRecord]] = []
    replayed = 0
    for entry in replay:  # explicit examples: replayed at their seed, never minimised again
        run = drive(entry.road)
        message = _breaks(prop, run)
        if message is not None:
            replayed += 1
            assert drive.last_record is not None
            found.append((run_badness(run), run, f"{message}\n(corpus road, replayed first)",
                          drive.last_record))  # fmt: skip

    from pytest_enps.jsonfiles import write_json
    from pytest_enps.report.page import plural
    from pytest_enps.report.searchdata import PROPERTY_FILE

    out = work / "search"
    check = _search(prop, drive, settings, out, evaluations, algorithm)
    counts = check.counts(name)
    write_json(out / PROPERTY_FILE, counts.to_document())
    drive.state.searches[drive.state.current or "road"] = str(out)  # the report's search part
    breaking = sorted(check.breaking, key=lambda b: (-b.badness, -b.run_badness, b.test_id))
    if not breaking and not found:
        return None

    minimal: set[str] = set()  # the search's distinct minimal roads (by corpus file)
    for candidate in breaking[:candidates]:
        if len(minimal) == counterexamples:
            break
        run, message, record, trail, runs = _minimise(prop, drive, candidate.road, candidate.seed)
        if record.corpus_file in minimal:
            continue  # two breaking roads shrank to one minimal road: report it once
        minimal.add(record.corpus_file)
        if any(item[3].corpus_file == record.corpus_file for item in found):
            continue  # a corpus road again: reported (and kept) once, as the replay
        drive.state.shrinks[record] = (corpus_json(candidate.road), trail)  # the report's history
        steps = ", ".join(trail) or "already minimal"
        found.append((run_badness(run), run, f"{message}\n(minimised from search test "
                      f"{candidate.test_id} in {plural(len(trail), 'step')}, "
                      f"{plural(runs, 'run')}: {steps})", record))  # fmt: skip
    found.sort(key=lambda item: -item[0])
    kept = list(reversed(found))
    drive.keep([item[3] for item in kept], [item[1] for item in kept])  # corpus + report
    # the report's cells: each counterexample with what the property said about it
    drive.state.messages[drive.state.current or "road"] = {
        item[3]: item[2].splitlines()[0] for item in found
    }
    departures = ""  # said when they are not the very roads breaking the property
    if check.departed != len(breaking) or check.departed_breaking != check.departed:
        departures = f" ({counts.departures()})"
    lines = [
        f"search ({algorithm}, {plural(evaluations, 'evaluation')}, seed {settings.seed}, "
        f"{check.label}): {counts.breaks()}{departures}"
        + (
            f", and {replayed} of {plural(len(replay), 'corpus road')} replayed first"
            if replay
            else ""
        )
        + f"; {plural(len(found), 'distinct counterexample')}, most severe first:"
    ]
    entries = [
        f"\n{number}. (badness {badness:.4f}) {message}\n   road file: {record.corpus_file}"
        for number, (badness, _run, message, record) in enumerate(found, start=1)
    ]
    # raised as the property's own failure on the first one: its message is not repeated
    badness, _run, message, record = found[0]
    first = (
        f"\n1. (badness {badness:.4f}) the failure above {message.splitlines()[-1]}\n"
        f"   road file: {record.corpus_file}"
    )
    return Found(
        "\n".join([*lines, *entries]), found[0][1], "\n".join([*lines, first, *entries[1:]])
    )
