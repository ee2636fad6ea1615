"""A PeP-compatible API, so controllers written for PeP switch over with one import.

Replace ``import pep`` with ``from pytest_enps.psystem import pep``; then
``pep.readInputFile(path)`` returns a system whose ``variables`` and ``enzymes`` are lists of
objects with ``.name`` and ``.value``, and whose ``runSimulationStep()`` advances one step.
As in PeP, a controller writes sensor readings into ``.value`` before a step and reads motor
values after it; the compiled engine does the step.

The names follow PeP's (camelCase included) on purpose.
"""

from __future__ import annotations

from pathlib import Path

from pytest_enps.psystem.engine import Engine, Number
from pytest_enps.psystem.loader import load
from pytest_enps.psystem.model import Model

__all__ = ["NumericalPsystem", "Pobject", "readInputFile"]


class Pobject:
    """A named value, as PeP's ``Pobject``."""

    def __init__(self, name: str = "", value: Number = 0) -> None:
        self.name = name
        self.value = value

    def __repr__(self) -> str:
        return f"Pobject(name={self.name!r}, value={self.value!r})"


class NumericalPsystem:
    """The system ``readInputFile`` returns; ``variables``/``enzymes`` are live ``Pobject``s."""

    def __init__(self, model: Model, seed: int | None = None) -> None:
        self.model = model
        self.engine = Engine(model, seed=seed)
        self.variables = [Pobject(n, model.declaration(n).initial) for n in model.variable_names]
        self.enzymes = [Pobject(n, model.declaration(n).initial) for n in model.enzyme_names]
        self.H = {m.name: m for m in model.membranes}
        self._own = self.variables + self.enzymes  # engine slot order; appended objects ignored

    def runSimulationStep(self) -> None:
        raw = self.engine.raw
        for i, obj in enumerate(self._own):
            raw[i] = obj.value
        self.engine.step()
        for i, obj in enumerate(self._own):
            obj.value = raw[i]

    def simulate(self, maxSteps: int = 1, **_ignored: object) -> None:
        """Run ``maxSteps`` steps (PeP's ``-n``); PeP's printing options are ignored."""
        for _ in range(maxSteps):
            self.runSimulationStep()

    def print(
        self, indentSpaces: int = 2, toString: bool = False, withPrograms: bool = False
    ) -> str | None:
        pad = " " * indentSpaces
        lines = [f"{self.model.name}:"]
        for membrane in self.model.membranes:
            values = ", ".join(
                f"{o.name} = {o.value:.2f}"
                for o in self._own
                if self.model.declaration(o.name).membrane == membrane.name
            )
            lines.append(f"{pad}{membrane.name}: {values}")
            if withPrograms:
                lines.extend(f"{pad * 2}pr = {{{p.source}}}" for p in membrane.programs)
        text = "\n".join(lines)
        if toString:
            return text
        print(text)
        return None


def readInputFile(filename: str | Path, printTokens: bool = False) -> NumericalPsystem:
    """Load ``filename`` as PeP does, with this package's located errors."""
    del printTokens
    return NumericalPsystem(load(filename))
