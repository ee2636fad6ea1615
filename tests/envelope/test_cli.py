"""``enps envelope``: bad input in one line (exit 2, nothing written), --list, a whole run."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from pytest_enps.envelope import read_envelope
from pytest_enps.envelope.page import heat_map_svg
from pytest_enps.envelope.parameters import PARAMETERS
from tests.cli.walk import invoke

MODELS = Path(__file__).parents[2] / "models"
M1, M2 = str(MODELS / "m1.pep"), str(MODELS / "m2.pep")


def _refused(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str], folder: Path
) -> None:
    before = sorted(folder.rglob("*"))
    result = invoke(argv, capsys)
    assert result.status == 2, result
    assert result.out == ""
    assert result.err.startswith("enps: "), result.err
    assert result.err.count("\n") == 1, result.err
    assert message in result.err, result.err
    assert sorted(folder.rglob("*")) == before


AXES = ["--x", "radius", "--y", "angle"]


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--x", "radus", "--y", "angle"], "--x: unknown parameter 'radus' (did you mean"),
        (["--x", "radius", "--y", "cruse"], "did you mean 'cruise'?"),
        ([*AXES, "--range-x", "0.3:0.1"], "--range-x: LO must be below HI"),
        ([*AXES, "--range-y", "0:400"], "--range-y: angle expected a decimal number in [-300"),
        ([*AXES, "--range-x", "0.1"], "--range-x: expected LO:HI"),
        ([*AXES, "--grid", "1"], "--grid: expected a whole number from 2 to 64"),
        ([*AXES, "--grid", "65"], "--grid: expected a whole number from 2 to 64"),
        (["--x", "radius", "--y", "radius"], "--x and --y are both 'radius'"),
        ([*AXES, "--set", "angle=30"], "--set: angle is an axis of the map"),
        ([*AXES, "--set", "cruise=7"], "--set: cruise expected a decimal number in [0.05, 6.28]"),
        (["--x", "radius"], "--y is required for a map"),
    ],
)  # fmt: skip
def test_bad_map_input_is_one_line_exit_2(
    extra: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _refused(["envelope", M2, *extra, "--out", str(tmp_path / "out")], message, capsys, tmp_path)


def test_a_map_needs_a_model_an_output_and_distinct_labels(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = str(tmp_path / "out")
    _refused(
        ["envelope", "--x", "radius", "--y", "angle", "--out", out],
        "name at least one MODEL.pep",
        capsys,
        tmp_path,
    )
    _refused(
        ["envelope", M2, "--x", "radius", "--y", "angle"],
        "--out is required for a map",
        capsys,
        tmp_path,
    )
    copy = tmp_path / "other" / "m2.pep"
    copy.parent.mkdir()
    copy.write_text(Path(M2).read_text())
    _refused(
        ["envelope", M2, str(copy), "--x", "radius", "--y", "angle", "--out", out],
        "both called 'm2'",
        capsys,
        tmp_path,
    )


def test_an_unwritable_output_folder_is_refused_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    plain = tmp_path / "plain.txt"
    plain.write_text("x\n")
    argv = ["envelope", M2, "--x", "radius", "--y", "angle", "--out"]
    _refused([*argv, str(plain / "out")], "is a file, not a folder", capsys, tmp_path)
    # as root every folder is writable: the permission check itself, with access refused
    monkeypatch.setattr("pytest_enps.files._can_write", lambda folder: False)
    _refused(
        [*argv, str(tmp_path / "out")],
        f"--out: {tmp_path / 'out'}: {tmp_path} is not writable",
        capsys,
        tmp_path,
    )


def test_bad_cell_input_is_one_line_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _refused(
        ["envelope", M2, "--cell", "radius"],
        "--cell: expected NAME=VALUE, got 'radius'",
        capsys,
        tmp_path,
    )
    _refused(["envelope", M2, "--cell", "raduis=0.1"], "did you mean 'radius'?", capsys, tmp_path)
    _refused(
        ["envelope", M2, M1, "--cell", "radius=0.1"],
        "--cell drives one model; 2 given",
        capsys,
        tmp_path,
    )
    _refused(
        ["envelope", M2, "--cell", "radius=0.1", "--out", str(tmp_path / "o")],
        "drop --out",
        capsys,
        tmp_path,
    )


def test_list_names_every_parameter_with_unit_default_and_range(
    capsys: pytest.CaptureFixture[str],
) -> None:
    result = invoke(["envelope", "--list"], capsys)
    assert result.status == 0
    for p in PARAMETERS.values():
        line = (
            rf"^{p.name} +{re.escape(p.unit)} +default {p.short(p.default)}, mapped "
            rf"{p.short(p.low)}:{p.short(p.high)} \(takes {re.escape(p.limits.describe())}\)$"
        )
        assert re.search(line, result.out, re.M), p.name
    assert "default none, mapped none:ps7 (takes one of none|ps0|" in result.out
    assert "obstacle_size   m          default 0, mapped 0.005:0.08 (takes 0 or a " in result.out


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--set", "right_gain=1.8"], "a corner of the map: noise=0.0, wheel_asymmetry=0.5, "
         "right_gain=1.8: right_gain must be in [0, 2], got 2.25"),
        (["--set", "obstacle=sphere"],
         "--set: obstacle expected one of box|cylinder, got 'sphere'"),
        (["--range-y", "0.5:1.5"],
         "--range-y: wheel_asymmetry expected a decimal number in [-1, 1]"),
    ],
)  # fmt: skip
def test_a_scenario_value_out_of_range_is_one_line_before_any_episode(
    extra: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["envelope", M2, "--x", "noise", "--y", "wheel_asymmetry", "--out", str(tmp_path / "o")]
    _refused([*argv, *extra], message, capsys, tmp_path)


def test_a_cell_out_of_the_scenarios_ranges_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cell = ["envelope", M2, "--cell"]
    _refused([*cell, "wheel_asymmetry=-0.5", "left_gain=1.7"],
             "--cell: wheel_asymmetry=-0.5, left_gain=1.7: left_gain must be in [0, 2], got 2.125",
             capsys, tmp_path)  # fmt: skip
    _refused([*cell, "noise=21"], "--cell: noise expected a decimal number in [0, 20]", capsys,
             tmp_path)  # fmt: skip
    _refused([*cell, "dead_sensor=3"], "dead_sensor expected one of none|ps0", capsys, tmp_path)


def test_a_run_writes_json_a_heat_map_per_model_and_a_self_contained_page(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "env"
    argv = [
        "envelope",
        M2,
        M1,
        "--x",
        "width",
        "--y",
        "angle",
        "--grid",
        "2",
        "--range-x",
        "0.084:0.19",
        "--range-y",
        "15:30",
        "--refine",
        "1",
        "--out",
        str(out),
    ]
    result = invoke(argv, capsys, seconds=60)
    assert result.status == 0, result.err
    assert (
        result.out.splitlines()[0] == "m2: 2 of 4 cells fail (2 FAIL, 2 PASS), 2 boundary crossings"
    )
    assert "  replay: enps envelope " in result.out
    assert result.out.endswith(f"wrote {out / 'index.html'}\n")
    assert sorted(p.name for p in out.iterdir()) == [
        "envelope.json",
        "index.html",
        "m1.svg",
        "m2.svg",
    ]
    document = json.loads((out / "envelope.json").read_text())
    assert [m["label"] for m in document["models"]] == ["m2", "m1"]
    assert document["x"] == {"name": "width", "unit": "m", "low": 0.084, "high": 0.19, "count": 2,
                             "values": [0.084, 0.19]}  # fmt: skip
    svg = (out / "m2.svg").read_text()
    for text in ("road width (m)", "turn angle A (deg)", "PASS", "FAIL", "boundary (bisected)"):
        assert f"<!-- {text} -->" in svg, text  # glyphs are paths; matplotlib names each text
    page = (out / "index.html").read_text()
    assert page.count("<svg") == 2
    assert 'href="m2.svg"' in page
    assert 'href="envelope.json"' in page
    assert not re.search(r"(src|href)=\"(https?:)?//", page)  # nothing fetched
    # the JSON holds all a heat map needs: drawn again from it, the same bytes
    spec, maps = read_envelope(out / "envelope.json")
    assert heat_map_svg(spec, maps[0]) + "\n" == svg
