"""The parameters an envelope can be mapped over: a registry, one entry per knob.

Each :class:`Parameter` names a knob of the test (a turn's radius, the road's width, the
cruise speed, an obstacle's size, a wheel's weakness, ...), its unit, the range a map covers
by default, the values it may take at all, and where its value goes (:class:`Target`): into
the test road's geometry (a keyword of :func:`~.turn.turn_road`), into the binding (a
constant of the model set before step 0), into the scenario's one obstacle or into its
perturbations (:class:`~pytest_enps.scenarios.Perturbations`).  :func:`~.turn.setup_of` turns
a full set of values into the scenario and constants an episode needs.

Most parameters are real numbers (:class:`~pytest_enps.values.Real`); a few are categorical
(:class:`Choice`: the obstacle's kind, the dead sensor), whose values are the index of a
choice: a categorical axis has one column per choice and is never bisected.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass
from enum import Enum

from pytest_enps.envelope.bisect import grid_values
from pytest_enps.errors import EnpsInputError
from pytest_enps.robot.epuck import EPUCK, IR_SENSORS
from pytest_enps.scenarios.obstacles import OBSTACLE_RANGES
from pytest_enps.scenarios.perturbations import PERTURBATION_RANGES
from pytest_enps.sim.world import DEFAULT_BORDER_REFLECTION, DEFAULT_ROAD_WIDTH
from pytest_enps.values import Real, shown

__all__ = [
    "CRUISE_CONSTANT",
    "DIMENSIONLESS",
    "NO_SENSOR",
    "PARAMETERS",
    "Choice",
    "Parameter",
    "Target",
    "ZeroOr",
    "parameter_named",
    "parse_assignments",
    "parse_range",
]

#: The unit of a plain number (a factor): shown in ``--list``, left out of labels.
DIMENSIONLESS = "1"
#: The binding constant the paper's models read their cruise speed from (rad/s of a wheel).
CRUISE_CONSTANT = "cruiseSpeed"
#: The dead-sensor choice of a healthy robot.
NO_SENSOR = "none"


class Target(Enum):
    """Where a parameter's value goes."""

    ROAD = "road"  # a keyword of turn_road()
    BINDING = "binding"  # a constant of the binding, set before step 0
    OBSTACLE = "obstacle"  # a property of the scenario's one obstacle
    PERTURBATION = "perturbation"  # a perturbation of the scenario (the robot's, its world's)


@dataclass(frozen=True)
class Choice:
    """A categorical value: one of ``names``, held as its index (a float, as every value)."""

    names: tuple[str, ...]

    @property
    def minimum(self) -> float:
        return 0.0

    @property
    def maximum(self) -> float:
        return float(len(self.names) - 1)

    def range_text(self) -> str:
        return "|".join(self.names)

    def describe(self) -> str:
        return f"one of {self.range_text()}"

    def parse(self, text: str) -> float:
        if text in self.names:
            return float(self.names.index(text))
        raise EnpsInputError(f"expected {self.describe()}, got {shown(text)}")

    def name(self, value: float) -> str:
        return self.names[int(value)]


@dataclass(frozen=True)
class ZeroOr(Real):
    """0 (the thing is absent) or a decimal number from ``minimum`` to ``maximum``."""

    def describe(self) -> str:
        return f"0 or a decimal number in [{self.minimum:g}, {self.maximum:g}]"

    def range_text(self) -> str:
        return f"0 or [{self.minimum:g}, {self.maximum:g}]"

    def parse(self, text: str) -> float:
        try:
            value = Real(0.0, self.maximum).parse(text)
        except EnpsInputError:
            value = -1.0
        if value == 0.0 or self.minimum <= value <= self.maximum:
            return value
        raise EnpsInputError(f"expected {self.describe()}, got {shown(text)}")


@dataclass(frozen=True)
class Parameter:
    """One knob: ``name`` on the command line, ``label`` on an axis, ``unit``, ``default``
    (its value when another pair is mapped), ``low``/``high`` (the range mapped by default),
    ``limits`` (every value it may take) and where it goes (``target``, ``key``)."""

    name: str
    label: str
    unit: str
    default: float
    low: float
    high: float
    limits: Real | Choice
    description: str
    target: Target
    key: str

    @property
    def axis_label(self) -> str:
        return self.label if self.unit == DIMENSIONLESS else f"{self.label} ({self.unit})"

    @property
    def choices(self) -> tuple[str, ...] | None:
        """The names of a categorical parameter's values; None for a number."""
        return self.limits.names if isinstance(self.limits, Choice) else None

    def text(self, value: float) -> str:
        """``value`` as ``--cell`` reads it back exactly: a number's repr, a choice's name."""
        return self.limits.name(value) if isinstance(self.limits, Choice) else repr(value)

    def short(self, value: float) -> str:
        """``value`` for a table: ``0.3``, or a choice's name."""
        return self.limits.name(value) if isinstance(self.limits, Choice) else f"{value:g}"

    def json_value(self, value: float) -> float | str:
        """``value`` in ``envelope.json``: a number, or a choice's name."""
        return self.limits.name(value) if isinstance(self.limits, Choice) else value

    def grid(self, low: float, high: float, count: int) -> list[float]:
        """The values an axis from ``low`` to ``high`` takes: ``count`` equally spaced for a
        number, every choice between them for a categorical parameter."""
        if self.choices:
            return [float(k) for k in range(int(low), int(high) + 1)]
        return grid_values(low, high, count)

    def with_unit(self, value: float) -> str:
        """``0.3 m``; a dimensionless value or a choice alone."""
        if self.unit == DIMENSIONLESS or self.choices:
            return self.short(value)
        return f"{value:g} {self.unit}"


def _real(name: str) -> Real:
    """The scenarios' own accepted range of a perturbation."""
    return Real(*PERTURBATION_RANGES[name])


_SENSORS = Choice((NO_SENSOR, *(s.name for s in IR_SENSORS)))
_HEADING = math.degrees(PERTURBATION_RANGES["start_heading"][1])
# a cylinder's diameter: the narrower of its and a box side's ranges
_OBSTACLE_SIZE = ZeroOr(2 * OBSTACLE_RANGES["radius"][0], 2 * OBSTACLE_RANGES["radius"][1])

_REGISTRY = (
    Parameter(
        "radius", "turn radius R", "m", 0.3, 0.096, 0.4, Real(0.02, 1.0),
        "radius of the test road's one turn (SBST minimum in the epuck preset: 0.226 m; a "
        "turn tighter than half the road's width folds the road: INVALID)",
        Target.ROAD, "radius",
    ),
    Parameter(
        "angle", "turn angle A", "deg", 90.0, 15.0, 180.0, Real(-300.0, 300.0),
        "how far the turn turns, left positive (the road: straight, the arc, straight)",
        Target.ROAD, "angle",
    ),
    Parameter(
        "width", "road width", "m", DEFAULT_ROAD_WIDTH, 0.084, 0.25, Real(0.074, 0.5),
        "distance between the borders (the E-puck's body is 0.074 m across; the paper's "
        "road 0.19 m)",
        Target.ROAD, "width",
    ),
    Parameter(
        "cruise", "cruise speed", "rad/s", 1.0, 0.5, EPUCK.max_wheel_speed,
        Real(0.05, EPUCK.max_wheel_speed),
        f"the binding constant {CRUISE_CONSTANT} (wheel rad/s; × 0.02 m = m/s; the motors' "
        f"limit is {EPUCK.max_wheel_speed} rad/s, faster commands are clamped)",
        Target.BINDING, CRUISE_CONSTANT,
    ),
    Parameter(
        "reflection", "border reflection factor", DIMENSIONLESS, DEFAULT_BORDER_REFLECTION,
        0.05, 1.0, _real("border_reflection"),
        "how much IR light the road borders reflect (1: white; the calibrated borders 0.25)",
        Target.PERTURBATION, "border_reflection",
    ),
    Parameter(
        "noise", "IR noise scale", "× Webots σ", 1.0, 0.0, 8.0, _real("noise_scale"),
        "the IR sensors' noise as a multiple of Webots' lookup-table sigma (0: noiseless "
        "readings; the scenario perturbation noise_scale)",
        Target.PERTURBATION, "noise_scale",
    ),
    Parameter(
        "obstacle", "obstacle kind", DIMENSIONLESS, 0.0, 0.0, 1.0, Choice(("box", "cylinder")),
        "the obstacle's shape when obstacle_size > 0: a square box (side obstacle_size, "
        "square to the road) or an upright cylinder (diameter obstacle_size)",
        Target.OBSTACLE, "kind",
    ),
    Parameter(
        "obstacle_size", "obstacle size", "m", 0.0, 0.005, 0.08,
        _OBSTACLE_SIZE,
        "the side of the box or the cylinder's diameter (0: no obstacle); solid and "
        "IR-visible (reflection 1): touching it is a FAIL, a road it blocks INVALID",
        Target.OBSTACLE, "size",
    ),
    Parameter(
        "obstacle_offset", "obstacle offset", "m", 0.0, -0.06, 0.06,
        Real(*OBSTACLE_RANGES["offset"]),
        "the obstacle centre's distance left of the road's spine (negative: right)",
        Target.OBSTACLE, "offset",
    ),
    Parameter(
        "obstacle_at", "obstacle progress", DIMENSIONLESS, 0.5, 0.1, 0.9,
        Real(*OBSTACLE_RANGES["at"]),
        "where along the road the obstacle stands, as a fraction of its length (0.5: the "
        "middle of the default turn)",
        Target.OBSTACLE, "at",
    ),
    Parameter(
        "wheel_asymmetry", "wheel asymmetry", DIMENSIONLESS, 0.0, -0.5, 0.5, Real(-1.0, 1.0),
        "a: the right wheel turns at (1 + a/2) × its command, the left at (1 − a/2) × "
        "(positive: the robot pulls left); multiplies left_gain and right_gain",
        Target.PERTURBATION, "left_gain/right_gain",
    ),
    Parameter(
        "left_gain", "left wheel gain", DIMENSIONLESS, 1.0, 0.5, 1.5, _real("left_gain"),
        "the left wheel turns at gain × its command (within the motors' limit)",
        Target.PERTURBATION, "left_gain",
    ),
    Parameter(
        "right_gain", "right wheel gain", DIMENSIONLESS, 1.0, 0.5, 1.5, _real("right_gain"),
        "the right wheel turns at gain × its command (within the motors' limit)",
        Target.PERTURBATION, "right_gain",
    ),
    Parameter(
        "sensor_gain", "IR sensor gain", DIMENSIONLESS, 1.0, 0.25, 2.0, _real("sensor_gain"),
        "every IR reading becomes gain × reading + bias, clipped to 0…4095",
        Target.PERTURBATION, "sensor_gain",
    ),
    Parameter(
        "sensor_bias", "IR sensor bias", "raw", 0.0, -500.0, 500.0, _real("sensor_bias"),
        "added to every IR reading after the gain (raw units of the 0…4095 reading)",
        Target.PERTURBATION, "sensor_bias",
    ),
    Parameter(
        "dead_sensor", "dead sensor", DIMENSIONLESS, 0.0, 0.0, float(len(IR_SENSORS)), _SENSORS,
        "one IR sensor reads 0 for ever (none: every sensor works)",
        Target.PERTURBATION, "stuck_sensor",
    ),
    Parameter(
        "start_offset", "start offset", "m", 0.0, -0.04, 0.04, _real("start_offset"),
        "where the robot starts, metres left of the spine",
        Target.PERTURBATION, "start_offset",
    ),
    Parameter(
        "start_heading", "start heading", "deg", 0.0, -45.0, 45.0, Real(-_HEADING, _HEADING),
        "added to the robot's starting heading, left positive",
        Target.PERTURBATION, "start_heading",
    ),
)  # fmt: skip

#: Every parameter by name, in the order ``enps envelope --list`` shows them.
PARAMETERS: Mapping[str, Parameter] = {p.name: p for p in _REGISTRY}


def parameter_named(name: str, what: str = "parameter") -> Parameter:
    """The parameter called ``name``, or one line naming it with a close spelling."""
    try:
        return PARAMETERS[name]
    except KeyError:
        pass
    close = difflib.get_close_matches(name.lower(), list(PARAMETERS), n=1, cutoff=0.5)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    known = ", ".join(PARAMETERS)
    raise EnpsInputError(f"{what}: unknown parameter {shown(name)}{hint}; known: {known}")


def parse_range(text: str, parameter: Parameter, what: str) -> tuple[float, float]:
    """``LO:HI`` → (lo, hi) within ``parameter``'s limits and lo < hi, or one line."""
    lo_text, colon, hi_text = text.partition(":")
    if not colon:
        raise EnpsInputError(f"{what}: expected LO:HI, got {shown(text)}")
    try:
        lo, hi = parameter.limits.parse(lo_text), parameter.limits.parse(hi_text)
    except EnpsInputError as error:
        raise EnpsInputError(f"{what}: {parameter.name} {error}") from None
    if not lo < hi:
        raise EnpsInputError(f"{what}: LO must be below HI, got {shown(text)}")
    return lo, hi


def parse_assignments(words: list[str], what: str) -> dict[str, float]:
    """``NAME=VALUE`` words → values by parameter name, each known, in range and given once."""
    values: dict[str, float] = {}
    for word in words:
        name, equals, value = word.partition("=")
        if not equals:
            raise EnpsInputError(f"{what}: expected NAME=VALUE, got {shown(word)}")
        parameter = parameter_named(name, what)
        if name in values:
            raise EnpsInputError(f"{what}: {name} is given twice")
        try:
            values[name] = parameter.limits.parse(value)
        except EnpsInputError as error:
            raise EnpsInputError(f"{what}: {name} {error}") from None
    return values
