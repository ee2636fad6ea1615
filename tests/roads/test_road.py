"""The Road value and its geometry."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import shapely

from pytest_enps.errors import EnpsRoadError
from pytest_enps.roads import EPUCK, SBST, AmbieGenGenome, Road
from pytest_enps.roads.locate import locate_on_polyline

from .conftest import arc

STRAIGHT = [(1.0, 1.0), (1.5, 1.0), (2.0, 1.0)]


def test_from_points_uses_the_preset_width() -> None:
    road = Road.from_points(STRAIGHT)
    assert road.preset is EPUCK
    assert road.width == pytest.approx(0.19)
    assert Road.from_points(STRAIGHT, width=0.3).width == 0.3


@pytest.mark.parametrize(
    ("points", "message"),
    [
        ([], "at least one point"),
        ([(0.0, 0.0, 1.0)], "pairs"),
        ([(0.0, math.nan), (1.0, 1.0)], "not finite"),
        ([(0.0, 0.0), (math.inf, 1.0)], "not finite"),
        ([("a", 1.0)], "number pairs"),
    ],
)
def test_bad_points_are_road_errors(points: list[tuple[float, ...]], message: str) -> None:
    with pytest.raises(EnpsRoadError, match=message):
        Road.from_points(points)


def test_bad_width_is_a_road_error() -> None:
    with pytest.raises(EnpsRoadError, match="width"):
        Road.from_points(STRAIGHT, width=-1)


def test_road_is_immutable_and_hashable_by_value() -> None:
    road = Road.from_points(STRAIGHT)
    with pytest.raises(dataclasses.FrozenInstanceError):
        road.width = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        road.spine_points[0, 0] = 5.0
    twin = Road.from_points(STRAIGHT, genome="something else", source="elsewhere")
    assert road == twin
    assert hash(road) == hash(twin)
    assert road != Road.from_points(STRAIGHT, width=0.2)


def test_geometry_is_cached() -> None:
    road = Road.from_points(STRAIGHT)
    assert road.polygon is road.polygon
    assert road.spine is road.spine


def test_straight_road_geometry() -> None:
    road = Road.from_points(STRAIGHT)
    assert len(road.spine_points) == 1 + 2 * 4
    assert road.length == pytest.approx(1.0)
    assert road.start == (1.0, 1.0)
    assert road.end == pytest.approx((2.0, 1.0))
    assert road.start_heading == pytest.approx(0.0)
    assert shapely.area(road.polygon) == pytest.approx(1.0 * 0.19)
    assert shapely.bounds(road.polygon) == pytest.approx((1.0, 0.905, 2.0, 1.095))
    np.testing.assert_allclose(shapely.get_coordinates(road.left_border)[:, 1], 1.095)
    np.testing.assert_allclose(shapely.get_coordinates(road.right_border)[:, 1], 0.905)


def test_locate_gives_progress_and_signed_offset() -> None:
    road = Road.from_points(STRAIGHT)
    progress, offset = road.locate(np.array([[1.25, 1.05], [1.75, 0.9], [0.5, 1.0]]))
    np.testing.assert_allclose(progress, [0.25, 0.75, 0.0])
    np.testing.assert_allclose(offset[:2], [0.05, -0.1])
    assert abs(offset[2]) == pytest.approx(0.5)  # behind the start: distance to the end point
    single_progress, single_offset = road.locate((1.5, 1.0))
    assert single_progress.shape == (1,)
    assert single_offset[0] == pytest.approx(0.0)


def test_locate_on_a_curve_agrees_with_shapely() -> None:
    road = Road.from_points(arc(20.0, 120.0), SBST)
    rng = np.random.default_rng(3)
    xy = rng.uniform(80, 120, size=(2000, 2))
    progress, offset = road.locate(xy)
    points = shapely.points(xy)
    np.testing.assert_allclose(np.abs(offset), shapely.distance(road.spine, points), atol=1e-9)
    np.testing.assert_allclose(progress, shapely.line_locate_point(road.spine, points), atol=1e-6)
    # a left-turning arc: its centre is on the left
    assert road.locate((100.0, 100.0))[1][0] > 0


def test_curvature_of_an_arc() -> None:
    for preset in (SBST, EPUCK):
        road = Road.from_points(arc(20.0, 90.0) * preset.scale, preset)
        inner = road.curvature[5:-5] * preset.scale
        assert np.mean(inner) == pytest.approx(1 / 20.0, rel=0.01)
        np.testing.assert_allclose(inner, 1 / 20.0, rtol=0.1)  # sbst rounds to 3 decimals


def test_ambiegen_genome_road_is_about_two_hundred_points_for_two_hundred_units() -> None:
    genome = AmbieGenGenome.from_lists([[0, 30, 0], [2, 0, 40], [0, 30, 0], [1, 0, 60], [0, 30, 0]])
    road = genome.decode(EPUCK)
    assert road.start == pytest.approx((1.57783, 1.57783))
    assert len(road.points) == pytest.approx(road.length / EPUCK.scale, abs=3)


def test_tree_locator_matches_brute_force_everywhere() -> None:
    road = AmbieGenGenome.from_lists([[0, 20, 0], [2, 0, 70], [0, 10, 0], [2, 0, 80]]).decode(EPUCK)
    rng = np.random.default_rng(5)
    near = road.spine_points[::3] + rng.normal(0, 0.05, size=(len(road.spine_points[::3]), 2))
    far = rng.uniform(-1.0, 4.0, size=(300, 2))
    xy = np.vstack([near, far, road.spine_points[:5]])
    expected = locate_on_polyline(road.spine_points, xy)
    actual = road.locate(xy)
    np.testing.assert_allclose(actual[0], expected[0], atol=1e-12)
    np.testing.assert_allclose(actual[1], expected[1], atol=1e-12)


def test_repr_is_python_that_rebuilds_the_road() -> None:
    import pytest_enps.roads as namespace

    genome = AmbieGenGenome.from_lists([[2, 0, 61]])
    decoded = genome.decode(EPUCK)
    assert (
        repr(decoded) == "AmbieGenGenome.from_lists([[2, 0.0, 61.0]]).decode(preset_named('epuck'))"
    )
    plain = Road.from_points([(50.0, 50.0), (80.0, 50.0)], SBST, width=3.0)
    for road in (decoded, plain):
        assert eval(repr(road), vars(namespace)) == road
    long = Road.from_points([(float(i), 0.0) for i in range(40)])
    assert "38 more" in repr(long)
