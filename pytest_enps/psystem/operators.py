"""PeP's operators and functions: spelling, precedence, arity and Python meaning.

PeP gives every operator a level of its own (its ``OperatorType`` enum values double as
precedences) and pushes a new operator only when its level is strictly greater than the one on
top of the stack.  So ``a+b-c`` is ``a+(b-c)``, ``a*b/c`` is ``a*(b/c)``, ``2^3^2`` is
``(2^3)^2`` and ``~2^2`` is ``(~2)^2``.  Those float results must be reproduced exactly, so the
table below copies PeP's levels (``../shared/docs/pep.md`` §1.2).  ``floor`` and ``sign`` come
from the paper authors' PeP variant and sit above PeP's own functions.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum

__all__ = ["BINARY", "FUNCTIONS", "PREFIX", "Fixity", "Operator"]

Number = int | float


class Fixity(Enum):
    BINARY = "binary"
    PREFIX = "prefix"  # `~` and every function: applied to the operand(s) that follow


@dataclass(frozen=True, slots=True)
class Operator:
    symbol: str
    level: int
    arity: int
    fixity: Fixity
    # The Python function computing PeP's result.  The code generator inlines the cheap ones.
    apply: Callable[..., Number]

    def __repr__(self) -> str:
        return f"Operator({self.symbol!r})"


def _bool(result: bool) -> int:
    return 1 if result else 0


def _pow(base: Number, exponent: Number) -> Number:
    result = base**exponent
    if isinstance(result, complex):
        # PeP crashes later with a TypeError; a negative base with a fractional exponent is a
        # domain error.
        raise ValueError("math domain error")
    return result


def _sign(x: Number) -> Number:
    return (x > 0) - (x < 0)


def _binary(symbol: str, level: int, apply: Callable[..., Number]) -> Operator:
    return Operator(symbol, level, 2, Fixity.BINARY, apply)


def _function(symbol: str, level: int, apply: Callable[..., Number], arity: int = 1) -> Operator:
    return Operator(symbol, level, arity, Fixity.PREFIX, apply)


BINARY: dict[str, Operator] = {
    op.symbol: op
    for op in (
        _binary("==", 2, lambda a, b: _bool(a == b)),
        _binary("!=", 3, lambda a, b: _bool(a != b)),
        _binary("<", 4, lambda a, b: _bool(a < b)),
        _binary("<=", 5, lambda a, b: _bool(a <= b)),
        _binary(">", 6, lambda a, b: _bool(a > b)),
        _binary(">=", 7, lambda a, b: _bool(a >= b)),
        _binary("+", 8, lambda a, b: a + b),
        _binary("-", 9, lambda a, b: a - b),
        _binary("*", 10, lambda a, b: a * b),
        _binary("/", 11, lambda a, b: a / b),
        _binary("^", 12, _pow),
    )
}

NEGATE = Operator("~", 13, 1, Fixity.PREFIX, lambda a: -a)

_rad, _deg = math.radians, math.degrees
FUNCTIONS: dict[str, Operator] = {
    op.symbol: op
    for op in (
        _function("sin", 14, math.sin),
        _function("sind", 15, lambda x: math.sin(_rad(x))),
        _function("asin", 16, math.asin),
        _function("asind", 17, lambda x: _deg(math.asin(x))),
        _function("cos", 18, math.cos),
        _function("cosd", 19, lambda x: math.cos(_rad(x))),
        _function("acos", 20, math.acos),
        _function("acosd", 21, lambda x: _deg(math.acos(x))),
        _function("tan", 22, math.tan),
        _function("tand", 23, lambda x: math.tan(_rad(x))),
        _function("atan", 24, math.atan),
        _function("atand", 25, lambda x: _deg(math.atan(x))),
        # Two-operand functions take juxtaposed operands: atan2((y) (x)).
        _function("atan2", 26, math.atan2, arity=2),
        _function("atan2d", 27, lambda y, x: _deg(math.atan2(y, x)), arity=2),
        _function("cot", 28, lambda x: 1 / math.tan(x)),
        _function("cotd", 29, lambda x: 1 / math.tan(_rad(x))),
        _function("acot", 30, lambda x: math.atan(1 / x)),
        _function("acotd", 31, lambda x: _deg(math.atan(1 / x))),
        _function("sqrt", 32, math.sqrt),
        _function("abs", 33, abs),
        _function("log", 34, math.log),
        _function("log10", 35, math.log10),
        _function("log2", 36, math.log2),
        # PeP calls min and max with the operands swapped (pep.py L536-542): min(b, a).
        _function("min", 37, lambda a, b: min(b, a), arity=2),
        _function("max", 38, lambda a, b: max(b, a), arity=2),
        _function("floor", 39, math.floor),
        _function("sign", 40, _sign),
    )
}

PREFIX: dict[str, Operator] = {"~": NEGATE, **FUNCTIONS}
