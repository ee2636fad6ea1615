"""Bindings: which P-system variables receive which sensors (through which conversion), which
drive the motors, and which constants and enzymes are set before step 0.

The default is the paper authors' controller (epuck.md §4.2): s1…s6 ← ps7, ps6, ps5, ps0, ps1,
ps2 through their distance quantiser, motors lw/rw in rad/s, their ``Weights.txt`` values, every
enzyme 1000 except the state-machine enzymes they leave alone.  Other bindings come from a small
TOML file (see :func:`read_binding`).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pytest_enps.errors import EnpsBindingError, EnpsFileNotFoundError
from pytest_enps.robot.epuck import IR_SENSORS, sensor_index
from pytest_enps.robot.ir import proximity, proximity_one, quantise_distance, quantise_one

__all__ = [
    "AUTHORS_EXCLUDED_ENZYMES",
    "AUTHORS_SENSORS",
    "AUTHORS_WEIGHTS",
    "CONVERSIONS",
    "Binding",
    "binding_for",
    "read_binding",
    "read_weights",
]

FloatArray = NDArray[np.float64]

# radubobe/Research@87499c4829ed "Modelling and testing robot controllers using ENPS/":
# Controllers/enps_controller.py (sensor order) and Models/Weights.txt (values).
AUTHORS_SENSORS: tuple[tuple[str, str], ...] = (
    ("s1", "ps7"),
    ("s2", "ps6"),
    ("s3", "ps5"),
    ("s4", "ps0"),
    ("s5", "ps1"),
    ("s6", "ps2"),
)
AUTHORS_WEIGHTS: Mapping[str, float] = {
    **{f"weightLeft{i}": w for i, w in enumerate((6.0, 4.0, 2.0, -6.0, -4.0, -2.0), 1)},
    **{f"weightRight{i}": w for i, w in enumerate((-6.0, -4.0, -2.0, 6.0, 4.0, 2.0), 1)},
    "cruiseSpeed": 1.0,
}
# Enzymes of Models 3/4's direction state machine, which the authors' Init.py does not set.
AUTHORS_EXCLUDED_ENZYMES = frozenset({"eds", "edw", "ed", "edd", "eds0", "eds1", "eds2", "eds3"})

CONVERSIONS = ("distance", "proximity", "raw")
"""distance: the authors' quantiser (bins 0.05…0.005 m, 0 for none); proximity: 0.06 − bin;
raw: the reading itself (0…4095)."""


@dataclass(frozen=True)
class Binding:
    """How the E-puck's sensors and motors connect to a P system's variables."""

    sensors: tuple[tuple[str, str], ...] = AUTHORS_SENSORS
    conversion: str = "distance"
    left: str = "lw"
    right: str = "rw"
    constants: Mapping[str, float] = field(default_factory=lambda: dict(AUTHORS_WEIGHTS))
    enzyme_value: float = 1000.0
    excluded_enzymes: frozenset[str] = AUTHORS_EXCLUDED_ENZYMES
    source: str = "the authors' binding"

    def __post_init__(self) -> None:
        if self.conversion not in CONVERSIONS:
            known = ", ".join(CONVERSIONS)
            raise EnpsBindingError(
                f"{self.source}: conversion {self.conversion!r} is not one of {known}"
            )
        names = {s.name for s in IR_SENSORS}
        for variable, sensor in self.sensors:
            if sensor not in names:
                raise EnpsBindingError(
                    f"{self.source}: variable {variable!r} reads unknown sensor {sensor!r}"
                )

    @cached_property
    def sensor_columns(self) -> NDArray[np.intp]:
        """Indices into ps0…ps7 of the bound sensors, in binding order."""
        return np.array([sensor_index(sensor) for _, sensor in self.sensors], dtype=np.intp)

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(variable for variable, _ in self.sensors)

    def with_weights(self, path: str | Path) -> Binding:
        """This binding with constants from a ``Weights.txt``-format file."""
        return replace(self, constants={**self.constants, **read_weights(path)})

    def convert(self, readings: FloatArray) -> FloatArray:
        """Readings (…, 8) → the bound variables' values (…, n_inputs)."""
        # take, not readings[..., columns]: that result is strided (column-major)
        chosen = readings.take(self.sensor_columns, axis=-1)
        if self.conversion == "distance":
            return quantise_distance(chosen)
        if self.conversion == "proximity":
            return proximity(chosen)
        return chosen

    def convert_one(self, readings: list[float]) -> list[float]:
        """:meth:`convert` for one robot's eight readings, in plain Python."""
        chosen = [readings[i] for i in self._columns]
        if self.conversion == "distance":
            return [quantise_one(r) for r in chosen]
        if self.conversion == "proximity":
            return [proximity_one(r) for r in chosen]
        return chosen

    @cached_property
    def _columns(self) -> list[int]:
        return [int(i) for i in self.sensor_columns]

    def check(self, variables: Sequence[str], enzymes: Sequence[str], model: str) -> None:
        """Every name the binding uses must be one of the model's variables (or enzymes)."""
        known = set(variables) | set(enzymes)
        used = [*self.input_names, self.left, self.right, *self.constants]
        for name in used:
            if name not in known:
                raise EnpsBindingError(
                    f"{self.source}: names variable {name!r}, which model {model} does not have"
                )

    def enzymes_to_set(self, enzymes: Sequence[str]) -> list[str]:
        return [e for e in enzymes if e not in self.excluded_enzymes and e not in self.constants]


def read_weights(path: str | Path) -> dict[str, float]:
    """A ``Weights.txt``-format file: ``name = value`` lines; other lines (name lists) ignored."""
    file = Path(path)
    try:
        text = file.read_text(encoding="utf-8")
    except OSError as error:
        raise EnpsFileNotFoundError(str(file), error.strerror or "cannot read") from error
    values: dict[str, float] = {}
    for number, line in enumerate(text.splitlines(), 1):
        if "=" not in line:
            continue
        name, _, value = (part.strip() for part in line.partition("="))
        try:
            values[name] = float(value)
        except ValueError:
            raise EnpsBindingError(f"{file}:{number}: {name} = {value!r} is not a number") from None
        if not name.isidentifier() or not math.isfinite(values[name]):
            raise EnpsBindingError(f"{file}:{number}: bad weight line {line.strip()!r}")
    return values


def read_binding(path: str | Path) -> Binding:
    """A TOML binding.  Every key is optional; missing ones keep the authors' defaults::

    conversion = "distance"          # or "proximity", "raw"
    weights = "Weights.txt"          # relative to this file
    [sensors]                        # variable = sensor
    s1 = "ps7"
    [motors]
    left = "lw"
    right = "rw"
    [constants]
    cruiseSpeed = 2.0
    [enzymes]
    value = 1000
    exclude = ["eds"]
    """
    file = Path(path)
    try:
        data = tomllib.loads(file.read_text(encoding="utf-8"))
    except OSError as error:
        raise EnpsFileNotFoundError(str(file), error.strerror or "cannot read") from error
    except tomllib.TOMLDecodeError as error:
        raise EnpsBindingError(f"{file}: {error}") from None
    known = {"conversion", "weights", "sensors", "motors", "constants", "enzymes"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise EnpsBindingError(
            f"{file}: unknown key {unknown[0]!r} (known: {', '.join(sorted(known))})"
        )
    options: dict[str, Any] = {"source": str(file)}
    try:
        if "sensors" in data:
            options["sensors"] = tuple((str(k), str(v)) for k, v in _table(data, "sensors").items())
        if "conversion" in data:
            options["conversion"] = str(data["conversion"])
        motors = _table(data, "motors")
        options.update({k: str(motors[k]) for k in ("left", "right") if k in motors})
        constants = dict(AUTHORS_WEIGHTS)
        if "weights" in data:
            constants.update(read_weights(file.parent / str(data["weights"])))
        constants.update({str(k): float(v) for k, v in _table(data, "constants").items()})
        options["constants"] = constants
        enzymes = _table(data, "enzymes")
        if "value" in enzymes:
            options["enzyme_value"] = float(enzymes["value"])
        if "exclude" in enzymes:
            options["excluded_enzymes"] = frozenset(str(e) for e in enzymes["exclude"])
    except (TypeError, ValueError) as error:
        if isinstance(error, EnpsBindingError):
            raise
        raise EnpsBindingError(f"{file}: {error}") from None
    return Binding(**options)


def _table(data: dict[str, Any], key: str) -> dict[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise EnpsBindingError(f"[{key}] must be a table")
    return value


def binding_for(
    model_path: str | Path, binding: str | Path | None = None, weights: str | Path | None = None
) -> Binding:
    """The binding a model runs with: ``binding`` (TOML) if given, else ``MODEL.toml`` beside
    the model if present, else the authors' default; then ``weights`` (Weights.txt) on top."""
    path = Path(binding) if binding else Path(model_path).with_suffix(".toml")
    chosen = read_binding(path) if binding or path.is_file() else Binding()
    return chosen.with_weights(weights) if weights else chosen
