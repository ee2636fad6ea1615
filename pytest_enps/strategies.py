"""Hypothesis strategies for roads, road genomes and scenarios (:func:`scenarios`: see
:mod:`pytest_enps.scenarios.strategies` for how they shrink).

Every road these strategies produce is valid by construction: a decoded genome that breaks a
validity rule is truncated to its longest valid prefix (and padded with a straight when it is too
short), never filtered, so there is no ``filter_too_much`` and the shrinker always has a road.
Shrinking is designed for readable failures: examples shrink towards a short straight road,
fewer segments first, then smaller turn angles, then shorter lengths.

``st.from_type(Road)`` resolves to :func:`roads` (and ``st.from_type(Scenario)`` to
:func:`scenarios`) through the ``hypothesis`` entry point in
``pyproject.toml`` (:func:`_hypothesis_setup_hook`).
"""

from __future__ import annotations

from collections.abc import Collection


def _hypothesis_setup_hook() -> None:
    """Entry point run when Hypothesis is imported: ``st.from_type(Road)`` gives :func:`roads`.

    Defined before this module imports Hypothesis, and importing nothing of it at module level:
    when this module is imported first, its ``import hypothesis`` runs Hypothesis's entry
    points, which load this very module, half-initialised, and call this hook at once."""
    from hypothesis import strategies as st

    from pytest_enps.roads import Road
    from pytest_enps.scenarios import Scenario

    # deferred: `roads` is not defined yet when the hook runs during this module's import
    st.register_type_strategy(Road, st.deferred(lambda: roads()))
    st.register_type_strategy(Scenario, st.deferred(lambda: scenarios()))


from hypothesis import strategies as st  # noqa: E402  (after the hook, see its docstring)
from hypothesis.errors import InvalidArgument  # noqa: E402

from pytest_enps.roads import EPUCK, AmbieGenGenome, KappaGenome, Move, Preset, Road, State  # noqa: E402
from pytest_enps.roads.repair import valid_kappa_road, valid_road  # noqa: E402
from pytest_enps.scenarios import DEFAULT_MARGIN, Scenario  # noqa: E402
from pytest_enps.scenarios.strategies import scenario_strategy  # noqa: E402

__all__ = [
    "ambiegen_genomes",
    "ambiegen_states",
    "kappa_genomes",
    "kappa_roads",
    "roads",
    "scenarios",
]

#: Frenetic draws curvatures from ``np.linspace`` over the admissible interval (50 steps).
_KAPPA_STEPS = 25


def _check_range(name: str, low: float, high: float, floor: float = 0) -> None:
    if not (floor <= low <= high):
        raise InvalidArgument(f"need {floor} <= min_{name}={low} <= max_{name}={high}")


@st.composite
def ambiegen_states(
    draw: st.DrawFn,
    *,
    min_length: int = 5,
    max_length: int = 30,
    min_angle: int = 10,
    max_angle: int = 80,
) -> State:
    """One AmbieGen gene: a straight of ``min_length…max_length`` units or a left/right turn of
    ``min_angle…max_angle`` degrees (whole numbers, as AmbieGen draws them).

    Examples shrink towards a straight (first in the ``sampled_from``), then left before right,
    then towards ``min_angle`` and ``min_length``.
    """
    _check_range("length", min_length, max_length)
    _check_range("angle", min_angle, max_angle)
    move = draw(st.sampled_from((Move.STRAIGHT, Move.LEFT, Move.RIGHT)))
    if move is Move.STRAIGHT:
        return State(move, float(draw(st.integers(min_length, max_length))), 0.0)
    return State(move, 0.0, float(draw(st.integers(min_angle, max_angle))))


def ambiegen_genomes(
    *,
    min_segments: int = 1,
    max_segments: int = 10,
    min_length: int = 5,
    max_length: int = 30,
    min_angle: int = 10,
    max_angle: int = 80,
) -> st.SearchStrategy[AmbieGenGenome]:
    """AmbieGen state genomes of ``min_segments…max_segments`` genes (:func:`ambiegen_states`).

    Drawn with ``st.lists``, so examples shrink by deleting genes first (fewer segments), then by
    simplifying each gene: towards straights, smaller angles, shorter lengths.
    """
    _check_range("segments", min_segments, max_segments, floor=1)
    states = ambiegen_states(
        min_length=min_length, max_length=max_length, min_angle=min_angle, max_angle=max_angle
    )
    return st.lists(states, min_size=min_segments, max_size=max_segments).map(AmbieGenGenome.of)


def roads(
    *,
    preset: Preset = EPUCK,
    min_segments: int = 1,
    max_segments: int = 10,
    min_length: int = 5,
    max_length: int = 30,
    min_angle: int = 10,
    max_angle: int = 80,
) -> st.SearchStrategy[Road]:
    """Valid roads of ``preset`` decoded from AmbieGen genomes (:func:`ambiegen_genomes`).

    Segment bounds count genes, ``*_length`` bound straights (AmbieGen units) and ``*_angle``
    bound turns (degrees; AmbieGen's turn radius is fixed, so this bounds curvature per segment).
    Invalid decodings are truncated to their longest valid prefix, not filtered.

    Examples shrink towards a short straight road: fewer segments first, then smaller turn angles,
    then shorter lengths.  A road too short for the preset gets a final straight just long enough,
    so the simplest road is a straight a little over the minimum length.  Each road keeps the
    genome it was built from in ``road.genome``.
    """
    genomes = ambiegen_genomes(
        min_segments=min_segments,
        max_segments=max_segments,
        min_length=min_length,
        max_length=max_length,
        min_angle=min_angle,
        max_angle=max_angle,
    )
    return genomes.map(lambda genome: valid_road(genome, preset))


_roads = roads  # for scenarios(), whose argument of that name hides it


def kappa_genomes(
    *,
    min_size: int = 3,
    max_size: int = 20,
    kappa_bound: float = 0.06,
    local_bound: float = 0.05,
    step: float = 10.0,
) -> st.SearchStrategy[KappaGenome]:
    """Frenetic-style κ genomes: ``min_size…max_size`` curvatures (1/unit) ``step`` units apart,
    ``|κ| ≤ kappa_bound`` and ``|κᵢ − κᵢ₋₁| ≤ local_bound`` by construction.

    Each κ is a change from the previous one (the first from 0), a whole number of
    ``kappa_bound / 25`` steps drawn symmetrically around 0 and clipped to the global bound, so
    examples shrink by deleting nodes first, then by zeroing changes, earliest first: towards a
    straight road (all κ = 0).  The default global bound is a little under Frenetic's 0.07, which
    would allow radii under the competition's 14.33-unit limit.
    """
    _check_range("size", min_size, max_size, floor=1)
    if not (kappa_bound > 0 and local_bound > 0 and step > 0):
        raise InvalidArgument("kappa_bound, local_bound and step must be positive")
    quantum = kappa_bound / _KAPPA_STEPS
    local_steps = max(int(local_bound / quantum), 0)
    deltas = st.lists(st.integers(-local_steps, local_steps), min_size=min_size, max_size=max_size)

    def to_genome(changes: list[int]) -> KappaGenome:
        level, kappas = 0, []
        for change in changes:
            level = max(-_KAPPA_STEPS, min(_KAPPA_STEPS, level + change))
            kappas.append(level * quantum)
        return KappaGenome(tuple(kappas), step)

    return deltas.map(to_genome)


def kappa_roads(
    *,
    preset: Preset = EPUCK,
    min_size: int = 3,
    max_size: int = 20,
    kappa_bound: float = 0.06,
    local_bound: float = 0.05,
) -> st.SearchStrategy[Road]:
    """Valid roads of ``preset`` decoded from :func:`kappa_genomes`, truncated to their longest
    valid prefix (a straight of the minimum length when none is valid).

    Examples shrink like :func:`kappa_genomes`: fewer nodes first, then towards a straight road.
    """
    genomes = kappa_genomes(
        min_size=min_size, max_size=max_size, kappa_bound=kappa_bound, local_bound=local_bound
    )
    return genomes.map(lambda genome: valid_kappa_road(genome, preset))


def scenarios(
    *,
    roads: st.SearchStrategy[Road] | None = None,
    obstacles: int = 3,
    perturbations: bool | Collection[str] = True,
    margin: float = DEFAULT_MARGIN,
) -> st.SearchStrategy[Scenario]:
    """Valid scenarios (:class:`pytest_enps.scenarios.Scenario`): a road from ``roads``
    (default ``roads(max_segments=4)``), up to ``obstacles`` obstacles and up to three
    perturbations chosen among ``perturbations`` (names of
    :data:`pytest_enps.scenarios.strategies.PERTURBATION_NAMES`; True: all, False: none).

    Valid by construction (an obstacle that would block the road is dropped, never filtered).
    Examples shrink towards no obstacles, then each one smaller and closer to its border, then
    no perturbations (each towards its default), then the road's own shrink."""
    chosen = roads if roads is not None else _roads(max_segments=4)
    return scenario_strategy(chosen, obstacles=obstacles, perturbations=perturbations,
                             margin=margin)  # fmt: skip
