"""A candidate's figures on a suite, and the objectives (all minimised) taken from them.

* ``failures``: the share of roads not passed (1 − pass rate).
* ``badness``: the mean :func:`~pytest_enps.search.objectives.badness` — below 1 for a pass
  (its lack of clearance), 1-2 for a failure (how deep, how early) — so it has a slope where
  every road fails, where the pass rate is flat.
* ``time``: the mean simulated time to the goal, a road not passed counting as its time
  limit (so no candidate gets faster by failing early).
* ``clearance``: the smallest clearance to a border over the suite, maximised (its negative
  minimised).

The recommended choice among a front is the candidate with the fewest failures on the
training suite, then the best on the first objective, then on the next ones (:func:`choose`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from pytest_enps.errors import EnpsInputError
from pytest_enps.tune.evaluate import Outcome

__all__ = ["OBJECTIVES", "Figures", "check_objectives", "choose", "figures", "front"]

OBJECTIVES = ("badness", "failures", "time", "clearance")


@dataclass(frozen=True)
class Figures:
    """What a candidate did on a suite."""

    roads: int
    passed: int
    badness: float
    time: float
    clearance: float

    @property
    def pass_rate(self) -> float:
        return self.passed / self.roads if self.roads else 0.0

    @property
    def failures(self) -> int:
        return self.roads - self.passed

    def objective(self, name: str) -> float:
        """The objective ``name`` of :data:`OBJECTIVES`, as a value to minimise."""
        if name == "failures":
            return 1.0 - self.pass_rate
        if name == "clearance":
            return -self.clearance
        return float(getattr(self, name))

    def to_dict(self) -> dict[str, Any]:
        names = ("roads", "passed", "pass_rate", "badness", "time", "clearance")
        return {name: getattr(self, name) for name in names}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Figures:
        return cls(int(data["roads"]), int(data["passed"]), float(data["badness"]),
                   float(data["time"]), float(data["clearance"]))  # fmt: skip


def figures(outcomes: Sequence[Outcome]) -> Figures:
    if not outcomes:
        raise EnpsInputError("a suite without roads has no figures")
    n = len(outcomes)
    return Figures(
        roads=n,
        passed=sum(o.passed for o in outcomes),
        badness=sum(o.badness for o in outcomes) / n,
        time=sum(o.sim_time if o.passed else max(o.sim_time, o.time_limit) for o in outcomes) / n,
        clearance=min(o.min_clearance for o in outcomes),
    )


def check_objectives(names: Sequence[str]) -> tuple[str, ...]:
    if not names:
        raise EnpsInputError(f"no objective given (known: {', '.join(OBJECTIVES)})")
    for name in names:
        if name not in OBJECTIVES:
            raise EnpsInputError(f"unknown objective {name!r} (known: {', '.join(OBJECTIVES)})")
    if len(set(names)) != len(names):
        raise EnpsInputError(f"an objective is named twice: {' '.join(names)}")
    return tuple(names)


def _vector(result: Figures, objectives: Sequence[str]) -> tuple[float, ...]:
    return tuple(result.objective(name) for name in objectives)


def front(results: Sequence[Figures], objectives: Sequence[str]) -> list[int]:
    """Indices of the non-dominated results (the first of equal ones only), in input order."""
    vectors = [_vector(r, objectives) for r in results]
    kept = []
    for i, v in enumerate(vectors):
        dominated = any(
            all(a <= b for a, b in zip(w, v, strict=True)) and (w != v or j < i)
            for j, w in enumerate(vectors) if j != i
        )  # fmt: skip
        if not dominated:
            kept.append(i)
    return kept


def choose(results: Sequence[Figures], candidates: Sequence[int], objectives: Sequence[str]) -> int:
    """The recommended candidate: fewest failures, then the objectives in order, then the
    earliest evaluated."""
    return min(candidates, key=lambda i: (results[i].failures, _vector(results[i], objectives), i))
