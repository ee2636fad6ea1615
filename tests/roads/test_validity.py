"""The SBST validity rules: competition messages, order, scaling and the fixed bugs."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import shapely

from pytest_enps.roads import EPUCK, SBST, AmbieGenGenome, Road, validate
from pytest_enps.roads.official import edge_points, quads, quads_are_valid
from pytest_enps.roads.validity import (
    NOT_ENOUGH_POINTS,
    NOT_INSIDE_MAP,
    NOT_LONG_ENOUGH,
    SELF_INTERSECTING,
    TOO_MANY_POINTS,
    TOO_SHARP,
)

from .conftest import arc


def reason(points: object, preset: object = SBST) -> str | None:
    return validate(Road.from_points(points, preset)).reason  # type: ignore[arg-type]


def test_samples_get_the_competitions_verdicts(shared_dir: Path) -> None:
    files = sorted((shared_dir / "reference/roads/sbst").glob("cps-tool-competition__*test.*.json"))
    assert len(files) == 7
    for file in files:
        document = json.loads(file.read_text())
        road = Road.from_points(document["road_points"], SBST)
        expected = document["validation_message"] or None
        assert validate(road).reason == expected, file.name
        np.testing.assert_array_equal(road.spine_points, document["interpolated_points"])


def test_sample_messages(shared_dir: Path) -> None:
    folder = shared_dir / "reference/roads/sbst"
    sharp = json.loads(
        (folder / "cps-tool-competition__sample_test_generators_data__test.0001.json").read_text()
    )
    crossing = json.loads(
        (folder / "cps-tool-competition__sample_test_generators_data__test.0004.json").read_text()
    )
    assert reason(sharp["road_points"]) == TOO_SHARP
    assert reason(crossing["road_points"]) == SELF_INTERSECTING


def test_point_counts() -> None:
    assert reason([(50.0, 50.0)]) == NOT_ENOUGH_POINTS
    many = [(50.0 + 0.2 * i, 50.0) for i in range(501)]
    assert reason(many) == TOO_MANY_POINTS
    assert reason(many[:500]) is None


def test_map_boundary_uses_the_whole_polygon() -> None:
    assert reason([(3.0, 50.0), (3.0, 100.0)]) == NOT_INSIDE_MAP
    assert reason([(4.5, 50.0), (4.5, 100.0)]) is None


def test_a_road_wholly_outside_the_map_is_invalid() -> None:
    # upstream's is_inside_map precedence bug reports this road valid
    assert reason([(250.0, 250.0), (300.0, 300.0)]) == NOT_INSIDE_MAP


def test_minimum_length() -> None:
    assert reason([(50.0, 50.0), (60.0, 50.0)]) == NOT_LONG_ENOUGH
    assert reason([(50.0, 50.0), (71.0, 50.0)]) is None


def test_minimum_length_is_measured_on_the_road_interpolated_again() -> None:
    # upstream measures _interpolate(interpolated_points), not the interpolated points: this
    # bend's spine is 20.000015 m long, interpolated once more 19.99909 m
    t = 0.830575
    bend = [(50.0, 50.0), (50.0 + 10 * t, 50.0 + 6 * t), (50.0 + 20 * t, 50.0)]
    assert Road.from_points(bend, SBST).length > SBST.min_length
    assert reason(bend) == NOT_LONG_ENOUGH
    longer = [(x * 1.0001, y) for x, y in bend]  # long enough: the next rule decides
    assert reason(longer) == TOO_SHARP


def test_turn_radius_limit_is_about_fourteen_point_three_three() -> None:
    assert reason(arc(14.3)) == TOO_SHARP
    assert reason(arc(14.5)) is None
    assert reason([(50.0, 50.0), (150.0, 50.0)]) is None  # straight: radius 0, never too sharp


def test_guidelines_sample_is_too_sharp() -> None:
    points = [(10, 20), (30, 20), (40, 30), (50, 40), (150, 100), (30, 180)]
    assert reason(points) == TOO_SHARP


def test_first_failure_wins() -> None:
    # outside the map and too short: the map rule comes first
    assert reason([(-5.0, -5.0), (-1.0, -1.0)]) == NOT_INSIDE_MAP
    # a tight loop is self-intersecting before it is too sharp
    loop = arc(10.0, 400.0)
    assert reason(loop) == SELF_INTERSECTING


def test_epuck_preset_scales_every_threshold() -> None:
    scale = EPUCK.scale
    assert reason(arc(14.3) * scale, EPUCK) == TOO_SHARP
    assert reason(arc(14.6) * scale, EPUCK) is None
    assert reason(np.array([(50.0, 50.0), (60.0, 50.0)]) * scale, EPUCK) == NOT_LONG_ENOUGH
    assert reason(np.array([(250.0, 250.0), (300.0, 300.0)]) * scale, EPUCK) == NOT_INSIDE_MAP


def test_radius_tolerance_accepts_roads_at_the_limit() -> None:
    # the B-spline cuts corners by ~0.1 %, so an arc just over the limit measures just under it
    at_limit = arc(SBST.min_radius * 1.0005) * EPUCK.scale
    assert reason(at_limit, EPUCK) is None
    assert reason(at_limit, dataclasses.replace(EPUCK, radius_rtol=0.0)) == TOO_SHARP
    assert reason(arc(SBST.min_radius * 0.99) * EPUCK.scale, EPUCK) == TOO_SHARP


@pytest.mark.parametrize("angle", [10, 45, 80])
def test_ambiegen_turns_are_valid_in_both_presets(angle: int) -> None:
    # the last move is executed but not drawn: the road ends with the 20-unit straight
    genome = AmbieGenGenome.from_lists(
        [[0, 20, 0], [2, 0, angle], [0, 10, 0], [1, 0, angle], [0, 20, 0], [0, 5, 0]]
    )
    for preset in (EPUCK, SBST):
        assert validate(genome.decode(preset)).valid, preset.name


def test_sbst_has_no_radius_tolerance() -> None:
    # this arc's official circumradius is 46.98 ft: under 47, within 0.1 % of it
    at_limit = arc(SBST.min_radius * 1.0025)
    assert SBST.radius_rtol == 0.0
    assert reason(at_limit, SBST) == TOO_SHARP
    assert reason(at_limit, dataclasses.replace(SBST, radius_rtol=1e-3)) is None


@pytest.mark.parametrize("preset", [SBST, EPUCK], ids=lambda preset: preset.name)
def test_a_turn_tighter_than_half_the_width_folds_the_road(preset: object) -> None:
    # upstream's quads overlap where the inner edge folds: self-intersecting, not too sharp
    unit = preset.unit  # type: ignore[attr-defined]
    half_width = preset.width / 2 / unit  # type: ignore[attr-defined]

    def bend(radius: float) -> np.ndarray:  # a 30-unit straight east, then a 120° left turn
        lead = [(100.0 - d, 100.0 - radius) for d in (30.0, 20.0, 10.0)]
        return np.vstack([lead, arc(radius, 120.0)]) * unit

    assert reason(bend(half_width * 0.8), preset) == SELF_INTERSECTING
    assert reason(bend(half_width * 1.5), preset) == TOO_SHARP


def test_all_one_point_is_not_enough_road_points() -> None:
    # upstream crashes in splprep ("Invalid inputs") on these
    assert reason([(50.0, 50.0), (50.0, 50.0)]) == NOT_ENOUGH_POINTS
    assert reason([(50.0, 50.0)] * 4, EPUCK) == NOT_ENOUGH_POINTS
    assert reason([(50.0, 50.0), (50.0, 50.0), (90.0, 50.0)]) is None  # the repeat is dropped


def test_a_spline_folding_back_on_itself_is_self_intersecting() -> None:
    # the interpolated nodes repeat at the turning point (a zero-length segment): upstream's
    # quads get NaN corners there and GEOS raises; here it is what it is, a road over itself
    assert reason([(60.0, 54.0), (50.0, 50.0), (60.0, 54.0)]) == SELF_INTERSECTING


def test_validity_string_and_bool() -> None:
    verdict = validate(Road.from_points([(50.0, 50.0)], SBST))
    assert not verdict
    assert str(verdict) == f"INVALID: {NOT_ENOUGH_POINTS}"
    assert str(validate(Road.from_points([(50.0, 50.0), (150.0, 50.0)], SBST))) == "VALID"


def _hairpin_beside_itself(gap: float) -> np.ndarray:
    """East along y = 50, a wide loop anticlockwise, then east again ``gap`` above the start."""
    east = [(x, 50.0) for x in np.arange(20.0, 150.0, 2.0)]
    up = [(150 + 30 * np.sin(t), 80 - 30 * np.cos(t)) for t in np.linspace(0, np.pi, 30)][1:]
    west = [(x, 110.0) for x in np.arange(148.0, 60.0, -2.0)]
    radius = (110 - 50 - gap) / 2
    centre_y = 110 - radius
    down = [
        (60 - radius * np.sin(t), centre_y + radius * np.cos(t)) for t in np.linspace(0, np.pi, 30)
    ]
    back = [(x, 50.0 + gap) for x in np.arange(62.0, 140.0, 2.0)]
    return np.array(east + up + west + down[1:] + back)


def test_a_road_running_beside_itself_overlaps() -> None:
    assert reason(_hairpin_beside_itself(6.0)) == SELF_INTERSECTING  # 8 m road, 6 m apart
    assert reason(_hairpin_beside_itself(10.0)) is None


@pytest.mark.parametrize("radius", [2.5, 3.0, 3.5, 4.0, 4.5, 6.0, 10.0])
def test_the_quads_shortcuts_agree_with_geos(radius: float) -> None:
    # quads_are_valid settles most pairs with exact side tests before asking GEOS; where it
    # settles them, GEOS must agree (tight arcs fold the inner edge, so both answers occur)
    from pytest_enps.roads.official import _clearly_apart, _clearly_meet_in_their_edge

    road = Road.from_points(arc(radius, 150.0), SBST)
    left, right = edge_points(road.spine_points, SBST.width)
    segments = quads(left, right)
    valid = shapely.is_valid(segments)
    meets = _clearly_meet_in_their_edge(left, right)
    for index in np.flatnonzero(meets & valid[:-1] & valid[1:]):
        shape = segments[index].intersection(segments[index + 1])
        assert isinstance(shape, shapely.LineString), index
    first, later = np.nonzero(np.triu(np.ones((len(segments),) * 2, dtype=bool), 2))
    apart = _clearly_apart(left, right, first, later)
    assert not shapely.intersects(segments[first[apart]], segments[later[apart]]).any()
    assert quads_are_valid(left, right) == (radius > SBST.width / 2)
