"""The report's building blocks: colours, atomic writes, reproducible SVG, runs as JSON."""

from __future__ import annotations

import json
import os
from pathlib import Path

import matplotlib as mpl
import numpy as np
import pytest

from pytest_enps.report import model_colours
from pytest_enps.report.colours import PAPER_COLOURS
from pytest_enps.report.files import atomic_write
from pytest_enps.report.roadplot import failure_index, ir_fan, road_figure
from pytest_enps.report.svg import svg_text
from pytest_enps.roads import Road
from pytest_enps.sim import Run


def test_paper_models_get_the_paper_colours_and_others_a_fixed_palette() -> None:
    colours = model_colours(["m1", "other", "Model 2.pep", "third"])
    assert colours["m1"] == PAPER_COLOURS["m1"]
    assert colours["Model 2.pep"] == PAPER_COLOURS["m2"]
    assert len(set(colours.values())) == 4
    assert model_colours(["other", "third"]) == {k: colours[k] for k in ("other", "third")}


def test_atomic_write_replaces_and_leaves_no_temporary_file(tmp_path: Path) -> None:
    target = tmp_path / "deep" / "index.html"
    atomic_write(target, "one")
    atomic_write(target, "two")
    assert target.read_text() == "two"
    assert os.listdir(target.parent) == ["index.html"]
    assert target.stat().st_mode & 0o044  # readable by others (not mkstemp's 0600)


def test_svg_is_byte_stable_and_leaves_matplotlib_settings_alone(
    roads: list[tuple[str, Road]], runs: dict[str, list[Run]]
) -> None:
    before = (mpl.get_backend(), dict(mpl.rcParams))
    road = roads[0][1]
    pair = {label: model_runs[0] for label, model_runs in runs.items()}
    first = svg_text(road_figure(road, pair, model_colours(pair)), "k")
    second = svg_text(road_figure(road, pair, model_colours(pair)), "k")
    assert first == second
    assert first.startswith("<svg")
    assert "<dc:date>" not in first
    assert 'id="' in first
    assert svg_text(road_figure(road, pair, model_colours(pair)), "j") != first
    assert (mpl.get_backend(), dict(mpl.rcParams)) == before


def test_failure_point_is_the_first_pose_off_the_road(runs: dict[str, list[Run]]) -> None:
    m1, m2 = runs["m1"][0], runs["m2"][0]
    assert m1.outcome == "FAIL"
    assert m2.passed
    index = failure_index(m1)
    assert index is not None
    assert m1.oob[index] > 0
    assert not (m1.oob[:index] > 0).any()
    assert failure_index(m2) is None


def test_ir_fan_rays_end_on_a_border_within_reach(
    roads: list[tuple[str, Road]], runs: dict[str, list[Run]]
) -> None:
    road, m1 = roads[0][1], runs["m1"][0]
    index = failure_index(m1)
    assert index is not None
    fan = ir_fan(road, m1.poses[index])
    assert len(fan) == 8
    hits = [(origin, end) for origin, end, hit in fan if hit]
    assert hits  # at the border some rays see it
    for origin, end in hits:
        assert np.hypot(*(end - origin)) < 0.07
        assert (
            min(road.left_border.distance(_point(end)), road.right_border.distance(_point(end)))
            < 1e-9
        )


def _point(xy: np.ndarray) -> object:
    import shapely

    return shapely.Point(xy)


def test_run_survives_json(runs: dict[str, list[Run]]) -> None:
    run = runs["m1"][1]
    back = Run.from_dict(json.loads(run.to_json()))
    for name in ("poses", "gps", "lateral", "oob", "sensors", "wheels"):
        assert np.array_equal(getattr(back, name), getattr(run, name), equal_nan=True), name
    assert (back.outcome, back.progress, back.road_width) == (
        run.outcome, run.progress, run.road_width,
    )  # fmt: skip


@pytest.mark.parametrize("missing", ["trajectory", "oob"])
def test_run_json_without_its_trace_is_an_error(runs: dict[str, list[Run]], missing: str) -> None:
    data = runs["m1"][0].to_dict()
    del data[missing]
    with pytest.raises(KeyError):
        Run.from_dict(data)


def test_the_reports_run_json_is_compact_and_faithful(runs: dict[str, list[Run]]) -> None:
    from pytest_enps.report.case import run_json

    run = runs["m1"][0]
    text = run_json(run)
    assert len(text) < 0.6 * len(run.to_json())
    back = Run.from_dict(json.loads(text))
    assert (back.outcome, back.description, back.progress, back.steps, back.seed) == (
        run.outcome, run.description, run.progress, run.steps, run.seed,
    )  # fmt: skip
    np.testing.assert_allclose(back.poses, run.poses, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(back.sensors, run.sensors, rtol=1e-6)


def test_the_table_header_counts_tests_not_roads(
    tmp_path: Path, roads: list[tuple[str, Road]], runs: dict[str, list[Run]]
) -> None:
    from pytest_enps.report import Case, TestResult, write_test_report

    pages = [Case(f"road-{i}", f"road {i}", road, {"m1": runs["m1"][i]})
             for i, (_, road) in enumerate(roads)]  # fmt: skip
    results = [TestResult("test_x", "m1", "FAIL", "", page) for page in pages]  # two roads
    results.append(TestResult("test_x", "m2", "PASS"))
    index = write_test_report(tmp_path, results, models={}, meta={}).read_text()
    assert "Tests × models (1 PASS, 1 FAIL)" in index
    assert sorted(p.name for p in (tmp_path / "cases").glob("*.html")) == [
        "road-0.html", "road-1.html",
    ]  # fmt: skip
    write_test_report(tmp_path, results[:1], models={}, meta={})
    assert [p.name for p in (tmp_path / "cases").glob("*.html")] == ["road-0.html"]  # no stale


def test_the_report_package_loads_its_parts_on_first_use() -> None:
    import pytest_enps.report as report

    assert all(callable(getattr(report, name)) or getattr(report, name) for name in report.__all__)
    assert sorted(report._HOMES) == sorted(report.__all__)
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        report.nothing  # noqa: B018
