"""Production functions: PeP's shunting-yard, then a checked expression tree.

The operator stack works exactly as PeP's ``processPostfixOperator``: an operator is pushed
only when its level is strictly greater than the level on top of the stack, otherwise the top
is popped first.  Where PeP would then crash or silently compute nonsense (an operator without
operands, two operands without an operator, an undeclared name), we stop with a located error.
"""

from __future__ import annotations

import difflib
import math
import sys
from collections.abc import Iterable
from dataclasses import dataclass

from pytest_enps.errors import EnpsSyntaxError, Location
from pytest_enps.psystem._lexer import Kind, Token
from pytest_enps.psystem.model import Call, Expr, Num, Ref
from pytest_enps.psystem.operators import BINARY, FUNCTIONS, PREFIX, Fixity, Operator

__all__ = ["parse_expression", "suggest"]


@dataclass(frozen=True, slots=True)
class _OpItem:
    op: Operator
    token: Token


_OPEN = "("


def suggest(name: str, candidates: Iterable[str], preferred: Iterable[str] = ()) -> str:
    """`` (did you mean `x`?)`` when a close spelling exists, else ``""``.

    Names in ``preferred`` (the membrane's own) are tried first.  A transposition (``sing``
    for ``sign``) beats difflib's closest match (``sin``).  The cost is bounded: a name longer
    than :data:`_MAX_SUGGESTED` gets no suggestion, and only candidates of about its length
    (at most :data:`_MAX_POOL` of them) are compared.
    """
    if len(name) > _MAX_SUGGESTED:
        return ""
    slack = max(2, len(name) // 2)
    for group in (preferred, candidates):
        pool = [c for c in group if abs(len(c) - len(name)) <= slack and c != name][:_MAX_POOL]
        key = sorted(name)
        swapped = [c for c in pool if len(c) == len(name) and sorted(c) == key]
        matches = swapped or difflib.get_close_matches(name, pool, n=1, cutoff=0.6)
        if matches:
            return f" (did you mean `{matches[0]}`?)"
    return ""


_MAX_SUGGESTED = 64  # longer names are not typos of a name anyone wrote
_MAX_POOL = 5_000  # difflib compares each: ~10 µs apiece
_LONGEST_FUNCTION = max(len(name) for name in FUNCTIONS)


def _pep_prefix(name: str) -> Operator | None:
    """The function PeP's tokenizer would see at the start of ``name`` (longest match)."""
    for length in range(min(len(name) - 1, _LONGEST_FUNCTION), 2, -1):
        op = FUNCTIONS.get(name[:length])
        if op is not None:
            return op
    return None


def parse_expression(
    tokens: list[Token],
    start: int,
    stop_symbols: frozenset[str],
    warnings: list[tuple[str, Location]],
    declared: frozenset[str] = frozenset(),
) -> tuple[Expr, int]:
    """Parse the expression starting at ``tokens[start]`` up to one of ``stop_symbols``.

    Returns the tree and the index of the stopping token.  Constructs PeP reads differently
    from how they look are appended to ``warnings``.
    """
    output: list[Expr | _OpItem] = []
    stack: list[_OpItem | Token] = []  # a Token on the stack is an open parenthesis
    i = start
    first = tokens[start]
    expect_operand = True  # at the start, after `(` and after an operator
    strays: list[Location] = []  # operands that follow an operand with no operator between
    while True:
        tok = tokens[i]
        if tok.kind is Kind.END or (tok.kind is Kind.SYMBOL and tok.text in stop_symbols):
            break
        expect_operand_before = expect_operand
        expect_operand = False
        starts_operand = tok.kind in (Kind.NUMBER, Kind.NAME) or tok.text in ("(", "~")
        juxtaposed = starts_operand and not expect_operand_before
        if juxtaposed and not _juxtaposition_allowed(stack, tokens[i - 1]):
            strays.append(tok.location)
        if tok.kind is Kind.NUMBER:
            output.append(Num(parse_number(tok), tok.location))
        elif tok.kind is Kind.NAME:
            op = FUNCTIONS.get(tok.text)
            nxt = tokens[i + 1]
            if op is not None:
                _push(_OpItem(op, tok), stack, output)
                expect_operand = True
            elif nxt.kind is Kind.SYMBOL and nxt.text == "(" and tok.text not in declared:
                hint = suggest(tok.text, FUNCTIONS)
                split = _pep_prefix(tok.text)
                if split is None:
                    raise EnpsSyntaxError(f"unknown function `{tok.text}`{hint}", tok.location)
                # PeP's tokenizer splits `sing(x)` into `sin`, `g`, `(x)` and drops the
                # undeclared `g`: it computes sin(x).  Files that PeP runs must run the same.
                warnings.append(
                    (
                        f"unknown function `{tok.text}`{hint}; PeP reads it as `{split.symbol}` "
                        f"and drops `{tok.text[len(split.symbol) :]}`, and so does this engine",
                        tok.location,
                    )
                )
                _push(_OpItem(split, tok), stack, output)
                expect_operand = True
            else:
                output.append(Ref(tok.text, tok.location))
        elif tok.text == "(":
            stack.append(tok)
            expect_operand = True
        elif tok.text == ")":
            while stack and not isinstance(stack[-1], Token):
                output.append(stack.pop())  # type: ignore[arg-type]
            if not stack:
                raise EnpsSyntaxError("unbalanced `)`: no `(` to close", tok.location)
            stack.pop()
        elif tok.text in BINARY:
            if expect_operand_before:
                # PeP's RPN would miss an operand and crash while running: say so now.
                hint = " (write `~` for unary minus)" if tok.text == "-" else ""
                raise EnpsSyntaxError(
                    f"`{tok.text}` needs an operand on its left{hint}", tok.location
                )
            _push(_OpItem(BINARY[tok.text], tok), stack, output)
            expect_operand = True
        elif tok.text == "~":
            _push(_OpItem(PREFIX["~"], tok), stack, output)
            expect_operand = True
        elif tok.text == ",":
            raise EnpsSyntaxError(
                "`,` cannot separate operands: PeP's two-operand functions take juxtaposed "
                "operands, as in `min((a) (b))`",
                tok.location,
            )
        else:
            expected = " or ".join(f"`{s}`" for s in sorted(stop_symbols))
            raise EnpsSyntaxError(
                f"unexpected {tok.describe()} in a production function (expected {expected})",
                tok.location,
            )
        i += 1
    while stack:
        top = stack.pop()
        if isinstance(top, Token):
            raise EnpsSyntaxError("unbalanced `(`: never closed", top.location)
        output.append(top)
    return _build_tree(output, first.location, tokens[i], strays), i


def _push(item: _OpItem, stack: list[_OpItem | Token], output: list[Expr | _OpItem]) -> None:
    while stack and isinstance(top := stack[-1], _OpItem) and top.op.level >= item.op.level:
        output.append(stack.pop())  # type: ignore[arg-type]
    stack.append(item)


def _juxtaposition_allowed(stack: list[_OpItem | Token], previous: Token) -> bool:
    """Whether an operand may follow an operand here: the second operand of a two-operand
    function, as in ``min((a) (b))``, ``min(a b)`` or ``atan2 (y) (x)``."""
    if not stack:
        return False
    top = stack[-1]
    if isinstance(top, _OpItem):
        return top.op.arity == 2
    below = stack[-2] if len(stack) > 1 else None
    return isinstance(below, _OpItem) and below.op.arity == 2 and previous.text != ")"


def parse_number(tok: Token) -> int | float:
    """A NUMBER token's value, or a located error for one beyond the float range.

    PeP keeps integers exact, but crashes (OverflowError) as soon as one of 309 digits meets a
    float or a division; the compiled and batched engines compute in float64 throughout.  So a
    literal must fit in a float64, integer or not.
    """
    if len(tok.text) > _MAX_DIGITS:
        raise EnpsSyntaxError(
            f"number with {len(tok.text):,} digits: at most {_MAX_DIGITS} are supported",
            tok.location,
        )
    value: int | float = int(tok.text) if "." not in tok.text else float(tok.text)
    # An int is compared exactly (no conversion); a float too large is already inf.
    if value > sys.float_info.max if isinstance(value, int) else math.isinf(value):
        raise EnpsSyntaxError(
            f"number `{tok.text[:20]}...` ({len(tok.text.split('.')[0])} digits) is beyond the "
            "float range (about 1.8e308)",
            tok.location,
        )
    return value


_MAX_DIGITS = 4000  # below Python's int/str conversion limit (4300)
MAX_DEPTH = 400  # deeper trees would exhaust Python's recursion in the code generators


def _build_tree(
    rpn: list[Expr | _OpItem], start: Location, stop: Token, strays: list[Location]
) -> Expr:
    operands: list[Expr] = []
    depth: list[int] = []
    for item in rpn:
        if not isinstance(item, _OpItem):
            operands.append(item)
            depth.append(1)
            continue
        op, tok = item.op, item.token
        if len(operands) < op.arity:
            raise EnpsSyntaxError(_missing_operand(op), tok.location)
        args = tuple(operands[len(operands) - op.arity :])
        level = 1 + max(depth[len(depth) - op.arity :])
        if level > MAX_DEPTH:
            raise EnpsSyntaxError(
                f"expression nests more than {MAX_DEPTH} operations deep: split it", tok.location
            )
        del operands[len(operands) - op.arity :]
        del depth[len(depth) - op.arity :]
        operands.append(Call(op, args, tok.location))
        depth.append(level)
    if not operands:
        raise EnpsSyntaxError(f"empty production function before {stop.describe()}", start)
    if len(operands) > 1:
        raise EnpsSyntaxError(
            "two operands with no operator between them (PeP would drop one)",
            strays[0] if strays else _first_location(operands[1]),
        )
    return operands[0]


def _missing_operand(op: Operator) -> str:
    if op.symbol == "-":
        return "`-` needs two operands: write `~` for unary minus"
    if op.fixity is Fixity.BINARY:
        return f"`{op.symbol}` needs an operand on each side"
    if op.symbol == "~":
        return "`~` has no operand (PeP cannot negate a negation or an operator: add parentheses)"
    if op.arity == 2:
        return f"`{op.symbol}` needs two operands, written `{op.symbol}((a) (b))`"
    return f"`{op.symbol}` has no operand: write `{op.symbol}(...)` with parentheses"


def _first_location(expr: Expr) -> Location:
    if isinstance(expr, Call) and expr.op.fixity is Fixity.BINARY:
        return _first_location(expr.args[0])
    return expr.location
