"""The P system inside a Webots controller: one step of the paper's Algorithm 1 per call.

:class:`EnpsController` is what ``enps_controller.py`` (the controller ``enps webots`` writes)
drives: eight IR readings in, the two wheel speeds out, with pytest-enps's engine and binding
doing exactly what ``enps drive`` does with them (same conversion, same constants and enzymes
set before step 0, same clamping to the motors' limit), so a Webots run and an ``enps drive``
run differ only in the world they drive in.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from pytest_enps.psystem import load
from pytest_enps.psystem.engine import Engine
from pytest_enps.robot.epuck import IR_SENSORS
from pytest_enps.sim.bindings import Binding, read_binding

__all__ = ["SENSOR_NAMES", "EnpsController", "NonFiniteSpeedError"]

SENSOR_NAMES = tuple(sensor.name for sensor in IR_SENSORS)
"""The E-puck's IR sensors in reading order (``ps0``…``ps7``): Webots' device names."""


class NonFiniteSpeedError(ArithmeticError):
    """The model put nan or inf on a motor variable (``enps drive`` calls this an ERROR)."""


class EnpsController:
    """A ``.pep`` model with its binding, one engine instance seeded with ``seed``."""

    def __init__(self, model: str | Path, binding: str | Path | None = None, seed: int = 0):
        self.model = load(model)
        self.binding = read_binding(binding) if binding is not None else Binding()
        self.engine = Engine(self.model, seed=seed, on_error="nan")
        self.steps = 0
        names, enzymes = self.model.variable_names, self.model.enzyme_names
        self.binding.check(names, enzymes, str(self.model.path))
        for name, value in self.binding.constants.items():
            self.engine.set(name, value)
        for name in self.binding.enzymes_to_set(enzymes):
            self.engine.set(name, self.binding.enzyme_value)

    def step(self, readings: Sequence[float], max_speed: float) -> tuple[float, float]:
        """The wheel speeds (rad/s, within ±``max_speed``) for the readings of ps0…ps7."""
        binding, engine = self.binding, self.engine
        for name, value in zip(binding.input_names, binding.convert_one(list(readings)),
                               strict=True):  # fmt: skip
            engine.set(name, value)
        engine.step()
        self.steps += 1
        left, right = engine.get(binding.left), engine.get(binding.right)
        for name, value in ((binding.left, left), (binding.right, right)):
            if not math.isfinite(value):
                raise NonFiniteSpeedError(f"non-finite speed {name} = {value} at step {self.steps}")
        return (min(max(float(left), -max_speed), max_speed),
                min(max(float(right), -max_speed), max_speed))  # fmt: skip
