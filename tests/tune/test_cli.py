"""``enps tune``: one-line errors before any work, and a run from the command line whose
training suite is a corpus and whose Weights.txt ``enps drive`` reads."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pytest_enps.cli import main
from pytest_enps.roads import write_road
from pytest_enps.sim.shapes import curved_roads

MODELS = Path(__file__).parents[2] / "models"


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--params", "speed=0:1"], "unknown parameter 'speed': the binding sets only these"),
        (["--params", "cruiseSpeed=2:1"], "cruiseSpeed=2:1: LO must be below HI"),
        (["--params", "cruiseSpeed=1:1"], "cruiseSpeed=1:1: LO must be below HI"),
        (["--params", "cruiseSpeed"], "expected NAME=LO:HI"),
        (["--params", "extra=0:1", "--weights", "W.txt"], "has no constant 'extra'"),
        (["--weights", "W.txt"], "'extra', which model"),  # set by the file, not tuned
        (["--weights", "none.txt"], "none.txt"),
        (["--train-random", "0"], "the training suite is empty"),
        (["--held-out", "0"], "--held-out must be at least 1, got 0"),
        (["--budget", "0"], "--budget: expected a whole number from 1 to 10000000, got '0'"),
        (["--budget", "5"], "--budget 5 is less than one generation (12)"),
        (["--objectives", "time", "badness", "--population", "6"], "multiple of 4 for NSGA-II"),
        (["--objectives", "speed"], "unknown objective 'speed' (known: badness, failures,"),
        (["--sigma", "0"], "--sigma must be positive"),
        (["--oob-tolerance", "1"], "--oob-tolerance: expected a decimal number in [0, 1)"),
        (["--corpus", "nowhere"], "--corpus nowhere: not a folder"),
        (["--campaign", "nowhere"], "nowhere: not an enps search campaign folder"),
        (["--backend", "serial", "--workers", "2"], "--workers does not apply"),
        (["--seed", "-1"], "--seed: expected a whole number from 0 to 4294967295"),
    ],
)
def test_bad_input_is_one_line_before_any_work(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
    arguments: list[str], message: str,
) -> None:  # fmt: skip
    monkeypatch.chdir(tmp_path)
    (tmp_path / "W.txt").write_text("cruiseSpeed = 0.5\nextra = 2\n")
    status = main(["tune", str(MODELS / "m1.pep"), "--out", "out", *arguments])
    error = capsys.readouterr().err
    assert status == 2
    assert message in error
    assert error.count("\n") == 1
    assert not (tmp_path / "out").exists()


def test_unknown_model(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tune", str(tmp_path / "nope.pep"), "--out", str(tmp_path / "o")]) == 2
    assert "nope.pep: no such file" in capsys.readouterr().err


def test_a_run_trains_on_the_models_corpus(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(tmp_path)
    road = curved_roads(1, seed=5)[0]
    (tmp_path / "enps-corpus").mkdir()
    write_road(road, tmp_path / "enps-corpus" / "keeps_lane--m1--s7--0123456789ab.json")
    write_road(road, tmp_path / "enps-corpus" / "keeps_lane--m2--s7--0123456789ab.json")
    arguments = ["--params", "cruiseSpeed=0.2:1.5", "weightLeft1=2:30", "--budget", "4",
                 "--population", "4", "--train-random", "0", "--held-out", "2",
                 "--search-budget", "4", "--grid", "0", "--backend", "serial"]  # fmt: skip
    assert main(["tune", str(MODELS / "m1.pep"), "--out", "out", *arguments]) == 0
    line = capsys.readouterr().out
    assert line.startswith("cma-es on m1.pep: held-out ")
    assert "out/Weights.txt" in line
    summary = json.loads((tmp_path / "out" / "tune.json").read_text())
    assert summary["rounds"][0]["train_roads"] == 1  # the m1 corpus road only
    train = json.loads((tmp_path / "out" / "checkpoint.json").read_text())["train"]
    assert train[0]["seed"] == 7
    assert train[0]["source"].endswith("--m1--s7--0123456789ab.json")
    weights = str(tmp_path / "out" / "Weights.txt")
    road_file = str(tmp_path / "enps-corpus" / "keeps_lane--m1--s7--0123456789ab.json")
    assert main(["drive", str(MODELS / "m1.pep"), "--road", road_file, "--weights", weights,
                 "--seed", "7"]) in (0, 1)  # fmt: skip
    assert capsys.readouterr().out.startswith(("PASS", "FAIL"))
    # a second run into the same folder is refused; --resume finishes it again, unchanged
    assert main(["tune", str(MODELS / "m1.pep"), "--out", "out", *arguments]) == 2
    assert "holds another tuning run" in capsys.readouterr().err
    assert main(["tune", str(MODELS / "m1.pep"), "--out", "out", *arguments, "--resume"]) == 0
    again = json.loads((tmp_path / "out" / "tune.json").read_text())
    assert again["held_out"] == summary["held_out"]
