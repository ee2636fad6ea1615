"""Seeded random AmbieGen genomes for the paper-result tests (valid, curved roads only)."""

from __future__ import annotations

import numpy as np

from pytest_enps.roads import AmbieGenGenome, Move, Road, State, validate


def curved_roads(count: int, seed: int = 2023, min_turning: float = 90.0) -> list[Road]:
    """``count`` valid epuck-preset roads whose turns add up to at least ``min_turning``°.

    Genes as AmbieGen draws them: 6–11 states, straights of 5–30 units, turns of 10–85°.
    """
    rng = np.random.default_rng(seed)
    roads: list[Road] = []
    while len(roads) < count:
        states = []
        for _ in range(int(rng.integers(6, 12))):
            move = Move(int(rng.integers(0, 3)))
            if move is Move.STRAIGHT:
                states.append(State(move, float(rng.integers(5, 31)), 0.0))
            else:
                states.append(State(move, 0.0, float(rng.integers(10, 86))))
        road = AmbieGenGenome(tuple(states)).decode()
        turning = sum(state.angle for state in road.genome.states)
        if validate(road).valid and turning >= min_turning:
            roads.append(road)
    return roads
