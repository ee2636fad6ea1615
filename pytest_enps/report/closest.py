"""The closest call of a run in which nothing failed: of every road the search campaigns drove
(or, without a search, the lane-keeping tests drove), the one the robot passed with the least
clearance, and where on it that was.

A green report still shows the road that came nearest to breaking the property, so a reader
sees how much margin the controller had, not only that it passed.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pytest_enps.report.campaignruns import (
    campaign_road,
    campaign_scenario,
    drive_like_campaign,
)
from pytest_enps.report.colours import model_colours
from pytest_enps.report.page import esc, section
from pytest_enps.report.searchdata import SearchRun
from pytest_enps.report.thumbnail import thumbnail_svg
from pytest_enps.roads import Road
from pytest_enps.robot.epuck import EPUCK
from pytest_enps.sim.run import Run

__all__ = [
    "CLOSEST_ROAD",
    "ClosestCall",
    "DrivenCall",
    "closest_call",
    "closest_section",
    "driven_section",
    "nearest_border",
]


@dataclass(frozen=True)
class ClosestCall:
    """The passing road with the least clearance; ``run`` when its model could be driven."""

    campaign: SearchRun
    test: dict[str, Any]
    road: Road
    clearance: float  # m, as the campaign measured it
    run: Run | None = None

    @property
    def file(self) -> Path:
        return self.campaign.folder / f"test.{int(self.test['id']):04d}.json"

    def where(self) -> tuple[float, float, float] | None:
        """(fraction of the road, x, y) of the pose nearest a border, from the run."""
        return None if self.run is None else nearest_border(self.road, self.run)


def nearest_border(road: Road, run: Run) -> tuple[float, float, float] | None:
    """(fraction of ``road``, x, y) of the pose of ``run`` with the least clearance."""
    if len(run.poses) == 0:
        return None
    clearance = run.road_width / 2 - np.abs(run.lateral) - EPUCK.body_radius
    index = int(np.argmin(clearance))
    x, y = (float(v) for v in run.poses[index, :2])
    progress = float(road.locate(np.array([[x, y]]))[0][0]) / road.length
    return min(max(progress, 0.0), 1.0), x, y


@dataclass(frozen=True)
class DrivenCall:
    """The closest call of a run in which no search did better: of the passing drives of the
    lane-keeping tests, the one with the least clearance, as the process that drove it
    described it (the report need not drive it again: a test's world options are its own)."""

    test: str  # the table's row
    model: str
    road: Road
    road_json: str  # written beside the index (a passing road goes to no corpus)
    clearance: float  # m
    badness: float
    path: np.ndarray  # (n, 2): the trajectory's x, y (thinned)
    where: tuple[float, float, float] | None
    replay: str  # the command driving it again from the written road file, or ""


CLOSEST_ROAD = "closest-road.json"
"""The closest call's road file, beside the index."""


def _clearance(test: Mapping[str, Any]) -> float | None:
    summary = test.get("execution_summary")
    value = summary.get("min_clearance") if isinstance(summary, dict) else None
    return float(value) if isinstance(value, int | float) else None


def closest_call(campaigns: Sequence[SearchRun], models: Mapping[str, Path]) -> ClosestCall | None:
    """The closest call over ``campaigns`` (None when no passing road is recorded); the road
    is driven again with its campaign's settings when ``models`` (label → ``.pep``) holds a
    file of the campaign's model name."""
    best: tuple[float, SearchRun, dict[str, Any]] | None = None
    for campaign in campaigns:
        for test in campaign.tests:
            clearance = _clearance(test)
            if test.get("test_outcome") != "PASS" or clearance is None:
                continue
            if best is None or clearance < best[0]:
                best = (clearance, campaign, test)
    if best is None:
        return None
    clearance, campaign, test = best
    road = campaign_road(campaign.folder / f"test.{int(test['id']):04d}.json", test)
    model = next((p for p in models.values() if Path(p).name == campaign.model), None)
    run = None
    if model is not None:
        seed = int(test.get("sim_seed", 0))
        scenario = campaign_scenario(campaign.folder / f"test.{int(test['id']):04d}.json", test)
        run = drive_like_campaign(scenario, Path(model), seed, campaign.evaluator_settings)
    return ClosestCall(campaign, test, road, clearance, run)


def _told(
    badness: object, clearance: float, where: tuple[float, float, float] | None, unknown: str = ""
) -> str:
    """``badness 0.123, least clearance 4.2 mm at 43% of the road (x = …, ringed)``;
    ``unknown`` in place of where when that is not known."""
    at = (
        f" at {where[0]:.0%} of the road (x = {where[1]:.3f} m, y = {where[2]:.3f} m, ringed)"
        if where else unknown
    )  # fmt: skip
    told = f"badness {float(badness):.3f}, " if isinstance(badness, int | float) else ""
    return f"{told}least clearance {1000 * clearance:.1f} mm{at}"


def driven_section(call: DrivenCall) -> str:
    """The index's section for a drive's closest call (its road file written beside it)."""
    runs = {call.model: call.path}
    mark = (call.where[1], call.where[2]) if call.where else None
    svg = thumbnail_svg(call.road, runs, model_colours(runs), size=220, mark=mark,
                        title=f"closest call: {call.test} on {call.model}")  # fmt: skip
    replay = f" Replay: <code>{esc(call.replay)}</code>" if call.replay else ""
    text = (
        f"<p>Nothing failed. The closest call: <code>{esc(call.test)}</code> on "
        f'{esc(call.model)} (road <a href="{CLOSEST_ROAD}"><code>{CLOSEST_ROAD}</code></a>), '
        f"passed with {esc(_told(call.badness, call.clearance, call.where))}.{replay}</p>"
    )
    return section("Closest call", f'<div class="thumb">{svg}</div>', text, anchor="closest")


def closest_section(call: ClosestCall, base: Path) -> str:
    """The index's section: thumbnail, where, badness, the test file (linked from ``base``)."""
    label = Path(call.campaign.model).stem
    runs = {label: call.run} if call.run is not None else {}
    where = call.where()
    mark = (where[1], where[2]) if where else None
    svg = thumbnail_svg(call.road, runs, model_colours(runs), size=220, mark=mark,
                        title=f"closest call: {call.file.name}")  # fmt: skip
    link = os.path.relpath(call.file, base).replace(os.sep, "/")
    told = _told(call.test.get("badness"), call.clearance, where, " (pass the model to see where)")
    text = (
        f'<p>Nothing failed. The closest call: <a href="{esc(link)}"><code>'
        f"{esc(call.file.name)}</code></a> of {esc(call.campaign.label)}, passed with "
        f"{esc(told)}.</p>"
    )
    return section("Closest call", f'<div class="thumb">{svg}</div>', text, anchor="closest")
