"""A case's status is the worst outcome of its runs, on every page that shows it: an ERROR or a
FAIL among passes is never shown as PASS."""

from __future__ import annotations

import itertools
from dataclasses import replace
from pathlib import Path

import pytest

from pytest_enps.report.case import Case, case_folder, write_case
from pytest_enps.roads import Road
from pytest_enps.sim import Run, drive
from pytest_enps.sim.shapes import straight_spine, world_from_spine
from tests.sim.conftest import Constant

OUTCOMES = ("PASS", "FAIL", "ERROR", "INVALID")
#: Worst first: what a case with several runs shows.
SEVERITY = ("ERROR", "FAIL", "INVALID", "PASS")


@pytest.fixture(scope="module")
def passing() -> Run:
    world = world_from_spine(straight_spine(0.3))
    run = drive(world, Constant(2.0, 2.0), seed=0)
    assert run.outcome == "PASS"
    return run


def _case(passing: Run, outcomes: tuple[str, ...]) -> Case:
    runs = {
        f"m{i}": replace(passing, outcome=outcome, description=f"{outcome.lower()} run")
        for i, outcome in enumerate(outcomes)
    }
    road = Road.from_points([(0.0, 0.0), (0.15, 0.0), (0.3, 0.0)])
    return Case(slug="c", title="case", road=road, runs=runs)


@pytest.mark.parametrize(
    "outcomes",
    [c for n in (1, 2, 3) for c in itertools.product(OUTCOMES, repeat=n)],
    ids="-".join,
)
def test_the_status_is_the_worst_outcome_of_the_runs(
    passing: Run, outcomes: tuple[str, ...]
) -> None:
    expected = next(status for status in SEVERITY if status in outcomes)
    assert _case(passing, outcomes).status == expected


@pytest.mark.parametrize("outcome", OUTCOMES)
def test_the_case_page_shows_the_status_and_every_run_s_outcome(
    passing: Run, tmp_path: Path, outcome: str
) -> None:
    case = _case(passing, ("PASS", outcome, "PASS"))
    with case_folder(tmp_path) as folder:
        write_case(folder, case)
    page = (tmp_path / "cases" / "c.html").read_text()
    assert f"<title>case: {outcome}</title>" in page
    assert page.count(f'<span class="badge {outcome}">{outcome}</span>') >= 1
    assert f"{outcome.lower()} run" in page


def test_a_verdict_without_runs_is_shown_as_given(passing: Run) -> None:
    case = replace(_case(passing, ("PASS",)), runs={}, verdict="FAIL")
    assert case.status == "FAIL"
