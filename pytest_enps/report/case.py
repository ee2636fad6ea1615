"""One road's page: a failure (plugin, search) or a road of the experiment.

The page shows the road with every model's trajectory and the failure zoom with the IR fan
(a scenario's obstacles drawn on it, to scale), a metrics table, a scenario's obstacles and
perturbations, the time series, the shrink history (original → minimal road) and the
Hypothesis example when known, and the replay commands.  Beside it, in a folder of the same
name: the road (or scenario) as project JSON, SBST JSON and Webots ``.wbt``, each run's JSON
and the images.
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from pytest_enps.report.colours import model_colours
from pytest_enps.report.files import atomic_write, swap_folder
from pytest_enps.report.page import badge, esc, page, plural, section, table
from pytest_enps.report.roadplot import road_axes, road_figure
from pytest_enps.report.scenario import scenario_section
from pytest_enps.report.series import series_figure
from pytest_enps.report.svg import new_figure, styled, svg_text
from pytest_enps.roads import Road
from pytest_enps.roads.formats import road_text
from pytest_enps.scenarios import Obstacle, Scenario, scenario_text
from pytest_enps.sim.run import Run

__all__ = ["CASES", "Case", "Shrink", "case_folder", "case_slug", "write_case"]

CASES = "cases"


@dataclass(frozen=True)
class Shrink:
    """How the road was minimised: the road it started from and the steps taken."""

    original: Road
    steps: Sequence[str] = ()
    how: str = ""  # when there are no steps to list: who shrank it


@dataclass(frozen=True)
class Case:
    """What one road's page shows.  ``runs``: model label → run on ``road``; ``scenario``: what
    the road carried when the runs drove it (obstacles, perturbations), its driven road being
    ``road``."""

    slug: str
    title: str
    road: Road
    runs: Mapping[str, Run]
    notes: Sequence[str] = ()
    example: str | None = None
    replay: Sequence[str] = ()
    shrink: Shrink | None = None
    colours: Mapping[str, str] = field(default_factory=dict)
    verdict: str | None = None  # the status when ``runs`` cannot tell (no run to show)
    failure: str | None = None  # pytest's text of the test's failure (its assertion's)
    focus: str | None = None  # whose failure the zoom shows; None: the first run's label
    scenario: Scenario | None = None

    @property
    def obstacles(self) -> list[Obstacle]:
        """The scenario's obstacles in world coordinates (none for a plain road)."""
        return self.scenario.solids() if self.scenario is not None else []

    @property
    def focus_label(self) -> str | None:
        """The model whose page it is: ``focus``, else the first run (the failing model's)."""
        return self.focus if self.focus is not None else next(iter(self.runs), None)

    def colour_map(self) -> dict[str, str]:
        return {**model_colours(self.runs), **self.colours}

    @property
    def status(self) -> str:
        """The worst outcome of its runs (PASS only when every run passed)."""
        if self.verdict is not None:
            return self.verdict
        outcomes = [run.outcome for run in self.runs.values()]
        for status in ("ERROR", "FAIL", "INVALID"):
            if status in outcomes:
                return status
        return "PASS"


def case_slug(*parts: str) -> str:
    """A file-name-safe, readable id from e.g. a test id and a model label."""
    text = "--".join(parts)
    return re.sub(r"[^\w.-]+", "-", text).strip("-.")[:120] or "case"


def _number(value: float, scale: float = 1.0, digits: int = 1) -> str:
    return "–" if not math.isfinite(value) else f"{value * scale:.{digits}f}"


def metrics_table(runs: Mapping[str, Run]) -> str:
    rows = []
    for label, run in runs.items():
        rows.append([
            f"<b>{esc(label)}</b>", badge(run.outcome), esc(run.description or ""),
            f"{run.progress:.0%}", f"{run.max_oob:.3g}", _number(run.min_clearance, 1000),
            _number(run.max_lateral, 100), str(run.steps), f"{run.sim_time:.1f}",
            str(run.seed),
        ])  # fmt: skip
    return table(
        ["model", "outcome", "description", "progress", "max OOB", "min clearance (mm)",
         "max |lateral| (cm)", "steps", "time (s)", "seed"],
        rows, numeric=(3, 4, 5, 6, 7, 8, 9),
    )  # fmt: skip


def _shrink_figure(shrink: Shrink, minimal: Road) -> str:
    with styled():
        figure = new_figure(7.0, 3.4)
        before, after = figure.subplots(1, 2)
        for ax, road, name in ((before, shrink.original, "original"), (after, minimal, "minimal")):
            road_axes(ax, road, {}, {}, legend=False)
            ax.set_title(f"{name}: {plural(len(road.points), 'point')}, {road.length:.2f} m",
                         fontsize=9)  # fmt: skip
    return svg_text(figure, "shrink")


def road_files(folder: Path, road: Road, scenario: Scenario | None = None) -> list[tuple[str, str]]:
    """Write the road in the three formats (a scenario with obstacles or perturbations: its
    own three, which carry them); (file name, label) pairs."""
    files = [("road.json", "project JSON"), ("road.sbst.json", "SBST JSON"), ("road.wbt", "Webots")]
    for name, fmt in zip((f for f, _ in files), ("json", "sbst", "wbt"), strict=True):
        if scenario is not None and not scenario.is_plain:
            atomic_write(folder / name, scenario_text(scenario, fmt))
        else:
            atomic_write(folder / name, road_text(road, fmt))
    return files


@contextmanager
def case_folder(out: Path) -> Iterator[Path]:
    """A fresh folder for a report's pages; when the block succeeds it becomes ``out/cases``
    (replacing the earlier report's, whose pages would otherwise linger beside the new ones)."""
    staging = out / f".{CASES}.{os.getpid()}.tmp"
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir(parents=True)
    try:
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    if any(staging.iterdir()):
        swap_folder(staging, out / CASES)
    else:  # no page: no folder
        staging.rmdir()
        shutil.rmtree(out / CASES, ignore_errors=True)


#: Significant digits of the numbers in a report's run JSON: below a micrometre on a map of a
#: few metres and a thousandth of an IR reading, and about half the size of full precision.
RUN_DIGITS = 7


_RUN_FORMAT = f".{RUN_DIGITS}g"


def _compact(value: object) -> object:
    if isinstance(value, float):
        return float(format(value, _RUN_FORMAT))
    if isinstance(value, list):
        if all(type(v) is float for v in value):  # a trace's rows: no call per number
            return [float(format(v, _RUN_FORMAT)) for v in value]
        return [_compact(v) for v in value]
    if isinstance(value, dict):
        return {k: _compact(v) for k, v in value.items()}
    return value


def run_json(run: Run) -> str:
    """The run as the report ships it: :meth:`Run.to_dict` to :data:`RUN_DIGITS` significant
    digits, no spaces (``Run.from_dict`` reads it back); verdict fields at full precision."""
    data = run.to_dict()
    trace = {k: _compact(v) for k, v in data.items() if isinstance(v, list | dict)}
    return json.dumps({**data, **trace}, allow_nan=False, separators=(",", ":"))


def write_case(cases: Path, case: Case, *, index: str = "../index.html") -> str:
    """Write ``<slug>.html`` into ``cases`` (a :func:`case_folder`) and its files into
    ``<slug>/``; the page's link from the index (``cases/<slug>.html``)."""
    folder = cases / case.slug
    colours = case.colour_map()
    files = road_files(folder, case.road, case.scenario)
    for label, run in case.runs.items():
        name = f"run-{case_slug(label)}.json"
        atomic_write(folder / name, run_json(run))
        files.append((name, f"run of {label}"))
    figure = road_figure(case.road, case.runs, colours, focus=case.focus_label,
                         obstacles=case.obstacles)  # fmt: skip
    road_svg = svg_text(figure, f"road-{case.slug}")
    atomic_write(folder / "road.svg", road_svg)
    solids = ("Dark outlined shapes: the obstacles, to scale (listed under Scenario). "
              if case.obstacles else "")  # fmt: skip
    parts = [
        section(
            "Road and trajectories",
            f'<div class="figure">{road_svg}</div>',
            f"<p>{solids}Grey: the road (white dashes: its spine). Circle: start; black bar: "
            "the end of the road; square: where a run ended; cross: where it failed (first "
            "pose off the road). The first model's trajectory is solid, the others' dashed, so "
            "coinciding ones all show. Zoom: the robot's body there and its eight IR rays, "
            "solid up to the border they see, dotted when no border is within their reach.</p>",
        ),
        section("Metrics", metrics_table(case.runs), *(f"<p>{esc(n)}</p>" for n in case.notes)),
    ]
    if case.scenario is not None and not case.scenario.is_plain:
        parts.append(scenario_section(case.scenario))
    if any(run.steps for run in case.runs.values()):
        series_svg = svg_text(series_figure(case.runs, colours), f"series-{case.slug}")
        atomic_write(folder / "series.svg", series_svg)
        files.append(("series.svg", "time series"))
        parts.append(section("Wheels, sensors and P-system variables",
                             f'<div class="figure">{series_svg}</div>'))  # fmt: skip
    files.append(("road.svg", "road plot"))
    if case.shrink is not None:
        steps = ", ".join(case.shrink.steps)
        told = f"{plural(len(case.shrink.steps), 'step')}: {steps}" if steps else case.shrink.how
        atomic_write(folder / "original.json", road_text(case.shrink.original, "json"))
        files.append(("original.json", "original road"))
        parts.append(section(
            "Shrink history", f'<div class="figure">{_shrink_figure(case.shrink, case.road)}</div>',
            f"<p>{esc(told or 'already minimal')}</p>",
        ))  # fmt: skip
    if case.failure:
        parts.append(section("Failure", f"<pre>{esc(case.failure)}</pre>"))
    if case.example:
        parts.append(section("Hypothesis example", f"<pre>{esc(case.example)}</pre>"))
    if case.replay:
        parts.append(section("Replay", f"<pre>{esc(chr(10).join(case.replay))}</pre>"))
    links = " ".join(
        f'<a href="{esc(case.slug)}/{esc(name)}">{esc(text)}</a>' for name, text in files
    )
    parts.append(section("Files", f'<p class="files">{links}</p>'))
    title = f"{case.title}: {case.status}"
    text = page(title, "\n".join(parts), crumbs=[(index, "report")])
    atomic_write(cases / f"{case.slug}.html", text)
    return f"{CASES}/{case.slug}.html"
