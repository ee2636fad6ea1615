"""The PeP API shim: a PeP-style controller loop runs unchanged but for the import."""

from __future__ import annotations

from pathlib import Path

import pytest

from pytest_enps.errors import EnpsSyntaxError
from pytest_enps.psystem import pep

CONTROLLER = """
robot = {
    H = {speed, sensor, weight};
    structure = [speed [sensor ]sensor [weight ]weight ]speed;
    speed = { var = {lw, rw}; pr = {0 * (lw + rw) -> 1|lw + 1|rw}; var0 = (0, 0); };
    sensor = { var = {s1, prox}; pr = {2 * s1 -> 1|s1 + 1|prox}; var0 = (0); };
    weight = { var = {w}; E = {ew};
        pr = {prox * w [ew -> ] 1|lw};
        pr = {w [ew -> ] 1|w}; var0 = (4); E0 = (1000); };
}
"""


@pytest.fixture
def system(tmp_path: Path) -> pep.NumericalPsystem:
    path = tmp_path / "robot.pep"
    path.write_text(CONTROLLER)
    return pep.readInputFile(str(path))


def test_controller_loop_in_pep_style(system: pep.NumericalPsystem) -> None:
    by_name = {obj.name: obj for obj in system.variables}
    assert [o.name for o in system.variables] == ["lw", "rw", "s1", "prox", "w"]
    assert [o.name for o in system.enzymes] == ["ew"]
    speeds = []
    for reading in (0.5, 0.25, 0.0, 0.0):
        by_name["s1"].value = reading  # the controller writes the sensor ...
        system.runSimulationStep()
        speeds.append(by_name["lw"].value)  # ... and reads the motor after the step
    # the sensor value reaches prox in step k and lw (prox * w) in step k + 1
    assert speeds == [0.0, 2.0, 1.0, 0.0]
    assert by_name["w"].value == 4.0


def test_pobject_and_print(
    system: pep.NumericalPsystem, capsys: pytest.CaptureFixture[str]
) -> None:
    extra = pep.Pobject(name="dummySensor", value=3)
    system.variables.append(extra)  # pep_controller appends objects; they are left alone
    system.runSimulationStep()
    assert extra.value == 3
    text = system.print(withPrograms=True, toString=True)
    assert text is not None
    assert "weight: w = 4.00" in text
    assert "pr = {prox * w [ew -> ] 1|lw}" in text
    system.print()
    assert "speed: lw = 0.00, rw = 0.00" in capsys.readouterr().out


def test_errors_are_located(tmp_path: Path) -> None:
    path = tmp_path / "bad.pep"
    path.write_text(CONTROLLER.replace("2 * s1", "2 * * s1"))
    with pytest.raises(EnpsSyntaxError, match=r"bad.pep:6:44: `\*` needs an operand"):
        pep.readInputFile(str(path))
