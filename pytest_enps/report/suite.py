"""The report of a pytest session: metadata, the tests × models table (grouped by status), a
thumbnail per failing road (or, when nothing failed, the search's closest call), one page per
failure."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pytest_enps.report.case import Case, case_folder, write_case
from pytest_enps.report.closest import (
    CLOSEST_ROAD,
    DrivenCall,
    closest_call,
    closest_section,
    driven_section,
)
from pytest_enps.report.files import atomic_write
from pytest_enps.report.metadata import meta_table, models_table
from pytest_enps.report.page import badge, esc, page, plural, section, table
from pytest_enps.report.search import search_section
from pytest_enps.report.searchdata import SearchRun
from pytest_enps.report.thumbnail import card, cards

__all__ = ["TestResult", "results_table", "write_test_report"]


@dataclass(frozen=True)
class TestResult:
    """One cell of the table: ``test`` (row) on ``model`` (column); ``case`` when it failed."""

    test: str
    model: str
    status: str
    detail: str = ""
    case: Case | None = None


def results_table(results: Sequence[TestResult], links: Mapping[int, str]) -> str:
    """Tests × models; a failing cell links to its page (``links``: result index → href).
    One table per status (a row's worst cell), each in a ``<details>`` that hides or shows
    it: a filter without a script, the worst first."""
    tests = list(dict.fromkeys(r.test for r in results))
    models = list(dict.fromkeys(r.model for r in results))
    cells: dict[tuple[str, str], str] = {}
    worst: dict[str, str] = {}
    for number, result in enumerate(results):
        cell = badge(result.status)
        if number in links:
            cell = f'<a href="{esc(links[number])}">{cell}</a>'
        if result.detail:
            cell += f" <small>{esc(result.detail)}</small>"
        key = (result.test, result.model)
        cells[key] = f"{cells[key]}<br>{cell}" if key in cells else cell
        known = worst.get(result.test)
        if known is None or _rank(result.status) < _rank(known):
            worst[result.test] = result.status
    groups = []
    for status in sorted(set(worst.values()), key=_rank):
        rows = [[f"<code>{esc(t)}</code>", *(cells.get((t, m), "") for m in models)]
                for t in tests if worst[t] == status]  # fmt: skip
        told = plural(len(rows), "test")
        groups.append(f'<details open class="status"><summary>{badge(status)} {esc(told)}'
                      f"</summary>\n{table(['test', *models], rows)}\n</details>")  # fmt: skip
    return "\n".join(groups)


_WORST_FIRST = ("ERROR", "FAIL", "INVALID", "PASS")


def _rank(status: str) -> int:
    """Worst first; a status this list does not know after all of them."""
    return _WORST_FIRST.index(status) if status in _WORST_FIRST else len(_WORST_FIRST)


def _counts(results: Sequence[TestResult]) -> str:
    """``3 PASS, 1 FAIL``: one status per cell of the table (a test on a model), the worst of
    its roads, so a test failing on two roads counts once."""
    cells: dict[tuple[str, str], str] = {}
    rank = _rank
    for result in results:
        key = (result.test, result.model)
        known = cells.get(key)
        if known is None or rank(result.status) < rank(known):
            cells[key] = result.status
    counts = {s: list(cells.values()).count(s) for s in ("PASS", "FAIL", "ERROR", "INVALID")}
    return ", ".join(f"{n} {s}" for s, n in counts.items() if n) or "no lane-keeping test ran"


def _failure_card(link: str, result: TestResult) -> str:
    assert result.case is not None
    case = result.case
    return card(link, case.road, case.runs, case.colour_map(),
                f"{result.test} on {result.model}", result.status, result.detail,
                case.obstacles)  # fmt: skip


def write_test_report(
    out: Path,
    results: Sequence[TestResult],
    *,
    models: Mapping[str, Path],
    meta: Mapping[str, Any],
    generated: str | None = None,
    title: str = "pytest-enps report",
    searches: Sequence[SearchRun] = (),
    driven: Sequence[DrivenCall] = (),
) -> Path:
    """Write ``out/index.html`` and the failure pages; returns the index's path.  When nothing
    failed, the index shows the closest call: the passing road with the least clearance of
    the ``searches`` and of the tests' own passing drives (``driven``)."""
    links = {}
    with case_folder(out) as cases:
        for number, result in enumerate(results):
            if result.case is not None:
                links[number] = write_case(cases, result.case)
    summary = _counts(results)
    failures = [_failure_card(links[n], r) for n, r in enumerate(results) if n in links and r.case]
    parts = [
        section("Run", models_table(models), meta_table(meta)),
        section(f"Tests × models ({summary})", results_table(results, links)),
    ]
    if failures:
        colours: dict[str, str] = {}
        for result in results:
            if result.case is not None:
                colours.update({k: v for k, v in result.case.colour_map().items()
                                if k not in colours})  # fmt: skip
        parts.append(section("Failures", cards(failures, colours),
                             "<p>Each failing road with every model's trajectory (cross: "
                             "where it failed, dot: the end of the road). Click one for its "
                             "page.</p>"))  # fmt: skip
    elif all(r.status == "PASS" for r in results):
        parts.append(_closest(out, searches, models, driven))
    else:
        (out / CLOSEST_ROAD).unlink(missing_ok=True)
    if searches:
        parts.append(search_section(searches, base=out))
    text = page(title, "\n".join(p for p in parts if p), generated=generated)
    return atomic_write(out / "index.html", text)


def _closest(
    out: Path,
    searches: Sequence[SearchRun],
    models: Mapping[str, Path],
    driven: Sequence[DrivenCall],
) -> str:
    """The closest call's section ("" when no passing road is known): the campaigns' or a
    test's drive, whichever passed nearer a border (a campaign's on a tie)."""
    searched = closest_call(searches, models) if searches else None
    drive = min(driven, key=lambda c: c.clearance, default=None)
    if drive is not None and (searched is None or drive.clearance < searched.clearance):
        atomic_write(out / CLOSEST_ROAD, drive.road_json)
        return driven_section(drive)
    (out / CLOSEST_ROAD).unlink(missing_ok=True)  # an earlier report's: not this one's
    return closest_section(searched, out) if searched is not None else ""
