"""Minimal counterexamples: a failing road made as simple as it can be while it still fails the
same way.

Greedy and deterministic: list every single simplification step of the current road in a fixed
order (the removals first: trim the end, trim the start, drop each interior segment; then,
segment by segment, straighten a turn, halve or ease its angle, halve or shorten a straight),
keep only those whose road is valid, run them in order (in small lockstep batches) and move to
the first that fails with the same failure kind.
Stop when none does: the result is then locally minimal by construction — no single step of
it still fails (the tests check exactly that).  Every step strictly lowers (segments, total
turning, straight length) in that order, so the loop ends.

AmbieGen and κ roads are simplified through their genome; a road with points only (an SBST
file) by dropping and straightening control points.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import AmbieGenGenome, KappaGenome, Road, road_features, validate
from pytest_enps.search.evaluation import Episode, Evaluator, SimEvaluator
from pytest_enps.search.genomes import AMBIEGEN, GENOME_KINDS, KAPPA, Genes
from pytest_enps.search.objectives import failure_kind

__all__ = [
    "Minimised",
    "check_seed",
    "counterexample_document",
    "describe_road",
    "minimise",
    "minimise_by",
    "road_of_document",
    "simplifications",
]

#: AmbieGen's turn path radius in units (turn radius 15 + half the 10-unit vector).
_TURN_PATH_RADIUS = 20.0
_MIN_LENGTH, _MAX_LENGTH, _MIN_ANGLE = 5.0, 30.0, 10.0


@dataclass(frozen=True)
class Minimised:
    """A minimisation's outcome: the simplest road found, its run, and the before/after report."""

    road: Road
    genome: str
    genes: Genes
    episode: Episode
    failure: str
    seed: int
    runs: int
    steps: int
    before: dict[str, float]
    after: dict[str, float]
    trail: list[str] = field(default_factory=list)

    def report(self) -> dict[str, Any]:
        return {
            "genome": self.genome,
            "failure": self.failure,
            "description": self.episode.description,
            "seed": self.seed,
            "runs": self.runs,
            "steps": self.steps,
            "before": self.before,
            "after": self.after,
            "trail": self.trail,
        }


def describe_road(road: Road, genome: str, genes: Genes) -> dict[str, float]:
    """Segments, length (m) and total turning (degrees) of a road."""
    segments = len(genes) if genome != "points" else max(len(road.points) - 1, 0)
    features = road_features(road)
    return {
        "segments": float(segments),
        "length": round(float(road.length), 6),
        "total_turning_deg": round(float(features["total_turning_deg"]), 6),
    }


def _removals(items: Genes, keep: int, what: str) -> Iterator[tuple[str, Genes]]:
    """Trim the end, trim the start, then drop each interior item, never below ``keep``."""
    n = len(items)
    if n > keep:
        yield "trim end", items[:-1]
        yield "trim start", items[1:]
        for i in range(1, n - 1):
            yield f"drop {what} {i}", items[:i] + items[i + 1 :]


def _ambiegen_steps(genes: Genes) -> Iterator[tuple[str, Genes]]:
    yield from _removals(genes, 1, "segment")
    for i, (move, length, angle) in enumerate(genes):

        def at(state: list[float], i: int = i) -> Genes:
            return [*genes[:i], state, *genes[i + 1 :]]

        if move != 0:
            arc = min(max(round(math.radians(angle) * _TURN_PATH_RADIUS), _MIN_LENGTH), _MAX_LENGTH)
            yield f"straighten turn {i}", at([0, float(arc), 0.0])
            if angle / 2 >= _MIN_ANGLE:
                yield f"halve angle {i}", at([move, 0.0, angle / 2])
            if angle - 5 >= _MIN_ANGLE:
                yield f"ease angle {i}", at([move, 0.0, angle - 5])
        else:
            if length / 2 >= _MIN_LENGTH:
                yield f"halve straight {i}", at([0, length / 2, 0.0])
            if length - 2 >= _MIN_LENGTH:
                yield f"shorten straight {i}", at([0, length - 2, 0.0])


def _kappa_steps(genes: Genes) -> Iterator[tuple[str, Genes]]:
    n = len(genes)
    if n > 2:
        yield "trim end", genes[:-1]
        yield "trim start", genes[1:]
    for i, kappa in enumerate(genes):
        if kappa != 0.0:
            yield f"straighten {i}", [*genes[:i], 0.0, *genes[i + 1 :]]
            if abs(kappa) > 1e-4:
                yield f"halve {i}", [*genes[:i], kappa / 2, *genes[i + 1 :]]


def _points_steps(points: Genes) -> Iterator[tuple[str, Genes]]:
    n = len(points)
    yield from _removals(points, 2, "point")
    for i in range(1, n - 1):
        (ax, ay), (bx, by) = points[i - 1], points[i + 1]
        mid = [(ax + bx) / 2, (ay + by) / 2]
        if math.dist(mid, points[i]) > 1e-6:
            yield f"straighten point {i}", [*points[:i], mid, *points[i + 1 :]]


def _decode(genome: str, genes: Genes, template: Road) -> Road:
    if genome == "ambiegen":
        return AMBIEGEN.decode(genes, template.preset)
    if genome == "kappa":
        return KAPPA.decode(genes, template.preset)
    return Road.from_points(genes, template.preset, template.width)


def _genes_of(genome: str, road: Road) -> Genes:
    if genome == "ambiegen":
        return AMBIEGEN.genes_of(road)
    if genome == "kappa":
        return KAPPA.genes_of(road)
    return [list(point) for point in road.points]


def _complexity(genome: str, genes: Genes, road: Road) -> tuple[float, float, float]:
    if genome == "ambiegen":
        turning = sum(a for m, _l, a in genes if m != 0)
        straight = sum(length for m, length, _a in genes if m == 0)
        return (len(genes), turning, straight)
    if genome == "kappa":
        return (len(genes), sum(abs(k) for k in genes), 0.0)
    return (len(genes), float(road_features(road)["total_turning_deg"]), float(road.length))


def simplifications(road: Road, genome: str, genes: Genes) -> list[tuple[str, Road, Genes]]:
    """Every single simplification step of ``road`` that gives a valid, strictly simpler road,
    in the order the minimiser tries them."""
    steps = {"ambiegen": _ambiegen_steps, "kappa": _kappa_steps}.get(genome, _points_steps)
    current = _complexity(genome, genes, road)
    result = []
    for name, candidate_genes in steps(genes):
        try:
            candidate = _decode(genome, candidate_genes, road)
        except EnpsInputError:
            continue
        if not validate(candidate).valid:
            continue
        decoded_genes = _genes_of(genome, candidate)
        if _complexity(genome, decoded_genes, candidate) >= current:
            continue
        result.append((name, candidate, decoded_genes))
    return result


def _genome_of(road: Road) -> tuple[str, Genes]:
    if isinstance(road.genome, AmbieGenGenome):
        return "ambiegen", AMBIEGEN.genes_of(road)
    if isinstance(road.genome, KappaGenome):
        return "kappa", KAPPA.genes_of(road)
    return "points", [list(point) for point in road.points]


def minimise_by(
    road: Road,
    fails: Callable[[Sequence[Road]], Sequence[Any]],
    *,
    batch: int = 8,
    max_steps: int = 10_000,
) -> tuple[Road, Genes, list[str], int, Any]:
    """Greedy local minimisation of ``road`` under any oracle.

    ``fails(roads)`` returns, per road, a truthy value (kept as the result's evidence) when
    the road still fails, else a falsy one.  Returns (road, genes, trail of step names, number
    of oracle calls, evidence of the last failing step or None when ``road`` was kept).
    """
    genome, genes = _genome_of(road)
    trail: list[str] = []
    runs = 0
    evidence: Any = None
    current, current_genes = road, genes
    for _ in range(max_steps):
        candidates = simplifications(current, genome, current_genes)
        found = None
        for start in range(0, len(candidates), batch):
            chunk = candidates[start : start + batch]
            verdicts = fails([c[1] for c in chunk])
            runs += len(chunk)
            for (name, candidate, candidate_genes), verdict in zip(chunk, verdicts, strict=True):
                if verdict:
                    found = (name, candidate, candidate_genes, verdict)
                    break
            if found:
                break
        if found is None:
            break
        name, current, current_genes, evidence = found
        trail.append(name)
    return current, current_genes, trail, runs, evidence


def minimise(
    road: Road, evaluator: Evaluator, *, seed: int = 0, batch: int = 8, max_steps: int = 10_000
) -> Minimised:
    """The simplest road reachable from failing ``road`` by single steps that keep it failing
    the same way (same outcome and failure kind, same simulator ``seed``)."""
    genome, genes = _genome_of(road)
    check_seed(seed)
    if not validate(road).valid:
        raise EnpsInputError(f"the road is invalid ({validate(road).reason}); nothing to minimise")
    if isinstance(evaluator, SimEvaluator):  # only the verdict matters here: no depth probe
        evaluator = replace(evaluator, depth_horizon=0.0)
    (episode,) = evaluator.run([road], [seed])
    if episode.outcome not in ("FAIL", "ERROR"):
        raise EnpsInputError(
            f"the road does not fail at simulator seed {seed} "
            f"({episode.outcome}: {episode.description}); nothing to minimise"
        )
    kind = (episode.outcome, failure_kind(episode.description))

    def same_failure(roads: Sequence[Road]) -> list[Episode | None]:
        episodes = evaluator.run(list(roads), [seed] * len(roads))
        return [e if (e.outcome, failure_kind(e.description)) == kind else None for e in episodes]

    current, current_genes, trail, runs, last = minimise_by(
        road, same_failure, batch=batch, max_steps=max_steps
    )
    return Minimised(
        road=current,
        genome=genome,
        genes=current_genes,
        episode=last or episode,
        failure=f"{kind[0]}: {kind[1]}",
        seed=seed,
        runs=runs + 1,
        steps=len(trail),
        before=describe_road(road, genome, genes),
        after=describe_road(current, genome, current_genes),
        trail=trail,
    )


def check_seed(seed: object, what: str = "simulator seed") -> int:
    """``seed`` when it is a whole number the simulator accepts (0 or more), else a one-line
    error naming it (a bool, a float or a negative number would fail deep in numpy)."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise EnpsInputError(f"{what} must be a whole number >= 0, got {seed!r}")
    return seed


def counterexample_document(result: Minimised, source: str | None = None) -> dict[str, Any]:
    """An SBST test document of the minimised road, with its genome and the report."""
    from pytest_enps.roads.formats.sbst import sbst_document

    document = sbst_document(
        result.road,
        1,
        result.episode.outcome,
        result.episode.description,
        road_features(result.road),
    )
    if result.genome != "points":
        document["genome"] = {"type": result.genome, "genes": result.genes}
    document["sim_seed"] = result.seed
    document["minimised"] = {**result.report(), "source": source}
    return document


def road_of_document(document: dict[str, Any], preset: Any = None) -> Road:
    """The road of a test document: from its genome when it has one, else its points.

    A genome that is not ours (another type, no gene list, genes that do not decode) is an
    error: falling back on the points would minimise another road than the one asked for.
    """
    from pytest_enps.errors import EnpsError, EnpsRoadError
    from pytest_enps.roads import EPUCK

    chosen = preset or EPUCK
    genome = document.get("genome")
    if genome is not None:
        kind_name = genome.get("type") if isinstance(genome, dict) else genome
        kind = GENOME_KINDS.get(kind_name) if isinstance(kind_name, str) else None
        if kind is None:
            known = " or ".join(repr(name) for name in GENOME_KINDS)
            raise EnpsRoadError(f"the document's genome type {kind_name!r} is not {known}")
        genes = genome.get("genes", genome.get("states", genome.get("kappas")))
        if not isinstance(genes, list):
            raise EnpsRoadError("the document's genome has no gene list")
        try:
            return kind.decode(list(genes), chosen)
        except EnpsError:
            raise
        except (ValueError, TypeError, ArithmeticError) as error:
            raise EnpsRoadError(
                f"the document's {kind_name} genes do not decode: {error}"
            ) from None
    points = document.get("road_points")
    if not isinstance(points, list):
        raise EnpsInputError("the document has neither a genome nor road_points")
    return Road.from_points(points, chosen)
