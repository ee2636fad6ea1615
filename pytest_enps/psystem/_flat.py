"""A model as flat integer and float tables, and one ENPS step over them in machine code.

Rather than compile code per model (seconds of LLVM for every model, nothing reusable between
processes), a model becomes tables that one compiled, disk-cached interpreter
(:func:`enps_step`) walks: productions as postfix programs over a small stack, activation,
resets and distribution as index lists.  Two callers: the compiled episode loop
(:mod:`pytest_enps.sim._kernel`), which runs the step inside its own loop, and
:class:`pytest_enps.psystem.compiled.CompiledLoop`, one closed-loop step a call
(:func:`closed_loop_call`).  Importing this module imports numba; compiling happens on a first
call, or loads from numba's disk cache.

Everything the compiled functions use is in this file, because numba's disk cache checks a
cached function against its own file only.  The episode loop, in another file, inlines the
step: it carries :data:`SOURCE_KEY`, a digest of this file, in its cache key (see there).

Semantics are the batched engine's (:mod:`._batchgen`, float64 with ``on_error="nan"``), in
its order: activation and productions from the start-of-step values, a program that does not
run produces exactly 0.0, consumed objects reset to 0.0, then every target receives
``old + P·share`` for its programs in PeP's order.  Only operations whose float64 result is
the same in numpy and in compiled code are covered (correctly rounded arithmetic, comparisons,
min/max, abs, floor, sign, sqrt); :func:`flatten` returns ``None`` for a model needing
anything else (trigonometry, logarithms, powers, random program choices), which then runs on
the numpy engines.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar, cast

import numpy as np
from numpy.typing import NDArray

from pytest_enps.psystem.model import Call, Expr, Model, Num, Program

__all__ = [
    "F_OUT", "I_BAD", "ON_CONST", "ON_VAR", "SOURCE_KEY", "STEPS", "Flat", "Uncovered",
    "closed_loop_call", "enps_step", "flatten", "jit", "pack", "source_key", "tables",
]  # fmt: skip

# Opcodes.  VAR and CONST push; the others pop their operands and push the result.  A binary
# operation whose right operand is a variable or a constant is fused with its push (code +
# ON_VAR or + ON_CONST, the operand its argument): the M2 paper model's 114 operations become
# 76 dispatches a step, the dearest part of the compiled P-system step.
VAR, CONST = 0, 1
_BINARY = {
    "+": 2, "-": 3, "*": 4, "/": 5, "==": 6, "!=": 7, "<": 8, "<=": 9, ">": 10, ">=": 11,
    "min": 12, "max": 13,
}  # fmt: skip
_UNARY = {"~": 14, "abs": 15, "floor": 16, "sign": 17, "sqrt": 18}
ON_VAR, ON_CONST = 20, 40

IntArray = NDArray[np.int64]
FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True, eq=False)
class Flat:
    """The tables of one model (slots are :attr:`Model.names` positions).

    ``ints`` packs, in order: op codes, op arguments, production starts (programs + 1),
    activating enzyme per program (-1: always runs), input starts (programs + 1), inputs,
    reset slots, reader starts (resets + 1), readers, distribution targets and programs.
    ``layout`` holds the offset of each of those eleven parts in ``ints`` (and the end).
    """

    ints: IntArray
    layout: IntArray
    consts: FloatArray
    shares: FloatArray
    programs: int
    stack: int  # deepest stack a production needs


class Uncovered(Exception):  # noqa: N818 (a reason, caught by flatten and the compiled loop)
    """What the tables cannot express: ``reason`` names it (an operation, a random choice)
    and ``program`` the first program that needs it."""

    def __init__(self, reason: str, program: Program) -> None:
        super().__init__(reason)
        self.reason, self.program = reason, program


def _postfix(node: Expr, slot: dict[str, int], ops: list[tuple[int, int]],
             consts: list[float]) -> int | str:  # fmt: skip
    """Append ``node``'s postfix code; return the stack depth it needs, or the symbol of the
    first operation it cannot express."""
    if isinstance(node, Num):
        consts.append(float(node.value))
        ops.append((CONST, len(consts) - 1))
        return 1
    if isinstance(node, Call):
        symbol = node.op.symbol
        code = _BINARY.get(symbol) if len(node.args) == 2 else _UNARY.get(symbol)
        if code is None or len(node.args) not in (1, 2):
            return symbol
        depth = 0
        for position, arg in enumerate(node.args):
            need = _postfix(arg, slot, ops, consts)
            if isinstance(need, str):
                return need
            depth = max(depth, position + need)
        last, operand = ops[-1]
        if len(node.args) == 2 and not isinstance(node.args[1], Call) and last in (VAR, CONST):
            ops[-1] = (code + (ON_VAR if last == VAR else ON_CONST), operand)  # same operands
        else:
            ops.append((code, 0))
        return depth
    ops.append((VAR, slot[node.name]))
    return 1


def flatten(model: Model) -> Flat | None:
    """The tables of ``model``, or None if it needs something :func:`enps_step` lacks."""
    try:
        return tables(model)
    except Uncovered:
        return None


def tables(model: Model) -> Flat:
    """The tables of ``model``; :class:`Uncovered` names the first thing they cannot hold."""
    slot = {name: i for i, name in enumerate(model.names)}
    programs: tuple[Program, ...] = model.programs
    ops: list[tuple[int, int]] = []
    consts: list[float] = []
    prod_start: list[int] = [0]
    enzyme: list[int] = []
    in_start: list[int] = [0]
    inputs: list[int] = []
    depth = 1
    for p in programs:
        membrane = model.membrane(p.membrane)
        if not membrane.enzymatic and len(membrane.programs) > 1:
            # a random choice among programs: PeP's generator, not ours
            raise Uncovered(f"a random choice among membrane `{p.membrane}`'s programs", p)
        need = _postfix(p.production, slot, ops, consts)
        if isinstance(need, str):
            raise Uncovered(f"`{need}`", p)
        depth = max(depth, need)
        prod_start.append(len(ops))
        conditional = membrane.enzymatic and p.enzyme is not None and bool(p.inputs)
        enzyme.append(slot[p.enzyme] if conditional and p.enzyme is not None else -1)
        inputs.extend(slot[name] for name in p.inputs)
        in_start.append(len(inputs))
    readers: dict[int, list[int]] = {}
    for j, p in enumerate(programs):
        for name in p.inputs:
            readers.setdefault(slot[name], []).append(j)
    reset_slots = sorted(readers)
    reader_start, reader_list = [0], []
    for s in reset_slots:
        reader_list.extend(readers[s])
        reader_start.append(len(reader_list))
    targets, sources, shares = [], [], []
    for j, p in enumerate(programs):  # PeP's order: H order, then rules in order
        for rule in p.rules:
            targets.append(slot[rule.target])
            sources.append(j)
            shares.append(rule.coefficient / p.total)
    parts = [
        [op for op, _ in ops], [arg for _, arg in ops], prod_start, enzyme, in_start, inputs,
        reset_slots, reader_start, reader_list, targets, sources,
    ]  # fmt: skip
    layout = np.cumsum([0] + [len(part) for part in parts]).astype(np.int64)
    ints = np.array([v for part in parts for v in part], dtype=np.int64)
    return Flat(
        ints, layout, np.array(consts, dtype=np.float64), np.array(shares, dtype=np.float64),
        len(programs), depth,
    )  # fmt: skip


F = TypeVar("F", bound=Callable[..., Any])


def jit(fn: F) -> F:
    """numba's ``njit`` as this package compiles: cached on disk, and ``error_model="numpy"``
    so that x/0 gives inf or nan, as numpy's divide does, instead of raising."""
    from numba import njit

    return cast(F, njit(cache=True, error_model="numpy", nogil=True)(fn))


@jit
def _apply(code: int, a: float, b: float) -> float:  # pragma: no cover - compiled
    if code == 4:  # the commonest first: a chain of tests, not a jump table
        return a * b
    if code == 2:
        return a + b
    if code == 3:
        return a - b
    if code == 5:
        return a / b
    if code == 6:
        return 1.0 if a == b else 0.0
    if code == 7:
        return 1.0 if a != b else 0.0
    if code == 8:
        return 1.0 if a < b else 0.0
    if code == 9:
        return 1.0 if a <= b else 0.0
    if code == 10:
        return 1.0 if a > b else 0.0
    if code == 11:
        return 1.0 if a >= b else 0.0
    if code == 12:  # PeP evaluates min(b, a): b unless a < b, as the batch engine does
        return a if a < b else b
    if code == 13:
        return a if a > b else b
    if code == 14:
        return -a
    if code == 15:
        return abs(a)
    if code == 16:
        return float(np.floor(a))
    if code == 17:  # numpy's sign: 0.0 for either zero, nan for nan
        if a > 0.0:
            return 1.0
        if a < 0.0:
            return -1.0
        return 0.0 if a == 0.0 else a
    return float(np.sqrt(a))  # 18


@jit
def enps_step(
    v: FloatArray, ints: IntArray, layout: IntArray, consts: FloatArray, shares: FloatArray,
    produced: FloatArray, active: BoolArray, stack: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    """One step of the model whose tables these are, on state ``v`` in place (``produced``,
    ``active`` and ``stack`` are work space: programs, programs and :attr:`Flat.stack`)."""
    op_code, op_arg, prod_start = layout[0], layout[1], layout[2]
    enzyme, in_start, inputs = layout[3], layout[4], layout[5]
    reset_slots, reader_start, readers = layout[6], layout[7], layout[8]
    targets, sources = layout[9], layout[10]
    n_programs = layout[3] - layout[2] - 1
    for j in range(n_programs):
        e = ints[enzyme + j]
        run = True
        if e >= 0:
            first, stop = ints[in_start + j], ints[in_start + j + 1]
            least = v[ints[inputs + first]]
            for q in range(first + 1, stop):  # Python's min: later values only if smaller
                other = v[ints[inputs + q]]
                if other < least:
                    least = other
            run = v[e] > least
        active[j] = run
        if not run:
            produced[j] = 0.0
            continue
        top = 0
        for q in range(ints[prod_start + j], ints[prod_start + j + 1]):
            code = ints[op_code + q]
            if code >= ON_CONST:
                stack[top - 1] = _apply(code - ON_CONST, stack[top - 1], consts[ints[op_arg + q]])
            elif code >= ON_VAR:
                stack[top - 1] = _apply(code - ON_VAR, stack[top - 1], v[ints[op_arg + q]])
            elif code == 0:
                stack[top] = v[ints[op_arg + q]]
                top += 1
            elif code == 1:
                stack[top] = consts[ints[op_arg + q]]
                top += 1
            elif code >= 14:
                stack[top - 1] = _apply(code, stack[top - 1], 0.0)
            else:
                stack[top - 2] = _apply(code, stack[top - 2], stack[top - 1])
                top -= 1
        produced[j] = stack[0]
    for r in range(layout[7] - layout[6]):
        for q in range(ints[reader_start + r], ints[reader_start + r + 1]):
            if active[ints[readers + q]]:
                v[ints[reset_slots + r]] = 0.0
                break
    for d in range(layout[10] - layout[9]):
        t = ints[targets + d]
        v[t] = v[t] + produced[ints[sources + d]] * shares[d]


# ``closed_loop_call``'s two packed arrays (numba's dispatch costs ~0.1-0.2 µs per array
# argument, so the state, the tables and the work space travel as one float and one int
# array).  The int array opens with this header of offsets: into the float array, where the
# state (its first ``it[N_STATE]`` entries), constants, shares, productions, the stack and the
# outputs lie; into itself, where the layout, the tables, the input and output slots and the
# first non-finite step of each slot lie; last, the steps taken.
(N_STATE, F_CONSTS, F_SHARES, F_PRODUCED, F_STACK, F_OUT, F_END, I_LAYOUT, I_INTS, I_IN,
 I_OUT, I_BAD, I_END, STEPS) = range(14)  # fmt: skip
HEADER = 14


def pack(
    flat: Flat, state: FloatArray, inputs: list[int], outputs: list[int]
) -> tuple[FloatArray, IntArray]:
    """:func:`closed_loop_call`'s float and int arrays for a model's tables, its ``state``
    and the slots of its inputs and outputs (no step taken, no slot non-finite yet)."""
    n = len(state)
    float_parts = [state, flat.consts, flat.shares, np.zeros(max(flat.programs, 1)),
                   np.zeros(flat.stack + 1), np.zeros(len(outputs))]  # fmt: skip
    f_at = np.cumsum([0] + [len(part) for part in float_parts])
    int_parts: list[IntArray] = [flat.layout, flat.ints, np.array(inputs, dtype=np.int64),
                                 np.array(outputs, dtype=np.int64), np.full(n, -1)]  # fmt: skip
    i_at = HEADER + np.cumsum([0] + [len(part) for part in int_parts])
    header = np.array([n, *f_at[1:], *i_at, 0], dtype=np.int64)
    assert len(header) == HEADER, header
    fl = np.concatenate(float_parts).astype(np.float64)
    it = np.concatenate([header, *int_parts]).astype(np.int64)
    return fl, it


@jit
def closed_loop_call(fl: FloatArray, it: IntArray, values: FloatArray) -> int:
    """Write ``values`` to the input slots, take one step, copy the outputs to their place in
    ``fl`` and note each slot's first non-finite step; returns -1.  An input that is not
    finite stops it before anything is written: returns that input's position."""
    in_at, out_at = it[I_IN], it[I_OUT]
    for q in range(out_at - in_at):
        if not math.isfinite(values[q]):
            return q
    n = it[N_STATE]
    v = fl[:n]
    for q in range(out_at - in_at):
        v[it[in_at + q]] = values[q]
    produced = fl[it[F_PRODUCED] : it[F_STACK]]
    active = np.empty(len(produced), dtype=np.bool_)
    enps_step(
        v, it[it[I_INTS] : it[I_IN]], it[it[I_LAYOUT] : it[I_INTS]],
        fl[it[F_CONSTS] : it[F_SHARES]], fl[it[F_SHARES] : it[F_PRODUCED]], produced, active,
        fl[it[F_STACK] : it[F_OUT]],
    )  # fmt: skip
    step = it[STEPS] + 1
    it[STEPS] = step
    f_out = it[F_OUT]
    for q in range(it[I_BAD] - out_at):
        fl[f_out + q] = v[it[out_at + q]]
    bad = it[I_BAD]
    for i in range(n):
        if not math.isfinite(v[i]) and it[bad + i] < 0:
            it[bad + i] = step
    return -1


def source_key(path: Path) -> int:
    """A digest of the file at ``path`` as a positive int64 (a constant numba can type)."""
    return int.from_bytes(hashlib.sha256(path.read_bytes()).digest()[:7], "big")


# numba's disk cache checks a cached function against its own file only (numba's "Notes on
# caching": a change to a function imported from another file is not detected, numba issue
# #1833), but its cache index does hash a function's closure.  So compiled code in another
# file that calls the step (the episode loop of :mod:`pytest_enps.sim._kernel`) holds this
# key in its closure: when this file changes, so does the key, and the stale copy of the
# step cached with that code is not found; it is compiled again.
SOURCE_KEY = source_key(Path(__file__))
