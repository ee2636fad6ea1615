"""The paper's experiment as a report: the Figure-1-style grid (every selected road with every
model's trajectory), the pass rate of each model, a page per road and the search section."""

from __future__ import annotations

import shlex
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsInputError
from pytest_enps.report.case import CASES, Case, case_folder, case_slug, write_case
from pytest_enps.report.colours import model_colours
from pytest_enps.report.files import atomic_write
from pytest_enps.report.metadata import meta_table, models_table
from pytest_enps.report.metaline import generated_line, split_meta
from pytest_enps.report.page import badge, esc, page, plural, section, table
from pytest_enps.report.roadplot import road_axes
from pytest_enps.report.search import campaign_times, counterexample_cases, search_section
from pytest_enps.report.searchdata import load_search_run
from pytest_enps.report.svg import new_figure, styled, svg_text
from pytest_enps.report.thumbnail import card, cards, colour_key
from pytest_enps.roads import Road, road_features
from pytest_enps.search.experiment import CURVED_TURNING_DEG
from pytest_enps.sim.run import OUTCOMES, Run

__all__ = ["grid_cell", "write_experiment_report"]


def _check(roads: Sequence[tuple[str, Road]], runs: Mapping[str, Sequence[Run]]) -> None:
    if not roads:
        raise EnpsInputError("the experiment report needs at least one road")
    for label, model_runs in runs.items():
        if len(model_runs) != len(roads):
            raise EnpsInputError(
                f"model {label}: {plural(len(model_runs), 'run')} for "
                f"{plural(len(roads), 'road')} (one per road)"
            )


def _turning(road: Road) -> float:
    return float(road_features(road).get("total_turning_deg", 0.0))


def _pass_rates(runs: Mapping[str, Sequence[Run]], roads: Sequence[tuple[str, Road]]) -> str:
    curved = [_turning(road) >= CURVED_TURNING_DEG for _, road in roads]
    rows = []
    for label, model_runs in runs.items():
        counts = {o: sum(r.outcome == o for r in model_runs) for o in OUTCOMES}
        total = len(model_runs)
        bends = [run.passed for run, bent in zip(model_runs, curved, strict=True) if bent]
        rows.append([
            f"<b>{esc(label)}</b>", f"{counts['PASS']} / {total}",
            f"{100 * counts['PASS'] / total:.0f} %" if total else "–",
            f"{sum(bends)} / {len(bends)}",
            *(str(counts[o]) for o in OUTCOMES[1:]),
        ])  # fmt: skip
    headers = ["model", "passed", "pass rate", "curved passed", "FAIL", "ERROR", "INVALID"]
    note = (f"<p>Curved: a road whose turns add up to at least {CURVED_TURNING_DEG:g}° of "
            "total turning.</p>")  # fmt: skip
    return table(headers, rows, numeric=(1, 2, 3, 4, 5, 6)) + note


def grid_cell(number: int, label: str, road: Road, runs: Mapping[str, Run],
              colours: Mapping[str, str], link: str) -> str:  # fmt: skip
    """One road of a Figure-1-style grid: its plot with every run, caption, link to its page."""
    with styled():
        figure = new_figure(2.9, 2.9)
        ax = figure.subplots()
        road_axes(ax, road, runs, colours, legend=False)  # the page's colour key names them
        ax.set_xticks([])
        ax.set_yticks([])
        for spine in ax.spines.values():
            spine.set_visible(False)
    svg = svg_text(figure, f"grid-{number}")
    verdicts = " ".join(f"{esc(m)} {badge(r.outcome)}" for m, r in runs.items())
    # the label names the turns (the experiment's labels do); the caption adds the rest
    curved = ", curved" if _turning(road) >= CURVED_TURNING_DEG else ""
    caption = f"<b>{esc(label)}</b> · {road.length:.2f} m{curved}<br>{verdicts}"
    return (f'<a href="{esc(link)}"><div class="cell"><div class="figure">{svg}</div>'
            f'<div class="caption">{caption}</div></div></a>')  # fmt: skip


def write_experiment_report(
    out: Path,
    *,
    roads: Sequence[tuple[str, Road]],
    runs: Mapping[str, Sequence[Run]],
    models: Mapping[str, Path],
    meta: Mapping[str, Any],
    searches: Mapping[str, Path] | None = None,
    oob_tolerance: float = 0.0,
) -> Path:
    """Write ``out/index.html`` (grid, pass rates, metadata, search section), a page per road
    in ``out/cases/`` with its files; returns the index's path.

    ``roads``: (label, road) in display order; ``runs``: model label → one run per road, same
    order; ``models``: model label → ``.pep`` path; ``meta``: seed, preset, budget, command
    line… (a ``duration`` goes on the generated line); ``searches``: model label → ``enps
    search`` output folder; ``oob_tolerance``: the runs' (for the replay commands)."""
    out = Path(out)
    _check(roads, runs)
    campaigns = {label: load_search_run(folder) for label, folder in (searches or {}).items()}
    counterexamples = [  # read (and driven) before anything is written
        case for label, campaign in campaigns.items()
        for case in counterexample_cases(campaign, models.get(label))
    ]  # fmt: skip
    colours = model_colours(runs)
    cells = []
    items = []
    tolerance = ["--oob-tolerance", f"{oob_tolerance:g}"] if oob_tolerance else []
    with case_folder(out) as pages:
        for number, (label, road) in enumerate(roads):
            road_runs = {model: model_runs[number] for model, model_runs in runs.items()}
            slug = case_slug(f"road-{number:02d}", label)
            road_file = out / CASES / slug / "road.json"
            replay = [
                shlex.join(["enps", "drive", str(models[m]), "--road", str(road_file),
                            "--seed", str(r.seed), *tolerance])
                for m, r in road_runs.items() if m in models
            ]  # fmt: skip
            case = Case(slug=slug, title=label, road=road, runs=road_runs, replay=replay,
                        colours=colours)  # fmt: skip
            link = write_case(pages, case)
            cells.append(grid_cell(number, label, road, road_runs, colours, link))
        for case in counterexamples:
            link = write_case(pages, case)
            items.append(card(link, case.road, case.runs, case.colour_map(), case.title,
                              case.status))  # fmt: skip
    stable, volatile = split_meta(meta)
    parts = [
        section("Roads and trajectories", colour_key(colours),
                f'<div class="grid">{"".join(cells)}</div>',
                "<p>Each road with every model's trajectory (as in the paper's Figure 1: "
                "Π<sub>M1</sub> red, Π<sub>M2</sub> green; the first model solid, the others "
                "dashed; black bar: the end of the road). Curved: at least "
                f"{CURVED_TURNING_DEG:g}° of total turning. Click a road for its page.</p>"),
        section("Pass rate per model", _pass_rates(runs, roads)),
        section("Run", models_table(models), meta_table(stable)),
    ]  # fmt: skip
    if campaigns:
        parts.append(search_section(list(campaigns.values()), base=out))
    if items:
        parts.append(section("Minimal counterexamples", cards(items, colours)))
    line = generated_line({**volatile, **campaign_times(list(campaigns.values()))})
    text = page("The paper's experiment", "\n".join(parts), generated=line)
    return atomic_write(out / "index.html", text)
