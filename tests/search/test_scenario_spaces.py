"""The realistic scenario space: its ranges at their boundaries, its obstacles beside the lane,
and the scenario objective's gradient (road-only badness unchanged)."""

from __future__ import annotations

import random
from typing import Any

import pytest
import shapely

from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import EPUCK
from pytest_enps.scenarios import Cylinder, Scenario
from pytest_enps.search import AMBIEGEN
from pytest_enps.search.objectives import badness, scenario_lack
from pytest_enps.search.scenario_genome import ScenarioKind, parse_parts, search_kind
from pytest_enps.search.scenario_spaces import EDGE, FAULT_NAMES, REALISTIC, WIDE

KIND = ScenarioKind(AMBIEGEN, ("obstacles", "faults"), REALISTIC)
STRAIGHT = [[0, 25.0, 0.0], [0, 25.0, 0.0], [0, 25.0, 0.0]]
BAND = REALISTIC.obstacle_genes["offset"][1]  # how far beyond EDGE a near edge may lie (left)


def _within_the_space(scenario: Scenario) -> None:
    changed = scenario.perturbations.changed()
    assert "stuck_sensor" not in changed
    for name, value in changed.items():
        low, high = REALISTIC.fault_ranges[name]
        assert low <= value <= high, (name, value)
    for ob in scenario.obstacles:
        near = abs(ob.offset) - ob.across
        assert EDGE - 1e-9 <= near <= EDGE + BAND + 1e-9, ob


def test_random_bred_and_nudged_realistic_scenarios_stay_in_the_space_and_reach_its_ends() -> None:
    rng = random.Random(11)
    population = [KIND.random(rng) for _ in range(60)]
    for _ in range(300):
        a, b = rng.sample(population, 2)
        for child in KIND.crossover(a, b, rng):
            population.append(KIND.mutate(child, rng))
    scenarios = [KIND.decode([STRAIGHT, *genes[1:]]) for genes in population]  # the road aside
    for scenario in scenarios:
        _within_the_space(scenario)
    obstacles = [KIND.obstacle(KIND.random_obstacle(rng)) for _ in range(2000)]
    for left in (True, False):  # each side's draws reach both ends of the band
        side = [abs(ob.offset) - ob.across for ob in obstacles if (ob.offset > 0) == left]
        assert min(side) == pytest.approx(EDGE, abs=1e-9)
        assert max(side) == pytest.approx(EDGE + BAND, abs=1e-9)
    for name in REALISTIC.faults:  # each fault's draws reach both ends of its range
        values = [KIND._random_fault(name, rng)[1] for _ in range(3000)]
        assert (min(values), max(values)) == REALISTIC.fault_ranges[name], name


def test_an_offset_gene_past_its_range_is_clamped_to_the_band_not_into_the_lane() -> None:
    for gene, near in (
        (-1.0, EDGE + BAND),
        (0.0, EDGE),
        (-0.001, EDGE),
        (-0.002, EDGE + 0.001),
        (0.001, EDGE + 0.001),
        (1.0, EDGE + BAND),
    ):
        ob = KIND.obstacle([0.0, 0.5, gene, 0.02, 0.01, 0.0, 1.0])
        assert abs(ob.offset) - ob.across == pytest.approx(near, abs=1e-9)
        assert (ob.offset > 0) == (gene >= 0)
    cylinder = KIND.obstacle([1.0, 0.5, 0.0, 0.02, 0.02, 0.0, 1.0])
    assert isinstance(cylinder, Cylinder)
    assert cylinder.offset == pytest.approx(EDGE + 0.01)


def test_realistic_genes_round_trip_through_their_scenario() -> None:
    rng = random.Random(3)
    for _ in range(30):
        genes = KIND.random(rng)
        genes[0] = STRAIGHT
        scenario = KIND.decode(genes)
        again = KIND.genes_of(scenario)
        assert KIND.decode(again) == scenario
        assert again[1:] == [[KIND._canonical_obstacle(g) for g in genes[1]], genes[2]]


def test_the_space_is_named_last_and_the_wide_one_is_the_default() -> None:
    assert parse_parts("realistic, faults ,obstacles") == "obstacles,faults,realistic"
    assert parse_parts("obstacles,wide") == "obstacles"
    kind: Any = search_kind("ambiegen", "faults,realistic")
    assert (kind.parts, kind.space, kind.name) == (
        ("faults",),
        REALISTIC,
        "ambiegen+faults+realistic",
    )
    assert search_kind("ambiegen", "obstacles,faults").space is WIDE
    with pytest.raises(EnpsInputError, match="no scenario part to search in 'realistic'"):
        parse_parts("realistic")
    with pytest.raises(EnpsInputError, match="repeated"):
        parse_parts("obstacles,realistic,wide")


def test_wide_and_realistic_genomes_draw_the_same_road_and_only_realistic_faults() -> None:
    wide = ScenarioKind(AMBIEGEN, ("obstacles", "faults"), WIDE)
    for seed in range(20):
        a, b = wide.random(random.Random(seed)), KIND.random(random.Random(seed))
        assert a[0] == b[0]
        assert len(b[2]) == len(FAULT_NAMES)
        assert b[2][FAULT_NAMES.index("stuck_sensor")][0] == 0.0


def test_scenario_lack_is_the_closer_of_the_obstacle_and_the_clock() -> None:
    box = shapely.box(1.0, -0.01, 1.02, 0.01)
    free, body = 0.058, 0.037
    xy = [(0.0, 0.0), (1.0 - body - 0.029, 0.0)]  # closest: a gap of half the free clearance
    assert scenario_lack(xy, [box], body, free, 0.3) == pytest.approx(0.5)
    assert scenario_lack(xy, [box], body, free, 0.7) == pytest.approx(0.7)
    assert scenario_lack([(1.0 - body, 0.0)], [box], body, free, 0.0) == 1.0  # touching
    assert scenario_lack([(1.0 - body - free, 0.0)], [box], body, free, 0.0) == 0.0
    assert scenario_lack([(0.0, 0.0)], [], body, free, 1.5) == 1.0


def test_a_scenario_pass_averages_its_lack_in_and_a_road_pass_scores_as_before() -> None:
    road = badness("PASS", 1.0, 0.0, 0.029, 0.058, 0.6)
    assert road == pytest.approx((0.5 + 0.6) / 2)
    assert badness("PASS", 1.0, 0.0, 0.029, 0.058, 0.6, None) == road
    assert badness("PASS", 1.0, 0.0, 0.029, 0.058, 0.6, 0.95) == pytest.approx((road + 0.95) / 2)
    assert badness("PASS", 1.0, 0.0, 0.0, 0.058, 1.0, 1.0) < 1.0  # a pass stays below a failure
    assert badness("FAIL", 0.5, 0.0, 0.0, 0.058, None, 0.2) == pytest.approx(1.1)


def test_a_realistic_scenario_decodes_on_its_road_as_the_wide_one_does() -> None:
    genes = KIND.random(random.Random(5))
    genes[0] = STRAIGHT
    assert KIND.repair(genes, EPUCK).road == AMBIEGEN.decode(STRAIGHT, EPUCK)
