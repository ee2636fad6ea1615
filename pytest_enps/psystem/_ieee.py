"""IEEE 754 meanings of PeP's operations, for ``on_error="nan"``.

Each operation first runs exactly as PeP runs it (Python numbers, Python operators), so a
run without errors gives the same numbers in both modes.  Only where Python raises (``1/0``,
``log(0)``, an int too large for a float) the result is recomputed in float64 with NumPy, as
the batched engine computes it: ``inf``, ``-inf`` or ``nan``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import Any

from pytest_enps.psystem.operators import Operator

__all__ = ["ieee"]

Number = int | float


@functools.cache
def _float64() -> dict[str, Callable[..., Any]]:
    """The float64 meaning of each operation (numpy, imported on the first error only: it
    costs more than the rest of ``enps run``'s start-up)."""
    import numpy as np

    def _deg(x: Any) -> Any:
        return np.degrees(x)

    return {
        "+": np.add,
        "-": np.subtract,
        "*": np.multiply,
        "/": np.divide,
        "^": np.power,
        "sin": np.sin,
        "sind": lambda x: np.sin(np.radians(x)),
        "asin": np.arcsin,
        "asind": lambda x: _deg(np.arcsin(x)),
        "cos": np.cos,
        "cosd": lambda x: np.cos(np.radians(x)),
        "acos": np.arccos,
        "acosd": lambda x: _deg(np.arccos(x)),
        "tan": np.tan,
        "tand": lambda x: np.tan(np.radians(x)),
        "atan": np.arctan,
        "atand": lambda x: _deg(np.arctan(x)),
        "atan2": np.arctan2,
        "atan2d": lambda y, x: _deg(np.arctan2(y, x)),
        "cot": lambda x: np.divide(1.0, np.tan(x)),
        "cotd": lambda x: np.divide(1.0, np.tan(np.radians(x))),
        "acot": lambda x: np.arctan(np.divide(1.0, x)),
        "acotd": lambda x: _deg(np.arctan(np.divide(1.0, x))),
        "sqrt": np.sqrt,
        "abs": np.abs,
        "log": np.log,
        "log10": np.log10,
        "log2": np.log2,
        "min": lambda a, b: b if not a < b else a,
        "max": lambda a, b: b if not a > b else a,
        "floor": np.floor,
        "sign": np.sign,
    }


def _as_float(value: Number) -> float:
    try:
        return float(value)
    except OverflowError:  # an int beyond the float range
        return math.inf if value > 0 else -math.inf


def ieee(op: Operator) -> Callable[..., Number]:
    """``op``'s Python meaning, falling back to float64 semantics where Python raises."""
    exact = op.apply

    def apply(*args: Number) -> Number:
        try:
            return exact(*args)
        except (ArithmeticError, ValueError, TypeError):
            import numpy as np

            fallback = _float64()[op.symbol]
            with np.errstate(all="ignore"):
                return float(fallback(*(np.float64(_as_float(a)) for a in args)))

    apply.__name__ = f"ieee_{op.symbol}"
    return apply
