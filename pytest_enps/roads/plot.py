"""A road as a standalone SVG: road surface, borders, spine, start and optional trajectories.

Drawn with matplotlib (the report's road drawing), so ``enps road plot`` and the HTML reports
show roads the same way.
"""

from __future__ import annotations

from collections.abc import Sequence
from xml.sax.saxutils import escape

import numpy as np

from pytest_enps.roads.road import Road
from pytest_enps.roads.spline import FloatArray
from pytest_enps.roads.validity import validate

__all__ = ["road_svg"]

TRAJECTORY_COLOURS = ("#e41a1c", "#1a9641", "#1f5fd1")


def road_svg(road: Road, trajectories: Sequence[FloatArray] = (), title: str | None = None) -> str:
    """SVG text for ``road`` (y up, in the preset's metres), with optional (K, 2) trajectories;
    its ``<title>`` names the road and its validity."""
    from pytest_enps.report.roadplot import draw_road
    from pytest_enps.report.svg import new_figure, styled, svg_text

    label = title or road.source or "road"
    with styled():
        figure = new_figure(5.0, 5.0)
        ax = figure.subplots()
        draw_road(ax, road)
        for colour, trajectory in zip(TRAJECTORY_COLOURS, trajectories, strict=False):
            points = np.asarray(trajectory, dtype=np.float64).reshape(-1, 2)
            if len(points) >= 2:
                ax.plot(points[:, 0], points[:, 1], color=colour, linewidth=1.5, zorder=4)
        ax.plot(*road.start, marker="o", markersize=6, color="white", markeredgecolor="black",
                zorder=5)  # fmt: skip
        ax.set_aspect("equal")
        ax.grid(False)
        ax.set_title(f"{label}: {validate(road)}", fontsize=8)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    svg = svg_text(figure, "road")
    head, rest = svg.split(">", 1)
    return f"{head}>\n<title>{escape(f'{label}: {validate(road)}')}</title>{rest}"
