"""``enps drive`` takes a scenario file wherever it takes a road file, and draws its obstacles."""

from __future__ import annotations

from pathlib import Path

import pytest
from matplotlib.patches import Circle, Polygon

from pytest_enps.cli import main
from pytest_enps.report.roadplot import road_figure
from pytest_enps.roads import Road
from pytest_enps.scenarios import Box, Cylinder, Perturbations, Scenario, write_scenario
from pytest_enps.sim import Limits, drive
from tests.scenarios.conftest import MODELS


def test_enps_drive_drives_a_scenario_file_and_plots_its_obstacles(
    straight: Road, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario = Scenario(straight, (Box(0.5, 0.0, 0.03, 0.02),))
    path = write_scenario(scenario, tmp_path / "box.json")
    svg = tmp_path / "run.svg"
    args = ["drive", str(MODELS / "m2.pep"), "--road", str(path), "--plot", str(svg)]
    assert main(args) == 1
    assert capsys.readouterr().out.strip() == "FAIL: collision with an obstacle at 37 %"
    assert svg.read_text().startswith("<svg")


def test_enps_drive_applies_the_files_perturbations(
    straight: Road, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    stuck = Scenario(straight, perturbations=Perturbations(stuck_sensor="ps0", stuck_value=500.0))
    path = write_scenario(stuck, tmp_path / "stuck.sbst.json", "sbst")
    assert main(["drive", str(MODELS / "m2.pep"), "--road", str(path), "--no-noise"]) == 1
    assert capsys.readouterr().out.strip() == "FAIL: stuck at 10 %: no progress for 60 s"


def test_a_bad_scenario_file_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "bad.json"
    path.write_text(
        '{"format": "pytest-enps-scenario", "road": {"points": [[0.2, 1], [0.6, 1]]},'
        ' "perturbations": {"left_gain": 9}}'
    )
    assert main(["drive", str(MODELS / "m2.pep"), "--road", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"enps: {path}: perturbations.left_gain must be in [0, 2], got 9"


def test_the_road_figure_draws_each_obstacle(straight: Road) -> None:
    scenario = Scenario(straight, (Box(0.5, 0.0, 0.03, 0.02), Cylinder(0.8, 0.05, 0.01)))
    run = drive(scenario, MODELS / "m2.pep", limits=Limits(noise=False), compiled=False)
    figure = road_figure(straight, {"m2": run}, {"m2": "red"}, obstacles=scenario.solids())
    drawn = [p for ax in figure.axes for p in ax.patches if "obstacle" in (p.get_gid() or "")]
    assert len(drawn) == 4  # two obstacles, on the whole road and in the zoom on the failure
    boxes = [p for p in drawn if isinstance(p, Polygon)]
    circles = [p for p in drawn if isinstance(p, Circle)]  # a cylinder as its true circle
    assert len(boxes) == len(circles) == 2
    assert circles[0].get_radius() == pytest.approx(0.01)
    box = boxes[0].get_xy()
    assert box[:, 0].min() == pytest.approx(0.385)
    assert box[:, 1].max() == pytest.approx(1.01)
