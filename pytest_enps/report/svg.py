"""matplotlib figures as SVG text to inline in a page, reproducibly.

Figures are made with :class:`matplotlib.figure.Figure` and rendered by the SVG canvas
object directly: no pyplot, so the user's backend choice and pyplot's figure list are left
alone.  SVG output is made byte-stable: no date in the metadata, element ids salted with the
figure's key (stable, and distinct between figures sharing one page), glyphs as paths (no
fonts to fetch, identical on every machine).
"""

from __future__ import annotations

import io
from contextlib import AbstractContextManager
from typing import Any

import matplotlib as mpl
from matplotlib.axes import Axes
from matplotlib.backends.backend_svg import FigureCanvasSVG
from matplotlib.figure import Figure

__all__ = ["legend_below", "legend_right", "new_figure", "styled", "svg_text"]

_STYLE: dict[Any, Any] = {
    "font.size": 9.0,
    "axes.titlesize": 10.0,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.grid": True,
    "grid.color": "#e6e6e6",
    "grid.linewidth": 0.6,
    "legend.frameon": False,
    "svg.fonttype": "path",
}


def styled() -> AbstractContextManager[None]:
    """The report's style for building a figure (axes read rcParams when they are made)."""
    return mpl.rc_context(_STYLE)


def new_figure(width: float, height: float) -> Figure:
    """A figure of ``width`` × ``height`` inches; build it inside :func:`styled`."""
    return Figure(figsize=(width, height), layout="constrained")


def legend_below(ax: Axes, ncols: int = 1, fontsize: float = 7.0) -> None:
    """``ax``'s legend under the figure's panels, outside every axes (the constrained layout
    makes room for it): it never covers the road or the data."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        figure = ax.get_figure()
        assert figure is not None
        figure.legend(handles, labels, loc="outside lower center", ncols=ncols,
                      fontsize=fontsize)  # fmt: skip


def legend_right(ax: Axes, ncols: int = 1, fontsize: float = 7.0) -> None:
    """The legend right of the axes, top-aligned (panels of a shared time axis)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), ncols=ncols, fontsize=fontsize,
                  borderaxespad=0.0)  # fmt: skip


def svg_text(figure: Figure, key: str) -> str:
    """The figure as an ``<svg>`` element (no XML prolog), the same bytes for the same figure."""
    buffer = io.StringIO()
    with mpl.rc_context({**_STYLE, "svg.hashsalt": key, "svg.id": None}):
        FigureCanvasSVG(figure)  # attaches itself: savefig then renders with it
        figure.savefig(buffer, format="svg", metadata={"Date": None, "Creator": None})
    text = buffer.getvalue()
    return text[text.index("<svg") :]
