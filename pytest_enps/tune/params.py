"""The constants a tuning run searches: names, bounds, and the map between a constant vector
and the optimisers' unit cube.

A parameter is a constant the binding sets before step 0 (by default its weights and
``cruiseSpeed``), searched within ``[lo, hi]``.  The optimisers work in ``[0, 1]`` per
parameter; CMA-ES samples the whole real line, which :func:`decode` folds back into the box
by reflection (a sample just past a bound maps just inside it, so the objective stays
continuous and the distribution is not piled up on the bound as clipping would).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from pytest_enps.errors import EnpsInputError

__all__ = [
    "DEFAULT_SPAN",
    "Parameter",
    "check_parameters",
    "decode",
    "default_parameters",
    "encode",
    "parse_parameter",
]

#: A default range spans 0 to this many times the starting value (its sign kept): the issue's
#: measurement (every weight × 3, cruise speed × 0.5 passes every road) lies well inside.
DEFAULT_SPAN = 5.0
_SPEC = re.compile(r"(?P<name>[^=\s]+)=(?P<lo>[^:]+):(?P<hi>.+)")


@dataclass(frozen=True)
class Parameter:
    """One constant searched within ``[lo, hi]`` (``lo < hi``, both finite)."""

    name: str
    lo: float
    hi: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.lo) and math.isfinite(self.hi)):
            raise EnpsInputError(f"--params {self.spec}: bounds must be finite numbers")
        if self.lo >= self.hi:
            raise EnpsInputError(f"--params {self.spec}: LO must be below HI")

    @property
    def spec(self) -> str:
        return f"{self.name}={self.lo:g}:{self.hi:g}"


def parse_parameter(text: str) -> Parameter:
    """``NAME=LO:HI`` → a :class:`Parameter`; a malformed one is a one-line error."""
    match = _SPEC.fullmatch(text.strip())
    if match is None:
        raise EnpsInputError(f"--params {text!r}: expected NAME=LO:HI, e.g. cruiseSpeed=0.2:3")
    name = match["name"]
    if not name.isidentifier():
        raise EnpsInputError(f"--params {text!r}: {name!r} is not a constant's name")
    bounds = []
    for part in (match["lo"], match["hi"]):
        try:
            bounds.append(float(part))
        except ValueError:
            raise EnpsInputError(f"--params {text!r}: {part!r} is not a number") from None
    return Parameter(name, bounds[0], bounds[1])


def default_parameters(constants: Mapping[str, float]) -> list[Parameter]:
    """Every constant the binding sets, from 0 to :data:`DEFAULT_SPAN` × its value (a zero
    one within ±1), in the binding's order."""
    found = []
    for name, value in constants.items():
        lo, hi = sorted((0.0, DEFAULT_SPAN * float(value))) if value else (-1.0, 1.0)
        found.append(Parameter(name, lo, hi))
    return found


def check_parameters(
    parameters: Sequence[Parameter],
    constants: Mapping[str, float],
    variables: Sequence[str],
    model: str,
) -> None:
    """Each parameter must be a constant the binding sets and a variable of the model, and be
    named once; the first one that is not is a one-line error (before any work)."""
    if not parameters:
        raise EnpsInputError("no parameter to tune (give --params NAME=LO:HI)")
    seen: set[str] = set()
    known = set(variables)
    for parameter in parameters:
        name = parameter.name
        if name in seen:
            raise EnpsInputError(f"--params: {name} is named twice")
        seen.add(name)
        if name not in constants:
            bound = ", ".join(constants) or "none"
            raise EnpsInputError(
                f"--params: unknown parameter {name!r}: the binding sets only these constants: "
                f"{bound}"
            )
        if name not in known:
            raise EnpsInputError(f"--params: model {model} has no constant {name!r}")


def encode(parameters: Sequence[Parameter], values: Mapping[str, float]) -> list[float]:
    """Constants → unit-cube coordinates (a value outside its range lands outside [0, 1])."""
    return [(float(values[p.name]) - p.lo) / (p.hi - p.lo) for p in parameters]


def decode(parameters: Sequence[Parameter], unit: Sequence[float]) -> dict[str, float]:
    """Unit-cube coordinates (any reals) → constants inside their ranges, by reflection."""
    return {
        p.name: p.lo + _reflect(float(u)) * (p.hi - p.lo)
        for p, u in zip(parameters, unit, strict=True)
    }


def _reflect(u: float) -> float:
    """``u`` folded into [0, 1]: a triangle wave of period 2 (identity on [0, 1])."""
    folded = math.fmod(abs(u), 2.0)
    return 2.0 - folded if folded > 1.0 else folded
