"""Any finite point list is a road: validity and features never crash."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pytest_enps.roads import EPUCK, SBST, Preset, Road, road_features, validate

coordinates = st.integers(-20, 220).map(float) | st.floats(-50, 250, allow_nan=False)
point_lists = st.lists(st.tuples(coordinates, coordinates), min_size=1, max_size=25)


@pytest.mark.parametrize("preset", [EPUCK, SBST], ids=lambda preset: preset.name)
def test_any_points_get_a_verdict_and_finite_features(preset: Preset) -> None:
    @settings(max_examples=150, deadline=None, database=None)
    @given(point_lists)
    def check(points: list[tuple[float, float]]) -> None:
        road = Road.from_points(np.array(points) * preset.scale, preset)
        verdict = validate(road)
        assert verdict.valid == (verdict.reason is None)
        assert all(math.isfinite(value) for value in road_features(road).values())
        progress, offset = road.locate(road.control_points)
        assert np.isfinite(progress).all()
        assert np.isfinite(offset).all()

    check()
