"""The parsed P system: an immutable tree that tools can inspect.

A :class:`Model` holds membranes in ``H`` order, their variables, enzymes and programs, the
membrane tree from ``structure`` and the source position of everything.  Expressions are
trees of :class:`Num`, :class:`Ref` and :class:`Call`, built from PeP's own operator
precedence, so evaluating them in tree order gives PeP's results.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

from pytest_enps.errors import Location
from pytest_enps.psystem.operators import Operator

__all__ = [
    "Call",
    "Declaration",
    "Diagnostic",
    "Expr",
    "Membrane",
    "Model",
    "Num",
    "Program",
    "Ref",
    "Rule",
]

Number = int | float


@dataclass(frozen=True, slots=True)
class Num:
    value: Number
    location: Location


@dataclass(frozen=True, slots=True)
class Ref:
    name: str
    location: Location


@dataclass(frozen=True, slots=True)
class Call:
    op: Operator
    args: tuple[Expr, ...]
    location: Location


Expr = Num | Ref | Call


def iter_refs(expr: Expr) -> Iterator[Ref]:
    """Every reference in ``expr``, in evaluation (left-to-right) order."""
    if isinstance(expr, Ref):
        yield expr
    elif isinstance(expr, Call):
        for arg in expr.args:
            yield from iter_refs(arg)


@dataclass(frozen=True, slots=True)
class Rule:
    """One term ``coefficient|target`` of a repartition protocol."""

    coefficient: int
    target: str
    location: Location


@dataclass(frozen=True)
class Program:
    membrane: str
    index: int  # 1-based position among the membrane's programs
    production: Expr
    enzyme: str | None
    rules: tuple[Rule, ...]
    location: Location
    source: str  # the program's text, for messages

    @cached_property
    def inputs(self) -> tuple[str, ...]:
        """The P objects of the production function, once each, in order of appearance.

        These are consumed (reset to 0) when the program runs, and their minimum is what the
        enzyme must exceed.
        """
        return tuple(dict.fromkeys(ref.name for ref in iter_refs(self.production)))

    @cached_property
    def total(self) -> int:
        return sum(rule.coefficient for rule in self.rules)

    @property
    def label(self) -> str:
        return f"membrane `{self.membrane}` program {self.index}"


@dataclass(frozen=True, slots=True)
class Declaration:
    name: str
    membrane: str
    kind: Literal["variable", "enzyme"]
    initial: Number
    location: Location


@dataclass(frozen=True, slots=True)
class Membrane:
    name: str
    variables: tuple[str, ...]
    enzymes: tuple[str, ...]
    programs: tuple[Program, ...]
    parent: str | None
    children: tuple[str, ...]
    location: Location

    @property
    def enzymatic(self) -> bool:
        """PeP's mode switch: a membrane with an ``E`` list runs all its active programs."""
        return bool(self.enzymes)


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """A warning about a model that runs but may not mean what its author thinks."""

    message: str
    location: Location

    def __str__(self) -> str:
        return f"{self.location}: warning: {self.message}"


@dataclass(frozen=True)
class Model:
    name: str
    path: str
    membranes: tuple[Membrane, ...]  # in H order: the order PeP runs them
    declarations: tuple[Declaration, ...]  # file order: CSV column order
    warnings: tuple[Diagnostic, ...] = ()
    content_hash: str = ""
    _by_name: dict[str, Declaration] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_by_name", {d.name: d for d in self.declarations})

    def __repr__(self) -> str:
        # Short: a model is a fixture value, and Hypothesis and pytest print fixture values in
        # failures; the full structure is ~50 kB for the paper's models.
        return (
            f"Model({self.name!r}, path={self.path!r}, {len(self.membranes)} membranes, "
            f"{len(self.declarations)} declarations, hash {self.content_hash or '-'})"
        )

    @cached_property
    def variable_names(self) -> tuple[str, ...]:
        return tuple(d.name for d in self.declarations if d.kind == "variable")

    @cached_property
    def enzyme_names(self) -> tuple[str, ...]:
        return tuple(d.name for d in self.declarations if d.kind == "enzyme")

    @cached_property
    def names(self) -> tuple[str, ...]:
        """Variables then enzymes, each in declaration order: the trace's columns."""
        return self.variable_names + self.enzyme_names

    @cached_property
    def programs(self) -> tuple[Program, ...]:
        return tuple(p for m in self.membranes for p in m.programs)

    def membrane(self, name: str) -> Membrane:
        for m in self.membranes:
            if m.name == name:
                return m
        raise KeyError(name)

    def declaration(self, name: str) -> Declaration:
        return self._by_name[name]

    def __contains__(self, name: object) -> bool:
        return name in self._by_name

    @property
    def initial_values(self) -> dict[str, Number]:
        return {name: self._by_name[name].initial for name in self.names}

    @property
    def root(self) -> Membrane:
        return next(m for m in self.membranes if m.parent is None)
