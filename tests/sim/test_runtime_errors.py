"""A runtime error in the P system is the same ERROR on every path: `enps run`, the single
episode loop, the compiled loop and the numpy lockstep (issue 14 §5)."""

from __future__ import annotations

from pathlib import Path

import pytest

from pytest_enps.cli import main
from pytest_enps.psystem import load
from pytest_enps.roads import write_road
from pytest_enps.roads.road import Road
from pytest_enps.sim import Binding, World, drive
from pytest_enps.sim.batch import drive_many

# Membrane `a` drives both wheels at 0.5 rad/s; membrane `b` computes FAULT from q into `junk`,
# which no motor reads: the fault is invisible in the speeds.
MODEL = """t = {{
    H = {{a, b}};
    structure = [a [b ]b ]a;
    a = {{
        var = {{s1, lw, rw}};
        pr = {{0 * s1 + 1 + 0 * lw * rw -> 1|lw + 1|rw}};
        var0 = (0, 0, 0);
    }};
    b = {{
        var = {{q, junk}};
        pr = {{{fault} -> 1|junk + 1|q}};
        var0 = ({q}, 0);
    }};
}};
"""
BINDING = Binding(sensors=(("s1", "ps7"),), constants={})
FAULTS = {
    "division": ("(0/0) * q", 1, "division by zero in membrane `b` program 1 `(0/0) * q"),
    "domain": ("sqrt(~q)", 1, "domain error in membrane `b` program 1 `sqrt(~q)"),
    # q doubles each step (half of 4q comes back): 1, 2, 4, 8, then 0 / (8 - 8) at step 4
    "later": ("4 * q + 0 / (q - 8)", 1, "division by zero in membrane `b` program 1"),
}


def _model(tmp_path: Path, fault: str, q: int) -> Path:
    path = tmp_path / "fault.pep"
    path.write_text(MODEL.format(fault=fault, q=q))
    return path


def _three_paths(world: World, model: Path) -> list[tuple[str, str, int]]:
    runs = [
        drive(world, model, binding=BINDING, compiled=False),
        drive(world, model, binding=BINDING),
        *drive_many([world], model, binding=BINDING, compiled=False, tail=0),
    ]
    return [(r.outcome, r.description, r.steps) for r in runs]


@pytest.mark.parametrize("case", sorted(FAULTS))
def test_every_path_reports_the_same_error_naming_the_program(
    tmp_path: Path, straight: World, case: str
) -> None:
    fault, q, message = FAULTS[case]
    model = _model(tmp_path, fault, q)
    single, compiled, lockstep = _three_paths(straight, model)
    assert single == compiled == lockstep
    outcome, description, steps = single
    assert outcome == "ERROR"
    assert description.startswith(message)
    assert description.endswith(f"({model}:11:14)")  # the program's own line and column
    assert steps == (4 if case == "later" else 1)
    assert f"at step {steps} " in description


def test_the_fault_is_the_one_enps_run_reports(
    tmp_path: Path, straight: World, capsys: pytest.CaptureFixture[str]
) -> None:
    model = _model(tmp_path, "(0/0) * q", 1)
    assert main(["run", str(model), "--steps", "5"]) == 1
    run_line = capsys.readouterr().err.strip()
    description = drive(straight, model, binding=BINDING).description
    message, location = description.rsplit(" (", 1)
    assert run_line == f"enps: {location.rstrip(')')}: {message}"


def test_enps_drive_prints_the_error_and_exits_1(
    tmp_path: Path, m1: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The issue's reproducer: Model 1 with ``(0/0) * s6``, which the motors never see (the
    NaN only disables c_6's enzymatic programs) and which `enps drive` called PASS."""
    text = m1.read_text()
    program = "pr = {3 * s6 -> 1|s6 + 1|csl6 + 1|csr6};"
    assert text.count(program) == 1
    model = tmp_path / "m1nan.pep"
    model.write_text(text.replace(program, program.replace("3 * s6", "(0/0) * s6")))
    line = 1 + text[: text.index(program)].count("\n")
    road = write_road(Road.from_points([(0.5, 0.5), (0.5, 1.5)]), tmp_path / "road.json")
    assert main(["drive", str(model), "--road", str(road)]) == 1
    out = capsys.readouterr().out
    assert out.startswith("ERROR: division by zero in membrane `s_6` program 1 `(0/0) * s6")
    assert f"({model}:{line}:14)" in out


def test_a_model_without_faults_is_not_an_error_on_any_path(
    tmp_path: Path, straight: World
) -> None:
    model = _model(tmp_path, "q * 1", 1)  # q stays 1: finite forever
    outcomes = {o for o, _, _ in _three_paths(straight, model)}
    assert outcomes == {"PASS"}  # 0.5 rad/s, straight on
    assert load(model).warnings == ()
