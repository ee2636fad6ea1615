"""``pytest models/m2.pep``: a model file collected as the built-in lane-keeping suite.

The suite is the paper's experiment as tests: replay every corpus road of the suite, then a
Hypothesis property (the model keeps the lane and reaches the end on every valid road the
``roads()`` strategy draws, shrunk to a minimal failing road), then the same property hunted by
the NSGA-II search with ``--enps-search-budget`` evaluations (minimal counterexamples).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from pytest_enps.errors import EnpsError

__all__ = ["PepFile"]

KEEPS_LANE = "keeps_lane"


class PepFile(pytest.File):
    def collect(self) -> Iterator[pytest.Item]:
        from pytest_enps._plugin.corpus import corpus_roads
        from pytest_enps.plugin import corpus_dir
        from pytest_enps.psystem import load

        try:
            model = load(self.path)
        except EnpsError as error:
            raise self.CollectError(getattr(error, "one_line", str(error))) from None
        for road_file in corpus_roads(corpus_dir(self.config)):
            if road_file.name.startswith(f"{KEEPS_LANE}--{self.path.stem}--"):
                yield CorpusReplay.from_parent(
                    self, name=f"corpus[{road_file.stem}]", model=model, road_file=road_file
                )
        yield KeepsLane.from_parent(self, name=f"{KEEPS_LANE}[hypothesis]", model=model)
        yield NoFailingRoad.from_parent(self, name=f"{KEEPS_LANE}[search]", model=model)


class _ModelItem(pytest.Item):
    def __init__(self, *, model: Any, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.model = model

    def driver(self) -> Any:
        from pytest_enps._plugin.driver import Driver
        from pytest_enps.plugin import SETTINGS, STATE, corpus_dir

        return Driver(
            self.model, self.path.stem, self.config.stash[SETTINGS], self.config.stash[STATE],
            corpus_dir(self.config),
        )  # fmt: skip

    def reportinfo(self) -> tuple[Path, int, str]:
        return self.path, 0, self.name

    def repr_failure(self, excinfo: pytest.ExceptionInfo[BaseException], style: Any = None) -> str:
        from pytest_enps.testing import LaneKeepingError

        error = excinfo.value
        if isinstance(error, LaneKeepingError | EnpsError):
            # Hypothesis adds the failing example (and its notes) as exception notes.
            notes = getattr(error, "__notes__", [])
            return "\n".join([str(error), *notes])
        return str(super().repr_failure(excinfo, style=style))


class CorpusReplay(_ModelItem):
    """A committed minimal failing road, driven again (an explicit example: not shrunk)."""

    def __init__(self, *, road_file: Path, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.road_file = road_file

    def runtest(self) -> None:
        from pytest_enps.roads import read_road
        from pytest_enps.testing import assert_keeps_lane, assert_reaches_end

        run = self.driver()(read_road(self.road_file))
        assert_keeps_lane(run)
        assert_reaches_end(run)


class KeepsLane(_ModelItem):
    """On every valid road, the robot keeps the lane and reaches the end."""

    def runtest(self) -> None:
        from hypothesis import HealthCheck, Phase, given, settings

        from pytest_enps.roads import Road
        from pytest_enps.strategies import roads
        from pytest_enps.testing import assert_keeps_lane, assert_reaches_end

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

        keeps_lane()


def _keeps_lane_and_reaches_end(run: Any) -> None:
    from pytest_enps.testing import assert_keeps_lane, assert_reaches_end

    assert_keeps_lane(run)
    assert_reaches_end(run)


class NoFailingRoad(_ModelItem):
    """The search finds no road on which the robot leaves the lane or stops short."""

    def runtest(self) -> None:
        from pytest_enps._plugin.searching import hunt
        from pytest_enps.plugin import SETTINGS
        from pytest_enps.testing import LaneKeepingError

        work = self.config._tmp_path_factory.mktemp("enps-search")  # type: ignore[attr-defined]
        settings = self.config.stash[SETTINGS]
        failures = hunt(_keeps_lane_and_reaches_end, self.model, self.driver(), settings, work)
        if failures:
            raise LaneKeepingError(failures)
