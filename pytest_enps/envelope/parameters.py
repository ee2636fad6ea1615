"""The parameters an envelope can be mapped over: a registry, one entry per knob.

Each :class:`Parameter` names a knob of the test (a turn's radius, the road's width, the
cruise speed, ...), its unit, the range a map covers by default, the values it may take at
all, and where its value goes: into the test road's geometry (:data:`Target.ROAD`, a keyword
of :func:`~.turn.turn_road`), into the world (:data:`Target.WORLD`, a keyword of
:class:`~pytest_enps.sim.world.World`, through ``world_option``) or into the binding
(:data:`Target.BINDING`, a constant of the model set before step 0).  :func:`setup_of` turns a
full set of values into the road, world options and constants an episode needs.

Scenario parameters (obstacle size, lateral offset, wheel asymmetry) join the registry as new
entries with a target of their own; nothing else here needs to change for them.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from pytest_enps.errors import EnpsInputError
from pytest_enps.robot.epuck import EPUCK, EPuck
from pytest_enps.sim.world import DEFAULT_BORDER_REFLECTION, DEFAULT_ROAD_WIDTH
from pytest_enps.values import Real, shown

__all__ = [
    "CRUISE_CONSTANT",
    "DIMENSIONLESS",
    "PARAMETERS",
    "Parameter",
    "Target",
    "noisy_robot",
    "parameter_named",
    "parse_assignments",
    "parse_range",
]

#: The unit of a plain number (a factor): shown in ``--list``, left out of labels.
DIMENSIONLESS = "1"
#: The binding constant the paper's models read their cruise speed from (rad/s of a wheel).
CRUISE_CONSTANT = "cruiseSpeed"


class Target(Enum):
    """Where a parameter's value goes."""

    ROAD = "road"  # a keyword of turn_road()
    WORLD = "world"  # a keyword of World (through the parameter's world_option)
    BINDING = "binding"  # a constant of the binding, set before step 0


def _same(value: float) -> Any:
    return value


@dataclass(frozen=True)
class Parameter:
    """One knob: ``name`` on the command line, ``label`` on an axis, ``unit``, ``default``
    (its value when another pair is mapped), ``low``/``high`` (the range mapped by default),
    ``limits`` (every value it may take), where it goes (``target``, ``key``) and, for a world
    option, how the value becomes the option (``world_option``)."""

    name: str
    label: str
    unit: str
    default: float
    low: float
    high: float
    limits: Real
    description: str
    target: Target
    key: str
    world_option: Callable[[float], Any] = field(default=_same, compare=False)

    @property
    def axis_label(self) -> str:
        return self.label if self.unit == DIMENSIONLESS else f"{self.label} ({self.unit})"

    def with_unit(self, value: float) -> str:
        """``0.3 m``; a dimensionless value alone."""
        return f"{value:g}" if self.unit == DIMENSIONLESS else f"{value:g} {self.unit}"


def noisy_robot(scale: float) -> EPuck:
    """The E-puck with its IR noise scaled: Webots' relative sigma (the lookup table's third
    column) times ``scale``; 0 reads every distance exactly, 1 is Webots' own noise."""
    if scale == 1.0:
        return EPUCK
    table = tuple((d, v, s * scale) for d, v, s in EPUCK.lookup_table)
    return EPuck(lookup_table=table)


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
        0.05, 1.0, Real(0.01, 1.0),
        "how much IR light the road borders reflect (1: white; the calibrated borders 0.25)",
        Target.WORLD, "border_reflection",
    ),
    Parameter(
        "noise", "IR noise scale", "× Webots σ", 1.0, 0.0, 8.0, Real(0.0, 50.0),
        "the IR sensors' relative noise as a multiple of Webots' lookup-table sigma (0: "
        "noiseless readings)",
        Target.WORLD, "robot", noisy_robot,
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
