"""The single-instance engine: PeP's semantics, compiled, with located run-time errors."""

from __future__ import annotations

import math
import random
from collections.abc import Iterator, Sequence
from types import TracebackType
from typing import Literal

from pytest_enps.errors import EnpsInputError, EnpsRuntimeError
from pytest_enps.psystem._codegen import Nonfinite, compile_model
from pytest_enps.psystem._expr import suggest
from pytest_enps.psystem._interp import active_programs, evaluate, is_active
from pytest_enps.psystem.model import Model, Program

__all__ = ["ClosedLoop", "Engine", "Number", "check_value", "step_fault"]

Number = int | float
ErrorMode = Literal["raise", "nan"]
_ERROR_KIND: dict[type[BaseException], str] = {
    ZeroDivisionError: "division by zero",
    OverflowError: "overflow",
    ValueError: "domain error",
    TypeError: "domain error",
}


def check_value(model: Model, name: str, value: object) -> Number:
    """``value`` as a number for variable ``name``, or a one-line :class:`EnpsInputError`."""
    if name not in model:
        raise EnpsInputError(
            f"{model.path}: no variable or enzyme `{name}`{suggest(name, model.names)}"
        )
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise EnpsInputError(f"value for `{name}` must be a number, got {value!r}")
    if isinstance(value, float) and not math.isfinite(value):
        raise EnpsInputError(f"value for `{name}` must be finite, got {value!r}")
    return value


class Engine:
    """One P system instance.

    ``on_error="raise"`` (default): division by zero, overflow and domain errors raise
    :class:`~pytest_enps.errors.EnpsRuntimeError` naming the membrane, program and step.
    ``on_error="nan"``: they yield IEEE values (``nan``/``inf``) that propagate, and
    :attr:`nonfinite` reports, per variable, the first step at which it stopped being finite.
    Random choices (non-enzymatic membranes with several programs) use
    ``random.Random(seed).randint`` in PeP's call order, so a seeded PeP run is reproduced.
    """

    def __init__(self, model: Model, *, seed: int | None = 0, on_error: ErrorMode = "raise"):
        if on_error not in ("raise", "nan"):
            raise EnpsInputError(f"on_error must be 'raise' or 'nan', got {on_error!r}")
        self.model = model
        self.on_error: ErrorMode = on_error
        self.seed = seed
        # The fast code raises exactly where Python raises; in nan mode only such a step is
        # redone with the IEEE code (slower: every operation is a guarded call).
        self._compiled = compile_model(model, "raise")
        self._ieee = compile_model(model, "nan") if on_error == "nan" else None
        self._slot = {name: i for i, name in enumerate(model.names)}
        self._random_membranes = any(
            not m.enzymatic and len(m.programs) > 1 for m in model.membranes
        )
        self.nonfinite: dict[str, int] = {}
        self.reset()

    # -- state ---------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to the initial values and step 0, with the random generator re-seeded."""
        self._values: list[Number] = [self.model.declaration(n).initial for n in self.model.names]
        self._rng = random.Random(self.seed)
        self.steps = 0
        self.nonfinite.clear()

    @property
    def names(self) -> tuple[str, ...]:
        return self.model.names

    @property
    def raw(self) -> list[Number]:
        """The live state list in :attr:`names` order: an unchecked fast path for hot loops."""
        return self._values

    def slot(self, name: str) -> int:
        try:
            return self._slot[name]
        except KeyError:
            check_value(self.model, name, 0)
            raise

    def get(self, name: str) -> Number:
        return self._values[self.slot(name)]

    def set(self, name: str, value: Number) -> None:
        self._values[self.slot(name)] = check_value(self.model, name, value)

    __getitem__ = get
    __setitem__ = set

    def values(self) -> dict[str, Number]:
        return dict(zip(self.model.names, self._values, strict=True))

    def closed_loop(self, inputs: Sequence[str], outputs: Sequence[str]) -> ClosedLoop:
        """A function ``f(values) -> outputs``: writes ``values`` to the ``inputs``, steps
        once and returns the ``outputs``' values, as ``set`` per input, :meth:`step` and
        ``get`` per output would (errors and values included), in one call of generated
        code: a controller's loop without a checked ``set`` per input, the snapshot
        :meth:`run` takes, and a ``get`` per output."""
        return ClosedLoop(self, tuple(inputs), tuple(outputs))

    # -- running -------------------------------------------------------------------------
    def step(self) -> None:
        self.run(1)

    def run(self, steps: int) -> None:
        """Advance ``steps`` steps."""
        if steps < 0:
            raise EnpsInputError(f"steps must be >= 0, got {steps}")
        if self.on_error == "nan":
            self._run_nan(steps)
            return
        snapshot = (list(self._values), self._rng.getstate() if self._random_membranes else None)
        start = self.steps
        try:
            self._run_checked(steps, snapshot)
        except Nonfinite:
            self._locate_nonfinite(snapshot, start, start + steps)

    def _run_nan(self, steps: int) -> None:
        """Fast code while all values are finite; the IEEE code for a step the fast code
        cannot do (Python raised) and for every step once a value is not finite."""
        assert self._ieee is not None
        end = self.steps + steps
        while self.steps < end:
            if self.nonfinite or self._random_membranes:
                # Random choices would be drawn twice by a redone step: stay on IEEE code.
                self._ieee.run(self._values, 1, self._rng.randint, False)
                self.steps += 1
                self._note_nonfinite()
                continue
            snapshot = (list(self._values), None)
            try:
                self._compiled.run(self._values, end - self.steps, self._rng.randint, True)
                self.steps = end
            except (Nonfinite, ArithmeticError, ValueError, TypeError) as signal:
                done, failure, frame_values = self._failure_point(signal.__traceback__)
                if isinstance(signal, Nonfinite) and frame_values is not None:
                    self._values[:] = frame_values  # the step completed; a value is inf/nan
                    self.steps += done + 1
                    self._note_nonfinite()
                    continue
                if isinstance(failure, tuple) and failure[1] == "production" and frame_values:
                    self._values[:] = frame_values  # before the step that raised
                    self.steps += done
                else:
                    self._replay(snapshot, done)
                self._ieee.run(self._values, 1, self._rng.randint, False)
                self.steps += 1
                self._note_nonfinite()

    def trace(self, steps: int) -> Iterator[tuple[int, list[Number]]]:
        """Yield ``(k, values)`` for k = current step .. current + steps (row 0 included)."""
        yield self.steps, list(self._values)
        for _ in range(steps):
            self.run(1)
            yield self.steps, list(self._values)

    def _run_checked(
        self,
        steps: int,
        snapshot: tuple[list[Number], object] | None = None,
        *,
        check: bool = True,
    ) -> None:
        try:
            self._compiled.run(self._values, steps, self._rng.randint, check)
        except (ArithmeticError, ValueError, TypeError) as error:
            done, failure, frame_values = self._failure_point(error.__traceback__)
            if failure == "check":
                raise Nonfinite from None  # an int too large for the check's float sum
            program = failure[0] if isinstance(failure, tuple) else None
            if isinstance(failure, tuple) and failure[1] == "production" and frame_values:
                self._values[:] = frame_values  # nothing of the failed step was written yet
                self.steps += done
            elif snapshot is not None:
                self._replay(snapshot, done)  # the step failed half-way: redo the good ones
            raise self._runtime_error(error, program, self.steps + 1) from None
        self.steps += steps

    def _replay(self, snapshot: tuple[list[Number], object], steps: int) -> None:
        values, rng_state = snapshot
        self._values[:] = values
        if rng_state is not None:
            self._rng.setstate(rng_state)  # type: ignore[arg-type]
        self._compiled.run(self._values, steps, self._rng.randint, False)
        self.steps += steps

    def _failure_point(
        self, tb: TracebackType | None
    ) -> tuple[int, tuple[Program, str] | str | None, list[Number] | None]:
        while tb is not None:
            frame = tb.tb_frame
            if frame.f_code.co_filename == self._compiled.code_name:
                if tb.tb_lineno == self._compiled.check_line:
                    return 0, "check", None
                program = self._compiled.line_programs.get(tb.tb_lineno)
                local = frame.f_locals
                done = int(local.get("_i", 0))
                values = [local.get(f"v{i}", 0) for i in range(len(self._values))]
                return done, program, values
            tb = tb.tb_next
        return 0, None, None

    def _runtime_error(
        self, error: BaseException, program: Program | None, step: int
    ) -> EnpsRuntimeError:
        kind = _error_kind(error)
        if program is None:
            return EnpsRuntimeError(f"{self.model.path}: {kind} at step {step}")
        return EnpsRuntimeError(
            f"{kind} in {program.label} `{program.source}` at step {step}", program.location
        )

    def _locate_nonfinite(
        self, snapshot: tuple[list[Number], object], start: int, end: int
    ) -> None:
        """Redo steps ``start..end`` from the snapshot, one at a time, checking exactly.

        Names the program whose production, or whose share in a sum, first left the float
        range.  A false alarm (a finite sum of targets that overflowed) just continues.
        """
        values, rng_state = snapshot
        self._values[:] = values
        if rng_state is not None:
            self._rng.setstate(rng_state)  # type: ignore[arg-type]
        self.steps = start
        while self.steps < end:
            before = list(self._values)
            rng_before = self._rng.getstate() if self._random_membranes else None
            self._run_checked(1, check=False)
            if _all_finite(self._values):
                continue
            bad = next(
                n for n, v in zip(self.model.names, self._values, strict=True) if not _finite(v)
            )
            self._values[:] = before
            self.steps -= 1
            rng = random.Random()
            if rng_before is not None:
                rng.setstate(rng_before)
            env = dict(zip(self.model.names, before, strict=True))
            programs = active_programs(self.model, env, rng)
            raise step_fault(self.model, before, self.steps + 1, bad, programs)

    def _note_nonfinite(self) -> None:
        if _all_finite(self._values):
            return
        for name, value in zip(self.model.names, self._values, strict=True):
            if not _finite(value) and name not in self.nonfinite:
                self.nonfinite[name] = self.steps


class ClosedLoop:
    """:meth:`Engine.closed_loop`'s function.  The fast path takes finite ints and floats and
    a model without random choices; anything else (another type, a bad value, a step that
    raises or leaves a value not finite) is redone by ``set``/``run(1)``/``get``, which check,
    raise the located error, or go on in ``nan`` mode exactly as they always do.  The fast
    code writes the state back only at the end of its step, so a step it gives up on has
    left the state untouched."""

    def __init__(self, engine: Engine, inputs: tuple[str, ...], outputs: tuple[str, ...]):
        for name in inputs + outputs:
            engine.slot(name)  # a one-line error naming a variable the model lacks
        self.engine, self.inputs, self.outputs = engine, inputs, outputs
        self._out_slots = tuple(engine.slot(name) for name in outputs)
        self._count = len(inputs)
        slots = ([engine.slot(name) for name in inputs], list(self._out_slots))
        fast = None if engine._random_membranes else compile_model(engine.model, io=slots)
        self._fast = None if fast is None else fast.run

    def __call__(self, values: Sequence[Number]) -> tuple[Number, ...]:
        engine, fast = self.engine, self._fast
        # the fast path's tests in one expression, cheapest first (a call costs ~10 µs, and
        # each attribute or global looked up here is a visible share of it)
        if (
            fast is not None
            and not engine.nonfinite  # nan mode: only until a value stopped being finite
            and len(values) == self._count
            and _PLAIN.issuperset(map(type, values))  # no bool, nothing else: set() checks
        ):
            try:
                if _isfinite(sum(values)):
                    # no random choices on this path: the generator is never drawn from
                    outputs: tuple[Number, ...] = fast(engine._values, values, None, True)
                    engine.steps += 1
                    return outputs
            except (Nonfinite, ArithmeticError, ValueError, TypeError):
                pass  # the checked path below redoes the step and reports it
        if len(values) != len(self.inputs):
            raise EnpsInputError(f"{len(self.inputs)} input values expected, got {len(values)}")
        for name, value in zip(self.inputs, values, strict=True):
            engine.set(name, value)
        engine.run(1)
        return tuple(engine._values[slot] for slot in self._out_slots)


_PLAIN = frozenset({int, float})
_isfinite = math.isfinite


def step_fault(
    model: Model,
    before: Sequence[Number],
    step: int,
    bad: str,
    programs: Sequence[Program] | None = None,
) -> EnpsRuntimeError:
    """The error of a step that left a value not finite, from the state ``before`` it.

    Names the first of ``programs`` (default: every program that can run from ``before``, a
    random membrane's all, since the batch draws its own choices) whose production raises in
    Python (as PeP and ``enps run`` would) or is not finite; failing that (every production
    finite, their shares overflowing a sum) the first program sending to ``bad``, the first
    value that is not finite after the step.
    The one message every path reports, so ``enps run`` and every ``drive`` agree.
    """
    env = dict(zip(model.names, before, strict=True))
    if programs is None:
        programs = _could_run(model, env)
    for program in programs:
        try:
            value = evaluate(program.production, env)
        except (ArithmeticError, ValueError, TypeError) as error:
            kind = _error_kind(error)
            return EnpsRuntimeError(
                f"{kind} in {program.label} `{program.source}` at step {step}", program.location
            )
        if not _finite(value):
            return EnpsRuntimeError(
                f"overflow in {program.label} `{program.source}` at step {step} "
                "(the result is not finite)",
                program.location,
            )
    senders = [p for p in model.programs if any(r.target == bad for r in p.rules)]
    if not senders:
        return EnpsRuntimeError(f"{model.path}: a value is not finite after step {step}")
    sender = senders[0]
    return EnpsRuntimeError(
        f"overflow at step {step}: the shares sent to `{bad}` sum beyond the float range "
        f"({sender.label} `{sender.source}` sends to it)",
        sender.location,
    )


def _error_kind(error: BaseException) -> str:
    if isinstance(error, OverflowError) or "too large" in str(error):
        return "overflow"
    return _ERROR_KIND.get(type(error), type(error).__name__)


def _could_run(model: Model, env: dict[str, Number]) -> list[Program]:
    chosen: list[Program] = []
    for membrane in model.membranes:
        if membrane.enzymatic:
            chosen.extend(p for p in membrane.programs if is_active(p, env))
        else:
            chosen.extend(membrane.programs)
    return chosen


def _finite(value: Number) -> bool:
    return not isinstance(value, float) or math.isfinite(value)


def _all_finite(values: list[Number]) -> bool:
    try:
        # One C-level pass; inf or nan anywhere makes the sum non-finite.  A sum that only
        # overflows falls through to the exact check.
        if math.isfinite(sum(values)):
            return True
    except OverflowError:
        pass
    return all(_finite(v) for v in values)
