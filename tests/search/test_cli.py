"""``enps search`` and ``enps shrink`` with the real closed loop (tiny budgets), and their
one-line errors before any work starts."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pytest_enps.cli import main

MODELS = Path(__file__).parents[2] / "models"


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--population", "10"], "multiple of 4"),
        (["--budget-evals", "-3"], "budget-evals must be positive"),
        (["--scheduler", "tcp://127.0.0.1:1"], "cannot reach dask scheduler tcp://127.0.0.1:1"),
    ],
)
def test_bad_arguments_fail_in_one_line_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], arguments: list[str], message: str
) -> None:
    out = tmp_path / "out"
    status = main(["search", str(MODELS / "m1.pep"), "--out", str(out), *arguments])
    error = capsys.readouterr().err
    assert status == 2
    assert message in error
    assert error.count("\n") == 1
    assert not out.exists()


def test_unknown_model(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["search", str(tmp_path / "nope.pep"), "--out", str(tmp_path / "o")]) == 2
    assert "nope.pep: no such file" in capsys.readouterr().err


def test_search_then_shrink_with_the_closed_loop(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "m1"
    arguments = ["--population", "8", "--generations", "2", "--seed", "1", "--minimise", "1"]
    model = str(MODELS / "m1.pep")
    assert main(["search", model, "--out", str(out), "--backend", "serial", *arguments]) == 0
    line = capsys.readouterr().out
    assert "nsga2 on m1.pep: 16 tests" in line
    summary = json.loads((out / "summary.json").read_text())
    assert summary["failures"] > 0  # M1 fails most roads (the paper's finding)
    (counterexample,) = summary["counterexamples"]
    assert (out / "counterexamples" / f"min.{counterexample['test_id']:04d}.json").is_file()
    failing = out / f"test.{summary['distinct_failure_tests'][0]:04d}.json"
    minimal = tmp_path / "min.json"
    assert main(["shrink", model, "--road", str(failing), "--out", str(minimal)]) == 0
    report = json.loads(minimal.read_text())
    assert report["test_outcome"] == "FAIL"
    assert report["minimised"]["runs"] > 1
    assert report["minimised"]["after"]["segments"] <= report["minimised"]["before"]["segments"]
    # resuming a finished campaign changes nothing
    assert (
        main(["search", model, "--out", str(out), "--backend", "serial", "--resume", *arguments])
        == 0
    )
    again = json.loads((out / "summary.json").read_text())
    assert {k: v for k, v in again.items() if k != "timing"} == {
        k: v for k, v in summary.items() if k != "timing"
    }
