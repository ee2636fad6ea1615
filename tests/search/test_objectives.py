from __future__ import annotations

import random

import numpy as np
import pytest
from deap.benchmarks.tools import hypervolume as deap_hypervolume

from pytest_enps.roads import AmbieGenGenome
from pytest_enps.search import Archive, RoadFitness, badness, descriptor, hypervolume_2d, objectives
from pytest_enps.search.campaign import Individual
from pytest_enps.search.objectives import (
    DESCRIPTOR_POINTS,
    descriptor_distance,
    failure_kind,
    lack_of_clearance,
    nondominated,
)


def test_badness_orders_runs_pass_below_fail_and_by_clearance() -> None:
    safe = badness("PASS", 1.0, 0.0, 0.05, 0.06)
    close = badness("PASS", 1.0, 0.0, 0.001, 0.06)
    early = badness("FAIL", 0.1, 0.2, -0.01, 0.06)
    late = badness("FAIL", 0.9, 0.2, -0.01, 0.06)
    deep = badness("FAIL", 0.9, 0.6, -0.01, 0.06)
    assert 0 <= safe < close < 1 <= late < deep <= 2
    assert late < early <= 2
    assert badness("INVALID", 0, 0, 0, 0) < 0


def test_failure_kind_drops_the_position() -> None:
    assert failure_kind("drove off the road at 24 %") == "drove off the road"
    assert failure_kind("stuck at 3 %: no progress for 60 s") == "stuck"
    nan, inf = "non-finite speed left = nan at step 12", "non-finite speed left = inf at step 3"
    assert failure_kind(nan) == failure_kind(inf) == "non-finite speed left"


def test_hypervolume_matches_deap() -> None:
    rng = random.Random(4)
    for _ in range(20):
        points = [(rng.uniform(0, 2), rng.uniform(0, 1)) for _ in range(rng.randint(1, 15))]
        individuals = []
        for point in points:
            individual = Individual([])
            individual.fitness.values = point
            individuals.append(individual)
        expected = deap_hypervolume(individuals, ref=[0.0, 0.0])
        assert hypervolume_2d(points) == pytest.approx(expected, rel=1e-12)


def test_hypervolume_ignores_points_outside_the_reference() -> None:
    assert hypervolume_2d([(-1.0, 0.0), (1.0, 0.5)]) == pytest.approx(0.5)
    assert hypervolume_2d([]) == 0.0


def test_nondominated_keeps_the_front_in_input_order() -> None:
    points = [(1.0, 0.1), (0.5, 0.5), (0.4, 0.4), (1.0, 0.1), (0.1, 0.9)]
    assert nondominated(points) == [0, 1, 4]


def test_fitness_maximises_both_objectives() -> None:
    assert RoadFitness.weights == (1.0, 1.0)


def _road(states: list[list[float]]):  # type: ignore[no-untyped-def]
    return AmbieGenGenome.from_lists(states).decode()


def test_descriptor_is_relative_and_fixed_length() -> None:
    right = _road([[0, 10, 0], [1, 0, 60], [0, 10, 0]])
    left = _road([[0, 10, 0], [2, 0, 60], [0, 10, 0]])
    straight = _road([[0, 30, 0]])
    assert len(descriptor(right)) == DESCRIPTOR_POINTS
    assert descriptor_distance(descriptor(straight), descriptor(straight)) == 0
    assert max(abs(v) for v in descriptor(straight)) < 1e-6
    # mirror images are equally far from the straight road, on opposite sides
    d_right = descriptor_distance(descriptor(right), descriptor(straight))
    d_left = descriptor_distance(descriptor(left), descriptor(straight))
    assert d_right == pytest.approx(d_left, rel=1e-3)
    assert descriptor(right)[-1] == pytest.approx(-descriptor(left)[-1], rel=1e-3)


def test_novelty_against_archive_and_batch() -> None:
    archive = Archive()
    a, b, c = (0.0,) * 4, (1.0,) * 4, (0.1,) * 4
    assert archive.novelty([a]) == [1.0]  # nothing to compare with
    novelty = archive.novelty([a, b, c])
    assert novelty[1] > novelty[0]
    assert novelty[1] > novelty[2]
    archive.extend([a, b])
    assert archive.novelty([c]) == [pytest.approx((0.1 + 0.9) / 2)]


def test_badness_weights_depth_over_progress_and_averages_the_lack_of_clearance() -> None:
    shallow_early = badness("FAIL", 0.05, 0.1, -0.001, 0.058)
    deep_late = badness("FAIL", 0.9, 0.5, -0.001, 0.058)
    assert 1 < shallow_early < deep_late < 2
    assert badness("FAIL", 0.0, 1.0, -0.001, 0.058) == pytest.approx(2.0)
    assert badness("FAIL", 1.0, 0.0, -0.001, 0.058) == pytest.approx(1.0)
    # same worst moment, more of the run near a border: worse, and still a pass
    hugging = badness("PASS", 1.0, 0.0, 0.006, 0.058, mean_lack=0.75)
    centred = badness("PASS", 1.0, 0.0, 0.006, 0.058, mean_lack=0.45)
    assert centred < hugging < 1
    assert badness("PASS", 1.0, 0.0, -0.001, 0.058, mean_lack=1.0) < 1


def test_lack_of_clearance_is_a_time_average_from_the_spine_offset() -> None:
    half, radius = 0.095, 0.037
    assert lack_of_clearance([0.0, 0.0], half, radius) == 0.0
    assert lack_of_clearance([0.058, -0.058], half, radius) == pytest.approx(1.0)
    assert lack_of_clearance([0.0, 0.029], half, radius) == pytest.approx(0.25)
    assert lack_of_clearance([0.2], half, radius) == pytest.approx(1.0)  # off the road: capped
    assert lack_of_clearance([], half, radius) == 0.0


def test_novelty_of_members_leaves_out_one_copy_of_itself() -> None:
    a, b, c = (0.0,) * 4, (1.0,) * 4, (0.1,) * 4
    archive = Archive([a, b, c], neighbours=1)
    assert archive.novelty_of_members([a, b]) == [pytest.approx(0.1), pytest.approx(0.9)]
    twice = Archive([a, a, b], neighbours=1)
    assert twice.novelty_of_members([a]) == [0.0]  # a duplicate is not novel
    assert Archive([a]).novelty_of_members([a]) == [1.0]


def test_novelty_is_computed_in_blocks_with_the_same_values(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    rng = np.random.default_rng(3)
    archive = Archive([tuple(row) for row in rng.uniform(-2, 2, size=(60, 48))])
    batch = [tuple(row) for row in rng.uniform(-2, 2, size=(25, 48))]
    whole = archive.novelty_and_nearest(batch)
    monkeypatch.setattr(objectives, "_CHUNK_ELEMENTS", 48 * 85 * 3)  # 3 rows a block
    assert archive.novelty_and_nearest(batch) == whole
    monkeypatch.setattr(objectives, "_CHUNK_ELEMENTS", 1)  # one row a block
    assert archive.novelty_and_nearest(batch) == whole
