"""Maps over the scenario's axes: an obstacle's size and place, the robot's faults, a
categorical axis (the dead sensor).  Tiny grids on a short road: these cells run on the
reference episode."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from pytest_enps.cli import main
from pytest_enps.envelope import Axis, EnvelopeSpec, ModelMap, Runner, map_envelope, read_envelope
from pytest_enps.envelope.outputs import JSON_FILE, write_envelope
from pytest_enps.envelope.page import heat_map_svg
from pytest_enps.psystem import load

M2 = Path(__file__).parents[2] / "models" / "m2.pep"
SHORT = {"radius": 0.1, "angle": 15.0}  # a 0.67 m road with a gentle turn
OBSTACLE = EnvelopeSpec(
    Axis("obstacle_size", 0.005, 0.0425, 2), Axis("obstacle_offset", -0.06, 0.0, 2), SHORT,
    rounds=1,
)  # fmt: skip
SENSOR = EnvelopeSpec(Axis("dead_sensor", 2.0, 3.0, 2), Axis("noise", 0.0, 8.0, 2), SHORT, rounds=1)


def _map(spec: EnvelopeSpec) -> ModelMap:
    runner = Runner(load(M2), str(M2), shown=(spec.x.name, spec.y.name))
    return map_envelope(runner, spec, "m2")


@pytest.fixture(scope="module")
def obstacle_map() -> ModelMap:
    return _map(OBSTACLE)


@pytest.fixture(scope="module")
def sensor_map() -> ModelMap:
    return _map(SENSOR)


def test_a_small_box_in_the_robots_path_fails_a_large_one_on_the_centre_line_is_invalid(
    obstacle_map: ModelMap,
) -> None:
    grid = obstacle_map.grid  # grid[size][offset]
    assert [[c.outcome for c in row] for row in grid] == [["PASS", "FAIL"], ["PASS", "INVALID"]]
    assert grid[0][1].description.startswith("collision with an obstacle at")
    assert grid[1][1].description == "The obstacles block the road: no corridor 0.084 m wide"
    # the one PASS/FAIL pair, along the offset, bisected once; the INVALID cell is no side
    (crossing,) = obstacle_map.crossings
    assert (crossing.axis, crossing.at, crossing.start_class, crossing.end_class) == (
        "y", 0.005, "PASS", "FAIL",
    )  # fmt: skip
    assert (crossing.start, crossing.end) == (-0.06, -0.03)  # the probe at -0.03 fails


def test_an_obstacle_cells_replay_pasted_as_printed_gives_its_verdict(
    obstacle_map: ModelMap, capsys: pytest.CaptureFixture[str]
) -> None:
    cell = obstacle_map.grid[0][1]
    assert "--cell radius=0.1 angle=15.0 obstacle_size=0.005 obstacle_offset=0.0 --seed 0" in (
        cell.replay
    )
    capsys.readouterr()
    assert main(shlex.split(cell.replay)[1:]) == 1
    assert capsys.readouterr().out == f"FAIL: {cell.description}\n"


def test_a_categorical_axis_has_a_column_per_choice_and_is_never_bisected(
    sensor_map: ModelMap, capsys: pytest.CaptureFixture[str]
) -> None:
    grid = sensor_map.grid  # grid[sensor][noise]: ps1, ps2 × noise 0, 8
    assert [[c.outcome for c in row] for row in grid] == [["PASS", "FAIL"], ["FAIL", "FAIL"]]
    by_axis = {c.axis: c for c in sensor_map.crossings}
    assert (by_axis["x"].start, by_axis["x"].end) == (2.0, 3.0)  # between ps1 and ps2: as is
    assert (by_axis["y"].start, by_axis["y"].end) == (4.0, 8.0)  # the noise: bisected
    probes = [c for c in sensor_map.cells if c.kind == "probe"]
    assert [(c.values["dead_sensor"], c.values["noise"]) for c in probes] == [(2.0, 4.0)]
    cell = grid[1][0]
    assert cell.replay.endswith("--cell radius=0.1 angle=15.0 noise=0.0 dead_sensor=ps2 --seed 0")
    capsys.readouterr()
    assert main(shlex.split(cell.replay)[1:]) == 1
    assert capsys.readouterr().out == f"FAIL: {cell.description}\n"


def test_choices_are_named_in_the_json_and_on_the_heat_map_and_read_back(
    sensor_map: ModelMap, tmp_path: Path
) -> None:
    write_envelope(tmp_path, SENSOR, [sensor_map])
    text = (tmp_path / JSON_FILE).read_text()
    assert '"values": ["ps1", "ps2"]' in text
    assert '"dead_sensor": "ps2"' in text
    assert read_envelope(tmp_path / JSON_FILE) == (SENSOR, [sensor_map])
    broken = tmp_path / "broken.json"
    broken.write_text(text.replace('"dead_sensor": "ps2"', '"dead_sensor": "ps9"', 1))
    with pytest.raises(Exception, match=r"broken.json: models\[0\].cells\[\d\].values.dead_sensor"):
        read_envelope(broken)
    labels = re.findall(r"<!-- (\S+) -->", heat_map_svg(SENSOR, sensor_map))
    assert labels[:2] == ["ps1", "ps2"]  # the x ticks: the choices, not 2 and 3
