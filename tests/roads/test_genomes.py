"""AmbieGen state genomes and Frenetic-style κ genomes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pytest_enps.errors import EnpsRoadError
from pytest_enps.roads import EPUCK, SBST, AmbieGenGenome, KappaGenome, Move, validate


def test_ambiegen_starts_at_the_map_centre_heading_down() -> None:
    points, _ = AmbieGenGenome.from_lists([[0, 30, 0]]).executed_points()
    np.testing.assert_allclose(points, [[100, 100], [100, 70]])


def test_ambiegen_turns_move_the_midpoint_on_a_circle_of_radius_plus_half_width() -> None:
    points, _ = AmbieGenGenome.from_lists([[1, 0, 90]]).executed_points()
    # heading -y, right turn: the centre of rotation is 20 units to the west
    np.testing.assert_allclose(points[1], [80, 80], atol=1e-9)
    points, _ = AmbieGenGenome.from_lists([[2, 0, 90]]).executed_points()
    # a first left turn heads +y (upstream quirk): centre to the west again
    np.testing.assert_allclose(points[1], [80, 120], atol=1e-9)


def test_ambiegen_drops_the_last_executed_moves_point() -> None:
    genome = AmbieGenGenome.from_lists([[0, 30, 0], [2, 0, 40], [0, 20, 0]])
    executed, _ = genome.executed_points()
    points, truncated = genome.unit_points()
    assert len(executed) == 4
    assert len(points) == 3  # upstream's road_points_list[:-1]
    np.testing.assert_array_equal(points, executed[:-1])
    assert truncated == genome
    assert len(genome.decode(SBST).points) == 3


def test_ambiegen_runs_the_move_that_leaves_the_map_and_keeps_it() -> None:
    genome = AmbieGenGenome.from_lists([[0, 30, 0]] * 10)
    executed, truncated = genome.executed_points()
    # 100 -> 70 -> 40 -> 10 (in range before it, so it runs) -> -20 (out of range: stop)
    assert len(truncated.states) == 4
    np.testing.assert_allclose(executed[:, 1], [100, 70, 40, 10, -20])
    points, _ = genome.unit_points()
    np.testing.assert_allclose(points[:, 1], [100, 70, 40, 10])
    assert genome.decode(SBST).genome == truncated


def test_ambiegen_range_is_strict_except_on_the_low_y_bound() -> None:
    # the vector's ends are at x = 95 and 105; after 96 units down they sit at y = 4 exactly:
    # upstream's ``4 <= y`` keeps that in range, so the next move still runs (and leaves)
    genome = AmbieGenGenome.from_lists([[0, 96, 0], [0, 1, 0], [0, 1, 0]])
    assert len(genome.executed_points()[1].states) == 2
    genome = AmbieGenGenome.from_lists([[0, 96.5, 0], [0, 1, 0], [0, 1, 0]])
    assert len(genome.executed_points()[1].states) == 1
    # on x the bound is strict: a first right turn of 90° ends at (80, 80) heading west, with
    # the vector vertical; 76 units west its ends sit at x = 4 exactly, which is out of range
    genome = AmbieGenGenome.from_lists([[1, 0, 90], [0, 76, 0], [0, 1, 0], [0, 1, 0]])
    assert len(genome.executed_points()[1].states) == 2
    genome = AmbieGenGenome.from_lists([[1, 0, 90], [0, 75.9, 0], [0, 1, 0], [0, 1, 0]])
    assert len(genome.executed_points()[1].states) == 3


def test_ambiegen_empty_and_one_move_genomes_have_one_point() -> None:
    for lists in ([], [[0, 30, 0]]):
        road = AmbieGenGenome.from_lists(lists).decode(SBST)
        assert road.points == ((100.0, 100.0),)
        assert validate(road).reason == "Not enough road points."


def test_ambiegen_epuck_road_is_the_scaled_densified_road() -> None:
    genome = AmbieGenGenome.from_lists([[0, 30, 0], [2, 0, 50], [0, 25, 0], [0, 5, 0]])
    sbst, epuck = genome.decode(SBST), genome.decode(EPUCK)
    assert len(sbst.points) == 4
    assert epuck.length / EPUCK.scale == pytest.approx(sbst.length, rel=2e-3)
    assert validate(sbst).valid
    assert validate(epuck).valid


def test_ambiegen_genome_round_trips_lists_and_totals_turning() -> None:
    lists = [[0, 12.0, 0.0], [1, 0.0, 30.0], [2, 0.0, 45.0]]
    genome = AmbieGenGenome.from_lists(lists)
    assert genome.as_lists() == lists
    assert genome.states[1].move is Move.RIGHT
    assert genome.total_turning == 30.0  # the last move is executed but never drawn
    assert genome.drawn == genome.states[:2]


def test_ambiegen_bad_gene_is_a_road_error() -> None:
    with pytest.raises(EnpsRoadError, match="gene 0"):
        AmbieGenGenome.from_lists([[7, 1, 1]])


def test_zero_kappas_give_a_straight_road_north_from_the_bottom_margin() -> None:
    road = KappaGenome.of([0.0] * 5).decode(SBST)
    np.testing.assert_allclose(road.points, [(100.0, 10.0 + 10 * i) for i in range(5)], atol=1e-9)


def test_kappa_heading_follows_the_trapezoid_rule() -> None:
    points, _ = KappaGenome.of([0.02, 0.02, 0.02]).unit_points()
    heading = math.atan2(*(points[2] - points[1])[::-1])
    assert heading == pytest.approx(math.pi / 2 + 0.02 * 10)


def test_kappa_truncates_at_the_margin() -> None:
    genome = KappaGenome.of([0.0] * 30)
    points, truncated = genome.unit_points()
    assert len(points) == 19  # y = 10, 20, ..., 190
    assert len(truncated.kappas) == 19
    assert genome.decode(EPUCK).genome == truncated
