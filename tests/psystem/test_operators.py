"""Hand-computed expectations for every PeP operator and function, quirks included.

Each case is a one-membrane model whose single program computes the expression into ``out``
(share 1/1 = 1.0, so ``out`` is ``1.0 * value``: exact for floats).  Variables ``a, b, c``
default to 1, 2, 3.
"""

from __future__ import annotations

import math

import pytest

from pytest_enps.errors import EnpsSyntaxError
from pytest_enps.psystem import loads
from pytest_enps.psystem._interp import evaluate
from pytest_enps.psystem.engine import Engine
from tests.psystem.helpers import EXPR_COLUMN, EXPR_LINE, load_one, value_after_one_step

Number = int | float

# (id, expression, variables, expected) - expected written out by hand (or as the one
# math-module call that defines it), never by running the engine.
CASES: list[tuple[str, str, dict[str, Number], float]] = [
    # --- arithmetic and PeP's one-level-per-operator precedence -------------------------
    ("plus", "a + b", {}, 3.0),
    ("minus", "a - b", {}, -1.0),
    ("times", "b * c", {}, 6.0),
    ("true-division", "7 / 2", {}, 3.5),
    ("power", "b ^ c", {}, 8.0),
    ("negate", "~a", {}, -1.0),
    ("negate-expression", "~(a + b)", {}, -3.0),
    ("float-literal", "2.5 * b", {}, 5.0),
    ("plus-minus-is-plus-of-difference", "0.1+0.2-0.3", {}, 2.7755575615628914e-17),
    ("a+b-c-right-grouped", "a + b - c", {"a": 3.3, "b": 4.0, "c": 0.6}, 6.699999999999999),
    ("a*b/c-right-grouped", "a * b / c", {"a": 1.3, "b": 2.5, "c": 2.3}, 1.4130434782608698),
    ("a-b+c-left-grouped", "a - b + c", {}, 2.0),
    ("a/b*c-left-grouped", "a / b * c", {}, 1.5),
    ("power-left-assoc", "2^3^2", {}, 64.0),
    ("negate-binds-tighter-than-power", "~2^2", {}, 4.0),
    ("negate-binds-tighter-than-power-spaced", "~ 2 ^ 2", {}, 4.0),
    ("negative-exponent", "2 ^ ~1", {}, 0.5),
    ("negate-variable-then-power", "~a^2", {"a": 3}, 9.0),
    ("times-before-plus", "1 + 2 * 3", {}, 7.0),
    ("parentheses", "(1 + 2) * 3", {}, 9.0),
    ("power-before-times", "2 * 3 ^ 2", {}, 18.0),
    ("fractional-power", "4 ^ 0.5", {}, 2.0),
    ("exact-big-int", "2^100 + 1 - 2^100", {}, 1.0),
    # --- comparisons: int 0/1, each on its own level -----------------------------------
    ("eq-true", "1 == 1", {}, 1.0),
    ("eq-false", "1 == 2", {}, 0.0),
    ("ne-true", "1 != 2", {}, 1.0),
    ("ne-false", "1 != 1", {}, 0.0),
    ("lt", "a < b", {}, 1.0),
    ("lt-equal-false", "b < b", {}, 0.0),
    ("le-equal", "2 <= 2", {}, 1.0),
    ("gt", "c > b", {}, 1.0),
    ("gt-false", "a > b", {}, 0.0),
    ("ge-false", "2 >= 3", {}, 0.0),
    ("ge-equal", "3 >= 3", {}, 1.0),
    ("comparison-below-arithmetic", "1 + 2 > 2", {}, 1.0),
    ("comparison-times", "(3 > 2) * 5", {}, 5.0),
    ("gt-then-lt-left-grouped", "a > b < c", {"a": 1, "b": 2, "c": 3}, 1.0),
    ("lt-then-gt-right-grouped", "a < b > c", {"a": 1, "b": 2, "c": 0.5}, 0.0),
    ("eq-then-ne-right-grouped", "2 == 2 != 0", {}, 0.0),
    ("ne-then-eq-left-grouped", "2 != 3 == 0", {}, 0.0),
    ("le-then-lt-left-grouped", "a <= b < c", {"a": 3, "b": 2, "c": 0.5}, 1.0),
    ("lt-then-le-right-grouped", "a < b <= c", {"a": -1, "b": 1, "c": 0.5}, 1.0),
    # int 2^1000 + (1 - 2^1000) is exactly 1; with a float comparison result it would be 0.0
    ("comparison-result-is-int", "2^(1000*(2>1)) + 1 - 2^1000", {}, 1.0),
    # --- trigonometry -------------------------------------------------------------------
    ("sin", "sin(a)", {}, 0.8414709848078965),
    ("sin-then-power", "sin(a)^2", {"a": 2}, math.sin(2) ** 2),
    ("cos", "cos(0)", {}, 1.0),
    ("cos-of-sin", "cos(sin(a))", {}, math.cos(math.sin(1))),
    ("tan", "tan(1)", {}, 1.5574077246549023),
    ("asin", "asin(1)", {}, math.pi / 2),
    ("acos", "acos(1)", {}, 0.0),
    ("atan", "atan(1)", {}, math.pi / 4),
    ("atan2-y-then-x", "atan2((a) (b))", {}, math.atan2(1, 2)),
    ("atan2-quadrant", "atan2((~1) (~1))", {}, -3 * math.pi / 4),
    ("cot", "cot(1)", {}, 1 / math.tan(1)),
    ("acot", "acot(2)", {}, math.atan(0.5)),
    # --- degree variants ---------------------------------------------------------------
    ("sind", "sind(30)", {}, math.sin(math.radians(30))),
    ("sind-prefix-without-parentheses", "sind 90 + a*0", {}, 1.0),
    ("cosd", "cosd(60)", {}, 0.5000000000000001),
    ("tand", "tand(45)", {}, 0.9999999999999999),
    ("cotd", "cotd(45)", {}, 1.0000000000000002),
    ("asind", "asind(1)", {}, 90.0),
    ("acosd", "acosd(0)", {}, 90.0),
    ("atand", "atand(1)", {}, 45.0),
    ("atan2d", "atan2d((1) (0))", {}, 90.0),
    ("atan2d-negative-x", "atan2d((0) (~1))", {}, 180.0),
    ("acotd", "acotd(1)", {}, 45.0),
    # --- other functions ----------------------------------------------------------------
    ("sqrt", "sqrt(16)", {}, 4.0),
    ("sqrt-2", "sqrt(2)", {}, 1.4142135623730951),
    ("sqrt-prefix-binds-tight", "sqrt a + 1", {"a": 16}, 5.0),
    ("sqrt-number-prefix", "sqrt 16", {}, 4.0),
    ("abs-negative", "abs(~3)", {}, 3.0),
    ("abs-positive", "abs(2.5)", {}, 2.5),
    ("negated-abs", "~abs(~3)", {}, -3.0),
    ("log", "log(2)", {}, 0.6931471805599453),
    ("log-1", "log(a)", {}, 0.0),
    ("log10", "log10(1000)", {}, 3.0),
    ("log10-prefix", "log10 100", {}, 2.0),
    ("log2", "log2(8)", {}, 3.0),
    ("log2-fraction", "log2(0.5)", {}, -1.0),
    ("min", "min((a) (b))", {}, 1.0),
    ("min-negative", "min((5) (~2))", {}, -2.0),
    ("min-without-inner-parentheses", "min(a b)", {}, 1.0),
    ("max", "max((a) (b))", {}, 2.0),
    ("max-of-expressions", "max((a+b) (c*2))", {}, 6.0),
    # PeP calls min(second, first): on an int/float tie the second (float) wins, and
    # float 2^1000 + (1 - 2^1000) is 0.0 whereas the int would give exactly 1.
    ("min-tie-returns-second", "min((2^1000) (2.0^1000)) + 1 - 2^1000", {}, 0.0),
    ("min-tie-returns-second-int", "min((2.0^1000) (2^1000)) + 1 - 2^1000", {}, 1.0),
    ("max-tie-returns-second", "max((2^1000) (2.0^1000)) + 1 - 2^1000", {}, 0.0),
    ("floor", "floor(2.7)", {}, 2.0),
    ("floor-negative", "floor(~2.5)", {}, -3.0),
    ("floor-prefix", "floor a", {"a": 1.5}, 1.0),
    # prefix functions without parentheses follow the level table too: a higher-level
    # function may follow a lower one (`sin sqrt 4`), not the reverse (`sqrt sin 4` fails)
    ("lower-then-higher-prefix-function", "sin sqrt 4", {}, math.sin(2.0)),
    ("prefix-function-binds-before-times", "sqrt 4 * 4", {}, 8.0),
    ("prefix-function-binds-before-power", "sin a ^ 2", {}, math.sin(1) ** 2),
    ("negated-call", "~sin(a)", {}, -math.sin(1)),
    ("times-negative", "2 * ~3", {}, -6.0),
    ("negative-times", "~3 * 2", {}, -6.0),
    ("nested-min", "min((min((c) (b))) (a))", {}, 1.0),
    ("sign-negative", "sign(~3)", {}, -1.0),
    ("sign-zero", "sign(0)", {}, 0.0),
    ("sign-positive", "sign(2.5)", {}, 1.0),
    ("sign-prefix-then-minus", "sign a - 1", {}, 0.0),
]


@pytest.mark.parametrize(
    ("expr", "variables", "expected"),
    [case[1:] for case in CASES],
    ids=[case[0] for case in CASES],
)
def test_operator_value(expr: str, variables: dict[str, Number], expected: float) -> None:
    actual = value_after_one_step(expr, **variables)
    assert actual == expected, f"{expr}: expected {expected!r}, got {actual!r}"


def test_case_ids_are_unique() -> None:
    ids = [case[0] for case in CASES]
    assert len(ids) == len(set(ids))


@pytest.mark.parametrize(
    ("expr", "kind"),
    [
        ("1 < 2", int),
        ("2.5 > 1", int),
        ("3 * 4", int),
        ("7 / 7", float),
        ("2 ^ 3", int),
        ("2.0 ^ 3", float),
        ("floor(2.5)", int),
        ("abs(~3)", int),
    ],
)
def test_result_keeps_python_type(expr: str, kind: type) -> None:
    """PeP keeps Python's int/float typing (it shows in PeP's CSV as `0` vs `0.0`)."""
    model = load_one(expr)
    value = evaluate(model.programs[0].production, dict(model.initial_values))
    assert type(value) is kind


def test_comparison_nests_by_level_in_the_tree() -> None:
    """`a < b > c` is `a < (b > c)`: the root operator is `<`."""
    tree = load_one("a < b > c").programs[0].production
    assert tree.op.symbol == "<"  # type: ignore[union-attr]
    assert tree.args[1].op.symbol == ">"  # type: ignore[union-attr]
    tree = load_one("a > b < c").programs[0].production
    assert tree.op.symbol == "<"  # type: ignore[union-attr]
    assert tree.args[0].op.symbol == ">"  # type: ignore[union-attr]


@pytest.mark.parametrize(
    ("expr", "column", "fragment"),
    [
        ("cos sin a", 0, "`cos` has no operand"),
        ("sqrt sin 4", 0, "`sqrt` has no operand"),
        ("abs ~3", 0, "`abs` has no operand"),
        ("sin()", 0, "`sin` has no operand"),
        ("min((a))", 0, "`min` needs two operands"),
        ("atan2(a)", 0, "`atan2` needs two operands"),
    ],
    ids=[
        "function-of-bare-function",
        "higher-level-then-lower",
        "function-of-bare-negation",
        "empty-call",
        "min-1",
        "atan2-1",
    ],
)
def test_function_without_operand_is_located(expr: str, column: int, fragment: str) -> None:
    with pytest.raises(EnpsSyntaxError) as info:
        load_one(expr)
    location = info.value.location
    assert location is not None
    assert (location.line, location.column) == (EXPR_LINE, EXPR_COLUMN + column)
    assert fragment in info.value.message


@pytest.mark.parametrize(
    "name",
    ["cost", "maxSpeed", "min_a", "logic", "absx", "tank", "sinus", "floored", "signal"],
)
def test_identifiers_starting_with_function_names_are_whole_words(name: str) -> None:
    """Unlike PeP, `cost` is an identifier, not `cos` + `t`."""
    source = f"""\
s = {{
 H = {{m}};
 structure = [m ]m;
 m = {{
   var = {{{name}, out}};
   pr = {{2 * {name} -> 1|out}};
   var0 = (21, 0);
 }};
}}
"""
    model = loads(source)
    assert model.warnings == ()
    engine = Engine(model)
    engine.step()
    assert engine.get("out") == 42.0
    assert engine.get(name) == 0
