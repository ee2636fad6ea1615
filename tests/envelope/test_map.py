"""Maps of the paper's models on real episodes: tiny grids, short roads."""

from __future__ import annotations

import re
import shlex
from dataclasses import replace
from pathlib import Path

import pytest

from pytest_enps.cli import main
from pytest_enps.envelope import (
    Axis,
    EnvelopeSpec,
    ModelMap,
    Runner,
    map_envelope,
    read_envelope,
)
from pytest_enps.envelope.outputs import JSON_FILE, write_envelope
from pytest_enps.envelope.page import COLOURS, heat_map_svg
from pytest_enps.errors import EnpsBindingError
from pytest_enps.psystem import load
from pytest_enps.sim import Limits
from pytest_enps.sim.bindings import AUTHORS_WEIGHTS, Binding

MODELS = Path(__file__).parents[2] / "models"
M1, M2 = MODELS / "m1.pep", MODELS / "m2.pep"
# short roads: gentle turns, so a cell costs a few ms
SPEC = EnvelopeSpec(Axis("radius", 0.1, 0.3, 2), Axis("angle", 15.0, 30.0, 2), rounds=1)


@pytest.fixture(scope="module")
def maps() -> list:
    return [
        map_envelope(Runner(load(path), str(path), shown=("radius", "angle")), SPEC, path.stem)
        for path in (M1, M2)
    ]


def test_every_grid_cell_is_judged_with_its_figures_and_replay(maps: list) -> None:
    m1, m2 = maps
    assert m2.counts() == {"PASS": 4}  # M2 keeps the lane on gentle turns
    assert m1.counts() == {"FAIL": 4}
    assert not m2.crossings
    assert not m1.crossings
    for m in maps:
        assert [c.kind for c in m.cells] == ["grid"] * 4
        corners = [(0.1, 15.0), (0.1, 30.0), (0.3, 15.0), (0.3, 30.0)]
        for cell, (x, y) in zip(m.cells, corners, strict=True):
            assert (cell.values["radius"], cell.values["angle"]) == (x, y)
            assert cell.values["width"] == 0.19
            assert cell.values["cruise"] == 1.0
            assert f"--cell radius={x!r} angle={y!r} --seed 0" in cell.replay
    for cell in m2.cells:
        assert cell.badness < 1
        assert cell.min_clearance > 0
        assert cell.max_oob == 0
    for cell in m1.cells:
        assert 1 <= cell.badness <= 2
        assert cell.min_clearance < 0 < cell.progress < 1
        assert cell.description.startswith("drove off the road at")


def test_a_failing_cells_replay_command_reproduces_its_verdict(
    maps: list, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    cell = maps[0].cells[3]
    words = shlex.split(cell.replay)
    assert words[:2] == ["enps", "envelope"]
    capsys.readouterr()
    assert main(words[1:]) == 1
    assert capsys.readouterr().out == f"FAIL: {cell.description}\n"


# the width: M2 gets stuck where it sees both borders at once, keeps the lane on 0.19 m
MIXED = EnvelopeSpec(Axis("width", 0.084, 0.19, 2), Axis("angle", 15.0, 30.0, 2), rounds=2)


@pytest.fixture(scope="module")
def mixed() -> ModelMap:
    return map_envelope(Runner(load(M2), str(M2)), MIXED, "m2")


def test_the_boundary_of_a_mixed_map_is_bisected_with_probes(mixed: ModelMap) -> None:
    m = mixed
    assert m.counts() == {"FAIL": 2, "PASS": 2}
    assert [c.axis for c in m.crossings] == ["x", "x"]
    probes = [c for c in m.cells if c.kind == "probe"]
    assert len(probes) == 4  # two rounds of both crossings
    for c in m.crossings:
        assert (c.start_class, c.end_class) == ("FAIL", "PASS")
        assert c.end - c.start == pytest.approx((0.19 - 0.084) / 4)


def test_the_same_seed_gives_the_same_map(maps: list) -> None:
    again = map_envelope(Runner(load(M2), str(M2), shown=("radius", "angle")), SPEC, "m2")
    assert again == maps[1]


def test_envelope_json_round_trips(maps: list, mixed: ModelMap, tmp_path: Path) -> None:
    write_envelope(tmp_path, SPEC, maps)
    spec, read = read_envelope(tmp_path / JSON_FILE)
    assert spec == SPEC
    assert read == maps
    write_envelope(tmp_path, MIXED, [mixed])  # with crossings and probes
    assert read_envelope(tmp_path / JSON_FILE) == (MIXED, [mixed])


def test_a_model_the_cruise_speed_cannot_be_set_on_is_refused_before_any_run(
    tmp_path: Path,
) -> None:
    sensors = ", ".join(f"s{i}" for i in range(1, 7))
    model = tmp_path / "bare.pep"
    model.write_text(
        "m = {\n H = {s};\n structure = [s ]s;\n"
        f" s = {{ var = {{lw, rw, {sensors}}}; pr = {{lw + 1 -> 1|lw}};\n"
        "  var0 = (0, 0, 0, 0, 0, 0, 0, 0); };\n}\n"
    )
    runner = Runner(load(model), str(model), Binding(constants={}))
    with pytest.raises(EnpsBindingError, match="names variable 'cruiseSpeed'"):
        runner.check()


def test_the_cruise_speed_defaults_to_the_bindings_and_stretches_the_clock_below_it() -> None:
    binding = replace(Binding(), constants={**AUTHORS_WEIGHTS, "cruiseSpeed": 2.0})
    runner = Runner(load(M2), str(M2), binding, shown=("radius",))
    assert runner.defaults["cruise"] == 2.0
    values = {**runner.defaults, "radius": 0.2}
    assert "cruise" not in runner.replay_command(values)
    assert runner.limits_for(values) == Limits()
    assert runner.limits_for({**values, "cruise": 4.0}) == Limits()
    slow = runner.limits_for({**values, "cruise": 0.5})
    assert (slow.seconds_per_metre, slow.min_time_limit) == (600.0, 240.0)


def test_a_slow_robot_is_judged_on_the_lane_not_on_the_default_clock() -> None:
    # M2 at half the cruise speed on white borders needs ~170 s: over the 168 s the default
    # clock gives this road, well within the stretched one
    runner = Runner(load(M2), str(M2))
    values = {"cruise": 0.5, "reflection": 0.8642857143}
    assert runner.run([values])[0].outcome == "PASS"
    fixed = Runner(load(M2), str(M2), limits=Limits())
    fixed.limits_for = lambda values: Limits()  # type: ignore[method-assign]
    assert fixed.run([values])[0].description.startswith("timeout at")


def test_a_replay_command_carries_the_seed_the_oracle_and_the_files() -> None:
    runner = Runner(load(M2), "my models/m2.pep", seed=7, limits=Limits(oob_tolerance=0.1),
                    options=["--weights", "W.txt"])  # fmt: skip
    command = runner.replay_command({**runner.defaults, "width": 0.1})
    assert command == ("enps envelope 'my models/m2.pep' --cell width=0.1 --seed 7 "
                       "--oob-tolerance 0.1 --weights W.txt")  # fmt: skip


def test_the_heat_map_colours_each_cell_by_its_verdict_in_place(mixed: ModelMap) -> None:
    svg = heat_map_svg(MIXED, mixed)
    mesh = svg[svg.index('<g id="QuadMesh_1">') : svg.index("</g>", svg.index("QuadMesh_1"))]
    by_colour = {colour: outcome for outcome, colour in COLOURS.items()}
    fills = [by_colour[c] for c in re.findall(r"fill: (#[0-9a-f]{6})", mesh)]
    grid = mixed.grid  # grid[i][j]: x index i (width), y index j (angle)
    assert fills == [grid[i][j].outcome for j in range(2) for i in range(2)]  # rows along x
    assert fills == ["FAIL", "PASS", "FAIL", "PASS"]  # the narrow road fails at both angles
