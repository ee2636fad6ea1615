"""write_experiment_report: the grid, pass rates, per-road pages and files, determinism."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from pytest_enps.errors import EnpsInputError
from pytest_enps.report import PAPER_COLOURS, write_experiment_report
from pytest_enps.roads import Road, read_road
from pytest_enps.sim import Run

META = {"seed": 0, "preset": "quick", "duration": 12.5}


def _snapshot(folder: Path) -> dict[str, str]:
    return {
        p.relative_to(folder).as_posix(): p.read_text(encoding="utf-8")
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


@pytest.fixture(scope="module")
def written(
    tmp_path_factory: pytest.TempPathFactory,
    roads: list[tuple[str, Road]],
    runs: dict[str, list[Run]],
    models: dict[str, Path],
    campaigns: dict[str, Path],
) -> tuple[Path, dict[str, str], dict[str, str]]:
    out = tmp_path_factory.mktemp("experiment")
    kwargs = dict(roads=roads, runs=runs, models=models, meta=META,
                  searches={"m1": campaigns["nsga2"]})  # fmt: skip
    index = write_experiment_report(out, **kwargs)  # type: ignore[arg-type]
    first = _snapshot(out)
    assert write_experiment_report(out, **kwargs) == index  # type: ignore[arg-type]
    return out, first, _snapshot(out)


def test_two_writes_differ_only_in_the_generated_line(
    written: tuple[Path, dict[str, str], dict[str, str]],
) -> None:
    _, first, second = written
    assert first.keys() == second.keys()
    for name in first:
        a, b = first[name].splitlines(), second[name].splitlines()
        differing = [(x, y) for x, y in zip(a, b, strict=True) if x != y]
        assert len(differing) <= 1, name
        for x, _ in differing:
            assert x.startswith('<p class="generated">generated ')
            assert name == "index.html"


def test_index_has_grid_pass_rates_metadata_and_search(
    written: tuple[Path, dict[str, str], dict[str, str]], models: dict[str, Path]
) -> None:
    _, files, _ = written
    index = files["index.html"]
    grid = index.split("<h2>Minimal counterexamples")[0]  # counterexamples are cards too
    assert grid.count('<div class="cell">') == 2
    rows = re.findall(r"<tr><td><b>(m\d)</b></td><td class=\"num\">(\d) / 2</td>", index)
    assert rows == [("m1", "0"), ("m2", "2")]  # M1 fails the curved roads, M2 keeps the lane
    assert PAPER_COLOURS["m1"] in index
    assert PAPER_COLOURS["m2"] in index
    for path in models.values():
        assert str(path) in index
    assert "duration 12.5 s" in index.splitlines()[index.splitlines().index("<main>") + 1]
    assert "matplotlib" in index
    assert "best badness" in index
    assert "Distinct failures" in index
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", index)
    assert "<script" not in index


def test_each_road_has_a_page_with_its_files(
    written: tuple[Path, dict[str, str], dict[str, str]], roads: list[tuple[str, Road]]
) -> None:
    out, files, _ = written
    pages = sorted(n for n in files if re.fullmatch(r"cases/road-\d\d--[^/]+\.html", n))
    assert len(pages) == 2
    for (_label, road), name in zip(roads, pages, strict=True):
        folder = out / name.removesuffix(".html")
        assert read_road(folder / "road.json") == road
        assert len(read_road(folder / "road.sbst.json").points) == len(road.points)
        assert "Road {" in (folder / "road.wbt").read_text()
        page = files[name]
        for needle in ("run-m1.json", "run-m2.json", "series.svg", "Metrics", "enps drive"):
            assert needle in page, needle
        for link in re.findall(r' href="([^"#]+)"', page):  # links, not inline images
            assert (out / "cases" / link).resolve().exists(), link


def test_counterexample_pages_show_the_shrink_history(
    written: tuple[Path, dict[str, str], dict[str, str]],
) -> None:
    _, files, _ = written
    pages = [n for n in files if "--min." in n and n.endswith(".html")]
    assert len(pages) == 1
    assert "Shrink history" in files[pages[0]]
    assert "steps:" in files[pages[0]]


def test_runs_that_do_not_match_the_roads_are_refused(
    tmp_path: Path, roads: list[tuple[str, Road]], runs: dict[str, list[Run]],
    models: dict[str, Path],
) -> None:  # fmt: skip
    short = {"m1": runs["m1"][:1], "m2": runs["m2"]}
    with pytest.raises(EnpsInputError, match="m1: 1 run for 2 roads"):
        write_experiment_report(tmp_path, roads=roads, runs=short, models=models, meta={})
    assert not (tmp_path / "index.html").exists()
