"""``enps road check|convert|plot|generate``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pytest_enps.cli import main
from pytest_enps.roads import EPUCK, SBST, AmbieGenGenome, read_road, validate, write_road
from pytest_enps.roads.plot import road_svg

GENOME = AmbieGenGenome.from_lists([[0, 30, 0], [2, 0, 50], [0, 25, 0]])


@pytest.fixture
def road_file(tmp_path: Path) -> Path:
    return write_road(GENOME.decode(EPUCK), tmp_path / "road.txt")


def test_check_prints_verdict_and_features(
    road_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["road", "check", str(road_file)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "VALID"
    assert any(line.split()[0] == "MAX_CURV" for line in lines[1:])


@pytest.mark.parametrize("json_output", [[], ["--json"]])
def test_check_an_invalid_road_exits_1_as_a_ci_gate(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], json_output: list[str]
) -> None:
    path = tmp_path / "short.txt"
    path.write_text("50 50\n55 50\n")
    assert main(["road", "check", str(path), "--preset", "sbst", *json_output]) == 1
    out = capsys.readouterr().out
    if json_output:
        assert json.loads(out)["valid"] is False
    else:
        assert out.splitlines()[0] == "INVALID: The road is not long enough."


def test_check_json(road_file: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["road", "check", str(road_file), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["valid"] is True
    assert report["preset"] == "epuck"
    assert "DIR_COV" in report["features"]


def test_check_sbst_samples(shared_dir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sample = (
        shared_dir
        / "reference/roads/sbst/cps-tool-competition__sample_test_generators_data__test.0004.json"
    )
    assert main(["road", "check", str(sample), "--preset", "sbst"]) == 1
    assert capsys.readouterr().out.startswith("INVALID: The road is self-intersecting\n")


def test_units_ambiegen(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "raw.txt"
    path.write_text("100 100\n100 70\n")
    assert main(["road", "check", str(path), "--units", "ambiegen", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["features"]["length"] == pytest.approx(
        30 * EPUCK.scale
    )


@pytest.mark.parametrize(
    ("fmt", "suffix"), [("json", "json"), ("sbst", "json"), ("points", "txt"), ("wbt", "wbt")]
)
def test_convert(road_file: Path, tmp_path: Path, fmt: str, suffix: str) -> None:
    output = tmp_path / f"out.{suffix}"
    assert main(["road", "convert", str(road_file), "--to", fmt, "-o", str(output)]) == 0
    if fmt != "wbt":
        assert read_road(output) == read_road(road_file)
    else:
        assert 'controller "enps_controller"' in output.read_text()


def test_plot_writes_an_svg(road_file: Path, tmp_path: Path) -> None:
    output = tmp_path / "road.svg"
    assert main(["road", "plot", str(road_file), "-o", str(output)]) == 0
    text = output.read_text()
    assert text.startswith("<svg ")
    assert text.rstrip().endswith("</svg>")
    assert "VALID" in text


def test_svg_draws_trajectories() -> None:
    road = GENOME.decode(SBST)
    plain, with_one = road_svg(road), road_svg(road, trajectories=[road.spine_points[:10]])
    assert "#e41a1c" not in plain.lower()  # the first trajectory's colour
    assert "#e41a1c" in with_one.lower()


@pytest.mark.parametrize("genome", ["ambiegen", "kappa"])
def test_generate_writes_n_valid_reproducible_roads(tmp_path: Path, genome: str) -> None:
    for folder in ("a", "b"):
        args = ["road", "generate", "--genome", genome, "--seed", "7", "-n", "3", "--out"]
        assert main([*args, str(tmp_path / folder)]) == 0
    files = sorted((tmp_path / "a").iterdir())
    assert [file.name for file in files] == ["road_0001.json", "road_0002.json", "road_0003.json"]
    for file in files:
        road = read_road(file)
        assert validate(road).valid
        assert file.read_text() == (tmp_path / "b" / file.name).read_text()


def test_generate_sbst_format(tmp_path: Path) -> None:
    args = [
        "road",
        "generate",
        "--seed",
        "1",
        "-n",
        "2",
        "--out",
        str(tmp_path),
        "--format",
        "sbst",
    ]
    assert main([*args, "--preset", "sbst"]) == 0
    document = json.loads((tmp_path / "road_0002.json").read_text())
    assert document["id"] == 2
    assert document["is_valid"] is True


def test_unreadable_input_exits_two(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "bad.json"
    path.write_text('{"road_points": [[1, 2], [3, "x"]]}')
    assert main(["road", "check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "bad.json" in err
    assert "not a number" in err
    assert main(["road", "check", str(tmp_path / "missing.txt")]) == 2
