"""Small builders shared by the psystem tests: one-membrane models and value comparison."""

from __future__ import annotations

import math

from pytest_enps.psystem import loads
from pytest_enps.psystem.engine import Engine
from pytest_enps.psystem.model import Model

Number = int | float

ONE_MEMBRANE = """\
s = {{
 H = {{m}};
 structure = [m ]m;
 m = {{
   var = {{a, b, c, out}};
   pr = {{{expr} -> 1|out}};
   var0 = ({a}, {b}, {c}, 0);
 }};
}}
"""
# Line and first column of the production function in ONE_MEMBRANE.
EXPR_LINE = 6
EXPR_COLUMN = 10


def one_membrane(expr: str, a: Number = 1, b: Number = 2, c: Number = 3) -> str:
    """Source of a model whose only program computes ``expr`` into ``out``."""
    return ONE_MEMBRANE.format(expr=expr, a=_literal(a), b=_literal(b), c=_literal(c))


def _literal(value: Number) -> str:
    # var0 lists write negative values with `-`, as PeP does.
    return repr(value)


def value_after_one_step(expr: str, a: Number = 1, b: Number = 2, c: Number = 3) -> Number:
    """``out`` after one step of the one-membrane model computing ``expr``."""
    engine = Engine(loads(one_membrane(expr, a, b, c), file="op.pep"))
    engine.step()
    return engine.get("out")


def load_one(expr: str, **values: Number) -> Model:
    return loads(one_membrane(expr, **values), file="op.pep")


def same(expected: float, actual: float, tol: float = 1e-9) -> bool:
    """PeP-trace equality: relative and absolute tolerance, NaN equals NaN."""
    if math.isnan(expected) or math.isnan(actual):
        return math.isnan(expected) and math.isnan(actual)
    return math.isclose(expected, actual, rel_tol=tol, abs_tol=tol)


def identical(expected: Number, actual: Number) -> bool:
    """Bit-identical: same type and value (NaN equals NaN)."""
    if type(expected) is not type(actual):
        return False
    if isinstance(expected, float) and math.isnan(expected):
        return math.isnan(actual)
    return expected == actual
