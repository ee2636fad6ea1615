"""``enps run``: traces, PeP's flags and layout, exit codes and one-line errors."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from pytest_enps.cli import main

MODEL = """
demo = {
    H = {m1, m2};
    structure = [m1 [m2 ]m2 ]m1;
    m1 = { var = {x, y}; E = {e}; pr = {x + 1 [e -> ] 1|x + 1|y}; var0 = (1, 0); E0 = (5); };
    m2 = { var = {z}; pr = {z * 3 -> 2|z + 1|y}; var0 = (1); };
}
"""


@pytest.fixture
def model(tmp_path: Path) -> Path:
    path = tmp_path / "demo.pep"
    path.write_text(MODEL)
    return path


def test_csv_trace_has_header_initial_row_and_repr_floats(
    model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "t.csv"
    assert main(["run", str(model), "--steps", "2", "--csv", str(out)]) == 0
    rows = list(csv.reader(out.open()))
    assert rows[0] == ["step", "x", "y", "z", "e"]
    assert rows[1] == ["0", "1.0", "0.0", "1.0", "5.0"]
    # step 1: x consumed -> (1+1)/2 = 1.0; y = 0 + 1.0 + (3/3)*1 = 2.0; z = (2/3)*3 = 2.0
    assert rows[2] == ["1", "1.0", "2.0", "2.0", "5.0"]
    assert len(rows) == 4
    assert capsys.readouterr().out == ""


def test_trace_goes_to_stdout_without_csv(model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", str(model), "-n", "1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines == ["step,x,y,z,e", "0,1.0,0.0,1.0,5.0", "1,1.0,2.0,2.0,5.0"]


def test_pep_style_invocation_and_layout(
    model: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    assert main([str(model), "-n", "1", "--csv", "--format", "pep"]) == 0
    (written,) = tmp_path.glob("pep_*.csv")
    assert written.read_text().splitlines() == [
        "PeP csv output. Format = STEP_NR VARIABLE_COLUMNS EMPTY_COLUMN ENZYME_COLUMNS",
        "step, x, y, z, ,e",
        "1, 1, 0, 1, ,5",
        "1, 1.0, 2.0, 2.0, ,5",
    ]


def test_batch_adds_instance_column(model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", str(model), "-n", "1", "--batch", "2"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "instance,step,x,y,z,e"
    assert lines[1:] == [
        "0,0,1.0,0.0,1.0,5.0",
        "1,0,1.0,0.0,1.0,5.0",
        "0,1,1.0,2.0,2.0,5.0",
        "1,1,1.0,2.0,2.0,5.0",
    ]


def test_steps_are_required(model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", str(model)]) == 2
    assert "--steps" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            "demo = { H = {m}; structure = [m ]m; m = { var = {x}; pr = {x +* 1 -> 1|x}; }; }",
            ":1:64: `*` needs an operand on its left",
        ),
        ("", ":1:1: empty file"),
        ("demo = { H = {m}; m = { var = {x}; }; }", "missing `structure"),
    ],
    ids=["operator", "empty", "structure"],
)
def test_bad_model_is_one_line_with_position(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, expected: str
) -> None:
    path = tmp_path / "bad.pep"
    path.write_text(text)
    assert main(["run", str(path), "-n", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith(f"enps: {path}")
    assert expected in err


def test_missing_file(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "no/such.pep", "-n", "1"]) == 2
    assert capsys.readouterr().err == "enps: no/such.pep: no such file\n"


def test_runtime_error_keeps_completed_rows(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "div.pep"
    path.write_text(
        "d = { H = {m, k}; structure = [m [k ]k ]m;\n"
        "  m = { var = {x}; pr = {x + 1 -> 1|x}; var0 = (0); };\n"
        "  k = { var = {y}; pr = {1 / (x - 3) + y * 0 -> 1|y}; };\n"
        "}\n"
    )
    out = tmp_path / "t.csv"
    assert main(["run", str(path), "-n", "10", "--csv", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"enps: {path}:3:")
    assert (
        "division by zero in membrane `k` program 1 `1 / (x - 3) + y * 0 -> 1|y` at step 4" in err
    )
    rows = list(csv.reader(out.open()))
    assert [row[0] for row in rows] == ["step", "0", "1", "2", "3"]  # completed steps kept
    assert rows[-1][1] == "3.0"


def test_nan_mode_reports_nonfinite_variables(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "div.pep"
    path.write_text(
        "d = { H = {m}; structure = [m ]m; m = { var = {x, y}; "
        "pr = {1 / x -> 1|y}; var0 = (0); }; }"
    )
    assert main(["run", str(path), "-n", "2", "--on-error", "nan"]) == 0
    captured = capsys.readouterr()
    assert "`y` is not finite from step 1" in captured.err
    assert captured.out.splitlines()[-1] == "2,0.0,inf"


def test_strict_turns_warnings_into_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "far.pep"
    path.write_text(
        "f = { H = {a, b, c}; structure = [a [b [c ]c ]b ]a;"
        " a = { var = {x}; var0 = (1); }; b = { var = {y}; };"
        " c = { var = {z}; pr = {z + 1 -> 1|x}; }; }"
    )
    assert main(["run", str(path), "-n", "1"]) == 0
    assert "warning" in capsys.readouterr().err
    assert main(["run", str(path), "-n", "1", "--strict"]) == 2
    assert "under --strict" in capsys.readouterr().err
