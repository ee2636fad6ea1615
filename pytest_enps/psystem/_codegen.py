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
    run: Callable[[list[Number], Any, Callable[[int, int], int] | None, bool], Any]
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
    ``set`` per input, a step and a ``get`` per output).

    The ``n``-step function runs PeP's three phases one after another (every production,
    then every reset, then every distribution), so a step that raises in a production has
    changed nothing yet: the engine locates errors on that.  The closed-loop step, whose
    caller redoes any step that raises from the untouched state, is scheduled
    (:func:`_fused_step`): each program's reset and distribution follow its production
    inside one test of its condition wherever no later program reads what they change."""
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
    random = any(not m.enzymatic and len(m.programs) > 1 for m in model.membranes)
    if io and not random:
        indent = 1  # one step: no loop
        _fused_step(w, model, number, indent)
    else:
        indent = 2
        w.emit(f"for _i in range({1 if io else 'n'}):", 1)
        _phased_step(w, model, number, indent)
    targets = sorted({w.slot[rule.target] for p in programs for rule in p.rules})
    check_line = 0
    if mode == "raise" and targets:
        # Python floats overflow to inf silently (1e308 * 10): catch it in the step it
        # happens.  Only targets change during a step; inf or nan anywhere makes the sum's
        # `_s - _s` nan (truthy), a finite sum gives 0.0.  A sum that merely overflows is a
        # false alarm the engine's exact replay clears.
        w.emit("if check:", indent)
        w.emit(f"_s = {' + '.join(f'v{t}' for t in targets)}", indent + 1)
        check_line = len(w.lines)
        w.emit("if _s - _s:", indent + 1)
        w.emit("raise _Nonfinite", indent + 2)
    if not programs:
        w.emit("pass", indent)
    if model.names and io:
        # the slots a step can change (inputs, resets, targets), as one slice
        changed = {*io[0], *targets, *(w.slot[n] for p in programs for n in p.inputs)}
        if changed:
            low, high = min(changed), max(changed) + 1
            block = "".join(f"v{i}, " for i in range(low, high))
            w.emit(f"values[{low}:{high}] = ({block})", 1)
    elif model.names:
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


def _produce(w: _Writer, p: Program, j: int, indent: int) -> str | None:
    """Emit program ``j``'s activity test and production (a program of an enzymatic membrane
    or a membrane's only one); its condition (None: it always runs).  The production stays
    open under its ``if`` at ``indent + 1``."""
    if p.enzyme is None or not p.inputs:
        w.production(f"p{j}", p, indent)
        return None
    enzyme = f"v{w.slot[p.enzyme]}"
    w.emit(f"a{j} = {enzyme} > {w.minimum(p.inputs)}", indent, p)
    w.emit(f"if a{j}:", indent)
    w.production(f"p{j}", p, indent + 1)
    return f"a{j}"


def _reset_conditions(
    programs: Sequence[Program], condition: dict[int, str | None]
) -> dict[str, str | None]:
    """Per consumed P object: the condition under which the step resets it to 0 (PeP: when
    any program consuming it ran; None: always)."""
    readers: dict[str, list[str | None]] = {}
    for j, p in enumerate(programs):
        for name in p.inputs:
            readers.setdefault(name, []).append(condition[j])
    return {
        name: None if None in conds else " or ".join(dict.fromkeys(c for c in conds if c))
        for name, conds in readers.items()
    }


def _distribute(w: _Writer, p: Program, j: int, indent: int) -> None:
    """Emit program ``j``'s distribution, in rule order: each target gets share × production
    (one product per distinct share, the same float however many targets take it)."""
    shares = [rule.coefficient / p.total for rule in p.rules]
    products: dict[float, str] = {}
    for share in shares:
        if w.mode == "raise" and shares.count(share) > 1 and share not in products:
            name = f"t{w.temps}"
            w.temps += 1
            products[share] = name
            w.emit(f"{name} = {share!r} * p{j}", indent, p, "distribution")
    for rule, share in zip(p.rules, shares, strict=True):
        if w.mode == "nan":
            term = f"_share({share!r}, p{j})"
        else:
            term = products.get(share, f"{share!r} * p{j}")
        w.emit(f"v{w.slot[rule.target]} += {term}", indent, p, "distribution")


def _phased_step(w: _Writer, model: Model, number: dict[int, int], indent: int) -> None:
    """One step in PeP's phases: every production, every reset, every distribution."""
    programs = model.programs
    # Phase 1: which programs run, and what they produce (start-of-step values only).
    condition: dict[int, str | None] = {}  # program number -> Python condition, None = always
    for m_index, membrane in enumerate(model.membranes):
        if not membrane.programs:
            continue
        if membrane.enzymatic or len(membrane.programs) == 1:
            for p in membrane.programs:
                j = number[id(p)]
                condition[j] = _produce(w, p, j, indent)
        else:
            # PeP draws random.randint(0, n - 1) for such a membrane, in H order.
            w.emit(f"c{m_index} = randint(0, {len(membrane.programs) - 1})", indent)
            for k, p in enumerate(membrane.programs):
                j = number[id(p)]
                condition[j] = f"c{m_index} == {k}"
                w.emit(f"{'if' if k == 0 else 'elif'} c{m_index} == {k}:", indent)
                w.production(f"p{j}", p, indent + 1)
    # Phase 2: reset every P object consumed by a program that ran, to int 0 as PeP does.
    resets: dict[str | None, list[str]] = {}
    for name, key in _reset_conditions(programs, condition).items():
        resets.setdefault(key, []).append(f"v{w.slot[name]}")
    for key, slots in resets.items():
        if key is None:
            w.emit(f"{' = '.join(slots)} = 0", indent)
        else:
            w.emit(f"if {key}:", indent)
            w.emit(f"{' = '.join(slots)} = 0", indent + 1)
    # Phase 3: distribution, in PeP's order: programs in H order, rules in order.
    for j, p in enumerate(programs):
        cond = condition[j]
        if cond is not None:
            w.emit(f"if {cond}:", indent)
        _distribute(w, p, j, indent + (cond is not None))


def _fused_step(w: _Writer, model: Model, number: dict[int, int], indent: int) -> None:
    """One step of a model without random choices, scheduled so that most programs test
    their condition once: PeP's result, float for float.

    PeP's order constrains only these pairs: a value is read (by a production or activity
    test, all at the start of the step) before it is reset or added to; a reset comes
    before every addition to its object; additions to one object keep the programs' order.
    So, programs in order: the production; then the resets of the objects whose last reader
    this program is (every reader's condition is known by then); then, if no later program
    reads a target, every target's reset (if any) is done and no earlier program's addition
    to it is still pending, the distribution, under the same test.  Programs that cannot
    distribute yet do so at the end, in order, as in the phased step."""
    programs = model.programs
    condition: dict[int, str | None] = {}
    last_read: dict[str, int] = {}
    for membrane in model.membranes:
        for p in membrane.programs:
            j = number[id(p)]
            gated = membrane.enzymatic and p.enzyme is not None and bool(p.inputs)
            condition[j] = f"a{j}" if gated else None
            for name in {*p.inputs, *([p.enzyme] if gated and p.enzyme else [])}:
                last_read[name] = max(j, last_read.get(name, -1))
    resets = _reset_conditions(programs, condition)
    pending: set[str] = set()  # targets of a distribution left for the end
    later: list[int] = []
    for j, p in enumerate(programs):
        cond = condition[j]
        if cond is None:
            w.production(f"p{j}", p, indent)
        else:
            assert _produce(w, p, j, indent) == cond
        opened = cond  # the condition the lines now emitted at indent + 1 are under
        due: dict[str | None, list[str]] = {}
        for name, key in resets.items():
            if last_read[name] == j:
                due.setdefault(key, []).append(name)
        for key, names in due.items():
            slots = " = ".join(f"v{w.slot[n]}" for n in names)
            if key is None:
                w.emit(f"{slots} = 0", indent)
                opened = None
                continue
            if opened != key:
                w.emit(f"if {key}:", indent)
                opened = key
            w.emit(f"{slots} = 0", indent + 1)
        targets = {rule.target for rule in p.rules}
        # (a reset not yet done is one whose last reader comes later: the first test)
        if any(last_read.get(t, -1) > j or t in pending for t in targets):
            later.append(j)
            pending |= targets
            continue
        if cond is not None and opened != cond:
            w.emit(f"if {cond}:", indent)
        _distribute(w, p, j, indent + (cond is not None))
    for j in later:
        cond = condition[j]
        if cond is not None:
            w.emit(f"if {cond}:", indent)
        _distribute(w, programs[j], j, indent + (cond is not None))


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
