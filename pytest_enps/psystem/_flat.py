"""A model as flat integer and float tables, and one ENPS step over them in machine code.

The compiled episode loop (:mod:`pytest_enps.sim._compiled`) runs the P system inside its own
loop, so the step must be machine code too (:func:`pytest_enps.sim._kernel.enps_step`, in the
kernel's own file: numba's disk cache is checked against that file only, so a step compiled
from another file's source could outlive a change to it).  Rather than compile code per model
(seconds of LLVM for every model, nothing reusable between processes), a model becomes tables
that one compiled, disk-cached interpreter walks: productions as postfix programs over a small
stack, activation, resets and distribution as index lists.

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

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar, cast

import numpy as np
from numpy.typing import NDArray

from pytest_enps.psystem.model import Call, Expr, Model, Num, Program

__all__ = ["ON_CONST", "ON_VAR", "Flat", "flatten", "jit"]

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


def _postfix(node: Expr, slot: dict[str, int], ops: list[tuple[int, int]],
             consts: list[float]) -> int | None:  # fmt: skip
    """Append ``node``'s postfix code; return the stack depth it needs (None: not covered)."""
    if isinstance(node, Num):
        consts.append(float(node.value))
        ops.append((CONST, len(consts) - 1))
        return 1
    if isinstance(node, Call):
        symbol = node.op.symbol
        code = _BINARY.get(symbol) if len(node.args) == 2 else _UNARY.get(symbol)
        if code is None or len(node.args) not in (1, 2):
            return None
        depth = 0
        for position, arg in enumerate(node.args):
            need = _postfix(arg, slot, ops, consts)
            if need is None:
                return None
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
            return None  # a random choice among programs: PeP's generator, not ours
        need = _postfix(p.production, slot, ops, consts)
        if need is None:
            return None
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
