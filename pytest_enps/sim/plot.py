"""A dependency-free SVG picture of a run: the road, its borders and the robot's path."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pytest_enps.sim.run import Run
from pytest_enps.sim.world import World

__all__ = ["write_svg"]

_COLOURS = {"PASS": "#2a9d3f", "FAIL": "#d62728", "ERROR": "#9467bd", "INVALID": "#7f7f7f"}


def _path(points: np.ndarray, scale: float, x0: float, y1: float) -> str:
    coords = " ".join(f"{(px - x0) * scale:.2f},{(y1 - py) * scale:.2f}" for px, py in points)
    return f"M {coords}"


def write_svg(path: str | Path, world: World, run: Run, pixels: int = 800) -> None:
    """Road polygon in grey, spine dashed, trajectory coloured by outcome, end marked."""
    exterior = np.asarray(world.polygon.exterior.coords)[:, :2]
    x0, y0 = exterior.min(axis=0) - 0.05
    x1, y1 = exterior.max(axis=0) + 0.05
    scale = pixels / max(x1 - x0, y1 - y0)
    width, height = (x1 - x0) * scale, (y1 - y0) * scale
    spine = np.column_stack([world.spine.ax, world.spine.ay])
    colour = _COLOURS.get(run.outcome, "#000000")
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}">',
        f"<title>{run}</title>",
        f'<path d="{_path(exterior, scale, x0, y1)} Z" fill="#cccccc" stroke="#555555"/>',
        f'<path d="{_path(spine, scale, x0, y1)}" fill="none" stroke="#ffffff" '
        'stroke-dasharray="4 4"/>',
    ]
    if run.steps:
        parts.append(
            f'<path d="{_path(run.poses[:, :2], scale, x0, y1)}" fill="none" '
            f'stroke="{colour}" stroke-width="2"/>'
        )
        ex, ey = run.poses[-1, :2]
        r = world.robot.body_radius * scale
        parts.append(
            f'<circle cx="{(ex - x0) * scale:.2f}" cy="{(y1 - ey) * scale:.2f}" r="{r:.2f}" '
            f'fill="none" stroke="{colour}"/>'
        )
    parts.append("</svg>")
    Path(path).write_text("\n".join(parts) + "\n", encoding="utf-8")
