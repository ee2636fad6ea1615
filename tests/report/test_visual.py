"""What a reader sees: paper colours however the labels come, legends off the data, the end
of the road, the zoom on the page's own model, overlapping trajectories told apart, thumbnails,
the closest call of a green run, words rather than keys."""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from pytest_enps.report import PAPER_COLOURS, model_colours, write_test_report
from pytest_enps.report import TestResult as Result
from pytest_enps.report.case import Case
from pytest_enps.report.metadata import meta_table
from pytest_enps.report.page import plural
from pytest_enps.report.roadplot import road_figure
from pytest_enps.report.suite import results_table
from pytest_enps.report.thumbnail import thumbnail_svg
from pytest_enps.roads import Road
from pytest_enps.sim import Run


def test_a_label_given_twice_keeps_its_paper_colour() -> None:
    # the plugin lists the configured models, then the runs' labels: each model twice
    colours = model_colours(["m1", "m2", "m1", "m2"])
    assert colours == {"m1": PAPER_COLOURS["m1"], "m2": PAPER_COLOURS["m2"]}
    assert model_colours(["x", "x", "y"]) == model_colours(["x", "y"])


def test_plural() -> None:
    assert [plural(n, "turn") for n in (0, 1, 2)] == ["0 turns", "1 turn", "2 turns"]
    assert plural(1.0, "test") == "1 test"


def test_meta_table_shows_words_not_keys() -> None:
    text = meta_table({"evaluations_per_model": 100, "oob_tolerance": 0.0})
    assert "evaluations per model" in text
    assert "evaluations_per_model" not in text


def _legends(figure: object) -> list[object]:
    return [*figure.legends, *(ax.get_legend() for ax in figure.axes if ax.get_legend())]  # type: ignore[attr-defined]


def test_the_road_legend_is_outside_every_axes_and_the_end_is_marked(
    roads: list[tuple[str, Road]], runs: dict[str, list[Run]]
) -> None:
    _, road = roads[0]
    pair = {"m1": runs["m1"][0], "m2": runs["m2"][0]}
    figure = road_figure(road, pair, model_colours(pair))
    figure.canvas.draw() if hasattr(figure.canvas, "draw") else None
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    renderer = FigureCanvasAgg(figure).get_renderer()
    figure.draw(renderer)
    legends = _legends(figure)
    assert len(legends) == 1
    box = legends[0].get_window_extent(renderer)  # type: ignore[attr-defined]
    for ax in figure.axes:
        assert not box.overlaps(ax.get_window_extent(renderer)), "the legend covers a panel"
    labels = [t.get_text() for t in legends[0].get_texts()]  # type: ignore[attr-defined]
    assert "end of the road" in labels
    bar = next(line for line in figure.axes[0].get_lines() if line.get_label() == "end of the road")
    middle = np.mean(bar.get_xydata(), axis=0)
    assert np.allclose(middle, road.spine_points[-1])
    assert np.hypot(*np.diff(bar.get_xydata(), axis=0)[0]) == pytest.approx(road.width)


def test_the_second_trajectory_is_dashed_over_the_first(
    roads: list[tuple[str, Road]], runs: dict[str, list[Run]]
) -> None:
    _, road = roads[0]
    pair = {"m1": runs["m1"][0], "m2": runs["m2"][0]}
    figure = road_figure(road, pair, model_colours(pair), zoom=False)
    lines = {line.get_label(): line for line in figure.axes[0].get_lines()}
    first = next(v for k, v in lines.items() if str(k).startswith("m1:"))
    second = next(v for k, v in lines.items() if str(k).startswith("m2:"))
    assert first.get_linestyle() == "-"
    assert second.get_linestyle() != "-"
    assert first.get_linewidth() > second.get_linewidth()
    assert second.get_zorder() > first.get_zorder()


def test_the_zoom_is_on_the_pages_own_model_and_its_title_fits(
    roads: list[tuple[str, Road]], runs: dict[str, list[Run]]
) -> None:
    _, road = roads[0]
    fail = runs["m1"][0]
    assert fail.outcome == "FAIL"
    other = replace(fail, poses=fail.poses[:-40], oob=fail.oob[:-40])  # fails earlier
    both = {"a": other, "b": fail}
    colours = model_colours(both)
    assert road_figure(road, both, colours).axes[1].get_title().startswith("a where it failed")
    zoom = road_figure(road, both, colours, focus="b", size=3.6).axes[1]
    assert zoom.get_title().startswith("b where it failed")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    figure = zoom.get_figure()
    renderer = FigureCanvasAgg(figure).get_renderer()  # type: ignore[arg-type]
    figure.draw(renderer)  # type: ignore[union-attr]
    title = zoom.title.get_window_extent(renderer)
    assert title.x0 >= 0
    assert title.x1 <= figure.bbox.width  # type: ignore[union-attr]


def test_a_thumbnail_is_small_svg_with_each_trajectory_and_the_failure(
    roads: list[tuple[str, Road]], runs: dict[str, list[Run]]
) -> None:
    _, road = roads[0]
    pair = {"m1": runs["m1"][0], "m2": runs["m2"][0]}
    svg = thumbnail_svg(road, pair, model_colours(pair), title="t <&>")
    assert svg.startswith("<svg")
    assert svg.endswith("</svg>")
    assert len(svg) < 12_000
    assert f'stroke="{PAPER_COLOURS["m1"]}" stroke-width="3.4"' in svg
    assert f'stroke="{PAPER_COLOURS["m2"]}" stroke-width="1.3" stroke-dasharray' in svg
    assert "<title>t &lt;&amp;&gt;</title>" in svg
    assert svg.count('stroke="black" stroke-width="2"') == 1  # one failure cross (m1's)
    width, height = (int(v) for v in re.findall(r'width="(\d+)" height="(\d+)"', svg)[0])
    assert max(width, height) == 180


def test_the_table_groups_tests_by_their_worst_status_worst_first(
    roads: list[tuple[str, Road]], runs: dict[str, list[Run]]
) -> None:
    results = [Result("t_pass", "m1", "PASS"), Result("t_fail", "m1", "PASS"),
               Result("t_fail", "m2", "FAIL", "off"), Result("t_err", "m1", "ERROR")]  # fmt: skip
    text = results_table(results, {})
    groups = re.findall(r'<details open class="status"><summary><span class="badge (\w+)">', text)
    assert groups == ["ERROR", "FAIL", "PASS"]
    fail_group = text.split("<details")[2]
    assert "t_fail" in fail_group
    assert "t_pass" not in fail_group
    assert "1 test</summary>" in fail_group


@pytest.fixture(scope="module")
def green_campaign(tmp_path_factory: pytest.TempPathFactory, models: dict[str, Path]) -> Path:
    """A tiny M2 campaign: M2 passes every road."""
    from pytest_enps.search import SearchConfig, SimEvaluator, search
    from pytest_enps.search.executors import SerialExecutor

    out = tmp_path_factory.mktemp("green")
    config = SearchConfig(algorithm="random", population=4, budget_evals=4, seed=2, minimise=0)
    search(config, SimEvaluator.for_model(models["m2"]), out, executor=SerialExecutor())
    return out


def test_an_all_green_plugin_report_shows_the_searchs_closest_call(
    tmp_path: Path, green_campaign: Path, models: dict[str, Path]
) -> None:
    from pytest_enps.report import load_search_run

    campaign = load_search_run(green_campaign)
    passing = [t for t in campaign.tests if t.get("test_outcome") == "PASS"]
    assert passing, "the fixture campaign has no passing road"
    closest = min(passing, key=lambda t: t["execution_summary"]["min_clearance"])
    index = write_test_report(tmp_path / "r", [Result("keeps_lane[search]", "m2", "PASS")],
                              models=models, meta={}, searches=[campaign])  # fmt: skip
    text = index.read_text()
    section = text[text.index('<section id="closest">') :].split("</section>")[0]
    name = f"test.{int(closest['id']):04d}.json"
    assert name in section
    assert f"badness {closest['badness']:.3f}" in section
    assert f"{1000 * closest['execution_summary']['min_clearance']:.1f} mm" in section
    assert re.search(r"at \d+% of the road \(x = [\d.]+ m, y = [\d.]+ m", section)
    href = re.search(r'<a href="([^"]+)"><code>' + re.escape(name), section)
    assert href is not None
    assert (index.parent / href.group(1)).resolve() == (campaign.folder / name).resolve()
    assert f'stroke="{PAPER_COLOURS["m2"]}"' in section  # the run is drawn on the thumbnail
    assert 'r="6" fill="none"' in section.split("</svg>")[0]  # the closest point ringed


def test_a_report_with_a_failure_shows_no_closest_call(
    tmp_path: Path, campaigns: dict[str, Path], models: dict[str, Path],
    roads: list[tuple[str, Road]], runs: dict[str, list[Run]],
) -> None:  # fmt: skip
    from pytest_enps.report import load_search_run

    case = Case(slug="c", title="c", road=roads[0][1], runs={"m1": runs["m1"][0]})
    results = [Result("t", "m1", "FAIL", "off", case)]
    index = write_test_report(tmp_path / "r", results, models=models, meta={},
                              searches=[load_search_run(campaigns["random"])])  # fmt: skip
    text = index.read_text()
    assert 'id="closest"' not in text
    assert '<a href="cases/c.html"><div class="cell"><div class="thumb"><svg' in text


def test_search_tables_link_each_test_file(tmp_path: Path, campaigns: dict[str, Path]) -> None:
    from pytest_enps.report import write_search_report

    index = write_search_report(tmp_path / "r", [campaigns["nsga2"]])
    links = re.findall(r'<a href="([^"]+)"><code>(test\.\d{4}\.json)</code></a>', index.read_text())
    assert links
    for href, name in links:
        target = (index.parent / href).resolve()
        assert target.name == name
        assert target.is_file()
    # the minimised counterexample as a thumbnail card linking to its page
    (page,) = (index.parent / "cases").glob("*.html")
    card = f'<a href="cases/{page.name}"><div class="cell"><div class="thumb"><svg'
    assert card in index.read_text()


def test_the_closest_call_is_the_campaigns_or_a_tests_whichever_passed_nearer(
    tmp_path: Path, green_campaign: Path, models: dict[str, Path],
    roads: list[tuple[str, Road]], runs: dict[str, list[Run]],
) -> None:  # fmt: skip
    from pytest_enps.report import load_search_run
    from pytest_enps.report.closest import DrivenCall, closest_call

    campaign = load_search_run(green_campaign)
    searched = closest_call([campaign], models)
    assert searched is not None
    road, run = roads[0][1], runs["m2"][0]

    def driven(clearance: float) -> DrivenCall:
        return DrivenCall("test_x", "m2", road, '{"road": 1}\n', clearance, 0.5,
                          run.poses[:, :2], None, "")  # fmt: skip

    results = [Result("test_x", "m2", "PASS")]
    for clearance, shown in ((searched.clearance - 1e-6, "test_x"),
                             (searched.clearance, searched.file.name)):  # fmt: skip
        out = tmp_path / f"r{clearance}"
        index = write_test_report(out, results, models=models, meta={}, searches=[campaign],
                                  driven=[driven(clearance)])  # fmt: skip
        section = index.read_text().split('<section id="closest">')[1].split("</section>")[0]
        assert f"<code>{shown}</code>" in section
        assert (out / "closest-road.json").is_file() == (shown == "test_x")
    alone = write_test_report(tmp_path / "alone", results, models=models, meta={},
                              driven=[driven(0.003), driven(0.002)])  # fmt: skip
    assert "passed with badness 0.500, least clearance 2.0 mm." in alone.read_text()  # nearer
    assert (tmp_path / "alone" / "closest-road.json").read_text() == '{"road": 1}\n'
