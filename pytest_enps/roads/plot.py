"""A road as a small standalone SVG: map square, road surface, borders, spine and start.

Hand-written SVG (a few polygons and polylines) rather than matplotlib: no heavy import, exact
coordinates, and the output is stable text that diffs and tests well.
"""

from __future__ import annotations

from collections.abc import Sequence
from xml.sax.saxutils import escape

import numpy as np
import shapely

from pytest_enps.roads.road import Road
from pytest_enps.roads.spline import FloatArray

__all__ = ["road_svg"]

_PIXELS = 640


def _path(points: FloatArray, closed: bool = False) -> str:
    head, *rest = (f"{x:.5g},{y:.5g}" for x, y in points)
    return f"M{head} L{' '.join(rest)}{' Z' if closed else ''}"


def _surface_path(polygon: shapely.Geometry) -> str:
    parts = []
    for piece in shapely.get_parts(polygon):
        parts.append(_path(shapely.get_coordinates(piece.exterior), closed=True))
        parts.extend(_path(shapely.get_coordinates(ring), closed=True) for ring in piece.interiors)
    return " ".join(parts)


def road_svg(road: Road, trajectories: Sequence[FloatArray] = (), title: str | None = None) -> str:
    """SVG text for ``road`` (y up, in the preset's metres), with optional (K, 2) trajectories."""
    size = road.preset.map_size
    low_x, low_y, high_x, high_y = shapely.bounds(road.polygon)
    pad = 0.05 * max(high_x - low_x, high_y - low_y, road.width)
    view = (low_x - pad, -(high_y + pad), high_x - low_x + 2 * pad, high_y - low_y + 2 * pad)
    stroke = view[2] / _PIXELS
    label = escape(title or road.source or "road")
    verdict = escape(str(road.validity))
    x0, y0 = road.start
    lines = [
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{" ".join(f"{v:.5g}" for v in view)}"'
        f' width="{_PIXELS}" height="{_PIXELS * view[3] / view[2]:.0f}">',
        f"<title>{label}: {verdict}</title>",
        '<g transform="scale(1,-1)">',
        f'<rect x="0" y="0" width="{size:.5g}" height="{size:.5g}" fill="#f7f7f2" '
        f'stroke="#999" stroke-width="{2 * stroke:.3g}"/>',
        f'<path d="{_surface_path(road.polygon)}" fill="#c8c8c8" fill-rule="evenodd"/>',
    ]
    for side in (+1, -1):
        lines.append(
            f'<path d="{_path(road.border_points(side))}" fill="none" stroke="#333" '
            f'stroke-width="{2 * stroke:.3g}"/>'
        )
    lines.append(
        f'<path d="{_path(road.spine_points)}" fill="none" stroke="#fff" '
        f'stroke-width="{stroke:.3g}" stroke-dasharray="{6 * stroke:.3g}"/>'
    )
    for colour, trajectory in zip(("#d62728", "#2ca02c", "#1f77b4"), trajectories, strict=False):
        points = np.asarray(trajectory, dtype=np.float64).reshape(-1, 2)
        if len(points) >= 2:
            lines.append(
                f'<path d="{_path(points)}" fill="none" stroke="{colour}" '
                f'stroke-width="{1.5 * stroke:.3g}"/>'
            )
    lines += [
        f'<circle cx="{x0:.5g}" cy="{y0:.5g}" r="{road.width / 4:.4g}" fill="#1f77b4"/>',
        "</g>",
        "</svg>",
        "",
    ]
    return "\n".join(lines)
