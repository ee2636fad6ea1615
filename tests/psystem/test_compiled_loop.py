"""CompiledLoop: one closed-loop step a call in machine code, equal to the float64 engines
(the batched engine and the single engine in nan mode) on the bench model, the paper's
models and random models, nan and inf included; its refusals are one line each."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pytest_enps.errors import EnpsInputError, EnpsModelError
from pytest_enps.psystem import load, loads
from pytest_enps.psystem._flat import closed_loop_call
from pytest_enps.psystem.batch import BatchEngine
from pytest_enps.psystem.compiled import CompiledLoop
from pytest_enps.psystem.engine import Engine
from pytest_enps.psystem.model import Model
from tests.psystem.test_fused_step import NUMBERS, models

ROOT = Path(__file__).parents[2]
MODELS = ROOT / "models"
BENCH = ROOT.parent / "shared" / "bench" / "ref_m2.pep"
INPUTS = [f"s{i}" for i in range(1, 7)]
# m2.pep in the state the closed loop steps it in: every one of its programs can run
M2_SETTINGS = {"cruiseSpeed": 1.0, "weightLeft1": 2.0, "weightRight1": -2.0, "ew": 5,
               "ec1": 5, "ew1": 5}  # fmt: skip


def _io(model: Model) -> tuple[list[str], list[str]]:
    """The six sensor inputs and two wheel outputs of a paper model or of the bench model."""
    names = model.names
    inputs = [n for n in names if n.startswith("x_p")] or INPUTS
    return inputs, (["x_s_l", "x_s_r"] if "x_s_l" in names else ["lw", "rw"])


def _same_floats(a: list[float], b: list[float]) -> bool:
    """Bit-identical floats: value, the sign of a zero, NaN equal to NaN."""
    return len(a) == len(b) and all(
        (math.isnan(x) and math.isnan(y)) or (x == y and math.copysign(1, x) == math.copysign(1, y))
        for x, y in zip(a, b, strict=True)
    )


def _against_the_engines(model: Model, start: dict[str, float], steps: int) -> CompiledLoop:
    """Step the compiled loop, the batched engine and the nan-mode engine side by side on
    inputs that vary per step; every value equal (the engine's ints as floats) each step."""
    inputs, outputs = _io(model)
    loop = CompiledLoop(model, inputs, outputs, values=start)
    engine, batch = Engine(model, on_error="nan"), BatchEngine(model, 1, on_error="nan")
    for name, value in start.items():
        engine.set(name, value), batch.set(name, value)
    for k in range(steps):
        values = [0.013 * ((k * 5 + i) % 11) for i in range(len(inputs))]
        got = loop(values if k % 2 else np.array(values))  # a list, then a float64 array
        for name, value in zip(inputs, values, strict=True):
            engine.set(name, value), batch.set(name, value)
        engine.step(), batch.step()
        assert _same_floats(list(got), [float(batch.get(n)[0]) for n in outputs]), k
        assert _same_floats(loop.state.tolist(), [float(batch.get(n)[0]) for n in model.names])
        assert loop.state.tolist() == [float(v) for v in engine.raw], k
    assert loop.steps == engine.steps == steps
    return loop


@pytest.mark.parametrize("name", ["m1.pep", "m2.pep"])
def test_the_paper_models_step_as_the_batched_and_the_single_engine(name: str) -> None:
    model = load(MODELS / name)
    start = M2_SETTINGS if name == "m2.pep" else {}
    loop = _against_the_engines(model, start, 25)
    assert any(v != 0.0 for v in loop.state.tolist())  # the inputs reached the state


def test_the_bench_model_steps_as_the_engines() -> None:
    if not BENCH.is_file():
        pytest.skip(f"the bench model is not at {BENCH}")
    _against_the_engines(load(BENCH), {}, 25)


@settings(max_examples=25, deadline=None)
@given(models(("+", "*", "-", "/")), st.lists(NUMBERS, min_size=4, max_size=4))
def test_random_models_step_as_the_nan_mode_engines(source: str, inputs: list[float]) -> None:
    """x / y with y = 0 gives inf or nan, which then spread: the first non-finite step of
    each variable is the engines' too."""
    model = loads(source, file="random.pep")
    loop = CompiledLoop(model, ["x0"], ["x1", "x2"])
    engine, batch = Engine(model, on_error="nan"), BatchEngine(model, 1, on_error="nan")
    for value in inputs:
        got = loop([value])
        engine.set("x0", value), batch.set("x0", value)
        engine.step(), batch.step()
        assert _same_floats(list(got), [float(batch.get("x1")[0]), float(batch.get("x2")[0])])
        every = [float(batch.get(n)[0]) for n in model.names]
        assert _same_floats(loop.state.tolist(), every), source
        assert np.array_equal(loop.state, np.array(engine.raw, dtype=float), equal_nan=True)
    assert loop.nonfinite == engine.nonfinite == batch.nonfinite
    assert loop.steps == len(inputs)


def test_a_division_by_zero_gives_inf_then_nan_and_says_when() -> None:
    model = loads(
        "f = { H = {m}; structure = [m ]m; m = { var = {x, y, out};"
        " pr = {x / y -> 1|out + 1|x}; var0 = (1, 1, 0); }; }"
    )
    loop = CompiledLoop(model, ["y"], ["out", "x"])
    assert loop([2.0]) == (0.25, 0.25)
    assert loop([0.0]) == (math.inf, math.inf)
    assert loop.nonfinite == {"x": 2, "out": 2}
    out, x = loop([0.0])  # inf / 0
    assert math.isinf(out)
    assert math.isinf(x)
    assert loop.nonfinite == {"x": 2, "out": 2}
    loop.reset()
    assert (loop.steps, loop.nonfinite, loop.get("x")) == (0, {}, 1.0)


@pytest.mark.parametrize(
    ("production", "named"),
    [("sin(x) -> 1|x", "`sin`"), ("x ^ 2 -> 1|x", "`^`"), ("log(x + 1) -> 1|x", "`log`")],
)
def test_an_uncovered_operation_is_refused_in_one_line_naming_it(
    production: str, named: str
) -> None:
    source = (f"m = {{ H = {{a}}; structure = [a ]a; a = {{ var = {{x}};"
              f" pr = {{{production}}}; var0 = (1); }}; }}")  # fmt: skip
    with pytest.raises(EnpsModelError) as caught:
        CompiledLoop(loads(source, file="m.pep"), ["x"], ["x"])
    column = source.index("{" + production) + 1  # the program's opening brace
    assert caught.value.one_line == (
        f"m.pep:1:{column}: the compiled loop cannot run {named} (membrane `a` program 1"
        f" `{production}`): Engine.closed_loop runs every model"
    )


def test_a_random_choice_of_programs_is_refused_naming_the_membrane() -> None:
    model = loads(
        "m = { H = {a}; structure = [a ]a; a = { var = {x};"
        " pr = {x + 1 -> 1|x}; pr = {x + 2 -> 1|x}; var0 = (1); }; }"
    )
    with pytest.raises(EnpsModelError, match="cannot run a random choice among membrane `a`'s"):
        CompiledLoop(model, ["x"], ["x"])


@pytest.mark.parametrize("bad", [True, math.nan, -math.inf, "0.1", None, np.bool_(True)])
def test_a_bad_input_is_refused_as_set_refuses_it_and_changes_nothing(bad: object) -> None:
    model = load(MODELS / "m2.pep")
    loop = CompiledLoop(model, INPUTS, ["lw", "rw"], values=M2_SETTINGS)
    loop([0.1] * 6)
    before = loop.state.copy()
    with pytest.raises(EnpsInputError) as caught:
        loop([0.1] * 5 + [bad])  # type: ignore[list-item]
    if isinstance(bad, float):  # nan, inf: the same message from an array
        with pytest.raises(EnpsInputError) as from_array:
            loop(np.array([0.1] * 5 + [bad]))
        assert str(from_array.value) == str(caught.value)
    with pytest.raises(EnpsInputError) as expected:
        Engine(model).set("s6", bad)  # type: ignore[arg-type]
    assert str(caught.value) == str(expected.value)
    assert np.array_equal(loop.state, before)
    assert loop.steps == 1


def test_counts_shapes_and_names_are_one_line_errors() -> None:
    model = load(MODELS / "m2.pep")
    with pytest.raises(EnpsInputError, match="no variable or enzyme `s9`"):
        CompiledLoop(model, ["s9"], ["lw"])
    loop = CompiledLoop(model, INPUTS, ["lw", "rw"])
    with pytest.raises(EnpsInputError, match=r"^6 input values expected, got 5$"):
        loop([0.1] * 5)
    with pytest.raises(EnpsInputError, match=r"^6 input values expected, got 7$"):
        loop(np.zeros(7))
    with pytest.raises(EnpsInputError, match="1-D array of numbers, got float64 of shape"):
        loop(np.zeros((6, 1)).T)
    with pytest.raises(EnpsInputError, match="must be a sequence, got 5"):
        loop(5)  # type: ignore[arg-type]
    with pytest.raises(EnpsInputError, match=r"^value for `s3` is beyond the float range$"):
        loop([0, 0, 10**400, 0, 0, 0])
    with pytest.raises(EnpsInputError, match="no variable or enzyme `nope`"):
        loop.get("nope")
    assert loop.steps == 0


def test_any_array_of_numbers_runs_on_the_one_compiled_signature() -> None:
    """Ints, float32, a strided or read-only array are copied into the input buffer: numba
    is never asked for another specialisation (each would be seconds of compiling)."""
    model = load(MODELS / "m2.pep")
    loop = CompiledLoop(model, INPUTS, ["lw", "rw"], values=M2_SETTINGS)
    twin = CompiledLoop(model, INPUTS, ["lw", "rw"], values=M2_SETTINGS)
    frozen = np.full(6, 0.25)
    frozen.flags.writeable = False
    arrays = [np.arange(6), np.full(6, 0.25, dtype=np.float32), np.full(12, 0.25)[::2], frozen]
    for array in arrays:
        assert loop(array) == twin([float(v) for v in array])
    assert len(closed_loop_call.signatures) == 1
    assert loop.values() == twin.values()


def test_the_state_api_and_values_from_an_engine() -> None:
    model = load(MODELS / "m2.pep")
    engine = Engine(model)
    for name, value in M2_SETTINGS.items():
        engine.set(name, value)
    loop = CompiledLoop(model, INPUTS, ["lw", "rw"], values=engine.values())
    assert loop.values() == {n: float(v) for n, v in engine.values().items()}
    loop.set("cruiseSpeed", 3)
    assert loop.get("cruiseSpeed") == 3.0
    with pytest.raises(EnpsInputError, match="must be finite"):
        loop.set("cruiseSpeed", math.inf)
    loop([0.2] * 6)
    loop.reset()  # to the values given, not the file's
    assert loop.get("cruiseSpeed") == 1.0
    assert loop.steps == 0
    assert loop.names == model.names
    assert loop.state.dtype == np.float64


def test_making_a_loop_s_module_does_not_import_numba() -> None:
    """numba is imported when the first loop is made: the engine alone never pays for it."""
    check = (
        "import sys; import pytest_enps.psystem.compiled, pytest_enps.psystem.engine;"
        " print('numba' in sys.modules)"
    )
    done = subprocess.run([sys.executable, "-c", check], cwd=ROOT, capture_output=True,
                          text=True, check=True)  # fmt: skip
    assert done.stdout.strip() == "False"
