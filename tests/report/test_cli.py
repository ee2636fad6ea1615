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
    assert index.count("<svg") == 3  # progress, Pareto front, failures over evaluations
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
