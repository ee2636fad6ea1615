"""A tuning run's settings, checked before any work."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from pytest_enps.errors import EnpsInputError
from pytest_enps.tune.objectives import check_objectives

__all__ = ["DEFAULT_BUDGET", "TuneConfig"]

#: Candidate evaluations per round of the default run: 30 CMA-ES generations of 12 on the
#: default training suite of 40 roads (docs/results.md has its time on two cores).
DEFAULT_BUDGET = 360


@dataclass(frozen=True)
class TuneConfig:
    """How a run tunes.  ``budget``: candidate evaluations per round (each candidate driven on
    the whole training suite), rounded down to whole generations; ``population``: per
    generation (default 12 for CMA-ES, 24 for NSGA-II); ``rounds``: tune-then-search rounds
    (each round's search, of ``search_budget`` roads, hunts failures of that round's choice,
    and its distinct failures, at most ``campaign_limit``, join the training suite; a search
    that finds none ends the run); ``train_random``/``held_out``: random curved roads in the
    training and held-out suites; ``sigma``: CMA-ES's initial step, in units of each range;
    ``grid``: held-out roads drawn in the report's grid."""

    objectives: tuple[str, ...] = ("badness",)
    budget: int = DEFAULT_BUDGET
    population: int | None = None
    seed: int = 0
    rounds: int = 1
    search_budget: int = 200
    campaign_limit: int = 20
    train_random: int = 40
    held_out: int = 200
    sigma: float = 0.3
    oob_tolerance: float = 0.0
    grid: int = 8

    def __post_init__(self) -> None:
        object.__setattr__(self, "objectives", check_objectives(tuple(self.objectives)))
        for name in ("budget", "rounds", "search_budget", "held_out"):
            if getattr(self, name) < 1:
                raise EnpsInputError(f"--{name.replace('_', '-')} must be at least 1, "
                                     f"got {getattr(self, name)}")  # fmt: skip
        for name in ("campaign_limit", "train_random", "grid", "seed"):
            if getattr(self, name) < 0:
                raise EnpsInputError(f"--{name.replace('_', '-')} must be ≥ 0, "
                                     f"got {getattr(self, name)}")  # fmt: skip
        if self.population is not None and self.population < 2:
            raise EnpsInputError(f"--population must be at least 2, got {self.population}")
        if self.population is not None and self.algorithm == "nsga2" and self.population % 4:
            raise EnpsInputError(
                f"--population must be a multiple of 4 for NSGA-II, got {self.population}"
            )
        if not (math.isfinite(self.sigma) and self.sigma > 0):
            raise EnpsInputError(f"--sigma must be positive, got {self.sigma}")
        if not 0.0 <= self.oob_tolerance < 1.0:
            raise EnpsInputError(f"--oob-tolerance must be in [0, 1), got {self.oob_tolerance}")
        if self.budget < self.generation_size:
            raise EnpsInputError(
                f"--budget {self.budget} is less than one generation ({self.generation_size})"
            )

    @property
    def algorithm(self) -> str:
        return "cma-es" if len(self.objectives) == 1 else "nsga2"

    @property
    def generation_size(self) -> int:
        if self.population is not None:
            return self.population
        return 12 if self.algorithm == "cma-es" else 24

    @property
    def generations(self) -> int:
        return self.budget // self.generation_size

    @property
    def search_population(self) -> int:
        """The adversarial search's: AmbieGen's 100 at the paper's budgets, else 20 (a few
        generations even at the default 200 roads); never more than the budget allows (a
        multiple of 4, NSGA-II's tournament)."""
        wanted = 100 if self.search_budget >= 2000 else 20
        return max(4, min(wanted, self.search_budget // 4 * 4))

    def to_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data["objectives"] = list(self.objectives)
        return data

    def resumable(self) -> dict[str, Any]:
        """Everything a resumed run must share with the checkpoint (all but the report's grid:
        it changes no figure)."""
        data = self.to_dict()
        data.pop("grid")
        return data
