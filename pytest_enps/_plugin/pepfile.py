"""``pytest --enps-model m2.pep`` (or ``pytest m2.pep``): the model's built-in lane-keeping suite.

The suite is the paper's experiment as tests: replay every corpus road of the suite, then a
Hypothesis property (the model keeps the lane and reaches the end on every valid road the
``roads()`` strategy draws, shrunk to a minimal failing road), then the same property hunted by
the NSGA-II search with ``--enps-search-budget`` evaluations (minimal counterexamples).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest
from _pytest._code.code import ReprFileLocation, TerminalRepr
from _pytest._io import TerminalWriter

from pytest_enps.errors import EnpsError

if TYPE_CHECKING:
    from pytest_enps._plugin.corpus import CorpusRoad

__all__ = ["BuiltinItem", "CorpusReplay", "KeepsLane", "NoFailingRoad", "PepFile"]

KEEPS_LANE = "keeps_lane"


class PepFile(pytest.File):
    def __init__(self, *, model_id: str, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.model_id = model_id  # unique among the session's models (settings.suites)

    def collect(self) -> Iterator[pytest.Item]:
        from pytest_enps._plugin.driver import safe_name
        from pytest_enps._plugin.session import CORPUS
        from pytest_enps.psystem import load

        try:
            model = load(self.path)
        except EnpsError as error:
            raise self.CollectError(getattr(error, "one_line", str(error))) from None
        common = {"model": model, "model_id": self.model_id}
        for entry in self.config.stash.get(CORPUS, []):
            if entry.prefix == KEEPS_LANE and entry.model == safe_name(self.model_id):
                yield CorpusReplay.from_parent(
                    self, name=f"corpus[{entry.path.stem}]", entry=entry, **common
                )
        yield KeepsLane.from_parent(self, name=f"{KEEPS_LANE}[hypothesis]", **common)
        yield NoFailingRoad.from_parent(self, name=f"{KEEPS_LANE}[search]", **common)


class BuiltinItem(pytest.Item):
    """A test of the built-in suite: its failures replay with ``enps drive``."""

    def __init__(self, *, model: Any, model_id: str, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.model = model
        self.model_id = model_id

    def driver(self) -> Any:
        from pytest_enps._plugin.driver import Driver
        from pytest_enps._plugin.session import SETTINGS, STATE, corpus_dir

        return Driver(
            self.model, self.model_id, self.config.stash[SETTINGS], self.config.stash[STATE],
            corpus_dir(self.config),
        )  # fmt: skip

    def reportinfo(self) -> tuple[Path, int, str]:
        return self.path, 0, self.name

    def repr_failure(
        self, excinfo: pytest.ExceptionInfo[BaseException], style: Any = None
    ) -> str | TerminalRepr:
        from pytest_enps._plugin.assertions import LaneKeepingError

        error = excinfo.value
        if isinstance(error, LaneKeepingError | EnpsError):
            # Hypothesis adds the failing example (and the drive's notes) as exception notes;
            # the error's message already says the road and the replay: not twice
            notes = [n for n in getattr(error, "__notes__", []) if not _drive_note(n)]
            return _Failure(self, "\n".join([str(error), *notes]))
        return str(super().repr_failure(excinfo, style=style))


def _drive_note(note: str) -> bool:
    return note.startswith("road: ") and "\nreplay: " in note


class _Failure(TerminalRepr):
    """A built-in test's failure: the full text in the failure section, and its first line
    (what failed) as the short summary's one line, on CI too (pytest prints the whole crash
    message there)."""

    def __init__(self, item: pytest.Item, text: str) -> None:
        self.text = text
        first = text.splitlines()[0] if text else "failed"
        self.reprcrash = ReprFileLocation(str(item.path), 0, first)

    def toterminal(self, tw: TerminalWriter) -> None:
        for line in self.text.splitlines():
            tw.line(line)

    def __str__(self) -> str:  # under xdist the report travels as this text
        return self.text


class CorpusReplay(BuiltinItem):
    """A committed minimal failing road, driven again (an explicit example: not shrunk)."""

    def __init__(self, *, entry: CorpusRoad, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.entry = entry

    def runtest(self) -> None:
        from pytest_enps._plugin.assertions import assert_keeps_lane, assert_reaches_end

        # the driver finds the entry by road: its seed, and its own file for the failure
        run = self.driver()(self.entry.road)
        assert_keeps_lane(run)
        assert_reaches_end(run)


class KeepsLane(BuiltinItem):
    """On every valid road, the robot keeps the lane and reaches the end."""

    def runtest(self) -> None:
        from hypothesis import HealthCheck, Phase, given, settings

        from pytest_enps._plugin.assertions import assert_keeps_lane, assert_reaches_end
        from pytest_enps.roads import Road
        from pytest_enps.strategies import roads

        drive = self.driver()

        # The active profile decides the examples; the "explain" phase would only add noise
        # (which lines of the simulator ran) to the counterexample.
        phases = [p for p in settings().phases if p is not Phase.explain]

        @settings(deadline=None, suppress_health_check=[HealthCheck.too_slow], phases=phases)
        @given(road=roads())
        def keeps_lane(road: Road) -> None:
            run = drive(road)
            assert_keeps_lane(run)
            assert_reaches_end(run)

        # A key of its own per item (as Hypothesis's pytest plugin gives parametrised tests):
        # otherwise every model's suite shares one database entry and overwrites its failures.
        keeps_lane.hypothesis.inner_test._hypothesis_internal_add_digest = (  # type: ignore[attr-defined]
            self.nodeid.encode()
        )
        keeps_lane()


def _keeps_lane_and_reaches_end(run: Any) -> None:
    from pytest_enps._plugin.assertions import assert_keeps_lane, assert_reaches_end

    assert_keeps_lane(run)
    assert_reaches_end(run)


class NoFailingRoad(BuiltinItem):
    """The search finds no road on which the robot leaves the lane or stops short."""

    def runtest(self) -> None:
        from pytest_enps._plugin.assertions import LaneKeepingError
        from pytest_enps._plugin.searching import hunt
        from pytest_enps._plugin.session import SETTINGS

        work = self.config._tmp_path_factory.mktemp("enps-search")  # type: ignore[attr-defined]
        settings = self.config.stash[SETTINGS]
        # no corpus replay here: the suite's corpus[...] items replay this search's roads
        found = hunt(_keeps_lane_and_reaches_end, self.driver(), settings, work, replay=[],
                     name="the lane-keeping property")  # fmt: skip
        if found is not None:
            raise LaneKeepingError(found.text)
