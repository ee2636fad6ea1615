"""The scenario genome (road + obstacle + perturbation genes) and campaigns over it: operators
keep every gene in its range and on its grid, decoding and repair give valid scenarios, the
campaign's files carry the scenario, resume and random search work on it."""

from __future__ import annotations

import json
import random
from pathlib import Path
from typing import Any

import pytest

from pytest_enps.errors import EnpsInputError
from pytest_enps.scenarios import (
    PERTURBATION_RANGES,
    Box,
    Cylinder,
    Perturbations,
    Scenario,
    read_scenario,
    validate_scenario,
)
from pytest_enps.search import AMBIEGEN, SearchConfig, SyntheticEvaluator, search
from pytest_enps.search.objectives import DESCRIPTOR_POINTS, descriptor
from pytest_enps.search.scenario_genome import (
    FAULT_NAMES,
    MAX_OBSTACLES,
    OBSTACLE_GENES,
    ScenarioKind,
    parse_parts,
    search_kind,
)

KIND = ScenarioKind(AMBIEGEN, ("obstacles", "faults"))
FIELDS = tuple(OBSTACLE_GENES)
#: The synthetic robot on roads it never fails: only obstacles and wheel faults stop it.
OBSTACLES_ONLY = SyntheticEvaluator(threshold_deg=720.0)
#: A straight of AmbieGen states that decodes to a valid road (about 1.1 m).
STRAIGHT = [[0, 25.0, 0.0], [0, 25.0, 0.0], [0, 25.0, 0.0]]


def _in_range(genes: Any) -> None:
    road, obstacles, faults = genes
    assert isinstance(road, list)
    assert road
    assert len(obstacles) <= MAX_OBSTACLES
    for gene in obstacles:
        assert gene[0] in (0.0, 1.0)
        for name, value in zip(FIELDS, gene[1:], strict=True):
            low, high, step = OBSTACLE_GENES[name]
            assert low <= value <= high, (name, value)
            assert abs(value / step - round(value / step)) < 1e-6, (name, value)
        if gene[0] == 1.0:  # a cylinder: one size, no angle
            assert gene[4] == gene[3]
            assert gene[5] == 0.0
    assert len(faults) == len(FAULT_NAMES)
    for name, gene in zip(FAULT_NAMES, faults, strict=True):
        assert gene[0] in (0.0, 1.0)
        if gene[0] == 1.0 and name != "stuck_sensor":
            low, high = PERTURBATION_RANGES[name]
            assert low <= gene[1] <= high, (name, gene)
        if gene[0] == 1.0 and name == "stuck_sensor":
            assert gene[1] in range(8)
            assert 0.0 <= gene[2] <= 4095.0


def test_random_crossover_and_mutation_keep_every_gene_in_range_and_on_its_grid() -> None:
    rng = random.Random(7)
    population = [KIND.random(rng) for _ in range(30)]
    for _ in range(20):  # generations of variation, no decoding (cheap)
        children = []
        for a, b in zip(population[::2], population[1::2], strict=True):
            x, y = KIND.crossover(a, b, rng)
            children += [KIND.mutate(x, rng), KIND.mutate(y, rng)]
        population = children
    for genes in population:
        _in_range(genes)
    counts = {len(g[1]) for g in population}
    assert counts <= set(range(MAX_OBSTACLES + 1))
    assert len(counts) > 1
    assert any(f[0] for g in population for f in g[2])  # some faults are on...
    assert any(not f[0] for g in population for f in g[2])  # ...and some off


def test_nudging_a_gene_at_its_boundary_stays_at_the_boundary() -> None:
    top = [[0.0, *(OBSTACLE_GENES[n][1] for n in FIELDS)]] * MAX_OBSTACLES
    bottom = [[0.0, *(OBSTACLE_GENES[n][0] for n in FIELDS)]] * MAX_OBSTACLES
    # every fault on, at the top (or the bottom) of its documented range
    highest = [[1.0, 7.0, 4095.0] if name == "stuck_sensor" else
               [1.0, PERTURBATION_RANGES[name][1]] for name in FAULT_NAMES]  # fmt: skip
    lowest = [[1.0, 0.0, 0.0] if name == "stuck_sensor" else
              [1.0, PERTURBATION_RANGES[name][0]] for name in FAULT_NAMES]  # fmt: skip
    for edge, faults in ((top, highest), (bottom, lowest)):
        genes = [STRAIGHT, [list(g) for g in edge], [list(f) for f in faults]]
        for seed in range(40):
            _in_range(KIND.mutate(genes, random.Random(seed)))
        # the boundary genes decode: every value is one the scenario layer accepts
        assert len(KIND.decode(genes).obstacles) == MAX_OBSTACLES
    assert KIND.decode([STRAIGHT, [], highest]).perturbations.left_gain == 2.0
    assert KIND.decode([STRAIGHT, [], lowest]).perturbations.sensor_bias == -4095.0


def test_decoding_and_genes_of_round_trip() -> None:
    rng = random.Random(3)
    for _ in range(5):
        genes = KIND.random(rng)
        scenario = KIND.decode(genes)
        assert KIND.decode(KIND.genes_of(scenario)) == scenario
    genes = [STRAIGHT, [[1.0, 0.5, -0.02, 0.03, 0.03, 0.0, 0.5]], [[0.0, 1.0]] * 11]
    genes[2] = [list(f) for f in genes[2]]
    genes[2][FAULT_NAMES.index("stuck_sensor")] = [1.0, 2.0, 410.0]
    scenario = KIND.decode(genes)
    assert scenario.obstacles == (Cylinder(0.5, -0.02, 0.015, 0.5),)
    assert scenario.perturbations == Perturbations(stuck_sensor="ps2", stuck_value=410.0)


def test_repair_drops_the_obstacle_that_blocks_the_road_and_keeps_the_others() -> None:
    passable = [0.0, 0.3, 0.08, 0.01, 0.01, 0.0, 1.0]  # a 1 cm box at the left border
    blocking = [0.0, 0.6, 0.0, 0.06, 0.06, 0.0, 1.0]  # 6 cm in the middle: no 8.4 cm corridor
    faults = [[0.0, 1.0] for _ in FAULT_NAMES]
    # 5 cm left of the spine on a 12 cm road, the robot starts across the border
    faults[FAULT_NAMES.index("road_width")] = [1.0, 0.12]
    faults[FAULT_NAMES.index("start_offset")] = [1.0, 0.05]
    genes = [STRAIGHT, [passable, blocking], faults]
    assert validate_scenario(KIND.decode(genes)).reason == "The robot starts off the road"
    repaired = KIND.repair(genes)
    assert validate_scenario(repaired).valid
    assert repaired.obstacles == (Box(0.3, 0.08, 0.01, 0.01),)
    # the road width is switched off first, which is enough: the start offset stays
    assert repaired.perturbations == Perturbations(start_offset=0.05)
    assert KIND.repair(genes) == repaired  # deterministic
    # the repaired genes are what the campaign keeps, and they decode to the repaired scenario
    assert KIND.decode(KIND.genes_of(repaired)) == repaired


def test_duplicates_need_the_same_obstacles_and_faults_and_a_near_duplicate_road() -> None:
    faults = [[0.0, 1.0] for _ in FAULT_NAMES]
    box = [0.0, 0.5, 0.05, 0.02, 0.02, 0.0, 1.0]
    genes = [STRAIGHT, [box], faults]
    index = KIND.duplicate_index([genes], 0.2)
    nudged = [STRAIGHT, [[0.0, 0.501, 0.05, 0.02, 0.02, 0.0, 1.0]], faults]
    assert index.duplicates(nudged)  # a millimetre along: the same scenario
    moved = [STRAIGHT, [[0.0, 0.9, 0.05, 0.02, 0.02, 0.0, 1.0]], faults]
    assert not index.duplicates(moved)
    assert not index.duplicates([STRAIGHT, [], faults])
    other_road = [[[1, 0.0, 60.0], [2, 0.0, 60.0], [1, 0.0, 60.0]], [box], faults]
    assert not index.duplicates(other_road)
    exact = KIND.duplicate_index([genes], 0.0)
    assert exact.duplicates(genes)
    assert not exact.duplicates(nudged)


def test_the_descriptor_weighs_each_searched_part_as_much_as_the_road() -> None:
    road = AMBIEGEN.decode(STRAIGHT)
    plain = KIND.descriptor(Scenario(road))
    assert len(plain) == 3 * DESCRIPTOR_POINTS
    assert plain[:DESCRIPTOR_POINTS] == descriptor(road)
    boxed = KIND.descriptor(Scenario(road, (Box(0.5, 0.0),)))
    assert boxed[:DESCRIPTOR_POINTS] == plain[:DESCRIPTOR_POINTS]
    assert boxed[DESCRIPTOR_POINTS : 2 * DESCRIPTOR_POINTS] != plain[DESCRIPTOR_POINTS:96]
    assert boxed[2 * DESCRIPTOR_POINTS :] == plain[2 * DESCRIPTOR_POINTS :]
    weak = KIND.descriptor(Scenario(road, perturbations=Perturbations(left_gain=0.0)))
    assert weak[2 * DESCRIPTOR_POINTS :] != plain[2 * DESCRIPTOR_POINTS :]
    assert all(0.0 <= v <= 1.0 for v in boxed[DESCRIPTOR_POINTS:] + weak[DESCRIPTOR_POINTS:])
    only = ScenarioKind(AMBIEGEN, ("faults",))
    assert len(only.descriptor(Scenario(road))) == 2 * DESCRIPTOR_POINTS


def test_parts_are_canonical_and_bad_ones_are_one_line() -> None:
    assert parse_parts("faults,obstacles") == "obstacles,faults"
    assert parse_parts(" obstacles ") == "obstacles"
    assert parse_parts("") == ""
    assert search_kind("ambiegen", "") is AMBIEGEN
    with pytest.raises(EnpsInputError, match="unknown scenario part 'wheels'"):
        parse_parts("obstacles,wheels")
    with pytest.raises(EnpsInputError, match="repeated"):
        SearchConfig(scenario="faults,faults")
    assert SearchConfig(scenario="faults,obstacles").scenario == "obstacles,faults"


def test_a_roads_only_campaign_writes_no_scenario_setting(tmp_path: Path) -> None:
    config = SearchConfig(population=4, generations=1, seed=1)
    assert "scenario" not in config.resumable_fields()
    assert "scenario" not in config.as_dict()
    scenario = SearchConfig(population=4, generations=1, seed=1, scenario="obstacles")
    assert scenario.resumable_fields()["scenario"] == "obstacles"


@pytest.fixture(scope="module")
def campaign(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A synthetic scenario campaign with one minimised counterexample (its roads never fail:
    its failures are collisions and wheel faults, which stay in the counterexample)."""
    out = tmp_path_factory.mktemp("scenario") / "campaign"
    config = SearchConfig(population=8, generations=3, seed=5, scenario="obstacles,faults",
                          minimise=1)  # fmt: skip
    search(config, OBSTACLES_ONLY, out)
    return out


def test_the_campaign_files_carry_each_scenario(campaign: Path) -> None:
    summary = json.loads((campaign / "summary.json").read_text())
    assert summary["config"]["scenario"] == "obstacles,faults"
    tests = [json.loads(p.read_text()) for p in sorted(campaign.glob("test.*.json"))]
    assert len(tests) == summary["evaluations"] == 24
    collisions = [t for t in tests if t["description"].startswith("collision")]
    assert collisions
    assert summary["failures"] >= len(collisions)
    for path in sorted(campaign.glob("test.*.json")):
        test = json.loads(path.read_text())
        assert test["genome"]["type"] == "ambiegen"
        assert test["scenario_genes"]["parts"] == ["obstacles", "faults"]
        scenario = read_scenario(path)  # what `enps drive --road` and `enps shrink` read
        kept = KIND.decode([test["genome"]["genes"], test["scenario_genes"]["obstacles"],
                            test["scenario_genes"]["faults"]])  # fmt: skip
        assert scenario.obstacles == kept.obstacles
        assert scenario.perturbations == kept.perturbations
        if test["description"].startswith("collision"):
            assert scenario.obstacles


def test_a_scenario_counterexample_is_minimised_as_a_scenario(campaign: Path) -> None:
    summary = json.loads((campaign / "summary.json").read_text())
    (entry,) = summary["counterexamples"]
    minimal = read_scenario(campaign / "counterexamples" / f"min.{entry['test_id']:04d}.json")
    original = read_scenario(campaign / f"test.{entry['test_id']:04d}.json")
    (run,) = OBSTACLES_ONLY.run([minimal], [0])
    assert run.outcome == "FAIL"
    assert entry["failure"].startswith("FAIL")
    assert len(minimal.obstacles) <= len(original.obstacles)
    assert len(minimal.perturbations.changed()) <= len(original.perturbations.changed())
    assert not minimal.is_plain  # the road alone never fails
    if entry["failure"] == "FAIL: collision with an obstacle":  # one obstacle stays, no fault
        assert len(minimal.obstacles) == 1
        assert not minimal.perturbations.changed()


def test_resume_with_the_scenario_genome_ends_like_an_uninterrupted_run(tmp_path: Path) -> None:
    synthetic = SyntheticEvaluator(threshold_deg=70.0)
    whole = SearchConfig(population=4, generations=3, seed=9, scenario="obstacles,faults")
    cut = SearchConfig(population=4, generations=2, seed=9, scenario="obstacles,faults")
    search(whole, synthetic, tmp_path / "whole")
    search(cut, synthetic, tmp_path / "cut")
    resumed = search(whole, synthetic, tmp_path / "cut", resume=True)

    def tests(out: Path) -> list[Any]:
        return [json.loads(p.read_text()) for p in sorted(out.glob("test.*.json"))]

    assert tests(tmp_path / "cut") == tests(tmp_path / "whole")
    assert (
        resumed.summary["distinct_failure_tests"]
        == json.loads((tmp_path / "whole" / "summary.json").read_text())["distinct_failure_tests"]
    )
    roads_only = SearchConfig(population=4, generations=4, seed=9)
    with pytest.raises(EnpsInputError, match="scenario 'obstacles,faults', not None"):
        search(roads_only, synthetic, tmp_path / "cut", resume=True)


def test_random_search_and_nsga2_over_obstacles_only(tmp_path: Path) -> None:
    synthetic = OBSTACLES_ONLY
    results = {}
    for algorithm in ("random", "nsga2"):
        config = SearchConfig(algorithm=algorithm, population=8, generations=3, seed=2,
                              scenario="obstacles")  # fmt: skip
        results[algorithm] = search(config, synthetic, tmp_path / algorithm).summary
        tests = [json.loads(p.read_text()) for p in (tmp_path / algorithm).glob("test.*.json")]
        assert all(not t["enps_scenario"]["perturbations"] for t in tests)  # faults not searched
        assert all(t["scenario_genes"]["faults"] == [] for t in tests)
        assert results[algorithm]["failures"] == sum(
            t["description"].startswith("collision") for t in tests
        )
    # generation 0 is the same random draw for both; NSGA-II then breeds from the collisions
    assert results["nsga2"]["failures"] > results["random"]["failures"] > 0


def test_the_search_report_carries_the_scenarios(campaign: Path, tmp_path: Path) -> None:
    from pytest_enps.report.search import write_search_report

    page = write_search_report(tmp_path / "report", [campaign]).read_text()
    assert "<th>scenario</th>" in page or ">scenario<" in page
    assert "obstacle" in page
    cases = list((tmp_path / "report").rglob("*.html"))
    assert any("the scenario adds" in p.read_text() for p in cases if p.name != "index.html")
