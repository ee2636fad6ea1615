"""Seeded random valid roads, for ``enps road generate`` and quick experiments.

The genomes are sampled the way their tools do: AmbieGen draws random moves (length 5–30 units,
angle 10–80°) until the map edge stops the road; Frenetic draws about 20 ± 5 curvatures with
bounded changes.  Invalid genes are skipped and invalid κ roads truncated
(:mod:`pytest_enps.roads.repair`), never redrawn, so every seed gives ``n`` roads.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from pytest_enps.errors import EnpsInputError
from pytest_enps.roads.ambiegen import AmbieGenGenome, Move, State
from pytest_enps.roads.kappa import KappaGenome
from pytest_enps.roads.preset import EPUCK, Preset
from pytest_enps.roads.repair import greedy_valid_road, valid_kappa_road
from pytest_enps.roads.road import Road

__all__ = ["GENOME_KINDS", "random_ambiegen_genome", "random_kappa_genome", "random_roads"]

GENOME_KINDS = ("ambiegen", "kappa")


def random_ambiegen_genome(rng: np.random.Generator, max_states: int = 40) -> AmbieGenGenome:
    """AmbieGen's sampler: uniformly random moves, lengths in [5, 30), angles in [10, 80)."""
    states = []
    for move in rng.integers(0, 3, size=max_states):
        if move == Move.STRAIGHT:
            states.append(State(Move.STRAIGHT, float(rng.integers(5, 30))))
        else:
            states.append(State(Move(int(move)), 0.0, float(rng.integers(10, 80))))
    return AmbieGenGenome(tuple(states))


def random_kappa_genome(
    rng: np.random.Generator, kappa_bound: float = 0.06, local_bound: float = 0.05
) -> KappaGenome:
    """Frenetic's sampler: 20 ± 5 curvatures, each within ``local_bound`` of the previous one."""
    count = 20 + int(rng.integers(-5, 6))
    kappas = [0.0]
    for _ in range(count - 1):
        low = max(-kappa_bound, kappas[-1] - local_bound)
        high = min(kappa_bound, kappas[-1] + local_bound)
        kappas.append(float(rng.choice(np.linspace(low, high, 50))))
    return KappaGenome(tuple(kappas))


def random_roads(kind: str, count: int, seed: int, preset: Preset = EPUCK) -> Iterator[Road]:
    """``count`` valid roads of ``preset`` from random ``kind`` genomes (same ``seed``, same
    roads)."""
    if kind not in GENOME_KINDS:
        raise EnpsInputError(f"unknown genome {kind!r} (known: {', '.join(GENOME_KINDS)})")
    rng = np.random.default_rng(seed)
    for _ in range(count):
        if kind == "ambiegen":
            yield greedy_valid_road(random_ambiegen_genome(rng), preset)
        else:
            yield valid_kappa_road(random_kappa_genome(rng), preset)
