"""The road (grey) with every model's trajectory, start, ends, failure points and the IR fan.

A road is drawn whole (left panel) and, when some run failed, zoomed on the first failure
(right panel): the robot's body at that moment and its eight IR rays, each drawn to where it
meets a road border (a dot) or to its full reach.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import shapely
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Circle, PathPatch
from matplotlib.path import Path as MplPath

from pytest_enps.report.colours import ROAD_BORDER, ROAD_GREY
from pytest_enps.report.svg import new_figure, styled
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


def ir_fan(road: Road, pose: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, bool]]:
    """Per sensor (origin, end, hit): each ray from its origin to the nearest road border
    within the sensors' horizontal reach, or to that reach."""
    x, y, theta = (float(v) for v in pose[:3])
    c, s = math.cos(theta), math.sin(theta)
    reach = EPUCK.ir_range * math.cos(EPUCK.ir_pitch)
    borders = shapely.union(road.left_border, road.right_border)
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


def draw_road(ax: Axes, road: Road) -> None:
    for piece in shapely.get_parts(road.polygon):
        rings = [piece.exterior, *piece.interiors]
        vertices = [shapely.get_coordinates(ring) for ring in rings]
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


def road_axes(
    ax: Axes,
    road: Road,
    runs: Mapping[str, Run],
    colours: Mapping[str, str],
    *,
    legend: bool = True,
    markers: bool = True,
) -> None:
    """Road, trajectories (one colour per model), start, ends (squares), failures (crosses)."""
    draw_road(ax, road)
    widths = np.linspace(2.6, 1.4, max(len(runs), 2))  # earlier models wider: overlaps stay visible
    for width, (label, run) in zip(widths, runs.items(), strict=False):
        colour = colours[label]
        xy = run.poses[:, :2]
        if len(xy) == 0:
            continue
        verdict = "PASS" if run.passed else f"{run.outcome} at {run.progress:.0%}"
        ax.plot(xy[:, 0], xy[:, 1], color=colour, linewidth=width, zorder=4,
                label=f"{label}: {verdict}")  # fmt: skip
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
    ax.set_aspect("equal")
    ax.grid(False)
    if legend:
        ax.legend(loc="best", fontsize=8)


def _zoom_axes(ax: Axes, road: Road, runs: Mapping[str, Run], colours: Mapping[str, str],
               label: str, index: int) -> None:  # fmt: skip
    run = runs[label]
    pose = run.poses[index]
    road_axes(ax, road, runs, colours, legend=False)
    for origin, end, hit in ir_fan(road, pose):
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
    ax.set_title(f"{label} at the failure (t = {t:.2f} s) and its IR rays")
    ax.set_xlabel("x (m)")


def road_figure(
    road: Road,
    runs: Mapping[str, Run],
    colours: Mapping[str, str],
    *,
    title: str | None = None,
    zoom: bool = True,
    size: float = 4.6,
) -> Figure:
    """The whole road with every run; a zoom on the first failing run's failure when ``zoom``."""
    failing = [(label, failure_index(run)) for label, run in runs.items()]
    focus = next(((label, i) for label, i in failing if i is not None), None)
    panels = 2 if zoom and focus is not None else 1
    with styled():
        figure = new_figure(size * panels, size)
        axes = figure.subplots(1, panels, squeeze=False)[0]
        road_axes(axes[0], road, runs, colours)
        axes[0].set_xlabel("x (m)")
        axes[0].set_ylabel("y (m)")
        if title:
            axes[0].set_title(title)
        if panels == 2 and focus is not None:
            _zoom_axes(axes[1], road, runs, colours, focus[0], int(focus[1] or 0))
    return figure
