"""The tuning run's page (``DIR/index.html``): held-out pass rates before and after, the
rounds, the front (plot and table), the constants as a table, and the Figure-1-style grid of
the original (red) and the tuned (green) controller on the same held-out roads, each road with
its own page in ``DIR/cases/``."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from pytest_enps.files import atomic_write
from pytest_enps.report.case import CASES, Case, case_folder, case_slug, write_case
from pytest_enps.report.colours import PAPER_COLOURS
from pytest_enps.report.experiment import grid_cell
from pytest_enps.report.metadata import meta_table, models_table
from pytest_enps.report.metaline import generated_line
from pytest_enps.report.page import esc, page, section, table
from pytest_enps.report.svg import new_figure, styled, svg_text
from pytest_enps.sim.episode import Limits
from pytest_enps.tune.config import TuneConfig
from pytest_enps.tune.outputs import (
    FRONT_CSV,
    FRONT_JSON,
    HELD_OUT_FAILURES,
    SUMMARY,
    WEIGHTS,
    number_text,
)
from pytest_enps.tune.plan import Plan

__all__ = ["ORIGINAL", "TUNED", "write_tune_report"]

ORIGINAL, TUNED = "original", "tuned"
#: As the paper's Figure 1 shows Π_M1 (red) against its improvement Π_M2 (green).
COLOURS = {ORIGINAL: PAPER_COLOURS["m1"], TUNED: PAPER_COLOURS["m2"]}


def _figures_table(held: Mapping[str, Any]) -> str:
    rows = []
    for label in (ORIGINAL, TUNED):
        f = held[label]
        rows.append([
            f"<b>{label}</b>", f"{f['passed']} / {f['roads']}", f"{100 * f['pass_rate']:.1f} %",
            f"{f['time']:.1f}", f"{f['badness']:.4f}", f"{1000 * f['clearance']:.1f}",
        ])  # fmt: skip
    return table(["constants", "passed", "pass rate", "mean time (s)", "mean badness",
                  "min clearance (mm)"], rows, numeric=(1, 2, 3, 4, 5))  # fmt: skip


def _rounds_table(rounds: Sequence[Mapping[str, Any]]) -> str:
    rows = []
    for r in rounds:
        s = r.get("search", {})
        rows.append([
            str(r["round"]), str(r["train_roads"]), str(r["evaluations"]),
            f"{100 * r['train']['pass_rate']:.1f} %", f"{r['train']['time']:.1f}",
            str(s.get("tests", "–")), str(s.get("failures", "–")),
            str(s.get("distinct_failures", "–")), str(s.get("added", "–")),
        ])  # fmt: skip
    return table(["round", "training roads", "evaluations", "chosen: training pass rate",
                  "mean time (s)", "search tests", "search failures", "distinct",
                  "added to training"], rows, numeric=tuple(range(9)))  # fmt: skip


def _front_figure(history: Sequence[Mapping[str, Any]], front: Sequence[Mapping[str, Any]],
                  objectives: Sequence[str]) -> str:  # fmt: skip
    """Every candidate of the last round (grey), the front (blue), the choice (green): the
    first two objectives against each other, or one objective over the evaluations."""

    def value(row: Mapping[str, Any], name: str) -> float:
        train = row["train"]
        if name == "failures":
            return 1.0 - float(train["pass_rate"])
        if name == "clearance":
            return 1000.0 * float(train["clearance"])
        return float(train[name])

    two = len(objectives) >= 2
    y_name = objectives[1] if two else objectives[0]

    def x_of(row: Mapping[str, Any]) -> float:
        return value(row, objectives[0]) if two else float(row["candidate"])

    with styled():
        figure = new_figure(6.0, 3.4)
        ax = figure.subplots()
        ax.set_xlabel(objectives[0] if two else "candidate (evaluation order)")
        ax.set_ylabel(y_name)
        for rows, size, marker, colour, label in (
            (history, 8, "o", "#a0a0a0", "candidates"),
            (front, 18, "o", "#1f5fd1", "front"),
            ([r for r in front if r["recommended"]], 60, "*", COLOURS[TUNED], "recommended"),
        ):
            ax.scatter([x_of(r) for r in rows], [value(r, y_name) for r in rows], s=size,
                       marker=marker, color=colour, label=label)  # fmt: skip
        ax.legend(fontsize=8)
    return svg_text(figure, "front")


def _front_table(front: Sequence[Mapping[str, Any]], names: Sequence[str]) -> str:
    rows = []
    for row in front:
        t = row["train"]
        rows.append([
            str(row["candidate"]), "★" if row["recommended"] else "",
            f"{100 * t['pass_rate']:.1f} %", f"{t['badness']:.4f}", f"{t['time']:.1f}",
            f"{1000 * t['clearance']:.1f}",
            *(f"{row['constants'][n]:.4g}" for n in names),
        ])  # fmt: skip
    return table(["candidate", "chosen", "pass rate", "badness", "time (s)", "clearance (mm)",
                  *names], rows, numeric=tuple(range(2, 6 + len(names))))  # fmt: skip


def _weights_table(parameters: Sequence[Mapping[str, Any]]) -> str:
    rows = [[f"<code>{esc(p['name'])}</code>", f"{number_text(p['lo'])} … {number_text(p['hi'])}",
             number_text(p["original"]), f"{p['tuned']:.6g}"] for p in parameters]  # fmt: skip
    return table(["constant", "range", "original", "tuned"], rows, numeric=(2, 3))


def write_tune_report(
    out: Path, plan: Plan, config: TuneConfig, summary: Mapping[str, Any],
    chosen: Mapping[str, float], limits: Limits, history: Sequence[Mapping[str, Any]] = (),
    front: Sequence[Mapping[str, Any]] = (),
) -> Path:  # fmt: skip
    """Write ``out/index.html`` and the grid's road pages; returns the index's path."""
    from pytest_enps.sim.batch import drive_many

    shown = plan.held_out[: config.grid]
    model = plan.model.load()
    bindings = {
        ORIGINAL: plan.binding,
        TUNED: replace(plan.binding, constants={**plan.binding.constants, **chosen}),
    }
    runs = {
        label: drive_many([e.road for e in shown], model, binding=binding,
                          seeds=[e.seed for e in shown], limits=limits)
        for label, binding in bindings.items()
    } if shown else {}  # fmt: skip
    tuned = out / WEIGHTS
    cells = []
    with case_folder(out) as pages:
        for number, entry in enumerate(shown):
            road_runs = {label: runs[label][number] for label in bindings}
            slug = case_slug(f"road-{number:02d}")
            road_file = out / CASES / slug / "road.json"
            replay = [plan.replay(road_file, entry.seed, tuned if label == TUNED else None,
                                  limits.oob_tolerance) for label in bindings]  # fmt: skip
            case = Case(slug=slug, title=entry.source, road=entry.road, runs=road_runs,
                        replay=replay, colours=COLOURS)  # fmt: skip
            cells.append(grid_cell(number, entry.source, entry.road, road_runs, COLOURS,
                                   write_case(pages, case)))  # fmt: skip
    held = summary["held_out"]
    files = " ".join(f'<a href="{name}">{name}</a>'
                     for name in (WEIGHTS, FRONT_JSON, FRONT_CSV, SUMMARY))  # fmt: skip
    parts = [
        section("Held-out suite: before and after", _figures_table(held),
                f"<p>{held['roads']} random valid curved roads never seen while tuning. "
                "A road not passed counts as its time limit in the mean time.</p>"),
        section("Rounds", _rounds_table(summary["rounds"]),
                "<p>Each round tunes on the training suite, then searches roads against its "
                "choice; the search's distinct failures join the training suite.</p>"),
        section("Constants", _weights_table(summary["parameters"]),
                f'<p class="files">{files}</p>'),
        section("Front (last round)",
                f'<div class="figure">{_front_figure(history, front, config.objectives)}</div>'
                if history else "", _front_table(front, plan.names),
                f"<p>Recommended: {esc(summary['recommendation'])}.</p>"),
    ]  # fmt: skip
    failures = held.get("tuned_failures", [])
    if failures:
        listing = "\n".join(f["replay"] for f in failures)
        parts.append(section(
            "Held-out roads the tuned constants fail", f"<pre>{esc(listing)}</pre>",
            f"<p>{held['roads'] - held['tuned']['passed']} of {held['roads']}; the first "
            f"{len(failures)} are in <code>{HELD_OUT_FAILURES}/</code>, each command replays "
            "one.</p>"))  # fmt: skip
    if cells:
        parts.append(section(
            "Original and tuned on the same roads", f'<div class="grid">{"".join(cells)}</div>',
            f"<p>The first {len(cells)} held-out roads: the original constants in red, the "
            "tuned ones in green (as the paper's Figure 1 draws Π<sub>M1</sub> and "
            "Π<sub>M2</sub>). Click a road for its page.</p>"))  # fmt: skip
    meta = {"algorithm": summary["algorithm"], **summary["config"]}
    parts.append(section("Run", models_table({plan.model_path.stem: plan.model_path}),
                         meta_table(meta)))  # fmt: skip
    timing = summary.get("timing", {})
    line = generated_line({k: v for k, v in timing.items() if isinstance(v, float)})
    title = f"Tuning {plan.model_path.name}"
    text = page(title, "\n".join(parts), generated=line)
    return atomic_write(out / "index.html", text)
