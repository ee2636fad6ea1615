from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pytest_enps.robot import ir
from pytest_enps.robot.epuck import EPUCK, IR_LOOKUP_TABLE, IR_SENSORS, sensor_index


def test_lookup_table_rows_are_reproduced_exactly() -> None:
    for d, value, _ in IR_LOOKUP_TABLE:
        assert float(ir.ir_value(d)) == pytest.approx(value, abs=1e-9)


def test_lookup_interpolates_linearly_and_saturates_past_range() -> None:
    # halfway between 0.02 (383.84) and 0.03 (234.93)
    assert float(ir.ir_value(0.025)) == pytest.approx((383.84 + 234.93) / 2)
    assert float(ir.ir_value(0.5)) == ir.NO_DETECTION == 67.19
    assert float(ir.ir_value(math.inf)) == ir.NO_DETECTION


def test_noise_is_relative_with_the_third_column_as_sigma() -> None:
    d = np.array([0.05])
    assert float(ir.noisy_reading(d, np.array([1.0]))[0]) == pytest.approx(120.0 * (1 + 0.04225))
    assert float(ir.noisy_reading(d, None)[0]) == pytest.approx(120.0)


def test_reflection_factor_formula() -> None:
    assert ir.reflection_factor() == 1.0
    assert ir.reflection_factor(red=0.0) == pytest.approx(0.2)
    assert ir.reflection_factor(red=1.0, roughness=1.0, occlusion=0.0) == pytest.approx(0.6)


@pytest.mark.parametrize(
    ("reading", "expected"),
    [
        (67.19, 0.0),
        (104.09, 0.0),
        (104.1, 0.05),
        (120.0, 0.05),
        (150.0, 0.04),
        (234.93, 0.03),
        (300.0, 0.02),
        (600.0, 0.015),
        (1465.73, 0.01),
        (2000.0, 0.005),
        (2133.34, 0.0),
        (4095.0, 0.0),
    ],
)
def test_authors_quantiser_bins(reading: float, expected: float) -> None:
    assert float(ir.quantise_distance(reading)) == expected


def test_proximity_grows_as_obstacles_near() -> None:
    assert float(ir.proximity(150.0)) == pytest.approx(0.02)
    assert float(ir.proximity(2000.0)) == pytest.approx(0.055)
    assert float(ir.proximity(67.19)) == 0.0


def test_sensor_table_geometry() -> None:
    assert [s.name for s in IR_SENSORS] == [f"ps{i}" for i in range(8)]
    assert sensor_index("ps5") == 5
    assert math.degrees(IR_SENSORS[7].heading) == pytest.approx(17.14)
    with pytest.raises(KeyError, match="ps8"):
        sensor_index("ps8")
    assert EPUCK.axle_length == 0.052
    assert EPUCK.body_diameter == pytest.approx(0.074)


@given(
    st.one_of(st.floats(-0.01, 0.5), st.just(math.inf)),
    st.one_of(st.none(), st.floats(-5, 5)),
    st.floats(0, 5000),
)
def test_plain_python_twins_give_the_same_floats(d: float, n: float | None, r: float) -> None:
    noise = None if n is None else np.array([n])
    assert ir.reading_one(d, n) == float(ir.noisy_reading(np.array([d]), noise)[0])
    assert ir.quantise_one(r) == float(ir.quantise_distance(r))
    assert ir.proximity_one(r) == float(ir.proximity(r))
