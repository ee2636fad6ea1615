"""Engine.closed_loop: one call per closed-loop step, equal to set/step/get in every case."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from pytest_enps.errors import EnpsInputError, EnpsRuntimeError
from pytest_enps.psystem import load, loads
from pytest_enps.psystem.engine import Engine

M2 = Path(__file__).parents[2] / "models" / "m2.pep"
INPUTS = [f"s{i}" for i in range(1, 7)]
OUTPUTS = ["lw", "rw"]

# x / y raises on y == 0 (raise mode) or gives inf (nan mode); the random membrane `r`
# draws from the engine's generator.
FRAGILE = """
f = {
    H = {m, r};
    structure = [m [r ]r ]m;
    m = { var = {x, y, out}; pr = {x / y -> 1|out + 1|x}; var0 = (1, 1, 0); };
    r = { var = {k}; pr = {k + 1 -> 1|k}; pr = {k + 2 -> 1|k}; var0 = (0); };
}
"""


def _pair(source: str | Path, nan_mode: bool = False) -> tuple[Engine, Engine]:
    model = load(source) if isinstance(source, Path) else loads(source)
    mode = "nan" if nan_mode else "raise"
    return Engine(model, on_error=mode), Engine(model, on_error=mode)


def _classic(
    engine: Engine, inputs: list[str], values: list[float], outputs: list[str]
) -> tuple[float, ...]:
    for name, value in zip(inputs, values, strict=True):
        engine.set(name, value)
    engine.step()
    return tuple(engine.get(name) for name in outputs)


def test_closed_loop_equals_set_step_get_on_m2_with_floats_and_ints() -> None:
    fast, plain = _pair(M2)
    settings = (("cruiseSpeed", 1.0), ("weightLeft1", 2.0), ("weightRight1", -2.0), ("ew", 5),
                ("ec1", 5), ("ew1", 5))  # fmt: skip
    for name, value in settings:
        fast.set(name, value), plain.set(name, value)
    loop = fast.closed_loop(INPUTS, OUTPUTS)
    for k in range(30):
        values: list[float] = [0.01 * ((k + i) % 7) for i in range(6)]
        if k % 5 == 0:
            values[0] = k  # an int input: stored as the int, as set() stores it
        got = loop(values)
        assert got == _classic(plain, INPUTS, values, OUTPUTS)
        assert [type(v) for v in got] == [type(v) for v in (plain.get("lw"), plain.get("rw"))]
    assert fast.values() == plain.values()
    assert fast.steps == plain.steps == 30


@pytest.mark.parametrize("bad", [True, math.nan, math.inf, "0.1", None])
def test_a_bad_input_is_refused_as_set_refuses_it(bad: object) -> None:
    fast, plain = _pair(M2)
    loop = fast.closed_loop(INPUTS, OUTPUTS)
    with pytest.raises(EnpsInputError) as caught:
        loop([0.1] * 5 + [bad])  # type: ignore[list-item]
    with pytest.raises(EnpsInputError) as expected:
        plain.set("s6", bad)  # type: ignore[arg-type]
    assert str(caught.value) == str(expected.value)


def test_unknown_names_and_a_wrong_count_are_one_line_errors() -> None:
    engine = Engine(load(M2))
    with pytest.raises(EnpsInputError, match="no variable or enzyme `s9`"):
        engine.closed_loop(["s9"], OUTPUTS)
    with pytest.raises(EnpsInputError, match="6 input values expected, got 5"):
        engine.closed_loop(INPUTS, OUTPUTS)([0.1] * 5)


def test_a_runtime_error_is_the_located_error_of_step_and_leaves_the_same_state() -> None:
    fast, plain = _pair(FRAGILE.replace("pr = {k + 2 -> 1|k}; ", ""))
    loop = fast.closed_loop(["y"], ["out"])
    assert loop([2.0]) == _classic(plain, ["y"], [2.0], ["out"])
    with pytest.raises(EnpsRuntimeError) as caught:
        loop([0.0])
    with pytest.raises(EnpsRuntimeError) as expected:
        _classic(plain, ["y"], [0.0], ["out"])
    assert str(caught.value) == str(expected.value)
    assert fast.values() == plain.values()
    assert fast.steps == plain.steps == 1


def test_nan_mode_and_random_choices_go_as_step_goes() -> None:
    fast, plain = _pair(FRAGILE, nan_mode=True)
    loop = fast.closed_loop(["y"], ["out", "k"])
    for y in (2.0, 0.0, 1.0, 4.0):  # 1/0: inf, then inf/1, inf/4
        got, want = loop([y]), _classic(plain, ["y"], [y], ["out", "k"])
        assert got == want or all(
            math.isnan(a) and math.isnan(b) for a, b in zip(got, want, strict=True)
        )
    assert fast.nonfinite == plain.nonfinite == {"x": 2, "out": 2}
    assert fast.get("k") == plain.get("k") > 0  # the random programs drew the same numbers
