"""Genome kinds: how the search samples, recombines, mutates, decodes and repairs a road genome.

The search itself only sees ``genes``: plain, picklable Python lists (AmbieGen: a list of
``[type, length, angle]`` states; κ: a list of curvatures).  A :class:`GenomeKind` turns genes
into a road and back, so another genome from :mod:`pytest_enps.roads` plugs in by adding one
kind to :data:`GENOME_KINDS`.  Every random draw goes through the ``Random`` the caller
passes in, so a campaign's random stream is one object that can be checkpointed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from random import Random
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import EPUCK, AmbieGenGenome, KappaGenome, Preset, Road

__all__ = [
    "AMBIEGEN",
    "GENOME_KINDS",
    "KAPPA",
    "AmbieGenKind",
    "DuplicateIndex",
    "ExactIndex",
    "GenomeKind",
    "KappaKind",
    "StateIndex",
    "genome_kind",
    "state_novelty",
]

Genes = list[Any]


class GenomeKind(Protocol):
    """The operations the search needs from a genome; ``name`` identifies it in files."""

    @property
    def name(self) -> str: ...

    def random(self, rng: Random) -> Genes: ...
    def crossover(self, a: Genes, b: Genes, rng: Random) -> tuple[Genes, Genes]: ...
    def mutate(self, genes: Genes, rng: Random) -> Genes: ...
    def decode(self, genes: Genes, preset: Preset = EPUCK) -> Road: ...
    def repair(self, genes: Genes, preset: Preset = EPUCK) -> Road: ...
    def genes_of(self, road: Road) -> Genes: ...
    def duplicate_index(self, genes: Sequence[Genes], threshold: float) -> DuplicateIndex: ...


class DuplicateIndex(Protocol):
    """Genomes seen so far, asked whether a new one duplicates any of them."""

    def duplicates(self, genes: Genes) -> bool: ...
    def add(self, genes: Genes) -> None: ...


def _one_point(a: Genes, b: Genes, rng: Random) -> tuple[Genes, Genes]:
    """AmbieGen's crossover: swap the tails after one cut, only when both parents have > 2
    genes (``vehicle_crossover.py``); the cut is in ``[1, min_len − 1]``."""
    if len(a) <= 2 or len(b) <= 2:
        return a, b
    cut = rng.randint(1, min(len(a), len(b)) - 1)
    return a[:cut] + b[cut:], b[:cut] + a[cut:]


def _exchange(genes: Genes, rng: Random) -> Genes:
    """AmbieGen's exchange mutation: swap two random genes, 1–3 times."""
    genes = list(genes)
    if len(genes) < 2:
        return genes
    for _ in range(rng.randint(1, 3)):
        i, j = rng.sample(range(len(genes)), 2)
        genes[i], genes[j] = genes[j], genes[i]
    return genes


def state_novelty(a: Genes, b: Genes, length_tolerance: float = 5.0,
                  angle_tolerance: float = 5.0) -> float:  # fmt: skip
    """AmbieGen's novelty of two state lists (sbst.md §4.1): ``1 − |I| / (|A| + |B| − |I|)``
    where position i is shared when both states have the same type and, for a straight, lengths
    within ``length_tolerance``, for a turn angles within ``angle_tolerance``."""
    shared = 0
    for (move_a, length_a, angle_a), (move_b, length_b, angle_b) in zip(a, b, strict=False):
        if int(move_a) != int(move_b):
            continue
        if int(move_a) == 0:
            shared += abs(length_a - length_b) <= length_tolerance
        else:
            shared += abs(angle_a - angle_b) <= angle_tolerance
    union = len(a) + len(b) - shared
    return 1.0 - shared / union if union else 0.0


class StateIndex:
    """State lists as padded arrays, so one new list is compared with all of them at once
    (a generation asks ~100 children against ~200 lists, often several rounds): the same
    novelty as :func:`state_novelty`, ~100x faster than pair by pair."""

    def __init__(self, genes: Sequence[Genes], threshold: float, tolerance: float = 5.0) -> None:
        self.threshold = threshold
        self.tolerance = tolerance
        self.width = max((len(g) for g in genes), default=1) or 1
        self.lists: list[Genes] = []
        self.rows = np.full((max(len(genes), 16), 3, self.width), np.nan)
        self.lengths = np.zeros(len(self.rows), dtype=np.int64)
        for g in genes:
            self.add(g)

    def _row(self, genes: Genes) -> NDArray[np.float64]:
        row = np.full((3, self.width), np.nan)
        if genes:
            row[:, : len(genes)] = np.array(genes, dtype=np.float64).T[:, : self.width]
        return row

    def add(self, genes: Genes) -> None:
        n = len(self.lists)
        if len(genes) > self.width:  # widen every row
            pad = np.full((len(self.rows), 3, len(genes) - self.width), np.nan)
            self.rows = np.concatenate([self.rows, pad], axis=2)
            self.width = len(genes)
        if n == len(self.rows):
            self.rows = np.concatenate([self.rows, np.full_like(self.rows, np.nan)])
            self.lengths = np.concatenate([self.lengths, np.zeros_like(self.lengths)])
        self.rows[n] = self._row(genes)
        self.lengths[n] = len(genes)
        self.lists.append(genes)

    def duplicates(self, genes: Genes) -> bool:
        n = len(self.lists)
        if n == 0:
            return False
        if self.threshold <= 0.0:  # equal genes only (above 0, novelty 0 covers them)
            return any(genes == other for other in self.lists)
        child = self._row(genes[: self.width])
        rows = self.rows[:n]
        same_type = rows[:, 0] == child[0]  # nan (padding) never matches
        straight = child[0] == 0
        value = np.where(straight, rows[:, 1], rows[:, 2])
        mine = np.where(straight, child[1], child[2])
        shared = np.count_nonzero(same_type & (np.abs(value - mine) <= self.tolerance), axis=1)
        union = self.lengths[:n] + len(genes) - shared
        novelty = np.where(union > 0, 1.0 - shared / np.maximum(union, 1), 0.0)
        return bool(np.any(novelty < self.threshold))


class ExactIndex:
    """Equal genes only."""

    def __init__(self, genes: Sequence[Genes]) -> None:
        self.seen = {repr(g) for g in genes}

    def duplicates(self, genes: Genes) -> bool:
        return repr(genes) in self.seen

    def add(self, genes: Genes) -> None:
        self.seen.add(repr(genes))


@dataclass(frozen=True)
class AmbieGenKind:
    """AmbieGen's ``[type, length, angle]`` states (sbst.md §1.3, §4.2).

    Lengths 5–30 and angles 10–80° as AmbieGen's sampler; mutation draws new values on its grids
    (lengths ``5, 7, …, 29``, angles ``10, 15, …, 75``).
    """

    name: str = "ambiegen"
    max_states: int = 40
    min_length: int = 5
    max_length: int = 30
    min_angle: int = 10
    max_angle: int = 80

    def _state(self, move: int, rng: Random) -> list[float]:
        if move == 0:
            return [0, float(rng.randrange(self.min_length, self.max_length, 2)), 0.0]
        return [move, 0.0, float(rng.randrange(self.min_angle, self.max_angle, 5))]

    def random(self, rng: Random) -> Genes:
        """Random moves until the decoder stops at the map edge (``vehicle_sampling.py``)."""
        states: Genes = []
        for _ in range(self.max_states):
            move = rng.randint(0, 2)
            if move == 0:
                states.append([0, float(rng.randint(self.min_length, self.max_length - 1)), 0.0])
            else:
                states.append([move, 0.0, float(rng.randint(self.min_angle, self.max_angle - 1))])
        return states

    def crossover(self, a: Genes, b: Genes, rng: Random) -> tuple[Genes, Genes]:
        return _one_point(a, b, rng)

    def mutate(self, genes: Genes, rng: Random) -> Genes:
        """50 %: exchange; 50 %: change of value, 1–3 times — each picks a state and either
        flips its type to one of the other two or redraws its length/angle."""
        if not genes:
            return genes
        if rng.random() < 0.5:
            return _exchange(genes, rng)
        genes = [list(state) for state in genes]
        for _ in range(rng.randint(1, 3)):
            index = rng.randrange(len(genes))
            move = int(genes[index][0])
            if rng.random() < 0.5:
                genes[index] = self._state(rng.choice([m for m in (0, 1, 2) if m != move]), rng)
            else:
                genes[index] = self._state(move, rng)
        return genes

    def decode(self, genes: Genes, preset: Preset = EPUCK) -> Road:
        return AmbieGenGenome.from_lists(genes).decode(preset)

    def repair(self, genes: Genes, preset: Preset = EPUCK) -> Road:
        """Skip the genes that would break validity (the roads package's greedy repair)."""
        from pytest_enps.roads.repair import greedy_valid_road

        return greedy_valid_road(AmbieGenGenome.from_lists(genes), preset)

    def genes_of(self, road: Road) -> Genes:
        genome = road.genome
        if not isinstance(genome, AmbieGenGenome):
            raise EnpsInputError("road has no AmbieGen genome")
        return [[int(s[0]), float(s[1]), float(s[2])] for s in genome.as_lists()]

    def duplicate_index(self, genes: Sequence[Genes], threshold: float) -> DuplicateIndex:
        """AmbieGen's duplicate elimination: state novelty below ``threshold`` (0: only equal
        genes are duplicates)."""
        return StateIndex(genes, threshold)


@dataclass(frozen=True)
class KappaKind:
    """Frenetic's curvature genome (sbst.md §1.2): |κ| ≤ 0.07, |Δκ| ≤ 0.05 per step."""

    name: str = "kappa"
    global_bound: float = 0.07
    local_bound: float = 0.05

    def random(self, rng: Random) -> Genes:
        """Frenetic's sampler: 20 ± 5 curvatures, each close to the previous one."""
        kappas = [0.0]
        for _ in range(20 + rng.randint(-5, 5) - 1):
            low = max(-self.global_bound, kappas[-1] - self.local_bound)
            high = min(self.global_bound, kappas[-1] + self.local_bound)
            kappas.append(round(rng.uniform(low, high), 6))
        return kappas

    def crossover(self, a: Genes, b: Genes, rng: Random) -> tuple[Genes, Genes]:
        return _one_point(a, b, rng)

    def mutate(self, genes: Genes, rng: Random) -> Genes:
        """50 %: exchange; 50 %: nudge 1–3 curvatures by up to the local bound."""
        if not genes:
            return genes
        if rng.random() < 0.5:
            return _exchange(genes, rng)
        genes = list(genes)
        bound = self.global_bound
        for _ in range(rng.randint(1, 3)):
            index = rng.randrange(len(genes))
            nudged = genes[index] + rng.uniform(-self.local_bound, self.local_bound)
            genes[index] = round(min(max(nudged, -bound), bound), 6)
        return genes

    def decode(self, genes: Genes, preset: Preset = EPUCK) -> Road:
        return KappaGenome.of(genes).decode(preset)

    def repair(self, genes: Genes, preset: Preset = EPUCK) -> Road:
        """The longest valid prefix (the roads package's κ repair)."""
        from pytest_enps.roads.repair import valid_kappa_road

        return valid_kappa_road(KappaGenome.of(genes), preset)

    def genes_of(self, road: Road) -> Genes:
        genome = road.genome
        if not isinstance(genome, KappaGenome):
            raise EnpsInputError("road has no κ genome")
        return [float(kappa) for kappa in genome.kappas]

    def duplicate_index(self, genes: Sequence[Genes], threshold: float) -> DuplicateIndex:
        """Equal curvature lists only: frenetic has no near-duplicate rule."""
        return ExactIndex(genes)


AMBIEGEN = AmbieGenKind()
KAPPA = KappaKind()
GENOME_KINDS: dict[str, GenomeKind] = {AMBIEGEN.name: AMBIEGEN, KAPPA.name: KAPPA}


def genome_kind(name: str) -> GenomeKind:
    """The genome kind called ``name`` (a one-line error for an unknown one)."""
    try:
        return GENOME_KINDS[name]
    except KeyError:
        known = ", ".join(GENOME_KINDS)
        raise EnpsInputError(f"unknown genome {name!r} (known: {known})") from None
