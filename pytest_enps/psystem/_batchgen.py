"""Generate the batched step: straight-line NumPy calls on preallocated buffers.

Every array operation of a step writes into a buffer allocated once, at compile time, for
the batch size: a step allocates nothing.  (Fresh 100 kB+ temporaries cost a page-fault storm
each under glibc's malloc and made a naive version 3x slower.)  Programs with the same
production shape are evaluated as one block; their rows in the produced-value matrix are
contiguous, so results land in place.

As in :mod:`._codegen`, the source only holds names invented here (``S``, ``P``, ``b3``,
``i7``, ...) and is audited before it is compiled.
"""

from __future__ import annotations

import ast
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from pytest_enps.psystem.model import Call, Expr, Model, Num, Program

__all__ = ["BatchCode", "generate"]

FloatArray = npt.NDArray[np.float64]

_UFUNC = {
    "+": "np_add",
    "-": "np_subtract",
    "*": "np_multiply",
    "/": "np_divide",
    "^": "np_power",
    "==": "np_equal",
    "!=": "np_not_equal",
    "<": "np_less",
    "<=": "np_less_equal",
    ">": "np_greater",
    ">=": "np_greater_equal",
    "~": "np_negative",
    "sin": "np_sin",
    "asin": "np_arcsin",
    "cos": "np_cos",
    "acos": "np_arccos",
    "tan": "np_tan",
    "atan": "np_arctan",
    "atan2": "np_arctan2",
    "sqrt": "np_sqrt",
    "abs": "np_absolute",
    "log": "np_log",
    "log10": "np_log10",
    "log2": "np_log2",
    "floor": "np_floor",
    "sign": "np_sign",
}
_COMPARISON = frozenset({"==", "!=", "<", "<=", ">", ">="})
# Degree variants: (input conversion, function, output conversion)
_COMPOSED = {
    "sind": ("np_radians", "np_sin", None),
    "cosd": ("np_radians", "np_cos", None),
    "tand": ("np_radians", "np_tan", None),
    "asind": (None, "np_arcsin", "np_degrees"),
    "acosd": (None, "np_arccos", "np_degrees"),
    "atand": (None, "np_arctan", "np_degrees"),
    "atan2d": (None, "np_arctan2", "np_degrees"),
}
RISKY = frozenset(
    {
        "/",
        "^",
        "asin",
        "asind",
        "acos",
        "acosd",
        "cot",
        "cotd",
        "acot",
        "acotd",
        "sqrt",
        "log",
        "log10",
        "log2",
        "tan",
        "tand",
    }
)
_NUMPY_FUNCTIONS = """
    add subtract multiply divide power equal not_equal less less_equal greater greater_equal
    negative sin arcsin cos arccos tan arctan arctan2 sqrt absolute log log10 log2 floor sign
    radians degrees take copyto logical_or logical_not
"""
NUMPY_NAMES: dict[str, Any] = {f"np_{name}": getattr(np, name) for name in _NUMPY_FUNCTIONS.split()}
# The method, not np.take: that one's Python wrapper costs ~1 µs a call, twice the gather.
NUMPY_NAMES["np_take"] = np.ndarray.take
_SAFE = re.compile(r"^(?:[SAP]|NA|[bik]\d+|np_\w+|_risky|rng_integers|size)$")


def _shape(expr: Expr) -> str:
    if isinstance(expr, Num):
        return "C"
    if isinstance(expr, Call):
        return f"{expr.op.symbol}({','.join(_shape(a) for a in expr.args)})"
    return "R"


def _leaves(expr: Expr) -> list[Expr]:
    if isinstance(expr, Call):
        return [leaf for arg in expr.args for leaf in _leaves(arg)]
    return [expr]


@dataclass
class BatchCode:
    source: str
    step: Callable[[Callable[..., Any]], FloatArray | None]
    programs: tuple[Program, ...]  # row j of P and A is programs[j]
    rows: dict[str, int]  # row of each variable and enzyme in S
    namespace: dict[str, Any] = field(repr=False)


class _Gen:
    def __init__(self, size: int) -> None:
        self.size = size
        self.ns: dict[str, Any] = dict(NUMPY_NAMES)
        self.lines: list[str] = []
        self.n_buffers = 0
        self.n_consts = 0

    def emit(self, line: str) -> None:
        self.lines.append("    " + line)

    def buffer(self, rows: int, dtype: type = np.float64) -> str:
        name = f"b{self.n_buffers}"
        self.n_buffers += 1
        self.ns[name] = np.zeros((rows, self.size), dtype=dtype)
        return name

    def const(self, value: Any) -> str:
        name = f"i{self.n_consts}" if np.asarray(value).dtype == np.intp else f"k{self.n_consts}"
        self.n_consts += 1
        self.ns[name] = value
        return name

    def rows_of(self, array: str, index: list[int]) -> str:
        """An expression for ``array[index]``: a slice view when the rows are consecutive."""
        if _consecutive(index):
            return f"{array}[{index[0]}:{index[0] + len(index)}]"
        idx = self.const(np.array(index, dtype=np.intp))
        buf = self.buffer(len(index))
        self.emit(f"np_take({array}, {idx}, 0, {buf})")
        return buf


def _consecutive(index: list[int]) -> bool:
    return index == list(range(index[0], index[0] + len(index)))


def generate(model: Model, size: int, mode: str) -> BatchCode:
    g = _Gen(size)
    # Number programs by production shape so that each shape's rows are contiguous.
    by_shape: dict[str, list[Program]] = {}
    for p in model.programs:
        by_shape.setdefault(_shape(p.production), []).append(p)
    slot = _row_order(model)
    programs = tuple(p for group in by_shape.values() for p in group)
    row = {id(p): j for j, p in enumerate(programs)}
    n = len(programs)
    g.ns["S"] = np.zeros((len(model.names), size))
    g.ns["P"] = np.zeros((max(n, 1), size))
    g.ns["A"] = np.ones((n + 1, size), dtype=np.bool_)  # row n: all False, pads reader lists
    g.ns["A"][n] = False
    g.ns["NA"] = np.zeros((max(n, 1), size), dtype=np.bool_)

    # 1. Activation of enzymatic programs (grouped by number of inputs) and random choices.
    conditional: set[int] = set()
    by_arity: dict[int, list[Program]] = {}
    for p in programs:
        membrane = model.membrane(p.membrane)
        if membrane.enzymatic and p.enzyme is not None and p.inputs:
            by_arity.setdefault(len(p.inputs), []).append(p)
    for ps in by_arity.values():
        conditional.update(row[id(p)] for p in ps)
        least = g.rows_of("S", [slot[p.inputs[0]] for p in ps])
        if len(ps[0].inputs) > 1:
            acc = g.buffer(len(ps))
            g.emit(f"np_copyto({acc}, {least})")
            less = g.buffer(len(ps), np.bool_)
            for column in range(1, len(ps[0].inputs)):
                other = g.rows_of("S", [slot[p.inputs[column]] for p in ps])
                # Python's min keeps the earlier value unless a later one is smaller.
                g.emit(f"np_less({other}, {acc}, {less})")
                g.emit(f"np_copyto({acc}, {other}, where={less})")
            least = acc
        enzymes = g.rows_of("S", [slot[p.enzyme] for p in ps])  # type: ignore[index]
        rows = [row[id(p)] for p in ps]
        if _consecutive(rows):  # straight into A's rows
            g.emit(f"np_greater({enzymes}, {least}, A[{rows[0]}:{rows[-1] + 1}])")
        else:
            idx = g.const(np.array(rows, dtype=np.intp))
            out = g.buffer(len(ps), np.bool_)
            g.emit(f"np_greater({enzymes}, {least}, {out})")
            g.emit(f"A[{idx}] = {out}")
    for membrane in model.membranes:
        if membrane.enzymatic or len(membrane.programs) < 2:
            continue
        rows = [row[id(p)] for p in membrane.programs]
        conditional.update(rows)
        idx = g.const(np.array(rows, dtype=np.intp))
        choices = g.const(np.arange(len(rows), dtype=np.intp).reshape(-1, 1))
        g.emit(f"A[{idx}] = rng_integers(0, {len(rows)}, size) == {choices}")

    # 2. Production, one block per shape, straight into P's rows.
    start = 0
    for group in by_shape.values():
        k = len(group)
        columns = list(zip(*(_leaves(p.production) for p in group), strict=True))
        leaves = iter(columns)
        target = f"P[{start}:{start + k}]"
        value = _emit_expr(g, group[0].production, leaves, (start, k), slot, mode, target)
        if value != target:
            g.emit(f"np_copyto({target}, {value})")
        start += k
    if conditional and n:
        # Programs that did not run produce nothing (exactly 0, even where they overflowed).
        g.emit(f"np_logical_not(A[:{n}], NA)")
        g.emit("np_copyto(P, 0.0, where=NA)")

    # 3. Reset every consumed P object to 0.
    readers: dict[int, list[int]] = {}
    for p in programs:
        for name in p.inputs:
            readers.setdefault(slot[name], []).append(row[id(p)])
    always = [s for s, rs in readers.items() if not conditional.issuperset(rs)]
    if always:
        g.emit(f"S[{g.const(np.array(sorted(always), dtype=np.intp))}] = 0.0")
    cond = {s: rs for s, rs in readers.items() if conditional.issuperset(rs)}
    if cond:
        slots = list(cond)
        width = max(len(rs) for rs in cond.values())
        matrix = np.array(
            [cond[s] + [n] * (width - len(cond[s])) for s in sorted(cond)], dtype=np.intp
        )
        slots.sort()
        values = g.rows_of("S", slots)
        consumed = g.buffer(len(slots), np.bool_)
        g.emit(f"np_take(A, {g.const(matrix[:, 0].copy())}, 0, {consumed})")
        for column in range(1, width):
            other = g.buffer(len(slots), np.bool_)
            g.emit(f"np_take(A, {g.const(matrix[:, column].copy())}, 0, {other})")
            g.emit(f"np_logical_or({consumed}, {other}, {consumed})")
        g.emit(f"np_copyto({values}, 0.0, where={consumed})")
        if not values.startswith("S["):  # a gathered copy: scatter it back
            g.emit(f"S[{g.const(np.array(slots, dtype=np.intp))}] = {values}")

    # 4. Distribution: per target, old value + share 1 + share 2 ... in PeP's order.
    shares: dict[int, list[tuple[int, float]]] = {}
    for p in model.programs:  # PeP's order: H order, then rules in order
        for rule in p.rules:
            shares.setdefault(slot[rule.target], []).append(
                (row[id(p)], rule.coefficient / p.total)
            )
    if shares:
        targets = sorted(shares)
        acc = g.rows_of("S", targets)  # a view when targets are consecutive rows: in place
        for rank in range(max(len(s) for s in shares.values())):
            positions = [i for i, t in enumerate(targets) if len(shares[t]) > rank]
            progs = [shares[targets[i]][rank][0] for i in positions]
            ks = np.array([shares[targets[i]][rank][1] for i in positions]).reshape(-1, 1)
            term = g.rows_of("P", progs)
            if (ks == 1.0).all():
                scaled = term  # x * 1.0 is x, bit for bit (nan and inf included)
            else:
                scaled = g.buffer(len(positions))
                g.emit(f"np_multiply({term}, {g.const(ks)}, {scaled})")
            if len(positions) == len(targets):
                g.emit(f"np_add({acc}, {scaled}, {acc})")
            elif acc.startswith("S[") and _consecutive(positions):  # a slice of the view
                first = targets[positions[0]]
                part = f"S[{first}:{first + len(positions)}]"
                g.emit(f"np_add({part}, {scaled}, {part})")
            else:
                idx = g.const(np.array(positions, dtype=np.intp))
                part = g.buffer(len(positions))
                g.emit(f"np_take({acc}, {idx}, 0, {part})")
                g.emit(f"np_add({part}, {scaled}, {part})")
                g.emit(f"{acc}[{idx}] = {part}")
        if not acc.startswith("S["):
            g.emit(f"S[{g.const(np.array(targets, dtype=np.intp))}] = {acc}")
        # Only targets change (resets write 0): their sum tells whether all stayed finite.
        g.emit(f"return {acc}")

    body = g.lines or ["    pass"]
    source = "def _step(rng_integers):\n" + "\n".join(body) + "\n"
    _audit(source)
    g.ns["size"] = size
    g.ns["__builtins__"] = {}
    exec(compile(source, f"<enps batch {model.name}>", "exec"), g.ns)  # audited source
    return BatchCode(source, g.ns["_step"], programs, slot, g.ns)


def _row_order(model: Model) -> dict[str, int]:
    """Rows of the state matrix, arranged so the hot row sets are slices, not gathers.

    Order: conditionally reset non-targets, conditionally reset targets, other targets
    (unconditionally reset ones last), other unconditionally reset, the rest.  Then the
    conditional resets and the distribution work in place on two slices of the state.
    """
    targets = {rule.target for p in model.programs for rule in p.rules}
    readers: dict[str, list[Program]] = {}
    for p in model.programs:
        for name in p.inputs:
            readers.setdefault(name, []).append(p)

    def always_runs(p: Program) -> bool:
        membrane = model.membrane(p.membrane)
        if membrane.enzymatic:
            return p.enzyme is None or not p.inputs
        return len(membrane.programs) == 1

    def block(name: str) -> int:
        read_by = readers.get(name, [])
        unconditional = any(always_runs(p) for p in read_by)
        conditional = bool(read_by) and not unconditional
        if conditional:
            return 1 if name in targets else 0
        if name in targets:
            return 3 if unconditional else 2
        return 4 if unconditional else 5

    order = sorted(range(len(model.names)), key=lambda i: (block(model.names[i]), i))
    return {model.names[i]: row for row, i in enumerate(order)}


def _emit_expr(
    g: _Gen,
    node: Expr,
    leaves: Any,
    block: tuple[int, int],
    slot: dict[str, int],
    mode: str,
    into: str | None = None,
) -> str:
    """Emit code computing ``node`` for the programs in rows ``block = (start, k)`` of P.

    Returns the name of the array holding the result (``into``, when given, for a call).
    """
    k = block[1]
    if not isinstance(node, Call):
        column = next(leaves)
        if isinstance(column[0], Num):
            return g.const(np.array([float(leaf.value) for leaf in column]).reshape(-1, 1))
        return g.rows_of("S", [slot[leaf.name] for leaf in column])
    args = [_emit_expr(g, arg, leaves, block, slot, mode) for arg in node.args]
    symbol = node.op.symbol
    out = into or g.buffer(k)
    if symbol in _COMPARISON:
        flag = g.buffer(k, np.bool_)
        g.emit(f"{_UFUNC[symbol]}({args[0]}, {args[1]}, {flag})")
        g.emit(f"np_copyto({out}, {flag})")
    elif symbol in ("min", "max"):
        # PeP evaluates min(b, a): Python keeps b unless a < b (a > b for max).
        flag = g.buffer(k, np.bool_)
        g.emit(f"{'np_less' if symbol == 'min' else 'np_greater'}({args[0]}, {args[1]}, {flag})")
        g.emit(f"np_copyto({out}, {args[1]})")
        g.emit(f"np_copyto({out}, {args[0]}, where={flag})")
    elif symbol in ("cot", "cotd", "acot", "acotd"):
        if symbol.endswith("d") and symbol.startswith("c"):
            g.emit(f"np_radians({args[0]}, {out})")
            args = [out]
        if symbol.startswith("a"):
            g.emit(f"np_divide(1.0, {args[0]}, {out})")
            g.emit(f"np_arctan({out}, {out})")
            if symbol == "acotd":
                g.emit(f"np_degrees({out}, {out})")
        else:
            g.emit(f"np_tan({args[0]}, {out})")
            g.emit(f"np_divide(1.0, {out}, {out})")
    elif symbol in _COMPOSED:
        before, fn, after = _COMPOSED[symbol]
        if before:
            g.emit(f"{before}({args[0]}, {out})")
            args = [out]
        g.emit(f"{fn}({', '.join(args)}, {out})")
        if after:
            g.emit(f"{after}({out}, {out})")
    else:
        g.emit(f"{_UFUNC[symbol]}({', '.join(args)}, {out})")
    if symbol in RISKY and mode == "raise":
        # Where Python raises (x/0, sqrt(-1), ...) NumPy yields inf/nan: check, for programs
        # that run, so the batch raises exactly when the single engine does.
        g.emit(f"_risky({out}, {block[0]})")
    return out


def _audit(source: str) -> None:
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Name) and not _SAFE.match(node.id):
            raise AssertionError(f"generated code names {node.id!r}")
        if isinstance(node, ast.Attribute | ast.Import | ast.ImportFrom | ast.Lambda):
            raise AssertionError(f"generated code contains {type(node).__name__}")
        if isinstance(node, ast.Constant) and not isinstance(node.value, int | float | bool):
            raise AssertionError(f"generated code contains the constant {node.value!r}")
