from __future__ import annotations

import json
from pathlib import Path

import pytest

from pytest_enps.cli import main
from pytest_enps.roads import write_road
from pytest_enps.sim.shapes import curved_roads

MODELS = Path(__file__).parents[2] / "models"


@pytest.fixture(scope="module")
def road_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_road(curved_roads(1, seed=2023)[0], tmp_path_factory.mktemp("r") / "road.json")


def test_drive_prints_one_line_and_writes_json_and_svg(
    road_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out, svg = tmp_path / "run.json", tmp_path / "run.svg"
    args = ["drive", str(MODELS / "m1.pep"), "--road", str(road_file), "--seed", "0"]
    status = main([*args, "--json", str(out), "--plot", str(svg)])
    line = capsys.readouterr().out.strip()
    assert status == 1
    assert line.startswith("FAIL: drove off the road at ")
    assert line.endswith(" %")
    data = json.loads(out.read_text())
    for key in ("outcome", "description", "progress", "max_oob", "steps", "sim_time", "trajectory"):
        assert key in data
    assert svg.read_text().startswith("<svg")
    assert main(["drive", str(MODELS / "m2.pep"), "--road", str(road_file)]) == 0
    assert capsys.readouterr().out.strip() == "PASS"


@pytest.mark.parametrize("bad", ["model", "road", "binding"])
def test_bad_input_exits_2_with_one_line(
    bad: str, road_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    model, road = str(MODELS / "m2.pep"), str(road_file)
    extra: list[str] = []
    if bad == "model":
        model = str(tmp_path / "broken.pep")
        Path(model).write_text("pi = { H = {a}; structure = [a ]a; a = { var = {x} }; }")
    elif bad == "road":
        road = str(tmp_path / "missing.json")
    else:
        binding = tmp_path / "b.toml"
        binding.write_text('[sensors]\nnosuch = "ps0"\n')
        extra = ["--binding", str(binding)]
    assert main(["drive", model, "--road", road, *extra]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert err.startswith("enps: ")


def test_a_toml_beside_the_model_is_its_binding(
    road_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    model = tmp_path / "mine.pep"
    model.write_text((MODELS / "m2.pep").read_text())
    (tmp_path / "mine.toml").write_text('[motors]\nleft = "leftWheel"\n')
    assert main(["drive", str(model), "--road", str(road_file)]) == 2
    assert "leftWheel" in capsys.readouterr().err
