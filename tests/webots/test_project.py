"""``enps webots``: the project's controller, run unchanged on the 2D stand-in for Webots,
drives exactly as ``enps drive`` does; the project files read back to what was written."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from pytest_enps.cli import main
from pytest_enps.roads import EPUCK, AmbieGenGenome, Road, write_road
from pytest_enps.sim import Run
from pytest_enps.sim.bindings import AUTHORS_WEIGHTS, Binding, binding_for, read_binding
from pytest_enps.sim.shapes import curved_roads
from pytest_enps.webots.emulate import run_controller, world_seed
from pytest_enps.webots.project import binding_toml

MODELS = Path(__file__).parents[2] / "models"
WEIGHTS = "cruiseSpeed = 1.5\nweightLeft1 = 5\n"


def _short(genes: list[list[float]]) -> Road:
    return AmbieGenGenome.from_lists(genes).decode(EPUCK)


# (model, road, seed, weights?): M1 leaving a curve, M2 on a short bend, M1 faster (weights)
CASES = [
    ("m1", curved_roads(1)[0], 3, False),
    ("m2", _short([[0, 8.0, 0.0], [2, 0.0, 40.0], [0, 4.0, 0.0]]), 0, False),
    ("m1", _short([[1, 0.0, 50.0], [0, 6.0, 0.0], [0, 4.0, 0.0]]), 7, True),
]
FAST = "cruiseSpeed = 9\n"  # above the motors' 6.28 rad/s: both sides must clamp alike


def _drive_json(tmp: Path, model: Path, road: Path, seed: int, weights: Path | None) -> Run:
    out = tmp / "drive.json"
    extra = ["--weights", str(weights)] if weights else []
    main(["drive", str(model), "--road", str(road), "--seed", str(seed), "--json", str(out),
          *extra])  # fmt: skip
    return Run.from_dict(json.loads(out.read_text()))


@pytest.mark.parametrize(("name", "road", "seed", "weighted"), CASES, ids=["m1-curve", "m2-bend",
                         "m1-weights"])  # fmt: skip
def test_the_controller_drives_exactly_as_enps_drive(
    tmp_path: Path, name: str, road: Road, seed: int, weighted: bool
) -> None:
    road_file = write_road(road, tmp_path / "road.json")
    weights = tmp_path / "W.txt" if weighted else None
    if weights:
        weights.write_text(WEIGHTS)
    model = MODELS / f"{name}.pep"
    expected = _drive_json(tmp_path, model, road_file, seed, weights)
    project = tmp_path / "project"
    extra = ["--weights", str(weights)] if weights else []
    assert main(["webots", str(model), "--road", str(road_file), "--out", str(project),
                 "--seed", str(seed), *extra]) == 0  # fmt: skip
    # Webots' first step only samples the devices: one step more than the run's moves
    simulation, status = run_controller(project, steps=expected.steps + 1)
    assert status == 0
    assert np.array_equal(np.array(simulation.poses), expected.poses)  # exact, every pose
    gps = np.loadtxt(project / "controllers" / "enps_controller" / "gps.txt", ndmin=2)
    assert np.array_equal(gps, expected.gps)


def test_speeds_above_the_motors_limit_are_clamped_as_enps_drive_clamps_them(
    tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    road_file = write_road(_short([[0, 20.0, 0.0], [2, 0.0, 60.0]]), tmp_path / "road.json")
    weights = tmp_path / "fast.txt"
    weights.write_text(FAST)
    model = MODELS / "m1.pep"
    expected = _drive_json(tmp_path, model, road_file, 0, weights)
    assert np.abs(expected.wheels).max() == pytest.approx(6.28)  # the limit was reached
    project = tmp_path / "project"
    main(["webots", str(model), "--road", str(road_file), "--out", str(project), "--weights",
          str(weights)])  # fmt: skip
    capfd.readouterr()
    simulation, status = run_controller(project, steps=expected.steps + 1)
    assert status == 0
    assert np.array_equal(np.array(simulation.poses), expected.poses)
    # the controller clamps, so Webots never has to (it warns when it does)
    assert "maxVelocity" not in capfd.readouterr().err


def test_the_project_holds_world_controller_model_and_binding(tmp_path: Path) -> None:
    road_file = write_road(curved_roads(1)[0], tmp_path / "road.json")
    project = tmp_path / "p"
    assert main(["webots", str(MODELS / "m2.pep"), "--road", str(road_file), "--out",
                 str(project), "--seed", "5"]) == 0  # fmt: skip
    files = sorted(str(p.relative_to(project)) for p in project.rglob("*") if p.is_file())
    assert files == [
        "controllers/enps_controller/binding.toml",
        "controllers/enps_controller/enps_controller.py",
        "controllers/enps_controller/m2.pep",
        "worlds/road.json",
        "worlds/road.wbt",
    ]
    world = (project / "worlds" / "road.wbt").read_text()
    assert 'controller "enps_controller"' in world
    assert world_seed(project / "worlds" / "road.wbt") == 5
    source = (project / "controllers" / "enps_controller" / "enps_controller.py").read_text()
    assert "MODEL_FILE = 'm2.pep'" in source
    assert "SEED = 5" in source
    assert "from controller import Robot" in source


def test_an_invalid_road_is_refused_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    road_file = write_road(_short([[0, 4.0, 0.0]]), tmp_path / "road.json")  # one point
    project = tmp_path / "p"
    status = main(["webots", str(MODELS / "m2.pep"), "--road", str(road_file),
                   "--out", str(project)])  # fmt: skip
    assert status == 2
    assert capsys.readouterr().err == (
        f"enps: {road_file}: not a valid road (INVALID: Not enough road points.)\n"
    )
    assert not project.exists()


def test_the_controller_runs_until_webots_stops_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    road = _short([[0, 20.0, 0.0], [0, 4.0, 0.0]])
    road_file = write_road(road, tmp_path / "road.json")
    project = tmp_path / "p"
    main(["webots", str(MODELS / "m2.pep"), "--road", str(road_file), "--out", str(project)])
    monkeypatch.chdir(tmp_path)
    simulation, status = run_controller(Path("p"), steps=40)  # a relative project folder
    assert Path.cwd() == tmp_path
    assert status == 0
    assert simulation.done == 40
    assert len(simulation.poses) == 40
    lines = (project / "controllers" / "enps_controller" / "gps.txt").read_text().splitlines()
    assert len(lines) == 40


@pytest.mark.parametrize("binding", [
    Binding(),
    Binding(sensors=(("s1", "ps0"), ("s2", "ps7")), conversion="proximity", left="a",
            right="b", constants={**AUTHORS_WEIGHTS, "k": -0.25, "cruiseSpeed": 2.0},
            enzyme_value=7.5,
            excluded_enzymes=frozenset({"e1", 'we"ird'}), source='x"\n[motors]\nleft = "evil"'),
])  # fmt: skip
def test_binding_toml_reads_back_to_the_same_binding(tmp_path: Path, binding: Binding) -> None:
    path = tmp_path / "b.toml"
    # (read_binding starts from the authors' weights: a binding always holds them)
    path.write_text(binding_toml(binding))
    assert read_binding(path) == replace(binding, source=str(path))


def test_weights_and_model_toml_go_into_the_written_binding(tmp_path: Path) -> None:
    model = tmp_path / "m1.pep"
    model.write_bytes((MODELS / "m1.pep").read_bytes())
    (tmp_path / "W.txt").write_text(WEIGHTS)
    (tmp_path / "m1.toml").write_text("[constants]\nweightRight1 = -3.0\n")
    road_file = write_road(_short([[0, 20.0, 0.0], [0, 4.0, 0.0]]), tmp_path / "road.json")
    project = tmp_path / "p"
    main(["webots", str(model), "--road", str(road_file), "--out", str(project), "--weights",
          str(tmp_path / "W.txt")])  # fmt: skip
    written = read_binding(project / "controllers" / "enps_controller" / "binding.toml")
    expected = binding_for(model, None, tmp_path / "W.txt")
    assert written.constants == expected.constants
    assert written.constants["cruiseSpeed"] == 1.5
    assert written.constants["weightRight1"] == -3.0


def test_an_out_that_is_a_file_is_refused_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    road_file = write_road(_short([[0, 20.0, 0.0], [0, 4.0, 0.0]]), tmp_path / "road.json")
    out = tmp_path / "taken"
    out.write_text("mine")
    status = main(["webots", str(MODELS / "m1.pep"), "--road", str(road_file), "--out", str(out)])
    assert status == 2
    assert capsys.readouterr().err.strip() == f"enps: --out: {out}: not a folder"
    assert out.read_text() == "mine"


@pytest.mark.parametrize(("args", "message"), [
    (["missing.pep"], "missing.pep"),
    (["MODEL", "--seed", "-1"], "--seed: expected a whole number from 0 to 4294967295"),
    (["MODEL", "--road", "nowhere.json"], "nowhere.json"),
    (["MODEL", "--binding", "BINDING"], "'nope'"),
])  # fmt: skip
def test_bad_input_is_one_line_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], message: str
) -> None:
    road_file = write_road(_short([[0, 20.0, 0.0], [0, 4.0, 0.0]]), tmp_path / "road.json")
    (tmp_path / "b.toml").write_text('[motors]\nleft = "nope"\n')  # m1 has no variable nope
    known = {"MODEL": str(MODELS / "m1.pep"), "BINDING": str(tmp_path / "b.toml")}
    words = [known.get(a, a) for a in args]
    if "--road" not in words:
        words += ["--road", str(road_file)]
    assert main(["webots", *words, "--out", str(tmp_path / "p")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert message in err
    assert not (tmp_path / "p").exists()
