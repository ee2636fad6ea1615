"""The road (grey) with every model's trajectory, start, ends, failure points and the IR fan.

A road is drawn whole (left panel) and, when some run failed, zoomed on a failure (right
panel: the page's own model's, else the first): the robot's body at that moment and its eight
IR rays, each drawn to where it meets a road border (a dot) or to its full reach.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import shapely
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Patch, PathPatch, Polygon
from matplotlib.path import Path as MplPath

from pytest_enps.report.colours import ROAD_BORDER, ROAD_GREY
from pytest_enps.report.svg import legend_below, new_figure, styled
from pytest_enps.roads import Road
from pytest_enps.robot.epuck import EPUCK
from pytest_enps.sim.run import Run

__all__ = ["draw_road", "failure_index", "ir_fan", "road_axes", "road_figure"]

_RAY = "#ff7f0e"
_ZOOM = 0.12  # m either side of the failure point


def failure_index(run: Run, oob_tolerance: float = 0.0) -> int | None:
    """The pose where the run failed: the first one off the road (beyond the tolerance), else
    the last one (stuck, out of time, model error); None for a passing run."""
    if run.passed or len(run.poses) == 0:
        return None
    off = np.flatnonzero(run.oob > oob_tolerance)
    return int(off[0]) if len(off) else len(run.poses) - 1


def ir_fan(
    road: Road, pose: np.ndarray, obstacles: Sequence[Any] = ()
) -> list[tuple[np.ndarray, np.ndarray, bool]]:
    """Per sensor (origin, end, hit): each ray from its origin to the nearest road border or
    obstacle outline within the sensors' horizontal reach, or to that reach."""
    x, y, theta = (float(v) for v in pose[:3])
    c, s = math.cos(theta), math.sin(theta)
    reach = EPUCK.ir_range * math.cos(EPUCK.ir_pitch)
    outlines = [ob.footprint().exterior for ob in obstacles]
    borders = shapely.union_all([road.left_border, road.right_border, *outlines])
    fan = []
    for sensor in EPUCK.sensors:
        origin = np.array([x + c * sensor.x - s * sensor.y, y + s * sensor.x + c * sensor.y])
        heading = theta + sensor.heading
        end = origin + reach * np.array([math.cos(heading), math.sin(heading)])
        hits = shapely.get_coordinates(shapely.LineString([origin, end]).intersection(borders))
        if len(hits):
            end = hits[np.argmin(np.hypot(*(hits - origin).T))]
        fan.append((origin, end, bool(len(hits))))
    return fan


def draw_road(ax: Axes, road: Road, obstacles: Sequence[Any] = (), panel: str = "road") -> None:
    """The road's surface, borders and spine, and its obstacles
    (:class:`pytest_enps.scenarios.Obstacle`) as dark outlined shapes to scale, each in an SVG
    group ``<panel>-obstacle-<n>``."""
    for piece in shapely.get_parts(road.polygon):
        rings = [piece.exterior, *piece.interiors]
        # an empty or degenerate ring (a road of one point has no area) has no path to draw
        vertices = [v for v in map(shapely.get_coordinates, rings) if len(v) >= 3]
        if not vertices:
            continue
        codes = [
            [MplPath.MOVETO] + [MplPath.LINETO] * (len(v) - 2) + [MplPath.CLOSEPOLY]
            for v in vertices
        ]
        path = MplPath(np.concatenate(vertices), np.concatenate(codes))
        ax.add_patch(PathPatch(path, facecolor=ROAD_GREY, edgecolor="none", zorder=1))
    for side in (+1, -1):
        border = road.border_points(side)
        ax.plot(border[:, 0], border[:, 1], color=ROAD_BORDER, linewidth=0.9, zorder=2)
    spine = road.spine_points
    ax.plot(spine[:, 0], spine[:, 1], color="white", linewidth=0.6, dashes=(4, 4), zorder=2)
    for number, ob in enumerate(obstacles):
        style = {"facecolor": ROAD_BORDER, "zorder": 3, "edgecolor": "black", "linewidth": 0.6}
        # a cylinder as its true circle (the rays' polygon is a detail of the simulator)
        if getattr(ob, "kind", "box") == "cylinder":
            patch: Patch = Circle((ob.x, ob.y), ob.radius, **style)
        else:
            patch = Polygon(ob.corners(), closed=True, **style)
        patch.set_gid(f"{panel}-obstacle-{number}")  # the SVG's <g id>: for tests and tools
        ax.add_patch(patch)


def _mark_end(ax: Axes, road: Road) -> None:
    """A black bar across the road where it ends (the finish line)."""
    spine = road.spine_points
    end, before = spine[-1], spine[-2]
    dx, dy = end - before
    norm = math.hypot(dx, dy) or 1.0
    across = np.array([-dy, dx]) / norm * road.width / 2
    bar = np.array([end - across, end + across])
    ax.plot(bar[:, 0], bar[:, 1], color="black", linewidth=2.2, solid_capstyle="butt", zorder=3,
            label="end of the road")  # fmt: skip


def road_axes(
    ax: Axes,
    road: Road,
    runs: Mapping[str, Run],
    colours: Mapping[str, str],
    *,
    legend: bool = True,
    markers: bool = True,
    obstacles: Sequence[Any] = (),
    panel: str = "road",
) -> None:
    """Road, trajectories (one colour per model), start, end of the road (black bar), where
    each run ended (squares) and failed (crosses); the legend below the axes, off the data."""
    draw_road(ax, road, obstacles, panel)
    for number, (label, run) in enumerate(runs.items()):
        colour = colours[label]
        xy = run.poses[:, :2]
        if len(xy) == 0:
            continue
        verdict = "PASS" if run.passed else f"{run.outcome} at {run.progress:.0%}"
        # the first model solid and wide, the others dashed and narrower on top of it: where
        # two trajectories coincide both colours still show
        style = {"linewidth": 2.4} if number == 0 else {"linewidth": 1.5, "dashes": (4, 2.5)}
        ax.plot(xy[:, 0], xy[:, 1], color=colour, zorder=4 + 0.01 * number,
                label=f"{label}: {verdict}", **style)  # fmt: skip
        if not markers:
            continue
        ax.plot(*xy[-1], marker="s", markersize=5, color=colour, markeredgecolor="black",
                markeredgewidth=0.5, zorder=6)  # fmt: skip
        failed = failure_index(run)
        if failed is not None:
            ax.plot(*xy[failed], marker="X", markersize=9, color=colour, markeredgecolor="black",
                    markeredgewidth=0.7, zorder=7)  # fmt: skip
    ax.plot(*road.start, marker="o", markersize=6, color="white", markeredgecolor="black",
            zorder=5, label="start")  # fmt: skip
    _mark_end(ax, road)
    ax.set_aspect("equal")
    ax.grid(False)
    if legend:
        legend_below(ax, ncols=2, fontsize=8)


def _zoom_axes(ax: Axes, road: Road, runs: Mapping[str, Run], colours: Mapping[str, str],
               label: str, index: int, obstacles: Sequence[Any] = ()) -> None:  # fmt: skip
    run = runs[label]
    pose = run.poses[index]
    road_axes(ax, road, runs, colours, legend=False, obstacles=obstacles, panel="zoom")
    for origin, end, hit in ir_fan(road, pose, obstacles):
        ax.plot([origin[0], end[0]], [origin[1], end[1]], color=_RAY, linewidth=1.0,
                zorder=8, linestyle="-" if hit else ":")  # fmt: skip
        if hit:
            ax.plot(*end, marker="o", markersize=3, color=_RAY, zorder=9)
    ax.add_patch(Circle((float(pose[0]), float(pose[1])), EPUCK.body_radius, fill=False,
                        edgecolor=colours[label], linewidth=1.2, zorder=8))  # fmt: skip
    # the heading as a black arrow, so it cannot be mistaken for a piece of trajectory
    centre = (float(pose[0]), float(pose[1]))
    tip = (centre[0] + EPUCK.body_radius * math.cos(pose[2]),
           centre[1] + EPUCK.body_radius * math.sin(pose[2]))  # fmt: skip
    ax.annotate("", xy=tip, xytext=centre, zorder=9,
                arrowprops={"arrowstyle": "-|>", "color": "black", "linewidth": 1.0})  # fmt: skip
    ax.set_xlim(pose[0] - _ZOOM, pose[0] + _ZOOM)
    ax.set_ylim(pose[1] - _ZOOM, pose[1] + _ZOOM)
    t = index * run.time_step
    # two short lines: one long one was cut off in the narrower pytest-html extra
    ax.set_title(f"{label} where it failed (t = {t:.2f} s)\nbody and IR rays", fontsize=9)
    ax.set_xlabel("x (m)")


def road_figure(
    road: Road,
    runs: Mapping[str, Run],
    colours: Mapping[str, str],
    *,
    title: str | None = None,
    zoom: bool = True,
    size: float = 4.6,
    focus: str | None = None,
    obstacles: Sequence[Any] = (),
) -> Figure:
    """The whole road with every run; when ``zoom``, a zoom on the failure of ``focus`` (the
    model whose page it is) if it failed, else of the first failing run."""
    failing = [(label, failure_index(run)) for label, run in runs.items()]
    failing.sort(key=lambda pair: pair[0] != focus)  # stable: the focus first, then in order
    first = next(((label, i) for label, i in failing if i is not None), None)
    panels = 2 if zoom and first is not None else 1
    with styled():
        figure = new_figure(size * panels, size)
        axes = figure.subplots(1, panels, squeeze=False)[0]
        road_axes(axes[0], road, runs, colours, obstacles=obstacles)
        axes[0].set_xlabel("x (m)")
        axes[0].set_ylabel("y (m)")
        if title:
            axes[0].set_title(title)
        if panels == 2 and first is not None:
            _zoom_axes(axes[1], road, runs, colours, first[0], int(first[1] or 0), obstacles)
    return figure
