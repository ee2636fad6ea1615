"""Compile a model into one straight-line Python function that runs ``n`` steps.

Why code generation: PeP walks an RPN list through a long ``elif`` chain for every token of
every program at every step.  A generated function keeps the whole state in local variables
and evaluates each production as a Python expression, which is 60-80x faster and bit-identical
(the same Python operations on the same Python numbers, in the same order).

Security: a ``.pep`` file is data.  The generated source contains only names this module
invents (``v3``, ``p7``, ``_fn2``), numeric literals written by ``repr`` of parsed ``int``/
``float`` values, and operators from a fixed table.  :func:`_audit` re-parses the source and
rejects any other name before it is compiled, and the function runs with no builtins but
``range``.
"""

from __future__ import annotations

import ast
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

from pytest_enps.psystem._ieee import ieee
from pytest_enps.psystem.model import Call, Expr, Model, Num, Program
from pytest_enps.psystem.operators import Fixity, Operator

__all__ = ["Compiled", "Nonfinite", "compile_model"]

Number = int | float
ErrorMode = Literal["raise", "nan"]

_COMPARISONS = frozenset({"==", "!=", "<", "<=", ">", ">="})
_INLINE = frozenset({"+", "-", "*", "/"})  # raise exactly as PeP's Python operators do
_SAFE_NAME = re.compile(
    r"^(?:[vpact]\d+|_fn\d+|_share|_Nonfinite|_i|_s|values|inputs|n|randint|check|range)$"
)
_SPILL = 40


@dataclass
class Compiled:
    source: str
    # (values, steps, randint, check) -> None; with ``io``: (values, inputs, …) -> outputs
    run: Callable[[list[Number], Any, Callable[[int, int], int], bool], Any]
    # generated line number -> (the program on it, "production" or "distribution")
    line_programs: dict[int, tuple[Program, str]] = field(default_factory=dict)
    code_name: str = "<enps>"
    check_line: int = 0  # the line summing the targets (0: none)


class Nonfinite(Exception):  # noqa: N818 (a signal, not an error for users)
    """Raised by the generated step when a value stopped being finite (raise mode)."""


def _ieee_share(share: float, value: Number) -> float:
    try:
        return share * value
    except OverflowError:  # an int too large for a float
        return math.inf if value > 0 else -math.inf


class _Writer:
    def __init__(self, model: Model, mode: ErrorMode) -> None:
        self.slot = {name: i for i, name in enumerate(model.names)}
        self.mode = mode
        self.functions: dict[str, Callable[..., Number]] = {}
        self._fn_names: dict[object, str] = {}
        self.lines: list[str] = []
        self.line_programs: dict[int, tuple[Program, str]] = {}
        self.temps = 0

    def emit(
        self, text: str, indent: int, program: Program | None = None, phase: str = "production"
    ) -> None:
        self.lines.append("    " * indent + text)
        if program is not None:
            self.line_programs[len(self.lines)] = (program, phase)

    def production(self, name: str, program: Program, indent: int) -> None:
        """Emit ``name = <production>``, spilling deep subexpressions into temporaries."""
        pre: list[str] = []
        text, _ = self.expr(program.production, pre)
        for line in pre:
            self.emit(line, indent, program)
        self.emit(f"{name} = {text}", indent, program)

    def function(self, fn: Callable[..., Number], key: object = None) -> str:
        key = id(fn) if key is None else key
        if key not in self._fn_names:
            name = f"_fn{len(self._fn_names)}"
            self._fn_names[key] = name
            self.functions[name] = fn
        return self._fn_names[key]

    def expr(self, node: Expr, pre: list[str]) -> tuple[str, int]:
        """Python source for ``node`` and its parenthesis depth.

        Python's parser refuses more than 200 nested parentheses, so a subexpression deeper
        than ``_SPILL`` is assigned to a temporary first (in ``pre``).
        """
        if isinstance(node, Num):
            return repr(node.value), 0
        if isinstance(node, Call):
            parts = [self.expr(arg, pre) for arg in node.args]
            text = self.call(node.op, [p for p, _ in parts])
            depth = 1 + max(d for _, d in parts)
            if depth > _SPILL:
                name = f"t{self.temps}"
                self.temps += 1
                pre.append(f"{name} = {text}")
                return name, 0
            return text, depth
        return f"v{self.slot[node.name]}", 0

    def call(self, op: Operator, args: list[str]) -> str:
        if op.fixity is Fixity.BINARY and op.symbol in _COMPARISONS:
            return f"(1 if {args[0]} {op.symbol} {args[1]} else 0)"  # never raises
        if op.symbol == "~":
            return f"(-{args[0]})"
        if self.mode == "nan":
            return f"{self.function(ieee(op), key=op.symbol)}({', '.join(args)})"
        if op.fixity is Fixity.BINARY and op.symbol in _INLINE:
            return f"({args[0]} {op.symbol} {args[1]})"
        return f"{self.function(op.apply)}({', '.join(args)})"

    def minimum(self, names: tuple[str, ...]) -> str:
        """Python's ``min(a, b, ...)`` without the call: keeps the first of equal values."""
        result = f"v{self.slot[names[0]]}"
        for name in names[1:]:
            v = f"v{self.slot[name]}"
            result = f"({v} if {v} < {result} else {result})"
        return result


def compile_model(
    model: Model,
    mode: ErrorMode = "raise",
    io: tuple[Sequence[int], Sequence[int]] | None = None,
) -> Compiled:
    """The model's step as a Python function ``run(values, n, randint, check)`` that runs
    ``n`` steps on ``values`` in place.  With ``io = (input slots, output slots)`` it is
    ``run(values, inputs, randint, check)`` instead: one closed-loop step, the inputs
    written to their slots first, returning the outputs' values (one call instead of a
    ``set`` per input, a step and a ``get`` per output)."""
    w = _Writer(model, mode)
    programs = model.programs
    number = {id(p): j for j, p in enumerate(programs)}
    state = ", ".join(f"v{i}" for i in range(len(model.names))) or "_"
    unpack = f"{state}," if len(model.names) == 1 else state
    w.emit(f"def _run(values, {'inputs' if io else 'n'}, randint, check):", 0)
    if model.names:
        w.emit(f"{unpack} = values", 1)
    if io and io[0]:
        w.emit(f"{''.join(f'v{slot}, ' for slot in io[0])}= inputs", 1)
    w.emit(f"for _i in range({1 if io else 'n'}):", 1)
    # Phase 1: which programs run, and what they produce (start-of-step values only).
    condition: dict[int, str | None] = {}  # program number -> Python condition, None = always
    for m_index, membrane in enumerate(model.membranes):
        if not membrane.programs:
            continue
        if membrane.enzymatic:
            for p in membrane.programs:
                j = number[id(p)]
                if p.enzyme is None or not p.inputs:
                    condition[j] = None
                    w.production(f"p{j}", p, 2)
                    continue
                condition[j] = f"a{j}"
                enzyme = f"v{w.slot[p.enzyme]}"
                w.emit(f"a{j} = {enzyme} > {w.minimum(p.inputs)}", 2, p)
                w.emit(f"if a{j}:", 2)
                w.production(f"p{j}", p, 3)
        elif len(membrane.programs) == 1:
            p = membrane.programs[0]
            condition[number[id(p)]] = None
            w.production(f"p{number[id(p)]}", p, 2)
        else:
            # PeP draws random.randint(0, n - 1) for such a membrane, in H order.
            w.emit(f"c{m_index} = randint(0, {len(membrane.programs) - 1})", 2)
            for k, p in enumerate(membrane.programs):
                j = number[id(p)]
                condition[j] = f"c{m_index} == {k}"
                w.emit(f"{'if' if k == 0 else 'elif'} c{m_index} == {k}:", 2)
                w.production(f"p{j}", p, 3)
    # Phase 2: reset every P object consumed by a program that ran, to int 0 as PeP does.
    readers: dict[str, list[str | None]] = {}
    for p in programs:
        for name in p.inputs:
            readers.setdefault(name, []).append(condition[number[id(p)]])
    resets: dict[str | None, list[str]] = {}
    for name, conditions in readers.items():
        key = None if None in conditions else " or ".join(dict.fromkeys(c for c in conditions if c))
        resets.setdefault(key, []).append(f"v{w.slot[name]}")
    for key, slots in resets.items():
        if key is None:
            w.emit(f"{' = '.join(slots)} = 0", 2)
        else:
            w.emit(f"if {key}:", 2)
            w.emit(f"{' = '.join(slots)} = 0", 3)
    # Phase 3: distribution, in PeP's order: programs in H order, rules in order.
    for p in programs:
        j = number[id(p)]
        cond = condition[j]
        indent = 2
        if cond is not None:
            w.emit(f"if {cond}:", 2)
            indent = 3
        for rule in p.rules:
            share = rule.coefficient / p.total
            term = f"_share({share!r}, p{j})" if mode == "nan" else f"{share!r} * p{j}"
            w.emit(f"v{w.slot[rule.target]} += {term}", indent, p, "distribution")
    targets = sorted({w.slot[rule.target] for p in programs for rule in p.rules})
    check_line = 0
    if mode == "raise" and targets:
        # Python floats overflow to inf silently (1e308 * 10): catch it in the step it
        # happens.  Only targets change during a step; inf or nan anywhere makes the sum's
        # `_s - _s` nan (truthy), a finite sum gives 0.0.  A sum that merely overflows is a
        # false alarm the engine's exact replay clears.
        w.emit("if check:", 2)
        w.emit(f"_s = {' + '.join(f'v{t}' for t in targets)}", 3)
        check_line = len(w.lines)
        w.emit("if _s - _s:", 3)
        w.emit("raise _Nonfinite", 4)
    if not programs:
        w.emit("pass", 2)
    if model.names:
        w.emit(f"values[:] = ({unpack})", 1)
    if io:
        w.emit(f"return ({''.join(f'v{slot}, ' for slot in io[1])})", 1)
    source = "\n".join(w.lines) + "\n"
    _audit(source, set(w.functions))
    namespace: dict[str, object] = {
        "__builtins__": {"range": range},
        "_Nonfinite": Nonfinite,
        "_share": _ieee_share,
        **w.functions,
    }
    code_name = f"<enps {model.name} {model.content_hash}>"
    exec(compile(source, code_name, "exec"), namespace)  # audited source: see module docstring
    run = namespace["_run"]
    return Compiled(source, run, w.line_programs, code_name, check_line)  # type: ignore[arg-type]


def _audit(source: str, functions: set[str]) -> None:
    """Refuse generated source that names anything this module did not invent."""
    tree = ast.parse(source)
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and not (
            _SAFE_NAME.match(node.id) or node.id in functions or node.id == "_"
        ):
            raise AssertionError(f"generated code names {node.id!r}")
        if isinstance(node, ast.Attribute | ast.Import | ast.ImportFrom | ast.Lambda):
            raise AssertionError(f"generated code contains {type(node).__name__}")
        if isinstance(node, ast.Constant) and not isinstance(node.value, int | float):
            raise AssertionError(f"generated code contains the constant {node.value!r}")
