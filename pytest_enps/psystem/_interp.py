"""A direct, slow interpreter of PeP's step semantics, straight from the model tree.

It is the executable specification: the compiled engines are tested against it, and the
single engine uses it to say which program failed when a compiled step produced a
non-finite value.
"""

from __future__ import annotations

import random
from collections.abc import MutableMapping

from pytest_enps.psystem.model import Call, Expr, Model, Num, Program

__all__ = ["active_programs", "evaluate", "is_active", "reference_step"]

Number = int | float


def evaluate(expr: Expr, values: MutableMapping[str, Number]) -> Number:
    if isinstance(expr, Num):
        return expr.value
    if isinstance(expr, Call):
        args = [evaluate(arg, values) for arg in expr.args]
        return expr.op.apply(*args)
    return values[expr.name]


def is_active(program: Program, values: MutableMapping[str, Number]) -> bool:
    if program.enzyme is None or not program.inputs:
        return True  # PeP: a program whose function has no P objects is always active
    return values[program.enzyme] > min(values[name] for name in program.inputs)


def active_programs(
    model: Model, values: MutableMapping[str, Number], rng: random.Random
) -> list[Program]:
    """The programs that run this step, in H order, drawing random choices like PeP."""
    chosen: list[Program] = []
    for membrane in model.membranes:
        programs = membrane.programs
        if not programs:
            continue
        if membrane.enzymatic:
            chosen.extend(p for p in programs if is_active(p, values))
        elif len(programs) == 1:
            chosen.append(programs[0])
        else:
            chosen.append(programs[rng.randint(0, len(programs) - 1)])
    return chosen


def reference_step(model: Model, values: MutableMapping[str, Number], rng: random.Random) -> None:
    """One PeP step in place: produce (start-of-step values), reset consumed, distribute."""
    active = active_programs(model, values, rng)
    produced = [evaluate(p.production, values) for p in active]
    for program in active:
        for name in program.inputs:
            values[name] = 0
    for program, value in zip(active, produced, strict=True):
        for rule in program.rules:
            values[rule.target] += (rule.coefficient / program.total) * value
