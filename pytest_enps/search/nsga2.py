"""NSGA-II's survival selection: DEAP's ``tools.selNSGA2`` to the last tie, with the
non-dominated sorting done on arrays.

DEAP's ``sortNondominated`` compares every pair of fitnesses in Python (200 individuals a
generation: ~20,000 ``dominates`` calls and ~500,000 fitness hashes, the largest cost of a
campaign's own process).  Here the domination matrix is one array comparison and the fronts are
peeled in DEAP's own order, so the selection, the order of the survivors and their crowding
distances are exactly DEAP's (``tests/search/test_nsga2.py``): a campaign's results, resumed or
not, do not change.
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import chain
from operator import attrgetter
from typing import Any

import numpy as np
from deap.tools.emo import assignCrowdingDist
from numpy.typing import NDArray

__all__ = ["select_nsga2", "sort_nondominated"]


def sort_nondominated(individuals: Sequence[Any], k: int) -> list[list[Any]]:
    """DEAP's ``sortNondominated(individuals, k)``: the fronts, each in DEAP's order.

    DEAP groups individuals by equal fitness (first seen first), puts in the first front the
    fitnesses nobody dominates, in that order, and then, walking each front in order, moves a
    fitness into the next front when the last of its dominators is taken; the fitnesses one
    dominator releases come in their own order.  So the next front is ordered by the position of
    each member's last dominator in the current front, then by the member's own position."""
    if k == 0:
        return []
    groups: dict[Any, list[Any]] = {}
    for individual in individuals:
        groups.setdefault(individual.fitness, []).append(individual)
    fits = list(groups)
    values = np.array([fit.wvalues for fit in fits], dtype=np.float64)
    # beats[p, q]: p dominates q, as Fitness.dominates says: nowhere worse, somewhere better
    better = (values[:, None, :] > values[None, :, :]).any(axis=2)
    worse = (values[:, None, :] < values[None, :, :]).any(axis=2)
    beats: NDArray[np.bool_] = np.asarray(better & ~worse)
    waiting = beats.sum(axis=0)
    current = np.flatnonzero(waiting == 0)

    def members(front: NDArray[np.intp]) -> list[Any]:
        return [individual for index in front for individual in groups[fits[index]]]

    fronts = [members(current)]
    placed = len(fronts[0])
    wanted = min(len(individuals), k)
    while placed < wanted:
        released = beats[current]  # rows: the current front, in its order
        waiting = waiting - released.sum(axis=0)
        freed = np.flatnonzero((waiting == 0) & released.any(axis=0))
        last_dominator = len(current) - 1 - np.argmax(released[::-1][:, freed], axis=0)
        current = freed[np.lexsort((freed, last_dominator))]
        fronts.append(members(current))
        placed += len(fronts[-1])
    return fronts


def select_nsga2(individuals: Sequence[Any], k: int) -> list[Any]:
    """DEAP's ``selNSGA2(individuals, k)``: whole fronts while they fit, then the last front's
    least crowded; every front's crowding distances assigned (DEAP's own function)."""
    fronts = sort_nondominated(individuals, k)
    for front in fronts:
        assignCrowdingDist(front)
    chosen = list(chain(*fronts[:-1]))
    k -= len(chosen)
    if k > 0:
        last = sorted(fronts[-1], key=attrgetter("fitness.crowding_dist"), reverse=True)
        chosen.extend(last[:k])
    return chosen
