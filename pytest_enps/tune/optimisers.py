"""The optimisers, in the unit cube of the parameters: DEAP's CMA-ES for one objective, DEAP's
NSGA-II (simulated binary crossover, polynomial mutation) for several.

Both are ask/tell loops whose whole state is plain JSON data (:meth:`state`, ``from_state``):
the checkpoint of a tuning run is a JSON file, never a pickle.  Their randomness is their own
stream (a numpy generator for CMA-ES's samples, a :class:`random.Random` lent to DEAP's
operators for NSGA-II), saved with the state, so a resumed run goes on exactly as an
uninterrupted one.
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np
from deap import base, cma, tools

# the search's way of lending a stream to DEAP's operators (they draw from global ``random``)
from pytest_enps.search.campaign import _deap_random as _lent

__all__ = ["CmaEs", "Nsga2", "Optimiser", "optimiser_from_state"]

Vector = list[float]


class Optimiser(Protocol):
    kind: str
    population: int

    def ask(self) -> list[Vector]: ...
    def tell(self, points: Sequence[Vector], values: Sequence[Sequence[float]]) -> None: ...
    def state(self) -> dict[str, Any]: ...


def _fitness_class(objectives: int) -> type:
    """A DEAP fitness minimising ``objectives`` values (made here, not in ``deap.creator``:
    individuals never leave this process)."""
    return type("TuneFitness", (base.Fitness,), {"weights": (-1.0,) * objectives})


def _individuals(points: Sequence[Vector], values: Sequence[Sequence[float]]) -> list[Any]:
    fitness = _fitness_class(len(values[0]) if values else 1)
    population = []
    for point, value in zip(points, values, strict=True):
        individual: Any = _Point(point)
        individual.fitness = fitness(tuple(value))
        population.append(individual)
    return population


class _Point(list):  # type: ignore[type-arg]
    """A list of coordinates that can carry a DEAP fitness."""

    fitness: Any


class CmaEs:
    """DEAP's :class:`deap.cma.Strategy` (Hansen's CMA-ES) minimising one objective."""

    kind = "cma-es"

    def __init__(self, start: Vector, sigma: float, population: int, seed: int) -> None:
        self.population = population
        self._strategy = cma.Strategy(centroid=list(start), sigma=sigma, lambda_=population)
        self._rng = np.random.default_rng(seed)

    def ask(self) -> list[Vector]:
        # DEAP's own generate() draws from numpy's global generator; the same formula with
        # this optimiser's stream keeps the run reproducible and resumable
        s = self._strategy
        z = self._rng.standard_normal((self.population, len(s.centroid)))
        return [list(map(float, row)) for row in s.centroid + s.sigma * z @ s.BD.T]

    def tell(self, points: Sequence[Vector], values: Sequence[Sequence[float]]) -> None:
        self._strategy.update(_individuals(points, values))

    @property
    def centroid(self) -> Vector:
        return [float(v) for v in self._strategy.centroid]

    def state(self) -> dict[str, Any]:
        s = self._strategy
        return {
            "kind": self.kind, "population": self.population, "centroid": self.centroid,
            "sigma": float(s.sigma), "pc": s.pc.tolist(), "ps": s.ps.tolist(), "C": s.C.tolist(),
            "update_count": int(s.update_count), "rng": self._rng.bit_generator.state,
        }  # fmt: skip

    @classmethod
    def from_state(cls, state: dict[str, Any]) -> CmaEs:
        self = cls.__new__(cls)
        self.population = int(state["population"])
        # the eigen-decomposition DEAP keeps is recomputed from C, as update() computes it
        self._strategy = cma.Strategy(
            centroid=state["centroid"], sigma=float(state["sigma"]), lambda_=self.population,
            cmatrix=np.array(state["C"], dtype=np.float64),
        )  # fmt: skip
        self._strategy.pc = np.array(state["pc"], dtype=np.float64)
        self._strategy.ps = np.array(state["ps"], dtype=np.float64)
        self._strategy.update_count = int(state["update_count"])
        self._rng = np.random.default_rng()
        self._rng.bit_generator.state = state["rng"]
        return self


class Nsga2:
    """DEAP's NSGA-II (its ``examples/ga/nsga2.py``): DCD tournament, simulated binary
    crossover and polynomial mutation bounded to the cube, ``selNSGA2`` survival."""

    kind = "nsga2"
    ETA = 20.0  # crowding degree of crossover and mutation, DEAP's example's value

    def __init__(self, start: Vector, population: int, seed: int) -> None:
        if population < 4 or population % 4:
            from pytest_enps.errors import EnpsInputError

            raise EnpsInputError(
                f"population must be a positive multiple of 4 for NSGA-II, got {population}"
            )
        self.population = population
        self._rng = random.Random(seed)
        self._start = list(start)
        self._members: list[tuple[Vector, list[float]]] = []

    def ask(self) -> list[Vector]:
        dim = len(self._start)
        if not self._members:  # generation 0: the starting point and uniform draws around it
            return [self._start] + [
                [self._rng.random() for _ in range(dim)] for _ in range(self.population - 1)
            ]
        parents = _individuals([p for p, _ in self._members], [v for _, v in self._members])
        tools.selNSGA2(parents, len(parents))  # assigns the crowding distances DCD reads
        with _lent(self._rng):
            chosen = tools.selTournamentDCD(parents, len(parents))
            children = [list(c) for c in chosen]
            for a, b in zip(children[::2], children[1::2], strict=True):
                if random.random() < 0.9:
                    tools.cxSimulatedBinaryBounded(a, b, eta=self.ETA, low=0.0, up=1.0)
            for child in children:
                tools.mutPolynomialBounded(child, eta=self.ETA, low=0.0, up=1.0, indpb=1 / dim)
        return [[float(v) for v in child] for child in children]

    def tell(self, points: Sequence[Vector], values: Sequence[Sequence[float]]) -> None:
        pool = self._members + [(list(p), list(v)) for p, v in zip(points, values, strict=True)]
        everyone = _individuals([p for p, _ in pool], [v for _, v in pool])
        survivors = tools.selNSGA2(everyone, self.population)
        self._members = [(list(s), list(s.fitness.values)) for s in survivors]

    def state(self) -> dict[str, Any]:
        version, internal, gauss = self._rng.getstate()
        return {"kind": self.kind, "population": self.population, "start": self._start,
                "members": self._members, "rng": [version, list(internal), gauss]}  # fmt: skip

    @classmethod
    def from_state(cls, state: dict[str, Any]) -> Nsga2:
        self = cls(state["start"], int(state["population"]), 0)
        self._members = [(list(p), list(v)) for p, v in state["members"]]
        version, internal, gauss = state["rng"]
        self._rng.setstate((version, tuple(internal), gauss))
        return self


def optimiser_from_state(state: dict[str, Any]) -> CmaEs | Nsga2:
    return CmaEs.from_state(state) if state["kind"] == CmaEs.kind else Nsga2.from_state(state)
