"""The report of ``enps search`` campaigns: progress, Pareto front, failures over
evaluations, distinct failures, and a page per minimised counterexample."""

from __future__ import annotations

import hashlib
import os
import shlex
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsInputError
from pytest_enps.report.campaignruns import (
    campaign_road,
    campaign_scenario,
    drive_like_campaign,
    scenario_summary,
    sim_seed,
)
from pytest_enps.report.case import Case, Shrink, case_folder, case_slug, write_case
from pytest_enps.report.closest import closest_call, closest_section
from pytest_enps.report.files import atomic_write
from pytest_enps.report.metadata import meta_table, models_table
from pytest_enps.report.metaline import generated_line
from pytest_enps.report.page import badge, esc, page, plural, section, table
from pytest_enps.report.searchdata import SearchRun, load_search_run, read_json
from pytest_enps.report.searchplots import failures_figure, pareto_figure, progress_figure
from pytest_enps.report.svg import svg_text
from pytest_enps.report.thumbnail import card, cards
from pytest_enps.roads.formats.sbst import EXTENSION

__all__ = [
    "campaign_times",
    "counterexample_cases",
    "search_section",
    "write_search_report",
]


def _runs(count: Any) -> str:
    """``1 run``, ``12 runs``; ``? runs`` when the summary does not say."""
    return plural(count, "run") if isinstance(count, int) else "? runs"


def _or_blank(value: Any) -> str:
    return "" if value is None else str(value)


def _or_dash(value: Any) -> str:
    return "–" if value is None else str(value)


def _summary_table(runs: Sequence[SearchRun]) -> str:
    rows = []
    for run in runs:
        s = run.summary
        hv = s.get("final_hypervolume")
        best = s.get("best_badness")
        rows.append([
            esc(run.label), str(s.get("evaluations", "")), _or_blank(run.failures),
            _or_blank(run.distinct_count),
            str(s.get("errors", "")),
            str(s.get("invalid", "")), "–" if best is None else f"{best:.4f}",
            "–" if hv is None else f"{hv:.4f}",
            _or_dash(s.get("evaluations_to_first_failure")),
            str((s.get("config") or {}).get("seed", "")),
        ])  # fmt: skip
    # no wall-clock column: two reports of one campaign differ only in their generated line,
    # where campaign_times puts the durations
    return table(
        ["campaign", "tests", "failures", "distinct", "errors", "invalid", "best badness",
         "hypervolume", "tests to 1st failure", "seed"],
        rows, numeric=tuple(range(1, 10)),
    )  # fmt: skip


def campaign_times(runs: Sequence[SearchRun]) -> dict[str, str]:
    """Each campaign's wall-clock time, for the generated line (it varies from run to run)."""
    times = {}
    for run in runs:
        elapsed = (run.summary.get("timing") or {}).get("elapsed_seconds")
        if isinstance(elapsed, int | float):
            times[f"search {run.label}"] = f"{elapsed:.1f} s"
    return times


def _file_link(file: Path, base: Path | None) -> str:
    """``<code>test.0004.json</code>``, linked (relative to the page's folder ``base``)."""
    code = f"<code>{esc(file.name)}</code>"
    if base is None:
        return code
    href = os.path.relpath(file, base).replace(os.sep, "/")
    return f'<a href="{esc(href)}">{code}</a>'


def _distinct_table(run: SearchRun, limit: int = 30, base: Path | None = None) -> str:
    by_id = {int(t["id"]): t for t in run.tests}
    chosen = [by_id[int(t)] for t in run.distinct_failure_tests[:limit] if int(t) in by_id]
    scenarios = any(EXTENSION in test for test in chosen)  # a scenario campaign's column
    rows = []
    for test_id in run.distinct_failure_tests[:limit]:
        test = by_id.get(int(test_id))
        if test is None:
            continue
        raw = test.get("features")
        features: dict[str, Any] = raw if isinstance(raw, dict) else {}
        rows.append([
            _file_link(run.folder / f"test.{int(test_id):04d}.json", base),
            badge(str(test.get("test_outcome"))),
            esc(test.get("description", "")), f"{float(test.get('badness', 0.0)):.3f}",
            f"{float(features.get('length', float('nan'))):.2f}",
            f"{float(features.get('total_turning_deg', float('nan'))):.0f}",
        ])  # fmt: skip
        if scenarios:
            path = run.folder / f"test.{int(test_id):04d}.json"
            rows[-1].append(esc(scenario_summary(campaign_scenario(path, test)) or "–"))
    header = ["test", "outcome", "description", "badness", "length (m)", "turning (°)"]
    return table(header + ["scenario"] * scenarios, rows, numeric=(3, 4, 5))


def search_section(runs: Sequence[SearchRun], key: str = "search", base: Path | None = None) -> str:
    """The search part of a report (also used by the experiment report); ``base``: the
    folder of the page, to link the test files from."""
    figures = [
        svg_text(progress_figure(runs), f"{key}-progress"),
        svg_text(pareto_figure(runs), f"{key}-pareto"),
        svg_text(failures_figure(runs), f"{key}-failures"),
    ]
    parts = [
        _summary_table(runs),
        *(_property_note(run) for run in runs if run.property_counts is not None),
        f'<div class="figure">{figures[0]}</div>',
        f'<div class="figure" style="display:flex;flex-wrap:wrap;gap:8px">{figures[1]}'
        f"{figures[2]}</div>",
    ]
    for run in runs:
        count = run.distinct_count or 0
        if run.property_counts is not None:
            what, none = f"roads breaking {run.property_counts.name}", "no road broke the property"
        else:
            what, none = "failures", "every road passed or was invalid"
        parts.append(f"<h3>Distinct {esc(what)} of {esc(run.label)} ({count})</h3>")
        parts.append(_distinct_table(run, base=base) if count else f"<p>None: {none}.</p>")
    return section("Search", *parts, anchor=key)


def _property_note(run: SearchRun) -> str:
    """A property search's counts in words: the failures it counts are the property's."""
    counts = run.property_counts
    assert counts is not None
    return (f"<p>{esc(run.label)}: {esc(counts.breaks())}; {esc(counts.departures())}. Its "
            "failures and distinct columns count the roads breaking the property.</p>")  # fmt: skip


def replay_command(model: Path, road: Path, seed: int, settings: Mapping[str, Any]) -> str:
    """``enps drive`` with the campaign's binding, weights, tolerance and noise: the same
    verdict the campaign (and the page) gave."""
    words = ["enps", "drive", str(model), "--road", str(road), "--seed", str(seed)]
    if settings.get("binding_path"):
        words += ["--binding", str(settings["binding_path"])]
    if settings.get("weights_path"):
        words += ["--weights", str(settings["weights_path"])]
    if settings.get("oob_tolerance"):
        words += ["--oob-tolerance", f"{settings['oob_tolerance']:g}"]
    if settings.get("noise") is False:
        words.append("--no-noise")
    return shlex.join(words)


def counterexample_cases(run: SearchRun, model: Path | None) -> list[Case]:
    """A page per minimised counterexample; with the model, each is driven again (with its
    seed and the campaign's binding, weights, OOB tolerance and noise, recording P-system
    variables) to show the trajectory."""
    by_id = {int(t["id"]): t for t in run.tests}
    settings = run.evaluator_settings
    cases = []
    for entry in run.summary.get("counterexamples", []):
        test_id = int(entry["test_id"])
        path = run.folder / "counterexamples" / f"min.{test_id:04d}.json"
        if not path.is_file():
            continue
        document = read_json(path)
        scenario = campaign_scenario(path, document)
        minimal = scenario.driven_road  # its borders where the robot met them
        test_file = run.folder / f"test.{test_id:04d}.json"
        original = campaign_road(test_file, by_id[test_id]) if test_id in by_id else None
        seed = entry["seed"] if "seed" in entry else sim_seed(path, document)
        runs = {}
        label = Path(run.model).stem
        replay = []
        if model is not None:
            runs[label] = drive_like_campaign(scenario, model, seed, settings)
            replay.append(replay_command(model, path, seed, settings))
        verdict = str(entry.get("failure", "FAIL")).split(":")[0]
        notes = [f"the campaign's verdict: {verdict}, {entry.get('description', '')}; "
                 f"minimised in {_runs(entry.get('runs'))} from test {test_id}"]  # fmt: skip
        if not scenario.is_plain:
            notes.append(f"the scenario adds {scenario_summary(scenario)}")
        if model is None:
            notes.append("Pass --model to `enps report` to drive it again and plot the run.")
        cases.append(Case(
            slug=case_slug(run.folder.name, f"min.{test_id:04d}"),
            title=f"{run.label}: counterexample from test {test_id}",
            road=minimal, runs=runs, notes=notes, replay=replay,
            shrink=Shrink(original, tuple(entry.get("trail", []))) if original else None,
            verdict=None if runs else verdict,
        ))  # fmt: skip
    return cases


def match_models(runs: Sequence[SearchRun], models: Mapping[str, Path]) -> dict[str, Path]:
    """``--model`` files by the campaign they belong to (file name, and content when the
    summary records its hash); a model that fits no campaign is refused, not ignored."""
    matched = {}
    for name, path in models.items():
        mine = [run for run in runs if run.model == name]
        if not mine:
            known = ", ".join(sorted({run.model for run in runs}))
            raise EnpsInputError(f"{path}: no campaign was run with {name} (they used {known})")
        digest = hashlib.sha256(path.read_bytes()).hexdigest()
        for run in mine:
            recorded = run.evaluator_settings.get("content_sha256")
            if recorded is not None and recorded != digest:
                raise EnpsInputError(
                    f"{path}: not the model {run.folder} was searched with (its content changed)"
                )
        matched[name] = path
    return matched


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
    known = match_models(runs, models or {})
    parts = [section_models(known), search_section(runs, base=out)]
    items = []
    # every page's road read (and driven) before anything is written: a damaged file fails
    # the report without leaving a half-made folder
    cases = [case for run in runs for case in counterexample_cases(run, known.get(run.model))]
    with case_folder(out) as pages:
        for case in cases:
            link = write_case(pages, case)
            note = case.notes[0] if case.notes else ""
            items.append(card(link, case.road, case.runs, case.colour_map(), case.title,
                              case.status, note))  # fmt: skip
    if items:
        colours = {k: v for case in cases for k, v in case.colour_map().items()}
        parts.append(section("Minimal counterexamples", cards(items, colours)))
    elif not any(run.failures for run in runs):
        call = closest_call(runs, known)
        if call is not None:
            parts.append(closest_section(call, out))
    meta = {"campaigns": ", ".join(str(f) for f in folders)}
    parts.insert(0, section("Run", meta_table(meta)))
    if generated is None:
        line = generated_line(campaign_times(runs), duration=time.monotonic() - started)
    else:
        line = generated
    text = page("pytest-enps search report", "\n".join(p for p in parts if p), generated=line)
    return atomic_write(out / "index.html", text)


def section_models(models: Mapping[str, Path]) -> str:
    return section("Models", models_table(models)) if models else ""
