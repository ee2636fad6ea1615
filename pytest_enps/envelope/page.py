"""The envelope's pictures and page: a heat map per model (SVG) and one HTML page with every
model's map side by side, their figures and the failing cells' replay commands.

A heat map colours each grid cell by its verdict (PASS green, FAIL red, ERROR purple,
INVALID grey: a road the validity rules refuse), draws the boundary bisection found as a
black line through the bisected crossings (black dots) and carries its legend below the axes,
so it never covers a cell.  Drawn with the report's matplotlib style (:mod:`..report.svg`):
byte-stable SVG, glyphs as paths, nothing fetched.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.artist import Artist
from matplotlib.collections import LineCollection
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from pytest_enps.envelope.bisect import boundary_segments
from pytest_enps.envelope.cells import PROBE, Cell
from pytest_enps.envelope.mapping import EnvelopeSpec, ModelMap
from pytest_enps.envelope.parameters import PARAMETERS
from pytest_enps.report.page import badge, esc, page, section, table
from pytest_enps.report.svg import new_figure, styled, svg_text

__all__ = ["COLOURS", "FAILURES_LISTED", "envelope_page", "heat_map_svg"]

#: Cell colours by outcome: light, so the black boundary reads on every one of them.
COLOURS = {"PASS": "#a6dba0", "FAIL": "#f4a582", "ERROR": "#c2a5cf", "INVALID": "#d9d9d9"}
_ORDER = ("PASS", "FAIL", "ERROR", "INVALID")
#: Failing cells listed on the page per model, worst first (every cell is in the JSON).
FAILURES_LISTED = 12


def _edges(values: Sequence[float]) -> np.ndarray:
    """Cell edges for cells centred on ``values``: halfway between neighbours, half a step
    beyond the ends."""
    v = np.asarray(values, dtype=np.float64)
    mid = (v[1:] + v[:-1]) / 2
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def heat_map_svg(spec: EnvelopeSpec, model_map: ModelMap) -> str:
    """``model_map`` as an SVG heat map (no XML prolog)."""
    xs, ys = spec.x.values, spec.y.values
    grid = model_map.grid
    codes = np.array([[_ORDER.index(grid[i][j].outcome) for i in range(len(xs))]
                      for j in range(len(ys))])  # fmt: skip
    cmap = ListedColormap([COLOURS[o] for o in _ORDER])
    norm = BoundaryNorm(np.arange(len(_ORDER) + 1) - 0.5, cmap.N)
    with styled():
        figure = new_figure(4.6, 4.4)
        ax = figure.add_subplot()
        ax.grid(False)
        ax.pcolormesh(_edges(xs), _edges(ys), codes, cmap=cmap, norm=norm,
                      edgecolors="#ffffff", linewidth=0.4)  # fmt: skip
        segments = boundary_segments(model_map.shape, model_map.crossings)
        if segments:
            ax.add_collection(LineCollection(segments, colors="#111111", linewidths=1.8))
        if model_map.crossings:
            px, py = zip(*(c.point for c in model_map.crossings), strict=True)
            ax.plot(px, py, "o", color="#111111", markersize=2.6, linestyle="none")
        ax.set_xlabel(spec.x.parameter.axis_label)
        ax.set_ylabel(spec.y.parameter.axis_label)
        for axis, set_ticks in ((spec.x, ax.set_xticks), (spec.y, ax.set_yticks)):
            if axis.categorical:  # a column per choice, named
                set_ticks(axis.values, [axis.parameter.short(v) for v in axis.values])
        counts = model_map.counts()
        failed = counts.get("FAIL", 0) + counts.get("ERROR", 0)
        ax.set_title(f"{model_map.label}: {failed} of {len(xs) * len(ys)} cells fail")
        shown = [o for o in _ORDER if counts.get(o)]
        handles: list[Artist] = [
            Patch(facecolor=COLOURS[o], edgecolor="#888888", label=o) for o in shown
        ]
        handles.append(Line2D([], [], color="#111111", linewidth=1.8, marker="o",
                              markersize=2.6, label="boundary (bisected)"))  # fmt: skip
        figure.legend(handles=handles, loc="outside lower center", ncols=len(handles),
                      fontsize=7.0)  # fmt: skip
        return svg_text(figure, f"envelope-{model_map.label}")


def _command(text: str) -> str:
    """A command that wraps only between its words (a browser would break ``--seed`` after
    its first hyphen); copied, it is the same text."""
    words = " ".join(f'<span class="word">{esc(w)}</span>' for w in text.split(" "))
    return f"<code>{words}</code>"


def _figures(model_map: ModelMap) -> str:
    counts = model_map.counts()
    probes = model_map.counts(PROBE)
    rows = [[badge(o), str(counts.get(o, 0)), str(probes.get(o, 0))] for o in _ORDER
            if counts.get(o) or probes.get(o)]  # fmt: skip
    return table(["verdict", "grid cells", "bisection probes"], rows, numeric=(1, 2))


def _failures(model_map: ModelMap, names: Sequence[str]) -> str:
    failing = [c for c in model_map.cells if c.outcome in ("FAIL", "ERROR")]
    if not failing:
        return "<p>No cell fails.</p>"
    worst = sorted(failing, key=lambda c: -c.badness)[:FAILURES_LISTED]
    rows = [[*(esc(PARAMETERS[n].short(c.values[n])) for n in names), badge(c.outcome),
             esc(c.description), f"{c.badness:.3f}", _command(c.replay)]
            for c in worst]  # fmt: skip
    head = [PARAMETERS[n].axis_label for n in names]
    note = (f"<p>{len(failing)} failing cells (grid and probes); the {len(worst)} worst by "
            "badness:</p>")  # fmt: skip
    return note + table([*head, "verdict", "reason", "badness", "replay"], rows)


def _closest(model_map: ModelMap) -> str:
    passing = [c for c in model_map.cells if c.outcome == "PASS"]
    if not passing:
        return ""
    near: Cell = min(passing, key=lambda c: c.min_clearance)
    return (f"<p>Closest pass: {1000 * near.min_clearance:.1f} mm from a border at "
            + ", ".join(f"{n} = {esc(PARAMETERS[n].short(v))}" for n, v in near.values.items())
            + f" ({_command(near.replay)})</p>")  # fmt: skip


def envelope_page(
    spec: EnvelopeSpec, maps: Sequence[ModelMap], svgs: Mapping[str, str],
    files: Mapping[str, str], *, generated: str | None = None,
) -> str:  # fmt: skip
    """The run's HTML page; ``svgs`` and ``files`` map each model's label to its heat map
    (:func:`heat_map_svg`) and the name of its SVG file."""
    x, y = spec.x, spec.y
    title = f"Envelope: {x.name} × {y.name}"
    cards = []
    for m in maps:
        cards.append(f'<div class="cell"><div class="figure">{svgs[m.label]}</div>'
                     f'<div class="caption"><b>{esc(m.label)}</b> (<code>{esc(m.model)}</code>) · '
                     f'<a href="{esc(files[m.label])}">SVG</a></div>'
                     f"{_figures(m)}</div>")  # fmt: skip
    fixed = {n: spec.fixed.get(n, p.default) for n, p in PARAMETERS.items()
             if n not in (x.name, y.name)}  # fmt: skip
    setting_rows = [
        [f"<b>{esc(a.name)}</b> (axis)",
         f"{esc(a.parameter.short(a.low))} … {esc(a.parameter.with_unit(a.high))}, "
         f"{a.count} values", esc(a.parameter.description)] for a in (x, y)
    ] + [
        [esc(n), esc(PARAMETERS[n].with_unit(v)), esc(PARAMETERS[n].description)]
        for n, v in fixed.items()
    ]  # fmt: skip
    settings = table(["parameter", "value", "what it is"], setting_rows)
    about = (f"<p>Seed {spec.seed}, {spec.rounds} bisection rounds per boundary crossing "
             f"(to 1/{2 ** spec.rounds} of a cell), OOB tolerance {spec.oob_tolerance:g}. "
             "The road: a straight, one turn, a straight (epuck preset, SBST minimum radius "
             "off), with one obstacle when obstacle_size is above 0. Every cell is in "
             '<a href="envelope.json">envelope.json</a>, with the command replaying '
             "it.</p>")  # fmt: skip
    body = [
        section("Maps", '<div class="grid envelope">' + "\n".join(cards) + "</div>"),
        section("Settings", about, settings),
    ]
    for m in maps:
        body.append(section(f"{m.label}: failing cells", _failures(m, (x.name, y.name)),
                            _closest(m), anchor=f"failures-{m.label}"))  # fmt: skip
    style = (
        "<style>.envelope { grid-template-columns: repeat(auto-fill, minmax(420px, 1fr)); }</style>"
    )
    return page(title, style + "\n" + "\n".join(body), generated=generated)
