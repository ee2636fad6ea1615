"""Time series of a run: wheel speeds, IR readings, lateral offset and P-system variables."""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from pytest_enps.report.roadplot import failure_index
from pytest_enps.report.svg import legend_right, new_figure, styled
from pytest_enps.robot.epuck import EPUCK
from pytest_enps.sim.run import Run

__all__ = ["select_variables", "series_figure"]

# The authors' binding names: sensor inputs s1…s6 and the motor outputs lw, rw.
_BOUND = re.compile(r"^(s\d+|lw|rw)$")
_MAX_VARIABLES = 8


def select_variables(run: Run, wanted: Sequence[str] | None = None) -> list[str]:
    """The recorded variables worth plotting: ``wanted`` if given, else the sensor inputs and
    motor outputs (``s1``…, ``lw``, ``rw``), else the first few."""
    if not run.variables:
        return []
    names = list(run.variables)
    if wanted is not None:
        return [n for n in wanted if n in run.variables]
    bound = [n for n in names if _BOUND.match(n)]
    return (bound or names)[:_MAX_VARIABLES]


def _mark_failure(ax: Axes, run: Run) -> None:
    index = failure_index(run)
    if index is not None:
        ax.axvline(index * run.time_step, color="black", linewidth=0.8, linestyle="--")


def series_figure(
    runs: Mapping[str, Run],
    colours: Mapping[str, str],
    *,
    variables: Sequence[str] | None = None,
    width: float = 9.2,
) -> Figure:
    """Panels sharing the time axis: wheel speeds and lateral offset of every run, then per
    run its eight IR readings and (when recorded) its selected P-system variables; dashed:
    the failure.  Readings are noisy (every step a new value): their lines are rasterised
    inside the SVG, a tenth of the size of thousands of vector segments."""
    per_run = []
    for label, run in runs.items():
        per_run.append((label, run, "sensors"))
        if select_variables(run, variables):
            per_run.append((label, run, "variables"))
    rows = 2 + len(per_run)
    with styled():
        figure = new_figure(width, 1.9 * rows)
        axes = figure.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]
        wheels, lateral = axes[0], axes[1]
        for label, run in runs.items():
            colour = colours[label]
            t = np.arange(1, run.steps + 1) * run.time_step
            if run.steps:
                wheels.plot(t, run.wheels[:, 0], color=colour, linewidth=1.0,
                            label=f"{label} left")  # fmt: skip
                wheels.plot(t, run.wheels[:, 1], color=colour, linewidth=1.0, linestyle="--",
                            label=f"{label} right")  # fmt: skip
            tp = np.arange(len(run.lateral)) * run.time_step
            lateral.plot(tp, 100 * run.lateral, color=colour, linewidth=1.0, label=label)
            _mark_failure(wheels, run)
            _mark_failure(lateral, run)
        edge = 100 * (max(r.road_width for r in runs.values()) / 2 - EPUCK.body_radius)
        for bound in (edge, -edge):
            lateral.axhline(bound, color="#888888", linewidth=0.8, linestyle=":")
        wheels.set_ylabel("wheel speed (rad/s)")
        legend_right(wheels)
        lateral.set_ylabel("lateral offset (cm)")
        lateral.set_title("offset from the spine, left positive (dotted: body touches a border)",
                          fontsize=8)  # fmt: skip
        for ax, (label, run, kind) in zip(axes[2:], per_run, strict=True):
            t = np.arange(1, run.steps + 1) * run.time_step
            if kind == "sensors":
                for i, sensor in enumerate(EPUCK.sensors):
                    ax.plot(t, run.sensors[:, i], linewidth=0.8, label=sensor.name,
                            color=f"C{i}", rasterized=True)  # fmt: skip
                ax.set_ylabel(f"{label}: IR value")
            else:
                assert run.variables is not None
                for i, name in enumerate(select_variables(run, variables)):
                    series = run.variables[name]
                    ax.plot(np.arange(1, len(series) + 1) * run.time_step, series,
                            linewidth=0.8, label=name, color=f"C{i}",
                            rasterized=True)  # fmt: skip
                ax.set_ylabel(f"{label}: P-system")
            legend_right(ax, ncols=1 if len(ax.get_lines()) <= 8 else 2)
            _mark_failure(ax, run)
        axes[-1].set_xlabel("time (s)")
    return figure
