"""The paper's experiment: diverse road selection, the straight control, pass rates, and a tiny
end-to-end run (search with both models, pick, drive)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import EPUCK, Road, road_features, validate
from pytest_enps.search.experiment import (
    ANGLE_BIN_DEG,
    MAX_TURNS_BIN,
    ExperimentConfig,
    Pick,
    pass_rates,
    run_experiment,
    select_diverse,
    straight_control,
)
from pytest_enps.sim.shapes import curved_roads

MODELS = Path(__file__).parents[2] / "models"


def _pick(road: Road, source: str) -> Pick:
    features = road_features(road)
    return Pick("", road, source, int(features["turns"]), float(features["total_turning_deg"]))


@pytest.fixture(scope="module")
def candidates() -> list[Pick]:
    roads = curved_roads(30, seed=11, min_turning=0.0)
    return [_pick(road, f"t/{i}") for i, road in enumerate(roads)]


def _cell(pick: Pick) -> tuple[int, int]:
    return min(pick.turns, MAX_TURNS_BIN), int(pick.total_turning_deg // ANGLE_BIN_DEG)


def test_every_occupied_cell_is_represented_before_any_repeats(candidates: list[Pick]) -> None:
    cells = {_cell(p) for p in candidates}
    assert len(cells) >= 4, "the fixture should span several cells"
    chosen = select_diverse(candidates, len(cells))
    assert {_cell(p) for p in chosen} == cells
    assert len(chosen) == len(cells)


def test_fewer_picks_than_cells_spread_over_turn_counts(candidates: list[Pick]) -> None:
    turn_counts = {min(p.turns, MAX_TURNS_BIN) for p in candidates}
    chosen = select_diverse(candidates, len(turn_counts))
    assert {min(p.turns, MAX_TURNS_BIN) for p in chosen} == turn_counts


def test_selection_is_ordered_deterministic_and_has_no_duplicates(
    candidates: list[Pick],
) -> None:
    doubled = candidates + [_pick(p.road, p.source + "-again") for p in candidates]
    chosen = select_diverse(doubled, 100)
    assert len(chosen) == len(candidates)  # the copies count once
    assert all(not p.source.endswith("-again") for p in chosen)  # the first occurrence wins
    keys = [(p.turns, p.total_turning_deg) for p in chosen]
    assert keys == sorted(keys)
    assert [p.source for p in select_diverse(doubled, 7)] == [
        p.source for p in select_diverse(doubled, 7)
    ]
    assert len(select_diverse(doubled, 7)) == 7


def test_straight_control_is_a_valid_straight_road_of_the_asked_length() -> None:
    road = straight_control(1.5)
    assert validate(road)
    assert road.length == pytest.approx(1.5)
    assert road_features(road)["total_turning_deg"] == pytest.approx(0.0, abs=1e-9)
    assert validate(straight_control(0.0))  # clamped to the preset's minimum
    assert straight_control(1e9).length < EPUCK.map_size


def test_pass_rates_count_curved_roads_and_the_control(candidates: list[Pick]) -> None:
    class FakeRun:
        def __init__(self, outcome: str) -> None:
            self.outcome = outcome
            self.passed = outcome == "PASS"

    control = Pick("straight", straight_control(1.0), "control", 0, 0.0)
    gentle = Pick("g", control.road, "x", 1, 30.0)
    sharp = Pick("s", control.road, "y", 2, 200.0)
    runs = {"m1": [FakeRun("PASS"), FakeRun("PASS"), FakeRun("FAIL")]}
    table = pass_rates([control, gentle, sharp], runs)  # type: ignore[arg-type]
    assert table["m1"] == {
        "roads": 3,
        "passed": 2,
        "curved_roads": 1,
        "curved_passed": 0,
        "curved_pass_rate": 0.0,
        "control": "PASS",
    }


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"preset": "huge"}, "unknown preset 'huge'"),
        ({"population": 10}, "multiple of 4"),
        ({"roads": 0}, "--roads must be at least 1"),
        ({"population": 0}, "--population must be at least 1, got 0"),
        ({"generations": 0}, "--generations must be at least 1, got 0"),
        ({"oob_tolerance": -1.0}, "--oob-tolerance must be a fraction between 0 and 1, got -1"),
        ({"models": {}}, "at least one model"),
    ],
)
def test_bad_configuration_is_refused_before_any_work(
    tmp_path: Path, changes: dict[str, object], message: str
) -> None:
    settings: dict[str, object] = {"models": {"m1": MODELS / "m1.pep"}, "out": tmp_path / "o"}
    settings.update(changes)
    with pytest.raises(EnpsInputError, match=message):
        ExperimentConfig(**settings)  # type: ignore[arg-type]
    assert not (tmp_path / "o").exists()


def test_tiny_experiment_reproduces_the_straight_road_finding(tmp_path: Path) -> None:
    config = ExperimentConfig(
        models={"m1": MODELS / "m1.pep", "m2": MODELS / "m2.pep"},
        out=tmp_path,
        preset="quick",
        population=8,
        generations=2,
        roads=4,
        backend="serial",
        record_variables=False,
    )
    result = run_experiment(config)
    assert set(result.searches) == {"m1", "m2"}
    assert all((path / "summary.json").is_file() for path in result.searches.values())
    assert result.picks[0].source == "control"
    assert 2 <= len(result.picks) <= 5
    for label in ("m1", "m2"):
        runs = result.runs[label]
        assert len(runs) == len(result.picks)
        assert runs[0].passed, f"{label} must pass the straight control"
    rates = result.meta["pass_rates"]
    # the paper's finding: M1 fails most curved roads, M2 keeps the lane on every road
    assert rates["m1"]["curved_roads"] >= 2
    assert 2 * rates["m1"]["curved_passed"] < rates["m1"]["curved_roads"]
    assert rates["m2"]["passed"] == rates["m2"]["roads"]
    # the same seed gives the same picks
    again = run_experiment(config)
    assert [p.source for p in again.picks] == [p.source for p in result.picks]
    for a, b in zip(again.runs["m1"], result.runs["m1"], strict=True):
        assert a.outcome == b.outcome
        assert np.array_equal(a.poses, b.poses)


def _lines_but_generated(path: Path) -> list[str]:
    return [line for line in path.read_text().splitlines()
            if not line.startswith('<p class="generated">generated ')]  # fmt: skip


def test_cli_writes_the_report_and_prints_the_pass_rates(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import json
    import re

    from pytest_enps.cli import main

    out = tmp_path / "paper"
    models = [str(MODELS / "m1.pep"), str(MODELS / "m2.pep")]
    arguments = ["--population", "8", "--generations", "2", "--roads", "3", "--backend", "serial"]
    command = ["experiment", "--models", *models, "--out", str(out), *arguments]
    assert main(command) == 0
    printed = capsys.readouterr().out.splitlines()
    assert printed[0].startswith("m1: passed ")
    assert "straight PASS" in printed[0]
    assert printed[1].startswith("m2: passed ")
    assert printed[2] == f"report → {out / 'index.html'}"
    summary = json.loads((out / "experiment.json").read_text())
    assert next(road["source"] for road in summary["roads"]) == "control"
    rates = summary["pass_rates"]
    assert set(rates) == {"m1", "m2"}
    assert 2 * rates["m1"]["curved_passed"] < rates["m1"]["curved_roads"]  # M1 fails most
    assert rates["m2"]["passed"] == rates["m2"]["roads"]  # M2 keeps the lane
    page = (out / "index.html").read_text()
    assert "enps experiment --models" in page  # the command that reproduces it
    table = re.findall(r'<tr><td><b>(m\d)</b></td><td class="num">(\d+) / (\d+)</td>', page)
    assert table == [(m, str(rates[m]["passed"]), str(rates[m]["roads"])) for m in ("m1", "m2")]

    # a smaller run there replaces the earlier one's files instead of mixing with them
    smaller = ["--population", "4", "--generations", "1", "--roads", "1", "--backend", "serial"]
    command = [*command[:6], *smaller, "--oob-tolerance", "0.5"]
    assert main(command) == 0
    for label in ("m1", "m2"):
        assert len(list((out / "search" / label).glob("test.*.json"))) == 4
    small = json.loads((out / "experiment.json").read_text())
    assert small["candidates"] <= 8
    assert len(list((out / "cases").glob("road-*.html"))) == len(small["roads"]) == 2
    straight = (out / "cases" / "road-00--straight.html").read_text()
    replays = re.findall(r"enps drive [^\n<]+", straight)
    assert len(replays) == 2  # one per model, each with the experiment's tolerance
    assert all(line.endswith("--oob-tolerance 0.5") for line in replays)
    first_index = _lines_but_generated(out / "index.html")
    pages = sorted(p.name for p in (out / "cases").iterdir())

    # the same command again, into the same folder: the same report but for its generated line
    assert main(command) == 0
    assert _lines_but_generated(out / "index.html") == first_index
    again = json.loads((out / "experiment.json").read_text())
    assert {**again, "timing": None} == {**small, "timing": None}
    assert isinstance(again["timing"]["elapsed_seconds"], float)
    assert sorted(p.name for p in (out / "cases").iterdir()) == pages


def test_an_output_folder_of_other_files_is_refused_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from pytest_enps.cli import main

    (tmp_path / "afile").write_text("")
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep me")
    refusals = (("afile", "afile: not a folder"),
                ("mine", "holds files an experiment did not write (notes.txt)"))  # fmt: skip
    for out, message in refusals:
        assert main(["experiment", "--models", str(MODELS / "m1.pep"), "--out",
                     str(tmp_path / out), "--backend", "serial"]) == 2  # fmt: skip
        error = capsys.readouterr().err
        assert message in error
        assert error.count("\n") == 1
    assert sorted(p.name for p in (tmp_path / "mine").iterdir()) == ["notes.txt"]


def test_an_unreachable_scheduler_keeps_the_earlier_experiment(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("distributed")
    from pytest_enps.cli import main

    (tmp_path / "experiment.json").write_text("{}")
    (tmp_path / "search").mkdir()
    (tmp_path / "search" / "summary.json").write_text("{}")
    assert main(["experiment", "--models", str(MODELS / "m1.pep"), "--out", str(tmp_path),
                 "--scheduler", "tcp://127.0.0.1:1"]) == 2  # fmt: skip
    error = capsys.readouterr().err
    assert "cannot reach dask scheduler tcp://127.0.0.1:1" in error
    assert error.count("\n") == 1
    assert (tmp_path / "experiment.json").read_text() == "{}"
    assert (tmp_path / "search" / "summary.json").exists()


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--preset", "huge"], "unknown preset 'huge'"),
        (["--population", "6"], "multiple of 4"),
        (
            ["--population", "0", "--generations", "0"],
            "--population: expected a whole number from 4 to 100000, got '0'",
        ),
        (
            ["--oob-tolerance", "-1"],
            "--oob-tolerance: expected a decimal number in [0, 1), got '-1'",
        ),
        (["--models", "nope.pep"], "nope.pep: no such file"),
        (["--models", "models/m1.pep", "models/m1.pep"], "two models are both called 'm1'"),
    ],
)
def test_cli_bad_arguments_fail_in_one_line_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], arguments: list[str], message: str
) -> None:
    from pytest_enps.cli import main

    out = tmp_path / "out"
    models = ["--models", str(MODELS / "m1.pep")] if "--models" not in arguments else []
    arguments = [str(MODELS.parent / a) if a.startswith("models/") else a for a in arguments]
    assert main(["experiment", *models, *arguments, "--out", str(out)]) == 2
    error = capsys.readouterr().err
    assert message in error
    assert error.count("\n") == 1
    assert not out.exists()
