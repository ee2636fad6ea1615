"""A model's envelope over two parameters: the grid, its boundary, and the JSON of both.

:func:`map_envelope` judges every grid point in one batch, bisects every boundary crossing
(:func:`~.bisect.refine`, a batch per round) and returns a :class:`ModelMap`: every cell
judged (grid points and bisection probes) and the crossings.  :func:`envelope_document` and
:func:`read_envelope` write and read the ``envelope.json`` of a run (every cell, with its
replay command); reading checks every key, so a damaged file is one line naming it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pytest_enps.envelope.bisect import Crossing, class_of, refine
from pytest_enps.envelope.cells import GRID, PROBE, Cell, Runner
from pytest_enps.envelope.parameters import PARAMETERS, Choice, Parameter
from pytest_enps.errors import EnpsInputError
from pytest_enps.jsonfiles import load_json_file

__all__ = [
    "FORMAT",
    "Axis",
    "EnvelopeSpec",
    "ModelMap",
    "envelope_document",
    "map_envelope",
    "read_envelope",
]

FORMAT = "pytest-enps envelope 1"


@dataclass(frozen=True)
class Axis:
    """One axis of a map: a parameter from ``low`` to ``high`` in ``count`` grid values."""

    name: str
    low: float
    high: float
    count: int

    @property
    def parameter(self) -> Parameter:
        return PARAMETERS[self.name]

    @property
    def values(self) -> list[float]:
        return self.parameter.grid(self.low, self.high, self.count)

    @property
    def categorical(self) -> bool:
        return self.parameter.choices is not None


@dataclass(frozen=True)
class EnvelopeSpec:
    """What a map covers: two axes, the other parameters' values (``fixed``; the rest at
    their defaults), the simulator seed, the bisection rounds and the OOB tolerance."""

    x: Axis
    y: Axis
    fixed: Mapping[str, float] = field(default_factory=dict)
    seed: int = 0
    rounds: int = 4
    oob_tolerance: float = 0.0

    def point(self, x: float, y: float) -> dict[str, float]:
        return {**self.fixed, self.x.name: x, self.y.name: y}


@dataclass(frozen=True)
class ModelMap:
    """One model's map: its name as given, its label, every cell (the grid's first, x-major:
    cell ``i * ny + j`` is ``(x[i], y[j])``; then the probes) and the boundary crossings."""

    model: str
    label: str
    cells: tuple[Cell, ...]
    crossings: tuple[Crossing, ...]
    shape: tuple[int, int]

    @property
    def grid(self) -> list[list[Cell]]:
        """``grid[i][j]``: the cell at (x[i], y[j])."""
        nx, ny = self.shape
        return [list(self.cells[i * ny : (i + 1) * ny]) for i in range(nx)]

    def counts(self, kind: str = GRID) -> dict[str, int]:
        """Cells of ``kind`` by outcome."""
        found: dict[str, int] = {}
        for cell in self.cells:
            if cell.kind == kind:
                found[cell.outcome] = found.get(cell.outcome, 0) + 1
        return found


def map_envelope(runner: Runner, spec: EnvelopeSpec, label: str) -> ModelMap:
    """``runner``'s model over ``spec``'s grid, its boundary bisected ``spec.rounds`` times."""
    xs, ys = spec.x.values, spec.y.values
    cells = runner.run([spec.point(x, y) for x in xs for y in ys], GRID)
    classes = [[class_of(cells[i * len(ys) + j].outcome) for j in range(len(ys))]
               for i in range(len(xs))]  # fmt: skip
    probes: list[Cell] = []

    def judge(points: Sequence[tuple[float, float]]) -> list[str]:
        done = runner.run([spec.point(x, y) for x, y in points], PROBE)
        probes.extend(done)
        return [class_of(cell.outcome) for cell in done]

    # between two choices of a categorical axis there is nothing to bisect
    unsplit = [name for name, a in (("x", spec.x), ("y", spec.y)) if a.categorical]
    crossings = refine(classes, xs, ys, judge, spec.rounds, unsplit)
    return ModelMap(runner.model_arg, label, (*cells, *probes), tuple(crossings),
                    (len(xs), len(ys)))  # fmt: skip


def envelope_document(spec: EnvelopeSpec, maps: Sequence[ModelMap]) -> dict[str, Any]:
    """The JSON document of a run: the spec, and each model's cells and crossings."""
    return {
        "format": FORMAT,
        "x": _axis_dict(spec.x),
        "y": _axis_dict(spec.y),
        "fixed": {n: PARAMETERS[n].json_value(v) for n, v in spec.fixed.items()},
        "seed": spec.seed,
        "rounds": spec.rounds,
        "oob_tolerance": spec.oob_tolerance,
        "models": [
            {
                "model": m.model,
                "label": m.label,
                "shape": list(m.shape),
                "counts": m.counts(),
                "cells": [cell.to_dict() for cell in m.cells],
                "crossings": [_crossing_dict(c) for c in m.crossings],
            }
            for m in maps
        ],
    }


def _axis_dict(axis: Axis) -> dict[str, Any]:
    p = axis.parameter
    return {"name": axis.name, "unit": p.unit, "low": axis.low, "high": axis.high,
            "count": axis.count,
            "values": [p.json_value(v) for v in axis.values]}  # fmt: skip


def _crossing_dict(c: Crossing) -> dict[str, Any]:
    return {"axis": c.axis, "i": c.i, "j": c.j, "at": c.at, "start": c.start, "end": c.end,
            "start_class": c.start_class, "end_class": c.end_class,
            "estimate": c.estimate}  # fmt: skip


# ---- reading back -----------------------------------------------------------------------------


class _Reader:
    """Typed access to a document's keys; a missing or mistyped key is one line naming the
    file and the key."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, where: str, what: str) -> EnpsInputError:
        return EnpsInputError(f"{self.path}: {where}: {what}")

    def get(self, data: Any, key: str, kind: type | tuple[type, ...], where: str) -> Any:
        if not isinstance(data, dict) or key not in data:
            raise self.fail(where, f"missing key {key!r}")
        value = data[key]
        if isinstance(value, bool) or not isinstance(value, kind):
            names = kind.__name__ if isinstance(kind, type) else "/".join(k.__name__ for k in kind)
            raise self.fail(f"{where}.{key}", f"expected {names}, got {type(value).__name__}")
        return value

    def number(self, data: Any, key: str, where: str) -> float:
        return float(self.get(data, key, (int, float), where))

    def values(self, data: Any, where: str) -> dict[str, float]:
        raw = self.get(data, "values", dict, where)
        for name in raw:
            if name not in PARAMETERS:
                raise self.fail(f"{where}.values", f"unknown parameter {name!r}")
        return {name: self.value(raw, name, f"{where}.values") for name in raw}

    def value(self, data: Any, name: str, where: str) -> float:
        """A parameter's value: a number, or the name of one of its choices."""
        limits = PARAMETERS[name].limits
        if not isinstance(limits, Choice):
            return self.number(data, name, where)
        text = self.get(data, name, str, where)
        try:
            return limits.parse(text)
        except EnpsInputError as error:
            raise self.fail(f"{where}.{name}", error.one_line) from None

    def axis(self, data: Any, key: str) -> Axis:
        raw = self.get(data, key, dict, "")
        name = self.get(raw, "name", str, key)
        if name not in PARAMETERS:
            raise self.fail(f"{key}.name", f"unknown parameter {name!r}")
        count = self.get(raw, "count", int, key)
        if count < 2:
            raise self.fail(f"{key}.count", f"expected at least 2, got {count}")
        return Axis(name, self.number(raw, "low", key), self.number(raw, "high", key), count)

    def cell(self, data: Any, where: str) -> Cell:
        kind, outcome, description, replay = (
            self.get(data, k, str, where) for k in ("kind", "outcome", "description", "replay")
        )
        progress, clearance, oob, lateral, sim_time, badness = (
            self.number(data, k, where)
            for k in ("progress", "min_clearance", "max_oob", "max_lateral", "sim_time", "badness")
        )
        return Cell(kind, self.values(data, where), outcome, description, progress, clearance,
                    oob, lateral, sim_time, badness, replay)  # fmt: skip

    def crossing(self, data: Any, where: str) -> Crossing:
        axis = self.get(data, "axis", str, where)
        if axis not in ("x", "y"):
            raise self.fail(f"{where}.axis", f"expected 'x' or 'y', got {axis!r}")
        i, j = (self.get(data, k, int, where) for k in ("i", "j"))
        at, start, end = (self.number(data, k, where) for k in ("at", "start", "end"))
        sides = [self.get(data, k, str, where) for k in ("start_class", "end_class")]
        return Crossing(axis, i, j, at, start, end, *sides)


def read_envelope(path: Path | str) -> tuple[EnvelopeSpec, list[ModelMap]]:
    """The spec and maps of an ``envelope.json``, each key checked."""
    file = Path(path)
    data = load_json_file(file)
    r = _Reader(file)
    if r.get(data, "format", str, "") != FORMAT:
        raise r.fail("format", f"expected {FORMAT!r}")
    fixed_raw = r.get(data, "fixed", dict, "")
    fixed = r.values({"values": fixed_raw}, "fixed") if fixed_raw else {}
    spec = EnvelopeSpec(
        r.axis(data, "x"), r.axis(data, "y"), fixed, r.get(data, "seed", int, ""),
        r.get(data, "rounds", int, ""), r.number(data, "oob_tolerance", ""),
    )  # fmt: skip
    maps = []
    for k, raw in enumerate(r.get(data, "models", list, "")):
        where = f"models[{k}]"
        shape = r.get(raw, "shape", list, where)
        if len(shape) != 2 or not all(isinstance(n, int) and n >= 2 for n in shape):
            raise r.fail(f"{where}.shape", "expected two whole numbers of at least 2")
        cells = tuple(r.cell(c, f"{where}.cells[{n}]")
                      for n, c in enumerate(r.get(raw, "cells", list, where)))  # fmt: skip
        if len([c for c in cells if c.kind == GRID]) != shape[0] * shape[1]:
            raise r.fail(f"{where}.cells", f"expected {shape[0] * shape[1]} grid cells")
        crossings = tuple(r.crossing(c, f"{where}.crossings[{n}]")
                          for n, c in enumerate(r.get(raw, "crossings", list, where)))  # fmt: skip
        maps.append(ModelMap(r.get(raw, "model", str, where), r.get(raw, "label", str, where),
                             cells, crossings, (shape[0], shape[1])))  # fmt: skip
    return spec, maps
