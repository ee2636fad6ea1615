"""The ``drive`` fixture's callable: road → :class:`~pytest_enps.sim.Run` for the model under test.

It knows the options (binding, weights, seed, OOB tolerance), remembers the last road each test
drove (the plugin turns a failing test's last road into a corpus file and a replay command),
and inside a Hypothesis test it notes a road summary and feeds :func:`hypothesis.target` with
the run's badness, so targeted search steers generation towards failures.
"""

from __future__ import annotations

import hashlib
import math
import re
import shlex
from collections.abc import Callable
from contextlib import suppress
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pytest_enps._plugin.settings import EnpsSettings
from pytest_enps.errors import EnpsError

if TYPE_CHECKING:
    from pytest_enps._plugin.assertions import RunContext
    from pytest_enps._plugin.corpus import CorpusRoad
    from pytest_enps.psystem import Model
    from pytest_enps.roads import Road
    from pytest_enps.scenarios import Scenario
    from pytest_enps.sim import Run

__all__ = [
    "DriveRecord",
    "DriveState",
    "Driver",
    "corpus_json",
    "corpus_name",
    "short_path",
    "test_prefix",
]


@dataclass(frozen=True)
class DriveRecord:
    """The last road a test drove, as plain data (it travels on reports under xdist)."""

    road_json: str
    corpus_file: str
    replay: str
    outcome: str
    description: str
    progress: float
    model_id: str
    model_path: str = ""


@dataclass
class DriveState:
    """Per-process plugin state: the test now running and what it drove."""

    current: str | None = None  # the node id of the test now running
    # corpus roads by (test prefix, road JSON): a road replayed from the corpus is driven at the
    # simulator seed it failed at, and a failure on it points at its own file (no duplicate)
    corpus: dict[tuple[str, str], CorpusRoad] = field(default_factory=dict)
    # per test: the roads that may explain a failure (see Driver.__call__)
    last: dict[str, list[DriveRecord]] = field(default_factory=dict)
    # the run of each record in `last` (for the HTML report; pruned with `last`)
    runs: dict[DriveRecord, Run] = field(default_factory=dict)
    # per Hypothesis test: the first road whose run did not pass, before shrinking
    first_failure: dict[str, DriveRecord] = field(default_factory=dict)
    # per test: the last road driven, whatever it was (a passing Hypothesis test keeps no
    # record in `last`, yet its report names the model)
    latest: dict[str, DriveRecord] = field(default_factory=dict)
    # per search test: its campaign's output folder
    searches: dict[str, str] = field(default_factory=dict)
    # per minimised counterexample: the road it was minimised from and the steps taken
    shrinks: dict[DriveRecord, tuple[str, list[str]]] = field(default_factory=dict)
    # per search test: its counterexamples' records with the property's message on each
    messages: dict[str, dict[DriveRecord, str]] = field(default_factory=dict)
    # per test: its passing drive with the least clearance (a green report's closest call)
    closest: dict[str, tuple[DriveRecord, Run, Road | Scenario]] = field(default_factory=dict)
    # node id -> the pytest command re-running that test with the session's options (set by
    # the hook module, which knows the command line); None: only `enps drive` replays
    rerun: Callable[[str], str | None] | None = None

    def replace(self, test: str, records: list[DriveRecord], runs: list[Run]) -> None:
        """Make ``records`` (with their runs) the test's roads, forgetting the old ones' runs."""
        for old in self.last.get(test, []):
            self.runs.pop(old, None)
        self.last[test] = list(records)
        self.runs.update(zip(records, runs, strict=True))

    def pop(self, test: str) -> tuple[list[DriveRecord], list[Run | None], DriveRecord | None]:
        """The test's records, their runs and its first failing road; forgets them all."""
        records = self.last.pop(test, [])
        return (
            records,
            [self.runs.pop(r, None) for r in records],
            self.first_failure.pop(test, None),
        )


def corpus_json(road: Road | Scenario) -> str:
    """The project JSON of ``road`` (a scenario's: a scenario document) without its provenance
    path, so that the same road read back from the corpus gives the same text."""
    from pytest_enps.jsonfiles import json_text
    from pytest_enps.roads.formats.project import project_document
    from pytest_enps.scenarios import Scenario, scenario_document

    if isinstance(road, Scenario) and not road.is_plain:
        document = scenario_document(road)
        document["road"]["source"] = None
    else:
        document = project_document(road.road if isinstance(road, Scenario) else road)
        document["source"] = None
    return json_text(document)


def safe_name(text: str) -> str:
    """``text`` with every run of characters other than word characters, ``.`` and ``-``
    replaced by ``-`` (file-name safe on every system)."""
    return re.sub(r"[^\w.-]+", "-", text).strip("-")


def corpus_name(prefix: str, model_id: str, seed: int, road_json: str) -> str:
    """``<test>--<model>--s<seed>--<hash>.json``: which test found the road, on which model and
    at which simulator seed (a replay needs it), and the road's content hash."""
    digest = hashlib.sha256(road_json.encode()).hexdigest()[:12]
    return f"{safe_name(prefix)}--{safe_name(model_id)}--s{seed}--{digest}.json"


def test_prefix(nodeid: str | None) -> str:
    """The corpus prefix of a test: module and test name (``test_lane--test_keeps_lane``;
    ``tests.lane.test_x--TestC.test_y`` below the root), so same-named tests in two files never
    share roads; parameters are left out, so a road failing on one model is replayed on all.
    The built-in suite of ``pytest MODEL.pep`` is ``keeps_lane`` (one suite per model id)."""
    if nodeid is None:
        return "road"
    path, _, names = nodeid.partition("::")
    if path.endswith(".pep"):
        return "keeps_lane"
    module = path.removesuffix(".py").replace("/", ".")
    return f"{module}--{names.split('[')[0].replace('::', '.')}"


class Driver:
    def __init__(
        self,
        model: Model,
        model_id: str,
        settings: EnpsSettings,
        state: DriveState,
        corpus: Path,
    ) -> None:
        from pytest_enps.sim import Limits
        from pytest_enps.sim.bindings import binding_for

        self.model = model
        self.model_id = model_id
        self.settings = settings
        self.state = state
        self.corpus = corpus
        self.last_record: DriveRecord | None = None
        self.binding = binding_for(model.path, settings.binding, settings.weights)
        self.limits = Limits(oob_tolerance=settings.oob_tolerance)
        # the runs a report may show record the P-system variables (about 8 % slower)
        self.recording = Limits(oob_tolerance=settings.oob_tolerance, record_variables=True)

    def __repr__(self) -> str:  # Hypothesis prints fixtures of failing examples: no address
        return f"drive[{self.model_id}]"

    def __call__(
        self, road: Road | Scenario, *, seed: int | None = None, **world_options: Any
    ) -> Run:
        """Drive ``road`` (or a scenario) once; ``seed`` defaults to ``--enps-seed`` (for a
        road replayed from the corpus, to the seed it failed at)."""
        from pytest_enps._plugin.assertions import RunContext, remember
        from pytest_enps.scenarios import Scenario
        from pytest_enps.sim import drive

        _check_road(road)
        road_json = corpus_json(road)
        test = self.state.current or "road"
        prefix = test_prefix(self.state.current)
        replayed = self.state.corpus.get((prefix, road_json))
        if seed is None:
            seed = replayed.seed if replayed and replayed.seed is not None else self.settings.seed
        limits = self.recording if _may_be_reported() else self.limits
        run = drive(road, self.model, binding=self.binding, seed=seed, limits=limits,
                    **world_options)  # fmt: skip
        same_file = replayed is not None and replayed.seed in (None, seed)
        path = (
            replayed.path
            if replayed is not None and same_file
            else self.corpus / corpus_name(prefix, self.model_id, seed, road_json)
        )
        replay = self.replay(path, seed, world_options)
        rerun = self.state.rerun(test) if self.state.rerun and self.state.current else None
        drawn = road.driven_road if isinstance(road, Scenario) else road  # the report's road
        context = RunContext(
            replay, self.settings.oob_tolerance, _summary(road), drawn, rerun or ""
        )
        remember(run, context)
        record = DriveRecord(
            road_json, str(path), replay, run.outcome, run.description, run.progress,
            self.model_id, str(self.model.path),
        )  # fmt: skip
        self.last_record = record
        self.state.latest[test] = record
        self._note_closest(test, record, run, road)
        final = _hypothesis_feedback(road, run, context)
        records = self.state.last.setdefault(test, [])
        if final is None:  # a plain test: its last road is the one to keep
            self.state.replace(test, [record], [run])
        elif final and record not in records:
            # Hypothesis replays each minimal failing example once more at the end ("final");
            # the examples it runs while shrinking or explaining are not failures to keep.
            records.append(record)
            self.state.runs[record] = run
        elif not final and not run.passed:
            # the road Hypothesis's shrinking starts from: the report's "original road"
            self.state.first_failure.setdefault(test, record)
        return run

    def _note_closest(
        self, test: str, record: DriveRecord, run: Run, road: Road | Scenario
    ) -> None:
        """Keep ``run`` as the test's closest call if it passed nearer a border than any
        passing drive of the test before it (the first of equals stays)."""
        if not run.passed or not math.isfinite(run.min_clearance):
            return
        known = self.state.closest.get(test)
        if known is None or run.min_clearance < known[1].min_clearance:
            self.state.closest[test] = (record, run, road)

    def drive_many(self, roads: list[Road], seeds: list[int]) -> list[Run]:
        """Drive ``roads`` in one batch (the compiled loop), with the options' binding and
        tolerance, remembering nothing: a search checking its property on every road."""
        from pytest_enps._plugin.assertions import RunContext, remember
        from pytest_enps.sim.batch import drive_many

        runs = drive_many(roads, self.model, binding=self.binding, seeds=seeds,
                          limits=self.limits)  # fmt: skip
        for road, run in zip(roads, runs, strict=True):
            remember(run, RunContext("", self.settings.oob_tolerance, _summary(road), road))
        return runs

    def keep(self, records: list[DriveRecord], runs: list[Run]) -> None:
        """Make ``records`` (driven as ``runs``) the roads the current test reports (and writes
        to the corpus) if it fails, instead of the last road driven."""
        self.state.replace(self.state.current or "road", records, runs)

    def replay(
        self, road_file: Path, seed: int, world_options: dict[str, Any] | None = None
    ) -> str:
        """The command that reproduces a run of this driver exactly: ``enps drive ...``, or
        with world options (which ``enps drive`` cannot set) the same episode from Python."""
        model, road = short_path(Path(self.model.path)), short_path(road_file)
        if world_options:
            return _python_replay(model, road, seed, self.settings, world_options)
        words = ["enps", "drive", model, "--road", road, "--seed", str(seed)]
        if self.settings.oob_tolerance:
            words += ["--oob-tolerance", repr(self.settings.oob_tolerance)]
        if self.settings.weights:
            words += ["--weights", short_path(self.settings.weights)]
        if self.settings.binding:
            words += ["--binding", short_path(self.settings.binding)]
        return shlex.join(words)


class DriveArgumentError(EnpsError, TypeError):
    """``drive`` was given something it cannot drive, write to the corpus and replay."""


def _check_road(road: object) -> None:
    __tracebackhide__ = True
    from pytest_enps.roads import Road
    from pytest_enps.scenarios import Scenario

    if not isinstance(road, Road | Scenario):
        raise DriveArgumentError(
            f"drive() takes a Road or Scenario, got {type(road).__name__}: a failing road must "
            "be written to the corpus and replayed; drive a World with "
            "pytest_enps.sim.drive(world, enps_model) instead"
        )


def _summary(road: Road | Scenario) -> str:
    """One line about a road (a scenario's, and what it adds), for failure messages and notes."""
    from pytest_enps.report.page import plural
    from pytest_enps.roads import road_features  # not at import: `pytest --help` loads this
    from pytest_enps.scenarios import Scenario

    if isinstance(road, Scenario):
        changed = ", ".join(f"{k}={v!r}" for k, v in road.perturbations.changed().items())
        added = f"; {plural(len(road.obstacles), 'obstacle')}; perturbations: {changed or 'none'}"
        return _summary(road.road) + added

    features = road_features(road)
    return (
        f"road: {plural(len(road.points), 'point')}, {road.length:.2f} m, "
        f"{plural(round(features.get('turns', 0)), 'turn')}, total turning "
        f"{features.get('total_turning_deg', 0.0):.0f} deg"
        + (f", genome {road.genome!r}" if road.genome is not None else "")
    )


def _python_replay(
    model: str, road: str, seed: int, settings: EnpsSettings, options: dict[str, Any]
) -> str:
    """A ``python -c`` command driving the episode with its world options, when every option
    is a literal (its repr reads back as itself); otherwise a note saying what is missing."""
    import ast

    try:
        literal = all(ast.literal_eval(repr(v)) == v for v in options.values())
    except (ValueError, SyntaxError):
        literal = False
    if not literal:
        names = ", ".join(sorted(options))
        return f"(no replay command: world options {names} are not literals)"
    keywords = "".join(f", {k}={v!r}" for k, v in sorted(options.items()))
    weights = f", weights={short_path(settings.weights)!r}" if settings.weights else ""
    binding = repr(short_path(settings.binding)) if settings.binding else "None"
    code = (
        "from pytest_enps.roads import read_road; from pytest_enps.sim import Limits, drive; "
        "from pytest_enps.sim.bindings import binding_for; "
        f"print(drive(read_road({road!r}), {model!r}, binding=binding_for({model!r}, {binding}"
        f"{weights}), seed={seed}, limits=Limits(oob_tolerance={settings.oob_tolerance!r})"
        f"{keywords}))"
    )
    return shlex.join(["python", "-c", code])


def short_path(path: Path) -> str:
    """``path`` relative to the working directory when it is below it (copy-pasteable)."""
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def _may_be_reported() -> bool:
    """Whether a failure of this run could reach the report: outside Hypothesis always, inside
    only on the final replay of a minimal example (not the hundreds of examples before it)."""
    from hypothesis.control import current_build_context, currently_in_test_context

    return not currently_in_test_context() or bool(current_build_context().is_final)


def _hypothesis_feedback(road: Road | Scenario, run: Run, context: RunContext) -> bool | None:
    """Note the road and target its badness; None outside Hypothesis, else whether this is the
    final replay of a failing example."""
    from hypothesis import note, target
    from hypothesis.control import current_build_context, currently_in_test_context
    from hypothesis.errors import InvalidArgument

    from pytest_enps._plugin.assertions import replay_lines
    from pytest_enps.search.objectives import run_badness

    if not currently_in_test_context():
        return None
    note(f"{_summary(road)} -> {run}\n{replay_lines(context)}")
    with suppress(InvalidArgument):  # several roads in one example: the first one steers
        target(run_badness(run), label="enps badness")
    return bool(current_build_context().is_final)
