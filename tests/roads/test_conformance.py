"""Conformance with the upstream tools: the official SBFT validator's verdicts and AmbieGen's roads.

Two kinds of evidence.  ``shared/reference/conformance`` holds what the upstream tools themselves
said (1,317 verdicts of the official validator, 300 AmbieGen decodings): pytest-enps must agree
with every one, apart from the rows the README's departures table names.  For fresh roads and
genomes (seeds other than the shared files'), the upstream tools cannot run here, so two
independent models in this folder stand in for them (:mod:`.sbst_oracle`, :mod:`.ambiegen_oracle`,
written from ``docs/sbst.md`` and sharing no code with the project); each is first checked
against the upstream tools' own outputs, then pytest-enps must agree with it to the same
standard.  Every departure is expected explicitly, never skipped.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import shapely

from pytest_enps.roads import SBST, AmbieGenGenome, KappaGenome, Road, validate
from pytest_enps.roads.validity import NOT_ENOUGH_POINTS, NOT_INSIDE_MAP, TOO_MANY_POINTS

from . import ambiegen_oracle, sbst_oracle

Row = dict[str, Any]


def _rows(shared_dir: Path, name: str) -> list[Row]:
    path = shared_dir / "reference/conformance" / name
    if not path.is_file():
        pytest.skip(f"conformance reference not found at {path}")
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


@pytest.fixture(scope="module")
def verdict_rows(shared_dir: Path) -> list[Row]:
    return _rows(shared_dir, "sbst-validity.jsonl")


@pytest.fixture(scope="module")
def decode_rows(shared_dir: Path) -> list[Row]:
    return _rows(shared_dir, "ambiegen-decode.jsonl")


def _ours(points: list[list[float]] | list[tuple[float, float]]) -> tuple[bool, str]:
    verdict = validate(Road.from_points(points, SBST))
    return verdict.valid, verdict.reason or ""


def _without_repeats(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    kept = points[:1]
    for point in points[1:]:
        if point != kept[-1]:
            kept.append(point)
    return kept


def _leaves_the_map(points: list[list[float]] | list[tuple[float, float]]) -> bool:
    """Whether the official interpolation of ``points`` leaves the open map square: what the
    shipped ``is_inside_map`` means to reject and, by its precedence bug, does not."""
    nodes = np.array(sbst_oracle.interpolate([tuple(p) for p in points]))
    return not bool(np.all((nodes > 0) & (nodes < sbst_oracle.MAP_SIZE)))


def _expected(
    points: list[tuple[float, float]], upstream: tuple[bool | None, str]
) -> tuple[bool, str]:
    """What pytest-enps must say, given upstream's verdict: upstream's own, except in the rows the
    README's departures table names."""
    valid, message = upstream
    if valid is None:  # upstream crashed building the test
        distinct = _without_repeats(points)
        if len(distinct) < 2:  # one point (GEOS), or all the same point (splprep)
            return False, NOT_ENOUGH_POINTS
        assert "Invalid inputs" in message, message  # splprep on a repeated point ...
        verdict = sbst_oracle.judge(distinct, fix_inside_map=True)  # ... which we drop
        return verdict.valid, verdict.message
    decided_before_the_map = message in (NOT_ENOUGH_POINTS, TOO_MANY_POINTS, NOT_INSIDE_MAP)
    if not decided_before_the_map and _leaves_the_map(points):
        return False, NOT_INSIDE_MAP  # is_inside_map as intended
    return valid, message


def test_every_official_verdict_is_ours_apart_from_the_named_departures(
    verdict_rows: list[Row],
) -> None:
    assert len(verdict_rows) == 1317
    departures: dict[str, list[str]] = {"inside_map": [], "crash": []}
    for index, row in enumerate(verdict_rows):
        points = [tuple(point) for point in row["road_points"]]
        official = (row["official_valid"], row["official_message"])
        expected = _expected(points, official)
        assert _ours(row["road_points"]) == expected, (index, row["note"], official)
        if row["official_valid"] is None:
            departures["crash"].append(row["note"])
        elif expected != official:
            departures["inside_map"].append(row["note"])
    # the departures are exactly the documented ones, no more
    assert len(departures["inside_map"]) == 12
    assert all(note.startswith("entirely outside") for note in departures["inside_map"])
    assert sum(_passed_outside(row) for row in verdict_rows) == 12
    assert sorted(departures["crash"]) == sorted(
        ["1 point", "2 identical points", "near-duplicate point, eps=0.0",
         "duplicate first point", "duplicate last point"]
    )  # fmt: skip


def test_every_reason_class_occurs_in_the_reference(verdict_rows: list[Row]) -> None:
    messages = {row["official_message"] for row in verdict_rows if row["official_valid"] is False}
    assert len(messages) == 5  # map, self-intersection, length, sharpness, too many points


def _passed_outside(row: Row) -> bool:
    """A road wholly outside the map that upstream's ``is_inside_map`` let through."""
    outside = str(row["note"]).startswith("entirely outside")
    return outside and row["official_message"] != NOT_INSIDE_MAP


def test_the_oracle_gives_the_official_verdicts(verdict_rows: list[Row]) -> None:
    # Every 7th row, every row that crashed or that the inside-map bug decided (the full 1,317
    # agree too; that run takes about 40 s: see docs/results.md).
    chosen = [
        row
        for index, row in enumerate(verdict_rows)
        if index % 7 == 0 or row["official_valid"] is None or _passed_outside(row)
    ]
    for row in chosen:
        points = [tuple(point) for point in row["road_points"]]
        if row["official_valid"] is None:  # the oracle crashes where upstream crashed
            kind, message = row["official_message"].split(": ", 1)
            with pytest.raises((ValueError, shapely.errors.GEOSException)) as crash:
                sbst_oracle.judge(points)
            assert type(crash.value).__name__ == kind
            assert str(crash.value).strip() == message.strip()
            continue
        verdict = sbst_oracle.judge(points)
        assert (verdict.valid, verdict.message) == (row["official_valid"], row["official_message"])
        assert verdict.inside_map_bug == _passed_outside(row), row["note"]


def test_ambiegen_points_are_ambiegens(decode_rows: list[Row]) -> None:
    assert len(decode_rows) == 300
    for row in decode_rows:
        genome = AmbieGenGenome.from_lists(row["genome"])
        points, truncated = genome.unit_points()
        expected = np.array(row["ambiegen_points"], dtype=float).reshape(-1, 2)
        if len(expected) == 0:  # AmbieGen draws no point for a one-move genome's road ...
            assert len(points) == 1  # ... we keep the start (a departure, see the README)
            continue
        assert points.shape == expected.shape, row["genome"]
        np.testing.assert_allclose(points, expected, rtol=0, atol=1e-9)
        oracle_points, executed = ambiegen_oracle.decode(row["genome"])
        np.testing.assert_allclose(oracle_points, expected, rtol=0, atol=1e-9)
        assert truncated.as_lists() == executed


def test_ambiegens_own_sampled_roads_are_valid_in_the_sbst_preset(decode_rows: list[Row]) -> None:
    # AmbieGen's sampler only keeps roads its own validity check accepts
    sampled = [row for row in decode_rows if row["kind"] == "sampler"]
    assert len(sampled) == 150
    for row in sampled:
        assert validate(AmbieGenGenome.from_lists(row["genome"]).decode(SBST)), row["genome"]


# --- fresh genomes and roads, other seeds than the shared files ---------------------------------

FRESH_SEED = 20261217


def _fresh_genomes(count: int, seed: int) -> list[list[list[float]]]:
    """Half as AmbieGen's sampler draws them (moves until the map edge), half uniform genes."""
    rng = np.random.default_rng(seed)
    genomes = []
    for index in range(count):
        size = 40 if index % 2 == 0 else int(rng.integers(2, 31))
        genes = []
        for move in rng.integers(0, 3, size=size):
            if move == 0:
                genes.append([0, float(rng.integers(5, 30)), 0.0])
            else:
                genes.append([int(move), 0.0, float(rng.integers(10, 80))])
        genomes.append(genes)
    return genomes


def test_fresh_genomes_decode_as_the_ambiegen_model_does(decode_rows: list[Row]) -> None:
    shared = {json.dumps(row["genome"]) for row in decode_rows}
    genomes = _fresh_genomes(300, FRESH_SEED)
    assert not shared & {json.dumps(genes) for genes in genomes}
    for genes in genomes:
        points, truncated = AmbieGenGenome.from_lists(genes).unit_points()
        expected, executed = ambiegen_oracle.decode(genes)
        assert len(points) == max(len(expected), 1), genes
        if expected:
            np.testing.assert_allclose(points, expected, rtol=0, atol=1e-9)
        assert truncated.as_lists() == executed


def _arc(radius: float, degrees: float, centre: tuple[float, float], count: int) -> list[Any]:
    angles = np.radians(np.linspace(0.0, degrees, count)) - math.pi / 2
    return [(centre[0] + radius * math.cos(a), centre[1] + radius * math.sin(a)) for a in angles]


def _fresh_roads(seed: int) -> list[list[tuple[float, float]]]:
    """Roads near every rule's boundary, and random ones, from ``seed``."""
    rng = np.random.default_rng(seed)
    roads: list[list[tuple[float, float]]] = []
    for genes in _fresh_genomes(40, seed + 1):  # AmbieGen roads
        points, _ = ambiegen_oracle.decode(genes)
        if len(points) >= 2:
            roads.append(points)
    for _ in range(15):  # Frenetic-style κ roads (any decoder will do: only the points matter)
        kappas = np.clip(np.cumsum(rng.uniform(-0.02, 0.02, int(rng.integers(8, 20)))), -0.07, 0.07)
        points = KappaGenome.of(kappas).unit_points()[0]
        roads.append([(float(x), float(y)) for x, y in points])
    for radius in rng.uniform(13.8, 15.0, 12):  # turn radius around 47 ft
        roads.append(
            _arc(
                float(radius), float(rng.uniform(40, 180)), (100.0, 100.0), int(rng.integers(4, 30))
            )
        )
    for radius in rng.uniform(2.0, 6.0, 4):  # tighter than half the width: the inner edge folds
        roads.append(_arc(float(radius), 120.0, (100.0, 100.0), 13))
    for x in rng.uniform(3.0, 5.0, 8):  # the map edge, half a width away
        roads.append([(float(x), 50.0 + 25.0 * i) for i in range(5)])
    for length in rng.uniform(19.0, 21.0, 6):  # the minimum length
        roads.append([(60.0, 60.0), (60.0 + length / 2, 60.0 + 1e-3), (60.0 + length, 60.0)])
    for _ in range(10):  # random polylines, some crossing themselves or the map edge
        count = int(rng.integers(3, 9))
        roads.append([(float(x), float(y)) for x, y in rng.uniform(-10, 210, (count, 2))])
    for shift in rng.uniform(201.0, 260.0, 3):  # wholly outside the map (the inside-map bug)
        roads.append([(shift, shift), (shift + 30.0, shift + 40.0)])
    base = [(40.0, 40.0), (70.0, 45.0), (100.0, 60.0), (120.0, 90.0)]
    roads.append([base[0], *base])  # repeated points: upstream's splprep crashes
    roads.append([*base[:2], base[1], *base[2:]])
    roads.append([base[0], (base[0][0] + 1e-9, base[0][1]), *base[1:]])  # a near repeat, kept
    return roads


def test_fresh_roads_get_the_oracles_verdicts() -> None:
    roads = _fresh_roads(FRESH_SEED)
    assert len(roads) > 100
    reasons = set()
    for points in roads:
        try:
            official = sbst_oracle.judge(points)
            upstream: tuple[bool | None, str] = (official.valid, official.message)
        except (ValueError, shapely.errors.GEOSException) as error:  # upstream's crashes
            upstream = (None, f"{type(error).__name__}: {error}")
        expected = _expected(points, upstream)
        assert _ours(points) == expected, (points, upstream)
        reasons.add(expected[1])
    # the fresh set reaches every rule, so agreement is not trivially "valid" everywhere
    assert len(reasons) == 5, reasons


def test_kappa_spline_is_sampled_at_the_pipelines_node_count() -> None:
    # the polyline is 130 units long by a summed np.hypot, 129.99999999999997 by shapely: the
    # pipeline (shapely) samples 129 nodes, not 130
    kappas = [0.0, 0.03571428571428571, 0.019067055393586003, 0.0228845124055453,
              -0.020004019219397175, -0.028776904627137796, 0.0013317250774673856,
              0.028882745485630662, 0.02523546235098456, 0.04962066885930423,
              0.01687190632807445, -0.017923506949978525, -0.05436266369081501,
              -0.049780897412598675]  # fmt: skip
    points = KappaGenome.of(kappas).unit_points()[0]
    assert float(np.sum(np.hypot(*np.diff(points, axis=0).T))) == 130.0
    assert float(shapely.length(shapely.linestrings(points))) < 130.0
    road = Road.from_points(points, SBST)
    expected = sbst_oracle.interpolate([(float(x), float(y)) for x, y in points])
    np.testing.assert_array_equal(road.spine_points, expected)
