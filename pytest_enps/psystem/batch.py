"""The batched engine: B independent instances of one model advanced together with NumPy.

This is what the closed-loop simulator uses for a whole population: write inputs into rows of
:attr:`BatchEngine.state` (shape ``(n_slots, B)``), :meth:`~BatchEngine.step`, read outputs
from rows.  No Python loop runs over instances.

Why it is fast: programs whose production functions have the same shape (``3*x``,
``x*y``, ...) are evaluated as one NumPy expression over a ``(k, B)`` block, so a step costs a
few dozen array operations whatever the number of instances (see :mod:`._batchgen`).
Distribution adds each target's shares to its old value in PeP's order, so results equal the
single engine's float for float, except where NumPy's transcendental functions differ from the
C library's in the last bit (the int/float distinction PeP keeps is lost: all is float64).
"""

from __future__ import annotations

import math
import re
from typing import Literal

import numpy as np
import numpy.typing as npt

from pytest_enps.errors import EnpsInputError, EnpsRuntimeError
from pytest_enps.psystem._batchgen import generate
from pytest_enps.psystem.engine import check_value
from pytest_enps.psystem.model import Model, Program

__all__ = ["BatchEngine"]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
ErrorMode = Literal["raise", "nan"]
_BUFFER = re.compile(r"^b\d+$")  # the generated step's scratch buffers (see _batchgen)


class BatchEngine:
    """``size`` independent instances of ``model``.

    Random choices are drawn per instance from ``numpy.random.Generator(PCG64(seed))``, so a
    seeded batch is reproducible (its stream differs from the single engine's
    ``random.Random``).  Errors behave as in :class:`~pytest_enps.psystem.engine.Engine`, and
    name the instance.
    """

    def __init__(
        self, model: Model, size: int, *, seed: int | None = 0, on_error: ErrorMode = "raise"
    ) -> None:
        if not isinstance(size, int) or size < 1:
            raise EnpsInputError(f"batch size must be a positive integer, got {size!r}")
        if on_error not in ("raise", "nan"):
            raise EnpsInputError(f"on_error must be 'raise' or 'nan', got {on_error!r}")
        self.model = model
        self.size = size
        self._capacity = size
        self.seed = seed
        self.on_error: ErrorMode = on_error
        self._compile()
        self._slot = self._code.rows
        by_row = sorted(self._slot, key=self._slot.__getitem__)
        self.row_names: tuple[str, ...] = tuple(by_row)
        self._initial = np.array(
            [float(model.declaration(n).initial) for n in by_row], dtype=np.float64
        ).reshape(-1, 1)
        self.nonfinite: dict[str, int] = {}
        self.reset()

    # -- compilation ---------------------------------------------------------------------
    def _compile(self) -> None:
        self._code = generate(self.model, self.size, self.on_error)
        ns = self._code.namespace
        self._programs = self._code.programs
        # Every (rows, size) array the step uses, at full width: keep() narrows them to views.
        self._full: dict[str, npt.NDArray[np.generic]] = {
            name: ns[name] for name in ns if name in ("S", "P", "A", "NA") or _BUFFER.match(name)
        }
        self._bind()
        ns["_risky"] = self._check_risky

    def _bind(self) -> None:
        ns = self._code.namespace
        self._S: FloatArray = ns["S"]
        self._P: FloatArray = ns["P"]
        self._A: BoolArray = ns["A"]

    # -- state ---------------------------------------------------------------------------
    def reset(self) -> None:
        """All instances back to the initial values, step 0, generator re-seeded (and the
        batch back to its full size after :meth:`keep`)."""
        self._narrow(self._capacity)
        self._S[:] = self._initial
        self._rng = np.random.Generator(np.random.PCG64(self.seed))
        self.steps = 0
        self.nonfinite.clear()

    @property
    def state(self) -> FloatArray:
        """The live state, shape ``(n_slots, size)``: row :meth:`slot` of a name is its values.

        Write inputs into rows and read outputs from rows; keep the array itself (it is
        bound into the compiled step) until :meth:`keep` or :meth:`reset` replaces it.
        """
        return self._S

    @property
    def names(self) -> tuple[str, ...]:
        return self.model.names

    def values(self) -> FloatArray:
        """A copy of the state with rows in :attr:`names` order (the trace's columns)."""
        rows = [self._slot[name] for name in self.model.names]
        values: FloatArray = self._S[rows]
        return values

    def slot(self, name: str) -> int:
        if name not in self._slot:
            check_value(self.model, name, 0)
        return self._slot[name]

    def get(self, name: str) -> FloatArray:
        """The row of ``name``: a view, one value per instance."""
        row: FloatArray = self._S[self.slot(name)]
        return row

    def set(self, name: str, values: float | npt.ArrayLike) -> None:
        """Set ``name`` in every instance (a scalar or one value per instance)."""
        row = self.slot(name)
        array = np.asarray(values, dtype=np.float64)
        if not np.isfinite(array).all():
            bad = array[~np.isfinite(array)].flat[0]
            raise EnpsInputError(f"value for `{name}` must be finite, got {bad!r}")
        self._S[row] = array

    def keep(self, instances: npt.ArrayLike) -> None:
        """Go on with only ``instances`` (indices, in the order given), renumbered from 0:
        later steps compute over those columns only.  The step's arrays are replaced by
        narrower contiguous ones (nothing is recompiled; views of the wide ones would make
        every operation strided and slower); :attr:`state` is a new array.  With random
        choices, a smaller batch draws a different stream from then on."""
        index = np.asarray(instances, dtype=np.intp).reshape(-1)
        if len(index) < 1 or index.min() < 0 or index.max() >= self.size:
            raise EnpsInputError(f"instances to keep must be in 0..{self.size - 1}")
        moved = self._S.take(index, axis=1)  # C order (self._S[:, index] is F order)
        self._narrow(len(index))
        self._code.namespace["S"] = moved
        self._bind()

    def _narrow(self, size: int) -> None:
        """Bind the step to ``size`` columns: the compiled full-width arrays themselves, or
        contiguous copies of their first columns (every column of A holds the same fixed
        rows; the others are scratch or overwritten)."""
        ns = self._code.namespace
        for name, full in self._full.items():
            ns[name] = full if size == self._capacity else full[:, :size].copy()
        ns["size"] = size
        self.size = size
        self._bind()

    # -- running -------------------------------------------------------------------------
    def step(self) -> None:
        self.run(1)

    def run(self, steps: int) -> None:
        if steps < 0:
            raise EnpsInputError(f"steps must be >= 0, got {steps}")
        with np.errstate(all="ignore"):
            for _ in range(steps):
                self._step()
                self.steps += 1

    def _step(self) -> None:
        changed = self._code.step(self._rng.integers)
        if changed is not None and not math.isfinite(float(changed.sum())):
            if self.on_error == "raise":
                self._fail_nonfinite()
            self._note_nonfinite()

    def _check_risky(self, value: FloatArray, start: int) -> None:
        bad = ~np.isfinite(value)
        if not bad.any():
            return
        bad &= self._A[start : start + len(value)]
        if bad.any():
            row, instance = np.argwhere(bad)[0]
            kind = "domain error" if np.isnan(value[row, instance]) else "division by zero"
            self._raise(self._programs[start + int(row)], int(instance), kind)

    def _fail_nonfinite(self) -> None:
        active = self._A[: len(self._programs)]
        bad = ~np.isfinite(self._P) & active
        if bad.any():
            row, instance = np.argwhere(bad)[0]
            self._raise(self._programs[int(row)], int(instance), "overflow")
        row, instance = np.argwhere(~np.isfinite(self._S))[0]
        raise EnpsRuntimeError(
            f"{self.model.path}: overflow at step {self.steps + 1}, instance {instance}: "
            f"`{self.row_names[row]}` is no longer finite"
        )

    def _raise(self, program: Program, instance: int, kind: str) -> None:
        raise EnpsRuntimeError(
            f"{program.location}: {kind} in {program.label} `{program.source}` at step "
            f"{self.steps + 1}, instance {instance}"
        )

    def _note_nonfinite(self) -> None:
        finite = np.isfinite(self._S).all(axis=1)
        for row in np.flatnonzero(~finite):
            self.nonfinite.setdefault(self.row_names[row], self.steps + 1)
