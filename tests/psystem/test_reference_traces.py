"""Differential tests against PeP: every reference trace, every reference model loads."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

from pytest_enps.errors import EnpsModelError
from pytest_enps.psystem import load
from pytest_enps.psystem.engine import Engine
from tests.psystem.helpers import same

EXAMPLES = [
    "input_boolean_condition",
    "input_boolean_condition_all_false",
    "input_boolean_condition_precedence_test",
    "input_enzymatic",
    "input_example_2",
    "input_example_3",
    "input_generic_func",
    "input_negate",
    "input_trigonometric_func",
    "test_led_sync_conditions",
]
RANDOM = [f"r{k}" for k in range(1, 31)]
TRACED = [("examples", name) for name in EXAMPLES] + [("random", name) for name in RANDOM]
CONTROLLERS = ["leader_follow_distance", "led_sync", "obstacle_avoid", "obstacle_avoid_with_led"]
AUTHORS = ["Model 1", "Model 2", "Model 3", "Model 4"]


def _pep_dir(shared_dir: Path) -> Path:
    return shared_dir / "reference" / "pep"


def _read_trace(path: Path) -> tuple[list[str], list[list[str]]]:
    with path.open(newline="") as handle:
        rows = list(csv.reader(handle))
    return rows[0], rows[1:]


def test_every_reference_trace_is_covered(shared_dir: Path) -> None:
    """The hard-coded lists below match the files present, so no trace is skipped silently."""
    on_disk = {
        (p.parent.name, p.name.removesuffix(".trace.csv"))
        for p in _pep_dir(shared_dir).glob("*/*.trace.csv")
    }
    assert on_disk == set(TRACED)


@pytest.mark.parametrize(("folder", "name"), TRACED, ids=[f"{n}.trace.csv" for _, n in TRACED])
def test_trace_equals_pep(shared_dir: Path, folder: str, name: str) -> None:
    directory = _pep_dir(shared_dir) / folder
    header, rows = _read_trace(directory / f"{name}.trace.csv")
    model = load(directory / f"{name}.pep")
    assert header[0] == "step"
    assert list(model.names) == header[1:], "column order differs from PeP's CSV header"
    assert len(rows) > 1
    engine = Engine(model, seed=0)
    produced = list(engine.trace(len(rows) - 1))
    assert len(produced) == len(rows)
    for row, (step, values) in zip(rows, produced, strict=True):
        assert int(row[0]) == step
        for column, text, actual in zip(header[1:], row[1:], values, strict=True):
            expected = float(text)
            assert same(expected, float(actual)), (
                f"{name} step {step} `{column}`: PeP {expected!r}, engine {actual!r}"
            )


def test_trace_row_zero_is_the_initial_state(shared_dir: Path) -> None:
    directory = _pep_dir(shared_dir) / "examples"
    _, rows = _read_trace(directory / "input_enzymatic.trace.csv")
    model = load(directory / "input_enzymatic.pep")
    initial = model.initial_values
    assert [float(initial[n]) for n in model.names] == [float(x) for x in rows[0][1:]]
    # and the trace is not trivially constant: the first step changes something
    assert rows[0][1:] != rows[1][1:]


LOADABLE = (
    [("pep/examples", n) for n in EXAMPLES]
    + [("pep/random", n) for n in RANDOM]
    + [("pep/controllers", n) for n in CONTROLLERS]
    + [("authors", n) for n in AUTHORS]
)


@pytest.mark.parametrize(("folder", "name"), LOADABLE, ids=[f"{n}.pep" for _, n in LOADABLE])
def test_reference_model_loads_and_runs(shared_dir: Path, folder: str, name: str) -> None:
    model = load(shared_dir / "reference" / folder / f"{name}.pep")
    assert model.membranes
    assert model.names
    engine = Engine(model, seed=1, on_error="nan")
    engine.run(5)
    assert engine.steps == 5
    assert set(engine.values()) == set(model.names)


def test_every_reference_model_is_listed(shared_dir: Path) -> None:
    reference = shared_dir / "reference"
    on_disk = {
        (str(p.parent.relative_to(reference)), p.stem)
        for p in [*reference.glob("pep/*/*.pep"), *reference.glob("authors/*.pep")]
    }
    assert on_disk == set(LOADABLE) | {("pep/examples", "input")}


def test_pep_input_pep_fails_with_located_error(shared_dir: Path) -> None:
    """PeP's own input.pep lists membranes it never defines (and has no structure)."""
    path = shared_dir / "reference" / "pep" / "examples" / "input.pep"
    with pytest.raises(EnpsModelError) as info:
        load(path)
    error = info.value
    assert error.location is not None
    assert error.location.file == str(path)
    assert (error.location.line, error.location.column) == (3, 16)
    assert "`plus`" in error.message
    assert "never defined" in error.message
    assert error.one_line.startswith(f"{path}:3:16: ")
    # str() shows the offending line with a caret under `plus`
    excerpt = str(error).splitlines()
    assert excerpt[1].strip() == "H = {skin, plus, minus};"
    assert excerpt[2].index("^") - 4 == excerpt[1].index("plus") - 4


def test_authors_sing_models_warn_but_load(shared_dir: Path) -> None:
    """The authors' Models 3 and 4 write `sing(...)`: PeP reads `sin`, we warn."""
    model = load(shared_dir / "reference" / "authors" / "Model 3.pep")
    sing = [w for w in model.warnings if "`sing`" in w.message]
    assert len(sing) == 2
    assert all("`sign`" in w.message for w in sing)
    assert {w.location.line for w in sing} == {37, 39}


def test_authors_traces_are_finite_without_errors(shared_dir: Path) -> None:
    """Model 2 (no warnings) runs 50 steps in raise mode without a runtime error."""
    model = load(shared_dir / "reference" / "authors" / "Model 2.pep")
    assert model.warnings == ()
    engine = Engine(model)
    engine.run(50)
    assert all(not isinstance(v, float) or math.isfinite(v) for v in engine.values().values())
