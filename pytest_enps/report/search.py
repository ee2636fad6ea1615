"""The report of ``enps search`` campaigns: progress, Pareto front, failures over
evaluations, distinct failures, and a page per minimised counterexample."""

from __future__ import annotations

import json
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pytest_enps.report.case import Case, Shrink, case_slug, write_case
from pytest_enps.report.files import atomic_write
from pytest_enps.report.metadata import meta_table, models_table
from pytest_enps.report.metaline import generated_line
from pytest_enps.report.page import badge, esc, page, section, table
from pytest_enps.report.searchdata import SearchRun, load_search_run
from pytest_enps.report.searchplots import failures_figure, pareto_figure, progress_figure
from pytest_enps.report.svg import svg_text
from pytest_enps.roads import Road

__all__ = ["counterexample_cases", "search_section", "write_search_report"]


def _or_dash(value: Any) -> str:
    return "–" if value is None else str(value)


def _summary_table(runs: Sequence[SearchRun]) -> str:
    rows = []
    for run in runs:
        s = run.summary
        timing = s.get("timing", {})
        hv = s.get("final_hypervolume")
        rows.append([
            esc(run.label), str(s.get("evaluations", "")), str(s.get("failures", "")),
            str(s.get("distinct_failures", "")), str(s.get("errors", "")),
            str(s.get("invalid", "")), f"{s.get('best_badness', float('nan')):.4f}",
            f"{hv:.4f}" if isinstance(hv, float) else "–",
            _or_dash(s.get("evaluations_to_first_failure")),
            f"{timing.get('elapsed_seconds', float('nan')):.1f}",
            str(s.get("config", {}).get("seed", "")),
        ])  # fmt: skip
    return table(
        ["campaign", "tests", "failures", "distinct", "errors", "invalid", "best badness",
         "hypervolume", "tests to 1st failure", "time (s)", "seed"],
        rows, numeric=tuple(range(1, 11)),
    )  # fmt: skip


def _distinct_table(run: SearchRun, limit: int = 30) -> str:
    by_id = {int(t["id"]): t for t in run.tests}
    rows = []
    for test_id in run.summary.get("distinct_failure_tests", [])[:limit]:
        test = by_id.get(int(test_id))
        if test is None:
            continue
        raw = test.get("features")
        features: dict[str, Any] = raw if isinstance(raw, dict) else {}
        rows.append([
            f"<code>test.{int(test_id):04d}.json</code>", badge(str(test.get("test_outcome"))),
            esc(test.get("description", "")), f"{float(test.get('badness', 0.0)):.3f}",
            f"{float(features.get('length', float('nan'))):.2f}",
            f"{float(features.get('total_turning_deg', float('nan'))):.0f}",
        ])  # fmt: skip
    return table(["test", "outcome", "description", "badness", "length (m)", "turning (°)"],
                 rows, numeric=(3, 4, 5))  # fmt: skip


def search_section(runs: Sequence[SearchRun], key: str = "search") -> str:
    """The search part of a report (also used by the experiment report)."""
    figures = [
        svg_text(progress_figure(runs), f"{key}-progress"),
        svg_text(pareto_figure(runs), f"{key}-pareto"),
        svg_text(failures_figure(runs), f"{key}-failures"),
    ]
    parts = [
        _summary_table(runs),
        f'<div class="figure">{figures[0]}</div>',
        f'<div class="figure" style="display:flex;flex-wrap:wrap;gap:8px">{figures[1]}'
        f"{figures[2]}</div>",
    ]
    for run in runs:
        count = run.summary.get("distinct_failures", 0)
        parts.append(f"<h3>Distinct failures of {esc(run.label)} ({count})</h3>")
        parts.append(_distinct_table(run))
    return section("Search", *parts, anchor=key)


def counterexample_cases(run: SearchRun, model: Path | None) -> list[Case]:
    """A page per minimised counterexample; with the model, each is driven again (with its
    seed, recording P-system variables) to show the trajectory."""
    from pytest_enps.search.shrink import road_of_document

    by_id = {int(t["id"]): t for t in run.tests}
    cases = []
    for entry in run.summary.get("counterexamples", []):
        test_id = int(entry["test_id"])
        path = run.folder / "counterexamples" / f"min.{test_id:04d}.json"
        if not path.is_file():
            continue
        document: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
        minimal = road_of_document(document)
        original = road_of_document(by_id[test_id]) if test_id in by_id else None
        seed = int(entry.get("seed", document.get("sim_seed", 0)))
        runs = {}
        label = Path(run.model).stem
        replay = []
        if model is not None:
            runs[label] = _drive(minimal, model, seed)
            replay.append(f"enps drive {model} --road {path} --seed {seed}")
        notes = [f"{entry.get('failure', '')}: {entry.get('description', '')}, "
                 f"minimised in {entry.get('runs', '?')} runs from test {test_id}"]  # fmt: skip
        if model is None:
            notes.append("Pass --model to `enps report` to drive it again and plot the run.")
        cases.append(Case(
            slug=case_slug(run.folder.name, f"min.{test_id:04d}"),
            title=f"{run.label}: counterexample from test {test_id}",
            road=minimal, runs=runs, notes=notes, replay=replay,
            shrink=Shrink(original, tuple(entry.get("trail", []))) if original else None,
            verdict=None if runs else str(entry.get("failure", "FAIL")).split(":")[0],
        ))  # fmt: skip
    return cases


def _drive(road: Road, model: Path, seed: int) -> Any:
    from pytest_enps.sim import Limits, drive

    return drive(road, model, seed=seed, limits=Limits(record_variables=True))


def write_search_report(
    out: Path,
    folders: Sequence[Path],
    *,
    models: Mapping[str, Path] | None = None,
    generated: str | None = None,
) -> Path:
    """Write the report of one or more campaign folders; ``models`` maps a campaign's model
    file name (``m1.pep``) to its path, to drive its counterexamples again."""
    started = time.monotonic()
    runs = [load_search_run(folder) for folder in folders]
    known = dict(models or {})
    parts = [section_models(known), search_section(runs)]
    items = []
    for run in runs:
        for case in counterexample_cases(run, known.get(run.model)):
            link = write_case(out, case).relative_to(out).as_posix()
            items.append(f'<li><a href="{esc(link)}">{esc(case.title)}</a> {badge(case.status)}'
                         f" {esc(case.notes[0] if case.notes else '')}</li>")  # fmt: skip
    if items:
        parts.append(section("Minimal counterexamples", "<ul>" + "\n".join(items) + "</ul>"))
    meta = {"campaigns": ", ".join(str(f) for f in folders)}
    parts.insert(0, section("Run", meta_table(meta)))
    line = generated_line(duration=time.monotonic() - started) if generated is None else generated
    text = page("pytest-enps search report", "\n".join(p for p in parts if p), generated=line)
    return atomic_write(out / "index.html", text)


def section_models(models: Mapping[str, Path]) -> str:
    return section("Models", models_table(models)) if models else ""
