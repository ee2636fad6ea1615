"""``enps report RUN_DIR... [--out DIR] [--model M.pep]``."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from pytest_enps.cli import main


def test_report_compares_campaigns_and_drives_counterexamples_again(
    campaigns: dict[str, Path], models: dict[str, Path], tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:  # fmt: skip
    out = tmp_path / "report"
    args = ["report", str(campaigns["nsga2"]), str(campaigns["random"]), "--out", str(out)]
    assert main([*args, "--model", str(models["m1"])]) == 0
    assert capsys.readouterr().out.strip() == f"wrote {out / 'index.html'}"
    index = (out / "index.html").read_text()
    assert "nsga2 on m1.pep" in index
    assert "random on m1.pep" in index
    # progress, Pareto front, failures over evaluations, and the counterexample's thumbnail
    assert index.count("<svg") == 4
    pages = list((out / "cases").glob("*.html"))
    assert len(pages) == 1  # the one minimised counterexample (random search minimised none)
    page = pages[0].read_text()
    assert "run-m1.json" in page
    assert "Shrink history" in page
    assert "IR rays" not in index
    assert re.search(r"enps drive \S+m1\.pep --road \S+min\.\d{4}\.json --seed \d+", page)


def test_without_the_model_the_counterexample_page_has_the_road_only(
    campaigns: dict[str, Path], tmp_path: Path
) -> None:
    assert main(["report", str(campaigns["nsga2"]), "--out", str(tmp_path)]) == 0
    (page,) = (tmp_path / "cases").glob("*.html")
    text = page.read_text()
    assert "Pass --model" in text
    assert "run-m1.json" not in text
    assert "FAIL" in text


@pytest.mark.parametrize("bad", ["missing", "not-a-run", "broken-summary", "model"])
def test_bad_input_is_one_line_and_exit_2(
    bad: str, campaigns: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = tmp_path / bad
    args = ["report", str(run), "--out", str(tmp_path / "out")]
    if bad == "not-a-run":
        run.mkdir()
    elif bad == "broken-summary":
        run.mkdir()
        (run / "summary.json").write_text("{")
    elif bad == "model":
        args = ["report", str(campaigns["random"]), "--model", str(tmp_path / "none.pep")]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("enps: ")
    assert err.count("\n") == 1
    assert not (tmp_path / "out").exists()


def _copy(campaign: Path, tmp_path: Path) -> Path:
    import shutil

    return Path(shutil.copytree(campaign, tmp_path / "campaign"))


def _edit(path: Path, **changes: object) -> None:
    import json

    document = json.loads(path.read_text())
    document.update(changes)
    path.write_text(json.dumps(document))


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        ("best_badness", "summary.json: 'best_badness' should be a finite number, got 'high'"),
        ("test_id", "test.0001.json: 'id' should be a test id, got 'abc'"),
        ("counterexample", "min.0"),
        ("no_tests", "summary.json: the campaign evaluated no test"),
        ("stale_test", "summary.json counts 8 evaluations but the folder holds 9 test.*.json"),
        ("other_model", "m2.pep: no campaign was run with m2.pep (they used m1.pep)"),
        ("out_is_a_file", "afile: not a folder"),
    ],
)
def test_damaged_campaigns_and_unusable_options_are_one_line_and_exit_2(
    damage: str, message: str, campaigns: dict[str, Path], models: dict[str, Path],
    tmp_path: Path, capsys: pytest.CaptureFixture[str],
) -> None:  # fmt: skip
    run = _copy(campaigns["nsga2"], tmp_path)
    out = tmp_path / "out"
    extra: list[str] = []
    if damage == "best_badness":
        _edit(run / "summary.json", best_badness="high")
    elif damage == "test_id":
        _edit(run / "test.0001.json", id="abc")
    elif damage == "counterexample":
        (minimal,) = (run / "counterexamples").glob("min.*.json")
        minimal.write_text('{"neither": "genome nor points"}')
        message = f"{minimal}: the document has neither a genome nor road_points"
    elif damage == "no_tests":
        for path in run.glob("test.*.json"):
            path.unlink()
        _edit(run / "summary.json", evaluations=0)
    elif damage == "stale_test":
        (run / "test.0009.json").write_text((run / "test.0001.json").read_text())
    elif damage == "other_model":
        extra = ["--model", str(models["m2"])]
    elif damage == "out_is_a_file":
        out = tmp_path / "afile"
        out.write_text("")
    assert main(["report", str(run), "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("enps: ")
    assert err.count("\n") == 1, err
    assert message in err
    assert not (tmp_path / "out").exists()


def test_the_report_drives_counterexamples_with_the_campaigns_tolerance(
    models: dict[str, Path], tmp_path: Path
) -> None:
    import json

    from pytest_enps.search import SearchConfig, SimEvaluator, search
    from pytest_enps.search.executors import SerialExecutor

    evaluator = SimEvaluator.for_model(models["m1"], oob_tolerance=0.5)
    config = SearchConfig(population=4, budget_evals=8, seed=1, minimise=1)
    summary = search(config, evaluator, tmp_path / "run", executor=SerialExecutor()).summary
    assert summary["evaluator_settings"]["oob_tolerance"] == 0.5
    (entry,) = summary["counterexamples"]
    out = tmp_path / "report"
    assert (
        main(["report", str(tmp_path / "run"), "--out", str(out), "--model", str(models["m1"])])
        == 0
    )
    (page,) = (out / "cases").glob("*.html")
    (run_file,) = (out / "cases").glob("*/run-m1.json")
    redriven = json.loads(run_file.read_text())
    # the page's run is the campaign's: same verdict at the same point
    assert (redriven["outcome"], redriven["description"]) == (
        entry["failure"].split(":")[0],
        entry["description"],
    )
    assert "--oob-tolerance 0.5" in page.read_text()
