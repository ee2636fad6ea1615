"""What a scenario adds to its road, as a page section: the obstacles and the perturbations
that are not at their default, each with its unit.

A failing scenario's page (:mod:`.case`) draws the obstacles on the road; this section says
what they are (kind, where, how large, turned how far, how bright) and how the robot and its
world were perturbed, so a reader can tell a dead sensor from a bad road.
"""

from __future__ import annotations

import math

from pytest_enps.report.page import esc, section, table
from pytest_enps.scenarios import Box, Scenario

__all__ = ["PERTURBATION_UNITS", "perturbation_rows", "scenario_section"]

#: Each perturbation's unit and what it means, as the page shows them.
PERTURBATION_UNITS: dict[str, tuple[str, str]] = {
    "noise_scale": ("× Webots σ", "IR noise, a multiple of the calibrated sensor's"),
    "stuck_sensor": ("", "this sensor reads stuck_value for ever"),
    "stuck_value": ("raw", "the stuck sensor's reading (0: dead)"),
    "sensor_gain": ("×", "every IR reading multiplied by this"),
    "sensor_bias": ("raw", "added to every IR reading"),
    "left_gain": ("×", "the left wheel turns at this times its command"),
    "right_gain": ("×", "the right wheel turns at this times its command"),
    "cruise_speed": ("rad/s", "the model's cruiseSpeed"),
    "start_offset": ("m", "start left of the spine"),
    "start_heading": ("rad", "added to the start heading, left positive"),
    "border_reflection": ("", "the borders' IR reflection factor (calibrated: 0.25)"),
    "road_width": ("m", "the road's width between its borders"),
}


def _number(value: float, unit: str) -> str:
    return f"{value:g} {unit}".strip()


def perturbation_rows(scenario: Scenario) -> list[list[str]]:
    """(name, value with unit, meaning) of each perturbation not at its default; a stuck
    sensor's value goes with it even at 0 (a dead sensor)."""
    changed = scenario.perturbations.changed()
    if "stuck_sensor" in changed:
        changed.setdefault("stuck_value", scenario.perturbations.stuck_value)
    rows = []
    for name, value in changed.items():
        unit, meaning = PERTURBATION_UNITS[name]
        if isinstance(value, str):
            shown = value
        elif name == "start_heading":
            shown = f"{value:g} rad ({math.degrees(value):.1f}°)"
        else:
            shown = _number(value, unit)
        rows.append([f"<code>{esc(name)}</code>", esc(shown), esc(meaning)])
    return rows


def _obstacle_rows(scenario: Scenario) -> list[list[str]]:
    rows = []
    for number, ob in enumerate(scenario.obstacles, 1):
        if isinstance(ob, Box):
            size = f"{1000 * ob.length:g} × {1000 * ob.width:g} mm"
            angle = f"{math.degrees(ob.angle):.1f}°"
        else:
            size, angle = f"⌀ {2000 * ob.radius:g} mm", "–"
        kind = "box" if isinstance(ob, Box) else "cylinder"
        rows.append([str(number), kind, f"{ob.at:.1%}", f"{1000 * ob.offset:+g} mm", esc(size),
                     angle, f"{ob.reflection:g}"])  # fmt: skip
    return rows


def scenario_section(scenario: Scenario) -> str:
    """The section listing ``scenario``'s obstacles and changed perturbations; empty for a
    plain road."""
    if scenario.is_plain:
        return ""
    parts = []
    if scenario.obstacles:
        parts.append(
            "<p>Obstacles (drawn to scale on the road, dark): where along the road, metres left "
            "of its spine, size, angle to the road and IR reflection factor.</p>"
        )
        parts.append(table(
            ["#", "kind", "at", "offset", "size", "angle", "reflection"],
            _obstacle_rows(scenario), numeric=(0, 2, 3, 6),
        ))  # fmt: skip
    rows = perturbation_rows(scenario)
    if rows:
        parts.append("<p>Perturbations not at their default:</p>")
        parts.append(table(["perturbation", "value", "what it does"], rows))
    return section("Scenario: obstacles and perturbations", *parts, anchor="scenario")
