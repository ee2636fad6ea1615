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
from matplotlib.backends.backend_svg import FigureCanvasSVG
from matplotlib.figure import Figure

__all__ = ["new_figure", "styled", "svg_text"]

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


def svg_text(figure: Figure, key: str) -> str:
    """The figure as an ``<svg>`` element (no XML prolog), the same bytes for the same figure."""
    buffer = io.StringIO()
    with mpl.rc_context({**_STYLE, "svg.hashsalt": key, "svg.id": None}):
        FigureCanvasSVG(figure)  # attaches itself: savefig then renders with it
        figure.savefig(buffer, format="svg", metadata={"Date": None, "Creator": None})
    text = buffer.getvalue()
    return text[text.index("<svg") :]
