"""Hypothesis strategies: validity by construction, health checks and shrink quality."""

from __future__ import annotations

import random

import pytest
from hypothesis import HealthCheck, find, given, settings
from hypothesis import strategies as st
from hypothesis.errors import FailedHealthCheck, InvalidArgument

from pytest_enps import strategies
from pytest_enps.roads import EPUCK, SBST, AmbieGenGenome, KappaGenome, Move, Preset, Road, validate
from pytest_enps.strategies import ambiegen_genomes, kappa_genomes, kappa_roads, roads

# Default settings, no example database: every health check on but the two that measure time
# (the 200 ms deadline and too_slow), whose verdict would depend on how loaded the machine is.
DEFAULT = settings(
    settings.get_profile("default"),
    database=None,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
# Shrink-quality searches: deterministic, generous budget.
SHRINK = settings(database=None, max_examples=1000, derandomize=True)


@pytest.mark.parametrize("preset", [EPUCK, SBST], ids=lambda preset: preset.name)
def test_roads_are_valid_at_default_settings(preset: Preset) -> None:
    @DEFAULT
    @given(roads(preset=preset))
    def check(road: Road) -> None:
        assert validate(road).valid, validate(road).reason
        assert road.preset is preset
        assert isinstance(road.genome, AmbieGenGenome)

    check()


@pytest.mark.parametrize("preset", [EPUCK, SBST], ids=lambda preset: preset.name)
def test_kappa_roads_are_valid_at_default_settings(preset: Preset) -> None:
    @DEFAULT
    @given(kappa_roads(preset=preset))
    def check(road: Road) -> None:
        assert validate(road).valid, validate(road).reason
        assert isinstance(road.genome, KappaGenome)

    check()


@DEFAULT
@given(kappa_genomes(kappa_bound=0.05, local_bound=0.01))
def test_kappa_genomes_respect_both_bounds(genome: KappaGenome) -> None:
    assert all(abs(kappa) <= 0.05 + 1e-12 for kappa in genome.kappas)
    steps = zip(genome.kappas, genome.kappas[1:], strict=False)
    assert all(abs(b - a) <= 0.01 + 1e-12 for a, b in steps)


@DEFAULT
@given(ambiegen_genomes(min_segments=2, max_segments=4, min_angle=20, max_angle=30))
def test_genome_bounds_are_respected(genome: AmbieGenGenome) -> None:
    assert 2 <= len(genome.states) <= 4
    for state in genome.states:
        if state.move is Move.STRAIGHT:
            assert 5 <= state.length <= 30
        else:
            assert 20 <= state.angle <= 30


def test_the_simplest_road_is_a_short_straight() -> None:
    road = find(roads(), lambda road: True, settings=SHRINK)
    assert [state.move for state in road.genome.drawn] == [Move.STRAIGHT]
    assert len(road.genome.states) == 2  # and AmbieGen's undrawn last move
    assert validate(road).valid
    assert road.length < EPUCK.min_length + 3 * EPUCK.unit


@pytest.mark.parametrize("preset", [EPUCK, SBST], ids=lambda preset: preset.name)
def test_shrinks_total_turning_over_ninety_to_two_segments_near_ninety(preset: Preset) -> None:
    road = find(roads(preset=preset), lambda road: road.genome.total_turning > 90, settings=SHRINK)
    assert len(road.genome.drawn) <= 2
    assert abs(road.genome.total_turning - 90) <= 10


def test_shrinks_a_sharp_left_turn_to_a_single_segment() -> None:
    def sharp_left(road: Road) -> bool:
        return any(s.move is Move.LEFT and s.angle > 60 for s in road.genome.drawn)

    road = find(roads(), sharp_left, settings=SHRINK)
    assert len(road.genome.drawn) == 1
    assert road.genome.drawn[0].move is Move.LEFT


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_shrink_quality_does_not_depend_on_luck(seed: int) -> None:
    budget = settings(database=None, max_examples=1000)
    road = find(
        roads(),
        lambda road: road.genome.total_turning > 90,
        settings=budget,
        random=random.Random(seed),
    )
    assert len(road.genome.drawn) <= 2
    assert abs(road.genome.total_turning - 90) <= 10


def test_from_type_road_uses_the_entry_point() -> None:
    strategy = st.from_type(Road)
    road = find(strategy, lambda road: True, settings=SHRINK)
    assert validate(road).valid


@pytest.mark.parametrize(
    "make",
    [
        lambda: roads(min_segments=0),
        lambda: roads(min_segments=5, max_segments=2),
        lambda: kappa_genomes(kappa_bound=-1.0),
    ],
)
def test_bad_arguments_raise_invalid_argument(make: object) -> None:
    with pytest.raises(InvalidArgument):
        make().example()  # type: ignore[operator]


@pytest.mark.parametrize("name", strategies.__all__)
def test_every_strategy_says_how_it_shrinks(name: str) -> None:
    function = getattr(strategies, name)
    if name == "valid_road":
        return
    assert "shrink" in (function.__doc__ or ""), name


def test_the_default_settings_catch_a_road_strategy_that_filters_too_much() -> None:
    # the control of the tests above: under DEFAULT, a road strategy that throws most draws
    # away fails a health check, so those tests passing says ours do not
    @DEFAULT
    @given(roads().filter(lambda road: road.length > 1e9))
    def check(road: Road) -> None:
        pass

    with pytest.raises(FailedHealthCheck, match="filter"):
        check()
