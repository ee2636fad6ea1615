"""Perturbations of a scenario: faults of the robot and changes to its world, each off by default.

The robot's faults (``noise_scale``, ``stuck_sensor``/``stuck_value``, ``sensor_gain``/
``sensor_bias``, ``left_gain``/``right_gain``) are :class:`pytest_enps.robot.faults.Faults`'
(units and ranges there).  The others:

- ``cruise_speed``: rad/s written to the model's ``cruiseSpeed`` constant, 0.01…6.28 (the
  motors' limit); None: the binding's (the authors' 1.0).
- ``start_offset``: m to the left of the spine where the robot starts, −0.05…0.05;
  ``start_heading``: rad added to its heading, −π/2…π/2.  A start off the road is INVALID.
- ``border_reflection``: the borders' IR reflection factor, 0.01…1; None: the calibrated 0.25.
- ``road_width``: m between the borders, 0.08…0.40 (the body is 0.074 m); None: the road's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

from pytest_enps.robot.faults import FAULT_RANGES, Faults, check_range

__all__ = ["NO_PERTURBATIONS", "PERTURBATION_RANGES", "SIMPLEST", "Perturbations"]

#: Each numeric perturbation's accepted closed range (None-able ones: when set).
PERTURBATION_RANGES: dict[str, tuple[float, float]] = {
    **FAULT_RANGES,
    "cruise_speed": (0.01, 6.28),
    "start_offset": (-0.05, 0.05),
    "start_heading": (-math.pi / 2, math.pi / 2),
    "border_reflection": (0.01, 1.0),
    "road_width": (0.08, 0.40),
}

#: Per numeric perturbation: the value generators and minimisers simplify it towards (the
#: healthy, calibrated one; None: the road's own width).
SIMPLEST: dict[str, float | None] = {
    "noise_scale": 1.0, "stuck_value": 0.0, "sensor_gain": 1.0, "sensor_bias": 0.0,
    "left_gain": 1.0, "right_gain": 1.0, "cruise_speed": 1.0, "start_offset": 0.0,
    "start_heading": 0.0, "border_reflection": 0.25, "road_width": None,
}  # fmt: skip


@dataclass(frozen=True, slots=True)
class Perturbations(Faults):
    """Every perturbation of a scenario (see the module docstring): the robot's faults (the
    fields of :class:`Faults`) and its world's; the defaults change nothing."""

    cruise_speed: float | None = None
    start_offset: float = 0.0
    start_heading: float = 0.0
    border_reflection: float | None = None
    road_width: float | None = None

    def __post_init__(self) -> None:
        super(Perturbations, self).__post_init__()  # the faults' ranges and sensor name
        for name, (low, high) in PERTURBATION_RANGES.items():
            value = getattr(self, name)
            if value is not None and name not in FAULT_RANGES:
                object.__setattr__(self, name, check_range(name, value, low, high))

    @property
    def faults(self) -> Faults:
        """The robot's share of the perturbations."""
        return Faults(**{f.name: getattr(self, f.name) for f in fields(Faults)})

    def changed(self) -> dict[str, Any]:
        """The perturbations that are not at their default, by name."""
        return {
            f.name: getattr(self, f.name)
            for f in fields(self)
            if getattr(self, f.name) != getattr(NO_PERTURBATIONS, f.name)
        }

    def without(self, name: str) -> Perturbations:
        """These perturbations with ``name`` back at its default."""
        return replace(self, **{name: getattr(NO_PERTURBATIONS, name)})


NO_PERTURBATIONS = Perturbations()
