"""A road as a small hand-written inline SVG (a few kB): the surface, a scenario's obstacles
(to scale, turned as they stand), each run's trajectory in its model's colour, the end of the
road and the point of failure.

The index shows one per failing road; matplotlib's SVG (glyphs as paths, every vertex) would
be 20 to 50 times larger, too much for a page listing dozens of them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import shapely

from pytest_enps.report.colours import ROAD_BORDER, ROAD_GREY
from pytest_enps.report.page import badge, esc
from pytest_enps.report.roadplot import failure_index
from pytest_enps.roads import Road
from pytest_enps.scenarios import Obstacle
from pytest_enps.sim.run import Run

__all__ = ["card", "cards", "colour_key", "thumbnail_svg"]

_MAX_POINTS = 120  # per trajectory, after simplification: plenty at thumbnail size
_MARGIN = 0.04  # of the drawing's larger side, around the road


def _path(points: np.ndarray, to_svg: np.ndarray, close: bool = False) -> str:
    xy = (points - to_svg[0]) * to_svg[1]
    body = " L".join(f"{x:.1f},{y:.1f}" for x, y in xy)
    return f"M{body}{' Z' if close else ''}"


def _thin(points: np.ndarray, tolerance: float) -> np.ndarray:
    """The polyline within ``tolerance`` (half a pixel: no visible change), at most
    :data:`_MAX_POINTS` points."""
    if len(points) > 2:
        points = shapely.get_coordinates(shapely.LineString(points).simplify(tolerance))
    if len(points) <= _MAX_POINTS:
        return points
    keep = np.unique(np.linspace(0, len(points) - 1, _MAX_POINTS).round().astype(int))
    thinned: np.ndarray = points[keep]
    return thinned


def colour_key(colours: Mapping[str, str]) -> str:
    """An HTML line naming each model's colour (the thumbnails have no legend)."""
    items = "".join(
        f'<span style="background:{esc(colour)}"></span>{esc(label)}'
        for label, colour in colours.items()
    )
    return f'<p class="key">Models:{items}</p>'


def thumbnail_svg(
    road: Road,
    runs: Mapping[str, Run | np.ndarray],
    colours: Mapping[str, str],
    *,
    size: int = 180,
    mark: tuple[float, float] | None = None,
    title: str = "",
    obstacles: Sequence[Obstacle] = (),
) -> str:
    """``<svg>`` of ``size`` px (the larger side) with y pointing up as in the plots; ``runs``:
    each model's run, or a passing run's trajectory alone ((n, 2) x, y: what a worker ships of
    a green test's closest call); ``mark``: a point to ring (the closest call), ``title``: the
    tooltip; ``obstacles``: a scenario's, in world coordinates."""
    exterior = road.polygon.exterior
    low, high = np.array(exterior.bounds[:2]), np.array(exterior.bounds[2:])
    span = float(max(high - low)) or 1.0
    low, high = low - _MARGIN * span, high + _MARGIN * span
    scale = size / float(max(high - low))
    width, height = ((high - low) * scale).round().astype(int)
    half_pixel = 0.5 / scale
    outline = shapely.get_coordinates(exterior.simplify(half_pixel))
    # world (x, y) → svg (x, height − y): subtract the corner, scale, then flip y
    origin = np.array([low[0], high[1]])
    to_svg = np.array([origin, [scale, -scale]])
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
        f'viewBox="0 0 {width} {height}" role="img">',
        f"<title>{esc(title)}</title>" if title else "",
        f'<path d="{_path(outline, to_svg, close=True)}" fill="{ROAD_GREY}" '
        f'stroke="{ROAD_BORDER}" stroke-width="0.8"/>',
    ]
    for ob in obstacles:  # its outline (a cylinder's: the rays' polygon), not thinned
        parts.append(f'<path class="obstacle" d="{_path(ob.corners()[:-1], to_svg, close=True)}" '
                     f'fill="{ROAD_BORDER}" stroke="black" stroke-width="0.6"/>')  # fmt: skip
    end = (np.array(road.spine_points[-1]) - origin) * to_svg[1]
    parts.append(f'<circle cx="{end[0]:.1f}" cy="{end[1]:.1f}" r="3" fill="black"/>')
    for number, (label, run) in enumerate(runs.items()):
        poses = run if isinstance(run, np.ndarray) else run.poses
        if len(poses) < 2:
            continue
        # the first run wide and solid, the others narrow and dashed on top: where two
        # trajectories coincide, both colours show (the first on either side of the second)
        style = 'stroke-width="3.4"' if number == 0 else 'stroke-width="1.3" stroke-dasharray="5 3"'
        parts.append(
            f'<path d="{_path(_thin(poses[:, :2], half_pixel), to_svg)}" fill="none" '
            f'stroke="{colours[label]}" {style}/>'
        )
        failed = None if isinstance(run, np.ndarray) else failure_index(run)
        if failed is not None:
            x, y = (poses[failed, :2] - origin) * to_svg[1]
            parts.append(
                f'<path d="M{x - 4:.1f},{y - 4:.1f} L{x + 4:.1f},{y + 4:.1f} M{x - 4:.1f},'
                f'{y + 4:.1f} L{x + 4:.1f},{y - 4:.1f}" stroke="black" stroke-width="2"/>'
            )
    if mark is not None:
        x, y = (np.array(mark) - origin) * to_svg[1]
        parts.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="6" fill="none" stroke="black" '
                     f'stroke-width="1.5"/>')  # fmt: skip
    parts.append("</svg>")
    return "".join(p for p in parts if p)


def card(link: str, road: Road, runs: Mapping[str, Run], colours: Mapping[str, str],
         title: str, status: str, detail: str = "",
         obstacles: Sequence[Obstacle] = ()) -> str:  # fmt: skip
    """A road's thumbnail (with a scenario's ``obstacles``) and caption (``title``, the status
    badge, ``detail``), linking to its page."""
    svg = thumbnail_svg(road, runs, colours, title=title, obstacles=obstacles)
    caption = f"<b>{esc(title)}</b><br>{badge(status)} {esc(detail)}"
    return (f'<a href="{esc(link)}"><div class="cell"><div class="thumb">{svg}</div>'
            f'<div class="caption">{caption}</div></div></a>')  # fmt: skip


def cards(items: list[str], colours: Mapping[str, str]) -> str:
    """Cards in a grid under the models' colour key."""
    return colour_key(colours) + f'<div class="grid thumbs">{"".join(items)}</div>'
