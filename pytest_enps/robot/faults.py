"""A faulty E-puck: what its IR sensors read and how its wheels turn when something is off.

Each fault is off at its default, and a robot with every fault off computes exactly the floats
of a healthy one (the episode skips this module then).  Units and ranges:

- ``noise_scale``: factor on Webots' relative IR noise (the lookup table's sigma), 0…20;
  1 is the calibrated sensor, 0 a noise-free one.
- ``stuck_sensor`` / ``stuck_value``: one sensor (``"ps0"``…``"ps7"``) that always reads
  ``stuck_value`` (raw reading, 0…4095); a *dead* sensor is one stuck at 0.
- ``sensor_gain`` / ``sensor_bias``: every reading becomes gain·reading + bias, clipped at
  0…4095 (gain 0…4, bias −4095…4095 raw units); the stuck sensor reads its value regardless.
- ``left_gain`` / ``right_gain``: each wheel turns at gain × its commanded speed (0…2), then
  clamped to the motor's limit (asymmetric wheels: a worn tyre, a weak motor).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from pytest_enps.errors import EnpsInputError
from pytest_enps.robot.epuck import IR_SENSORS, sensor_index

__all__ = ["FAULT_RANGES", "MAX_READING", "NO_FAULTS", "Faults", "check_range"]

MAX_READING = 4095.0
"""The largest raw reading (the lookup table's contact value)."""

#: Each numeric fault's accepted closed range.
FAULT_RANGES: dict[str, tuple[float, float]] = {
    "noise_scale": (0.0, 20.0),
    "stuck_value": (0.0, MAX_READING),
    "sensor_gain": (0.0, 4.0),
    "sensor_bias": (-MAX_READING, MAX_READING),
    "left_gain": (0.0, 2.0),
    "right_gain": (0.0, 2.0),
}


def check_range(name: str, value: object, low: float, high: float) -> float:
    """``value`` as a float when it is a finite number in [low, high], else one error line."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise EnpsInputError(f"{name} must be a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number) or not low <= number <= high:
        raise EnpsInputError(f"{name} must be in [{low:g}, {high:g}], got {value!r}")
    return number


@dataclass(frozen=True, slots=True)
class Faults:
    """The robot's faults (see the module docstring for units and ranges)."""

    noise_scale: float = 1.0
    stuck_sensor: str | None = None
    stuck_value: float = 0.0
    sensor_gain: float = 1.0
    sensor_bias: float = 0.0
    left_gain: float = 1.0
    right_gain: float = 1.0

    def __post_init__(self) -> None:
        for name, (low, high) in FAULT_RANGES.items():
            object.__setattr__(self, name, check_range(name, getattr(self, name), low, high))
        if self.stuck_sensor is not None:
            try:
                sensor_index(self.stuck_sensor)
            except KeyError:
                names = ", ".join(s.name for s in IR_SENSORS)
                raise EnpsInputError(
                    f"stuck_sensor must be one of {names}, got {self.stuck_sensor!r}"
                ) from None

    @property
    def is_default(self) -> bool:
        """No fault at all: the healthy robot."""
        return all(getattr(self, f.name) == getattr(NO_FAULTS, f.name) for f in fields(Faults))

    @property
    def senses_faultily(self) -> bool:
        return any(getattr(self, name) != getattr(NO_FAULTS, name) for name in _SENSING)

    @property
    def drives_faultily(self) -> bool:
        return self.left_gain != 1.0 or self.right_gain != 1.0

    def noise(self, row: list[float] | None) -> list[float] | None:
        """A step's standard-normal draws, scaled by :attr:`noise_scale`."""
        if row is None or self.noise_scale == 1.0:
            return row
        return [self.noise_scale * n for n in row]

    def readings(self, values: list[float]) -> list[float]:
        """The readings a faulty robot reports for the healthy sensor ``values``."""
        gain, bias = self.sensor_gain, self.sensor_bias
        if gain != 1.0 or bias != 0.0:
            values = [min(max(gain * v + bias, 0.0), MAX_READING) for v in values]
        if self.stuck_sensor is not None:
            values = list(values)
            values[sensor_index(self.stuck_sensor)] = self.stuck_value
        return values

    def wheels(self, left: float, right: float, limit: float) -> tuple[float, float]:
        """The wheel speeds (rad/s) a faulty robot turns at for commanded (clamped) ones."""
        left = min(max(self.left_gain * left, -limit), limit)
        right = min(max(self.right_gain * right, -limit), limit)
        return left, right


NO_FAULTS = Faults()
_SENSING = ("noise_scale", "stuck_sensor", "stuck_value", "sensor_gain", "sensor_bias")
