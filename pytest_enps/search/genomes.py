"""Genome kinds: how the search samples, recombines, mutates, decodes and repairs a road genome.

The search itself only sees ``genes``: plain, picklable Python lists (AmbieGen: a list of
``[type, length, angle]`` states; κ: a list of curvatures).  A :class:`GenomeKind` turns genes
into a road and back, so another genome from :mod:`pytest_enps.roads` plugs in by adding one
kind to :data:`GENOME_KINDS`.  Every random draw goes through the ``Random`` the caller
passes in, so a campaign's random stream is one object that can be checkpointed.
"""

from __future__ import annotations

from dataclasses import dataclass
from random import Random
from typing import Any, Protocol

from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import EPUCK, AmbieGenGenome, KappaGenome, Preset, Road

__all__ = [
    "AMBIEGEN",
    "GENOME_KINDS",
    "KAPPA",
    "AmbieGenKind",
    "GenomeKind",
    "KappaKind",
    "genome_kind",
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
