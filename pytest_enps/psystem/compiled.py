"""The compiled closed loop: set the inputs, one ENPS step, read the outputs, in one call into
machine code (the flat-table interpreter the compiled episode loop runs, :mod:`._flat`).

Why not :meth:`.engine.Engine.closed_loop`: that one keeps PeP's number types (ints stay
ints) and its error modes, and so runs Python bytecode for every operation of the step (the
floor of that approach, ~300 bytecodes a step on the bench model).  This one has the batched
engine's semantics instead (float64, ``on_error="nan"``: x/0 gives inf or nan, which
propagate, and :attr:`CompiledLoop.nonfinite` says where they started), owns its state (an
:class:`~.engine.Engine`'s values can seed it), and covers what :func:`._flat.tables` covers:
arithmetic, comparisons, min/max, abs, floor, sign and sqrt, no random choices.  numba is
imported when the first loop is made, not before.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from pytest_enps.errors import EnpsInputError, EnpsModelError
from pytest_enps.psystem.engine import Number, check_value
from pytest_enps.psystem.model import Model

if TYPE_CHECKING:
    from collections.abc import Callable

__all__ = ["CompiledLoop"]

FloatArray = NDArray[np.float64]
_NDARRAY = np.ndarray
_F64 = np.dtype(np.float64)
_PLAIN = frozenset({int, float})
_SEQUENCES = frozenset({list, tuple})


class CompiledLoop:
    """``loop(values) -> outputs``: writes ``values`` (a sequence of numbers, or a 1-D float64
    array, the cheapest) to ``inputs``, takes one step and returns the ``outputs``' values as
    floats.  ``values`` (a name → number mapping) overrides the model's initial values, e.g.
    ``values=engine.values()`` to go on from an engine's state."""

    def __init__(
        self,
        model: Model,
        inputs: Sequence[str],
        outputs: Sequence[str],
        *,
        values: Mapping[str, Number] | None = None,
    ) -> None:
        from pytest_enps.psystem import _flat  # imports numba: only when a loop is made

        self.model = model
        self.inputs, self.outputs = tuple(inputs), tuple(outputs)
        slot = {name: i for i, name in enumerate(model.names)}
        for name in self.inputs + self.outputs:
            check_value(model, name, 0)  # a one-line error naming a variable the model lacks
        try:
            flat = _flat.tables(model)
        except _flat.Uncovered as why:
            program = why.program
            raise EnpsModelError(
                f"the compiled loop cannot run {why.reason} ({program.label}"
                f" `{program.source}`): Engine.closed_loop runs every model",
                program.location,
            ) from None
        start = {n: float(model.declaration(n).initial) for n in model.names}
        for name, value in (values or {}).items():
            start[name] = _float(name, check_value(model, name, value))
        self._start = np.array([start[n] for n in model.names], dtype=np.float64)
        self._fl, self._it = _flat.pack(
            flat, self._start.copy(), [slot[n] for n in self.inputs],
            [slot[n] for n in self.outputs],
        )  # fmt: skip
        self._fresh = self._it.copy()
        self._call: Callable[[FloatArray, NDArray[np.int64], FloatArray], int]
        self._call = _flat.closed_loop_call
        self._slot = slot
        self._n = len(model.names)
        self._steps_at = _flat.STEPS
        self._bad_at = int(self._it[_flat.I_BAD])
        self._out = self._fl[int(self._it[_flat.F_OUT]) :][: len(self.outputs)]
        self._buffer = np.zeros(len(self.inputs), dtype=np.float64)
        self._count = len(self.inputs)
        self._shape = (self._count,)

    def __call__(self, values: Sequence[Number] | FloatArray) -> tuple[float, ...]:
        given: FloatArray | None = None
        if type(values) is _NDARRAY:
            if (
                values.dtype is _F64
                and values.shape == self._shape  # 1-D, one value per input
                and values.flags.carray  # C-contiguous, aligned, writeable: numba's one type
            ):
                given = values
        elif (
            type(values) in _SEQUENCES
            and len(values) == self._count
            and _PLAIN.issuperset(map(type, values))  # no bool, str, None: set() refuses them
        ):
            try:
                self._buffer[:] = values
                given = self._buffer
            except OverflowError:  # an int beyond the float range: _convert names it
                pass
        if given is None:
            given = self._convert(values)
        bad = self._call(self._fl, self._it, given)
        if bad >= 0:  # nothing was written: the state is as before the call
            value = float(given[bad])
            raise EnpsInputError(f"value for `{self.inputs[bad]}` must be finite, got {value!r}")
        return tuple(self._out.tolist())

    def _convert(self, values: Sequence[Number] | FloatArray) -> FloatArray:
        """``values`` in the input buffer, or a one-line error naming what is wrong."""
        array = isinstance(values, np.ndarray)
        if isinstance(values, np.ndarray) and (values.ndim != 1 or values.dtype.kind not in "iuf"):
            raise EnpsInputError(
                f"input values must be a 1-D array of numbers, got {values.dtype} of shape"
                f" {values.shape}"
            )
        try:
            count = len(values)
        except TypeError:
            raise EnpsInputError(f"input values must be a sequence, got {values!r}") from None
        if count != self._count:
            raise EnpsInputError(f"{self._count} input values expected, got {count}")
        if array:
            self._buffer[:] = values
        else:
            for i, (name, value) in enumerate(zip(self.inputs, values, strict=True)):
                self._buffer[i] = _float(name, _number(name, value))
        return self._buffer

    # -- state ---------------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        return self.model.names

    @property
    def steps(self) -> int:
        return int(self._it[self._steps_at])

    @property
    def state(self) -> FloatArray:
        """The live state in :attr:`names` order (a view: writes go into the next step)."""
        return self._fl[: self._n]

    @property
    def nonfinite(self) -> dict[str, int]:
        """Per variable, the step at which it first stopped being finite (as ``nan`` mode
        of the engines reports it)."""
        first = self._it[self._bad_at : self._bad_at + self._n].tolist()
        return {name: step for name, step in zip(self.model.names, first, strict=True) if step >= 0}

    def get(self, name: str) -> float:
        return float(self._fl[self._slot_of(name)])

    def set(self, name: str, value: Number) -> None:
        self._fl[self._slot_of(name)] = _float(name, check_value(self.model, name, value))

    def values(self) -> dict[str, float]:
        return dict(zip(self.model.names, self.state.tolist(), strict=True))

    def reset(self) -> None:
        """Back to the start values (the model's, with the ``values`` given) and step 0."""
        self._fl[: self._n] = self._start
        self._it[:] = self._fresh

    def _slot_of(self, name: str) -> int:
        if name not in self._slot:
            check_value(self.model, name, 0)
        return self._slot[name]


def _number(name: str, value: object) -> Number:
    """``value`` if it is a number (numpy's included, bool not), else a one-line error."""
    if isinstance(value, np.integer | np.floating) and not isinstance(value, np.bool_):
        return float(value)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise EnpsInputError(f"value for `{name}` must be a number, got {value!r}")
    return value


def _float(name: str, value: Number) -> float:
    try:
        return float(value)
    except OverflowError:
        raise EnpsInputError(f"value for `{name}` is beyond the float range") from None
