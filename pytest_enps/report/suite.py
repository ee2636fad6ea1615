"""The report of a pytest session: metadata, the tests × models table, one page per failure."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pytest_enps.report.case import Case, case_folder, write_case
from pytest_enps.report.files import atomic_write
from pytest_enps.report.metadata import meta_table, models_table
from pytest_enps.report.page import badge, esc, page, section, table
from pytest_enps.report.search import search_section
from pytest_enps.report.searchdata import SearchRun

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
    """Tests × models; a failing cell links to its page (``links``: result index → href)."""
    tests = list(dict.fromkeys(r.test for r in results))
    models = list(dict.fromkeys(r.model for r in results))
    cells: dict[tuple[str, str], str] = {}
    for number, result in enumerate(results):
        cell = badge(result.status)
        if number in links:
            cell = f'<a href="{esc(links[number])}">{cell}</a>'
        if result.detail:
            cell += f" <small>{esc(result.detail)}</small>"
        key = (result.test, result.model)
        cells[key] = f"{cells[key]}<br>{cell}" if key in cells else cell
    rows = [[f"<code>{esc(t)}</code>", *(cells.get((t, m), "") for m in models)] for t in tests]
    return table(["test", *models], rows)


_WORST_FIRST = ("ERROR", "FAIL", "INVALID", "PASS")


def _counts(results: Sequence[TestResult]) -> str:
    """``3 PASS, 1 FAIL``: one status per cell of the table (a test on a model), the worst of
    its roads, so a test failing on two roads counts once."""
    cells: dict[tuple[str, str], str] = {}
    rank = _WORST_FIRST.index
    for result in results:
        key = (result.test, result.model)
        known = cells.get(key)
        if known is None or rank(result.status) < rank(known):
            cells[key] = result.status
    counts = {s: list(cells.values()).count(s) for s in ("PASS", "FAIL", "ERROR", "INVALID")}
    return ", ".join(f"{n} {s}" for s, n in counts.items() if n) or "no lane-keeping test ran"


def write_test_report(
    out: Path,
    results: Sequence[TestResult],
    *,
    models: Mapping[str, Path],
    meta: Mapping[str, Any],
    generated: str | None = None,
    title: str = "pytest-enps report",
    searches: Sequence[SearchRun] = (),
) -> Path:
    """Write ``out/index.html`` and the failure pages; returns the index's path."""
    links = {}
    with case_folder(out) as cases:
        for number, result in enumerate(results):
            if result.case is not None:
                links[number] = write_case(cases, result.case)
    summary = _counts(results)
    failures = [
        f'<li><a href="{esc(links[n])}">{esc(r.test)} on {esc(r.model)}</a>: '
        f"{badge(r.status)} {esc(r.detail)}</li>"
        for n, r in enumerate(results) if n in links
    ]  # fmt: skip
    parts = [
        section("Run", models_table(models), meta_table(meta)),
        section(f"Tests × models ({summary})", results_table(results, links)),
    ]
    if failures:
        parts.append(section("Failures", "<ul>" + "\n".join(failures) + "</ul>"))
    if searches:
        parts.append(search_section(searches))
    text = page(title, "\n".join(parts), generated=generated)
    return atomic_write(out / "index.html", text)
