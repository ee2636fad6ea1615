"""Plots of search campaigns: progress per generation, the Pareto front, failures over
evaluations (NSGA-II against random search when both ran)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from pytest_enps.report.searchdata import SearchRun
from pytest_enps.report.svg import legend_below, new_figure, styled

__all__ = ["failures_figure", "pareto_figure", "progress_figure", "run_colours"]

_ALGORITHM_COLOURS = {"nsga2": "#1f5fd1", "random": "#ff8c00"}
_OTHERS = ("#8e44ad", "#00a6a6", "#b8860b", "#e377c2", "#5c3a21", "#7f7f7f")


def run_colours(runs: Sequence[SearchRun]) -> list[str]:
    """NSGA-II blue and random orange for the first campaign of each; others in order."""
    used: set[str] = set()
    spare = iter(_OTHERS * 4)
    colours = []
    for run in runs:
        colour = _ALGORITHM_COLOURS.get(run.algorithm)
        if colour is None or colour in used:
            colour = next(spare)
        used.add(colour)
        colours.append(colour)
    return colours


def progress_figure(runs: Sequence[SearchRun]) -> Figure:
    """Best badness and hypervolume after each generation."""
    with styled():
        figure = new_figure(9.2, 3.6)
        best, volume = figure.subplots(1, 2)
        for run, colour in zip(runs, run_colours(runs), strict=True):
            badness = run.summary.get("best_badness_per_generation") or []
            hv = run.summary.get("hypervolume") or []
            best.plot(range(len(badness)), badness, marker="o", markersize=3, color=colour,
                      label=run.label)  # fmt: skip
            volume.plot(range(len(hv)), hv, marker="o", markersize=3, color=colour)
        best.set_title("best badness")
        volume.set_title("hypervolume (badness × novelty)")
        for ax in (best, volume):
            ax.set_xlabel("generation")
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        legend_below(best)
    return figure


def pareto_figure(runs: Sequence[SearchRun]) -> Figure:
    """Every valid test as (novelty, badness); the final Pareto front joined and ringed."""
    with styled():
        figure = new_figure(4.6, 4.2)
        ax = figure.subplots()
        for run, colour in zip(runs, run_colours(runs), strict=True):
            points = np.array(
                [(t.get("novelty", 0.0), t.get("badness", 0.0)) for t in run.tests
                 if t.get("is_valid", True) and "badness" in t],
                dtype=np.float64,
            ).reshape(-1, 2)  # fmt: skip
            ax.scatter(points[:, 0], points[:, 1], s=14, color=colour, alpha=0.5,
                       linewidths=0)  # fmt: skip
            front = sorted(
                (float(p.get("novelty", 0.0)), float(p.get("badness", 0.0)))
                for p in run.summary.get("pareto_front", [])
            )
            if front:
                fx, fy = zip(*front, strict=True)
                ax.plot(fx, fy, color=colour, linewidth=1.2, marker="o", markersize=6,
                        markerfacecolor="none", label=f"{run.label}: front")  # fmt: skip
        ax.set_xlabel("novelty")
        ax.set_ylabel("badness")
        ax.set_title("tests and Pareto front")
        legend_below(ax)
    return figure


def failures_figure(runs: Sequence[SearchRun]) -> Figure:
    """Cumulative failures (solid) and distinct failures (dashed) against evaluations."""
    with styled():
        figure = new_figure(4.6, 4.2)
        ax = figure.subplots()
        for run, colour in zip(runs, run_colours(runs), strict=True):
            ids = np.array([int(t["id"]) for t in run.tests])
            failed = np.array([t.get("test_outcome") == "FAIL" for t in run.tests])
            distinct_ids = set(run.summary.get("distinct_failure_tests", []))
            distinct = np.array([int(t["id"]) in distinct_ids for t in run.tests])
            if len(ids) == 0:
                continue
            ax.step(ids, np.cumsum(failed), where="post", color=colour, label=run.label)
            ax.step(ids, np.cumsum(distinct), where="post", color=colour, linestyle="--",
                    label=f"{run.label}: distinct")  # fmt: skip
        ax.set_xlabel("evaluations")
        ax.set_ylabel("failures found")
        ax.set_ylim(bottom=0)  # counts: no negative axis when nothing failed
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_title("failures over evaluations")
        legend_below(ax)
    return figure
