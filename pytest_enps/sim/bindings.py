"""Bindings: which P-system variables receive which sensors (through which conversion), which
drive the motors, and which constants and enzymes are set before step 0.

The default is the paper authors' controller (epuck.md §4.2): s1…s6 ← ps7, ps6, ps5, ps0, ps1,
ps2 through their distance quantiser, motors lw/rw in rad/s, their ``Weights.txt`` values, every
enzyme 1000 except the state-machine enzymes they leave alone.  Other bindings come from a small
TOML file (see :func:`read_binding`).
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pytest_enps.errors import EnpsBindingError, EnpsInputError, Location
from pytest_enps.files import read_input_text
from pytest_enps.numbers import plain_float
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
        if not self.sensors:
            raise EnpsBindingError(f"{self.source}: no sensor is bound: the robot would be blind")
        if self.left == self.right:
            raise EnpsBindingError(
                f"{self.source}: both motors are bound to {self.left!r}: the robot cannot steer"
            )
        inputs = set(self.input_names)
        for side, motor in (("left", self.left), ("right", self.right)):
            if motor in inputs:
                raise EnpsBindingError(
                    f"{self.source}: the {side} motor reads {motor!r}, which a sensor writes"
                )
            if motor in names:
                raise EnpsBindingError(
                    f"{self.source}: the {side} motor is bound to the sensor {motor!r}; bind it "
                    "to the model variable that holds the wheel speed"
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
        enzyme_names = set(enzymes)
        wired = [("the left motor", self.left), ("the right motor", self.right)]
        wired += [(f"sensor {sensor}", variable) for variable, sensor in self.sensors]
        for what, name in wired:
            if name in enzyme_names:
                raise EnpsBindingError(
                    f"{self.source}: {what} is bound to {name!r}, an enzyme of model {model} "
                    "(bind a variable)"
                )

    def enzymes_to_set(self, enzymes: Sequence[str]) -> list[str]:
        return [e for e in enzymes if e not in self.excluded_enzymes and e not in self.constants]


def read_weights(path: str | Path) -> dict[str, float]:
    """A ``Weights.txt``-format file, read strictly.

    Each line is blank, a ``#`` comment, a comma-separated list of names (the authors' files
    start with three) or ``name = value`` with a plain decimal value (:mod:`pytest_enps.numbers`).
    Anything else (a file that is not a weights file at all), a name given twice, or a value
    that is not a plain finite number is one error line naming the file and line.
    """
    file = Path(path)
    text = _read_text(file)
    values: dict[str, float] = {}
    lines: dict[str, int] = {}
    for number, line in enumerate(text.split("\n"), 1):
        content = line.split("#", 1)[0].strip()
        where = f"{file}:{number}"
        if not content:
            continue
        if "=" not in content:
            if not all(_NAME.fullmatch(n.strip()) for n in content.split(",")):
                raise EnpsBindingError(
                    f"{where}: {_shown(content)} is neither `name = value` nor a list of names "
                    "(is this a Weights.txt file?)"
                )
            continue
        name, _, value = (part.strip() for part in content.partition("="))
        if not _NAME.fullmatch(name):
            raise EnpsBindingError(f"{where}: {_shown(name)} is not a variable name")
        try:
            values[name] = plain_float(value)
        except ValueError as error:
            raise EnpsBindingError(f"{where}: {name} = {_shown(value)}: {error}") from None
        if name in lines:
            raise EnpsBindingError(f"{where}: {name} is given twice (first on line {lines[name]})")
        lines[name] = number
    return values


def _read_text(file: Path) -> str:
    try:
        return read_input_text(file).removeprefix("\ufeff").replace("\r\n", "\n")
    except EnpsInputError as error:
        if isinstance(error, EnpsBindingError):
            raise
        raise EnpsBindingError(error.one_line) from None


def _shown(text: str) -> str:
    return repr(text) if len(text) <= 40 else repr(text[:37] + "...")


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

    Read strictly: every value has its one type (no string read as a list of characters, no
    ``true`` read as 1.0), numbers are plain finite decimals (no ``1_0``, ``0x10``, ``inf``),
    unknown keys are errors at every level, and the wiring must make sense (see
    :class:`Binding`).
    """
    file = Path(path)
    text = _read_text(file)
    _check_plain_numbers(file, text)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise EnpsBindingError(*_toml_error(file, text, error)) from None
    except RecursionError:  # tomllib recurses once per nested array or inline table
        raise EnpsBindingError(f"{file}: TOML nests too deep to read") from None
    except ValueError as error:  # a number Python will not convert (the scan should stop it)
        raise EnpsBindingError(f"{file}: {str(error)[:100]}") from None
    _keys(file, "the binding", data, _TOP_KEYS)
    options: dict[str, Any] = {"source": str(file)}
    if "sensors" in data:
        sensors = _table(file, data, "sensors")
        options["sensors"] = tuple(
            (k, _string(file, f"sensors.{k}", v)) for k, v in sensors.items()
        )
    if "conversion" in data:
        options["conversion"] = _string(file, "conversion", data["conversion"])
    motors = _table(file, data, "motors")
    _keys(file, "[motors]", motors, ("left", "right"))
    options.update(
        {k: _string(file, f"motors.{k}", motors[k]) for k in ("left", "right") if k in motors}
    )
    constants = dict(AUTHORS_WEIGHTS)
    if "weights" in data:
        constants.update(read_weights(file.parent / _string(file, "weights", data["weights"])))
    for key, value in _table(file, data, "constants").items():
        constants[key] = _number(file, f"constants.{key}", value)
    options["constants"] = constants
    enzymes = _table(file, data, "enzymes")
    _keys(file, "[enzymes]", enzymes, ("value", "exclude"))
    if "value" in enzymes:
        options["enzyme_value"] = _number(file, "enzymes.value", enzymes["value"])
    if "exclude" in enzymes:
        exclude = enzymes["exclude"]
        if not isinstance(exclude, list):
            raise EnpsBindingError(f"{file}: enzymes.exclude must be a list of enzyme names")
        options["excluded_enzymes"] = frozenset(
            _string(file, "enzymes.exclude", e) for e in exclude
        )
    return Binding(**options)


_TOP_KEYS = ("conversion", "weights", "sensors", "motors", "constants", "enzymes")
_NAME = re.compile(r"[^\W\d]\w*")
# TOML's numbers that are not plain decimals: 1_000, 0x1F, 0o17, 0b101 (tomllib reads them all).
_NOT_PLAIN = re.compile(r"(?<![\w.])[+-]?(?:[0-9][0-9_]*_[0-9]|0[xob])", re.ASCII)
_LONG_NUMBER = re.compile(r"[0-9]{309,}", re.ASCII)
_TOML_STRING = re.compile(
    r'"""[\s\S]*?"""|\'\'\'[\s\S]*?\'\'\'|"(?:[^"\\\n]|\\.)*"|\'[^\'\n]*\'|#[^\n]*'
)
_TOML_WHERE = re.compile(r"^(.*) \(at line (\d+), column (\d+)\)$")


def _check_plain_numbers(file: Path, text: str) -> None:
    """Numbers are plain decimals of at most 308 digits (the float range): found in the text,
    outside strings and comments, since tomllib reads ``1_0`` as 10 and a 5,000-digit
    integer raises ValueError."""
    bare = _TOML_STRING.sub(lambda m: " " * len(m.group()), text)  # positions kept
    for pattern, message in (
        (_NOT_PLAIN, "not a plain decimal number: write digits without `_` (and not "
                     "hexadecimal, octal or binary)"),
        (_LONG_NUMBER, "a number of more than 308 digits: beyond the float range"),
    ):  # fmt: skip
        match = pattern.search(bare)
        if match is not None:
            line = text.count("\n", 0, match.start()) + 1
            start = text.rfind("\n", 0, match.start()) + 1
            end = text.find("\n", start)
            source = text[start : end if end >= 0 else len(text)]
            column = match.start() - start + 1
            where = Location(str(file), line, column, source if len(source) <= 200 else "")
            raise EnpsBindingError(message, where)


def _toml_error(
    file: Path, text: str, error: tomllib.TOMLDecodeError
) -> tuple[str, Location | None]:
    found = _TOML_WHERE.match(str(error))
    if found is None:
        return f"{file}: {error}", None
    line, column = int(found.group(2)), int(found.group(3))
    lines = text.split("\n")
    source = lines[line - 1] if 0 < line <= len(lines) else ""
    return f"invalid TOML: {found.group(1)}", Location(str(file), line, column, source[:200])


def _keys(file: Path, where: str, table: Mapping[str, Any], known: Sequence[str]) -> None:
    unknown = sorted(set(table) - set(known))
    if unknown:
        raise EnpsBindingError(
            f"{file}: unknown key {_shown(unknown[0])} in {where} (known: {', '.join(known)})"
        )


def _string(file: Path, key: str, value: Any) -> str:
    if not isinstance(value, str):
        raise EnpsBindingError(f"{file}: {key} must be a string, not {_toml_kind(value)}")
    return value


def _number(file: Path, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise EnpsBindingError(f"{file}: {key} must be a number, not {_toml_kind(value)}")
    if not abs(value) <= _MAX_VALUE:  # an int is compared exactly, nan fails too
        shown = f"{value:g}" if isinstance(value, float) else f"{str(value)[:12]}..."
        raise EnpsBindingError(f"{file}: {key} = {shown} is not a finite number of sane size")
    return float(value)


#: Largest constant or enzyme value read: the float range, less room to compute with.
_MAX_VALUE = 1e300


def _toml_kind(value: Any) -> str:
    kinds = {bool: "a boolean", str: "a string", int: "an integer", float: "a number"}
    kinds |= {list: "a list", dict: "a table"}
    return kinds.get(type(value), f"a {type(value).__name__}")


def _table(file: Path, data: dict[str, Any], key: str) -> dict[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise EnpsBindingError(f"{file}: [{key}] must be a table, not {_toml_kind(value)}")
    return value


def binding_for(
    model_path: str | Path, binding: str | Path | None = None, weights: str | Path | None = None
) -> Binding:
    """The binding a model runs with: ``binding`` (TOML) if given, else ``MODEL.toml`` beside
    the model if present, else the authors' default; then ``weights`` (Weights.txt) on top."""
    path = Path(binding) if binding else Path(model_path).with_suffix(".toml")
    chosen = read_binding(path) if binding or path.is_file() else Binding()
    return chosen.with_weights(weights) if weights else chosen
