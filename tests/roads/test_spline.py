"""The Webots B-spline and the competition's splprep spine."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import splev, splprep

from pytest_enps.roads.spline import (
    drop_unparametrisable,
    resample,
    splprep_spine,
    webots_bspline,
)


@pytest.mark.parametrize("count", [2, 3, 7, 50])
def test_bspline_has_one_plus_four_per_segment_points_and_exact_ends(count: int) -> None:
    rng = np.random.default_rng(count)
    points = np.cumsum(rng.uniform(0.5, 1.5, size=(count, 2)), axis=0)
    spine = webots_bspline(points, 4)
    assert len(spine) == 1 + (count - 1) * 4
    np.testing.assert_array_equal(spine[0], points[0])
    np.testing.assert_allclose(spine[-1], points[-1], atol=1e-12)


def test_bspline_matches_the_documented_formula_inside() -> None:
    points = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [3.0, 2.0]])
    spine = webots_bspline(points, 4)
    # segment P1 -> P2 at t = 1/2 uses P0..P3 with the uniform cubic B-spline weights
    t = 0.5
    weights = np.array(
        [(1 - t) ** 3, 3 * t**3 - 6 * t**2 + 4, -3 * t**3 + 3 * t**2 + 3 * t + 1, t**3]
    )
    expected = weights @ points / 6
    np.testing.assert_allclose(spine[1 + 4 + 1], expected)


def test_bspline_is_approximating_not_interpolating() -> None:
    points = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
    spine = webots_bspline(points, 4)
    assert not np.any(np.all(np.isclose(spine, points[1]), axis=1))


def test_collinear_points_stay_on_their_line() -> None:
    points = np.array([[0.0, 0.0], [1.0, 0.0], [2.5, 0.0], [4.0, 0.0]])
    spine = webots_bspline(points, 4)
    assert np.all(spine[:, 1] == 0)
    assert np.all(np.diff(spine[:, 0]) > 0)


def test_splprep_spine_is_about_one_point_per_unit() -> None:
    spine = splprep_spine(np.array([[0.0, 0.0], [50.0, 0.0], [100.0, 0.0]]), 1.0)
    assert len(spine) == 101
    np.testing.assert_allclose(spine[-1], [100.0, 0.0], atol=1e-9)


def test_splprep_spine_ignores_repeated_points() -> None:
    spine = splprep_spine(np.array([[0.0, 0.0], [0.0, 0.0], [30.0, 0.0]]), 1.0)
    # upstream's arange grid sometimes overshoots by one point past the end
    assert len(spine) in (31, 32)
    np.testing.assert_allclose(spine[:31, 0], np.arange(31.0), atol=1e-9)


def test_only_points_fitpack_rejects_are_dropped() -> None:
    road = np.array([[0.0, 0.0], [10.0, 5.0], [20.0, 0.0], [30.0, 5.0]])
    repeated = np.insert(road, 2, road[1], axis=0)
    with pytest.raises(ValueError, match="Invalid inputs"):  # upstream crashes here
        splprep([repeated[:, 0], repeated[:, 1]], s=0, k=3)
    np.testing.assert_array_equal(drop_unparametrisable(repeated), road)
    np.testing.assert_array_equal(splprep_spine(repeated), splprep_spine(road))
    # a repeat at the end drops the one before, so the end point stays exact
    np.testing.assert_array_equal(drop_unparametrisable(np.vstack([road, road[-1:]])), road)
    # a near repeat FITPACK accepts is kept, and the spline is FITPACK's own through it
    near = np.insert(road, 2, road[1] + [1e-9, 0.0], axis=0)
    assert len(drop_unparametrisable(near)) == 5
    tck, _ = splprep([near[:, 0], near[:, 1]], s=0, k=3)
    step = 1 / 33  # the polyline is 33.5 units long: 33 nodes
    np.testing.assert_array_equal(
        splprep_spine(near), np.column_stack(splev(np.arange(0.0, 1.0 + step, step), tck))
    )
    assert len(drop_unparametrisable(np.array([[1.0, 2.0]] * 3))) == 1


def test_resample() -> None:
    points = np.array([[0.0, 0.0], [0.0, 0.0], [10.0, 0.0]])
    sampled = resample(points, 1.0)
    assert len(sampled) == 11
    np.testing.assert_allclose(np.diff(sampled[:, 0]), 1.0)
