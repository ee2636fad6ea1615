"""Road features."""

from __future__ import annotations

import numpy as np
import pytest

from pytest_enps.roads import EPUCK, FEATURE_NAMES, SBST, AmbieGenGenome, Road, road_features

from .conftest import arc


def test_straight_road_features() -> None:
    features = road_features(Road.from_points([(50.0, 50.0), (150.0, 50.0)], SBST))
    assert set(features) == set(FEATURE_NAMES)
    assert features["length"] == pytest.approx(100.0)
    assert features["turns"] == 0
    assert features["total_turning_deg"] == pytest.approx(0.0, abs=1e-6)
    assert features["MAX_CURV"] == 0.0
    assert features["DIR_COV"] == pytest.approx(1 / 36)
    assert features["max_curvature"] == pytest.approx(0.0, abs=1e-9)


def test_quarter_circle_features() -> None:
    features = road_features(Road.from_points(arc(30.0, 90.0), SBST))
    assert features["turns"] == 1
    assert features["total_turning_deg"] == pytest.approx(90.0, abs=3.0)
    assert features["MAX_CURV"] == pytest.approx(1 / 30.0, rel=0.05)
    assert features["mean_curvature"] == pytest.approx(1 / 30.0, rel=0.05)


def test_full_circle_covers_almost_every_direction() -> None:
    features = road_features(Road.from_points(arc(30.0, 358.0), SBST))
    assert features["DIR_COV"] >= 35 / 36


def test_two_opposite_turns_count_as_two() -> None:
    genome = AmbieGenGenome.from_lists([[0, 30, 0], [2, 0, 60], [0, 30, 0], [1, 0, 60], [0, 30, 0]])
    features = road_features(genome.decode(EPUCK))
    assert features["turns"] == 2


def test_features_are_a_fresh_dict() -> None:
    road = Road.from_points([(50.0, 50.0), (150.0, 50.0)], SBST)
    road_features(road)["length"] = -1.0
    assert road_features(road)["length"] == pytest.approx(100.0)
    assert np.isfinite(list(road_features(road).values())).all()


def test_a_one_point_road_points_nowhere() -> None:
    features = road_features(Road.from_points([(50.0, 50.0)], SBST))
    assert features["DIR_COV"] == 0.0
    assert features["length"] == 0.0
