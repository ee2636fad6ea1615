"""The batched engine against the single engine, instance by instance."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pytest_enps.errors import EnpsInputError, EnpsRuntimeError
from pytest_enps.psystem import Model, load, loads
from pytest_enps.psystem.batch import BatchEngine
from pytest_enps.psystem.engine import Engine

TRIG = {
    "sin",
    "cos",
    "tan",
    "asin",
    "acos",
    "atan",
    "atan2",
    "sind",
    "cosd",
    "tand",
    "asind",
    "acosd",
    "atand",
    "atan2d",
    "cot",
    "cotd",
    "acot",
    "acotd",
}

CONTROLLER = """
ctl = {
    H = {s, w, c, p};
    structure = [s [w [c [p ]p ]c ]w ]s;
    s = { var = {left, right}; pr = {0 * left * right -> 1|left + 1|right}; var0 = (0, 0); };
    w = { var = {acc, cruise}; E = {ew};
          pr = {cruise * acc + (acc == 0) * cruise [ew -> ] 1|left};
          pr = {cruise [ew -> ] 1|cruise}; var0 = (0, 2); E0 = (1000); };
    c = { var = {sens, weight}; E = {ec};
          pr = {sens * weight [ec -> ] 1|acc};
          pr = {2 * weight [ec -> ] 1|weight + 1|right}; var0 = (0, 0.5); E0 = (1000); };
    p = { var = {x}; pr = {3 * x -> 1|x + 1|sens + 2|acc}; var0 = (0.25); };
}
"""

RANDOM = """
r = {
    H = {m, k};
    structure = [m [k ]k ]m;
    m = { var = {a, b, c};
          pr = {a + 1 -> 1|a};
          pr = {b + 1 -> 1|b};
          pr = {c + 1 -> 1|c}; var0 = (0, 0, 0); };
    k = { var = {z}; pr = {z / 2 + 1 -> 1|z}; var0 = (1); };
}
"""


def _reference_models(shared: Path) -> list[Path]:
    paths = sorted((shared / "reference" / "pep").glob("*/*.pep"))
    return [*paths, shared / "bench" / "ref_m2.pep"]


def _uses_trig(model: Model) -> bool:
    return any(
        fn in p.source.split() or f"{fn}(" in p.source for p in model.programs for fn in TRIG
    )


def _assert_batch_equals_single(model: Model, steps: int) -> None:
    single = Engine(model)
    batch = BatchEngine(model, 4)
    exact = not _uses_trig(model)
    for _ in range(steps):
        try:
            single.step()
        except EnpsRuntimeError:
            with pytest.raises(EnpsRuntimeError):
                batch.step()
            return
        batch.step()
        expected = np.array([float(v) for v in single.raw])
        for instance in range(4):
            got = batch.values()[:, instance]
            if exact:
                np.testing.assert_array_equal(got, expected)
            else:
                np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)


def test_batch_equals_single_on_every_deterministic_reference_model(shared_dir: Path) -> None:
    checked = 0
    for path in _reference_models(shared_dir):
        try:
            model = load(path)
        except EnpsInputError:
            continue
        if any(not m.enzymatic and len(m.programs) > 1 for m in model.membranes):
            continue  # random choices: batch streams differ by design, tested below
        _assert_batch_equals_single(model, 15)
        checked += 1
    assert checked >= 30


def test_batch_equals_single_on_a_controller_shaped_model() -> None:
    _assert_batch_equals_single(loads(CONTROLLER), 25)


def test_inputs_written_per_instance_give_per_instance_results() -> None:
    model = loads(CONTROLLER)
    batch = BatchEngine(model, 3)
    readings = np.array([0.0, 1.0, 2.0])
    singles = [Engine(model) for _ in range(3)]
    for _ in range(6):
        batch.set("x", readings)
        for engine, value in zip(singles, readings, strict=True):
            engine.set("x", float(value))
            engine.step()
        batch.step()
        for i, engine in enumerate(singles):
            assert batch.get("left")[i] == engine.get("left")
            assert batch.state[batch.slot("right"), i] == engine.get("right")


def test_keep_goes_on_with_the_chosen_instances_only() -> None:
    model = loads(CONTROLLER)
    batch = BatchEngine(model, 5)
    singles = [Engine(model) for _ in range(5)]
    readings = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    alive = list(range(5))
    for step in range(8):
        if step == 3:
            batch.keep([4, 1, 3])  # reordered, two dropped
            alive = [4, 1, 3]
        batch.set("x", readings[alive])
        batch.step()
        for column, i in enumerate(alive):
            singles[i].set("x", float(readings[i]))
            singles[i].step()
            assert batch.state.shape[1] == len(alive)
            assert batch.get("left")[column] == singles[i].get("left")
            assert batch.get("right")[column] == singles[i].get("right")
    with pytest.raises(EnpsInputError, match="instances to keep"):
        batch.keep([3])
    batch.reset()
    assert batch.size == 5
    assert batch.state.shape == (len(batch.row_names), 5)


def test_random_choices_are_independent_per_instance_and_reproducible() -> None:
    model = loads(RANDOM)
    first = BatchEngine(model, 200, seed=7)
    first.run(30)
    again = BatchEngine(model, 200, seed=7)
    again.run(30)
    np.testing.assert_array_equal(first.state, again.state)
    # each step exactly one of a, b, c grows by one, chosen uniformly per instance
    totals = first.get("a") + first.get("b") + first.get("c")
    np.testing.assert_array_equal(totals, 30.0)
    assert len({tuple(col) for col in first.values().T}) > 50
    assert abs(float(first.get("a").mean()) - 10.0) < 1.5
    other = BatchEngine(model, 200, seed=8)
    other.run(30)
    assert not np.array_equal(other.state, first.state)


def test_reset_restores_initial_state_and_stream() -> None:
    batch = BatchEngine(loads(RANDOM), 10, seed=3)
    batch.run(5)
    after_five = batch.values().copy()
    batch.reset()
    assert batch.steps == 0
    assert batch.get("z")[0] == 1.0
    batch.run(5)
    np.testing.assert_array_equal(batch.values(), after_five)


def test_division_by_zero_names_program_step_and_instance() -> None:
    model = loads("""
d = { H = {m}; structure = [m ]m;
      m = { var = {x, y}; E = {e};
            pr = {1 / x [e -> ] 1|y}; var0 = (1, 0); E0 = (5); }; }
""")
    batch = BatchEngine(model, 3)
    batch.set("x", [1.0, 0.0, 2.0])
    with pytest.raises(
        EnpsRuntimeError,
        match=r"division by zero in membrane `m` program 1 .* "
        r"at step 1, instance 1",
    ):
        batch.step()


def test_inactive_program_dividing_by_zero_is_not_an_error() -> None:
    model = loads("""
d = { H = {m}; structure = [m ]m;
      m = { var = {x, y}; E = {e};
            pr = {1 / x [e -> ] 1|y}; var0 = (0, 0); E0 = (0); }; }
""")
    batch = BatchEngine(model, 2)
    batch.run(3)  # e = 0 is not > min(x) = 0: the program never runs
    np.testing.assert_array_equal(batch.get("y"), 0.0)
    with pytest.raises(EnpsRuntimeError):
        Engine(loads(model_text_with_enzyme(1))).step()


def model_text_with_enzyme(e0: int) -> str:
    return f"""
d = {{ H = {{m}}; structure = [m ]m;
      m = {{ var = {{x, y}}; E = {{e}};
            pr = {{1 / x [e -> ] 1|y}}; var0 = (0, 0); E0 = ({e0}); }}; }}
"""


def test_nan_mode_propagates_and_reports_first_step() -> None:
    batch = BatchEngine(loads(model_text_with_enzyme(1)), 2, on_error="nan")
    batch.run(2)
    assert math.isinf(float(batch.get("y")[0]))
    assert batch.nonfinite == {"y": 1}


def test_overflow_by_repeated_multiplication_is_reported() -> None:
    model = loads("""
o = { H = {m}; structure = [m ]m;
      m = { var = {x}; pr = {x * 1000000 -> 1|x}; var0 = (1); }; }
""")
    batch = BatchEngine(model, 2)
    with pytest.raises(EnpsRuntimeError, match="overflow in membrane `m` program 1"):
        batch.run(100)
    assert batch.steps == 51


def test_set_rejects_nan_unknown_names_and_bad_sizes() -> None:
    batch = BatchEngine(loads(CONTROLLER), 2)
    with pytest.raises(EnpsInputError, match="must be finite"):
        batch.set("x", [1.0, float("nan")])
    with pytest.raises(EnpsInputError, match=r"no variable or enzyme `sensx`.*did you mean `sens`"):
        batch.set("sensx", 1.0)
    with pytest.raises(EnpsInputError, match="batch size"):
        BatchEngine(loads(CONTROLLER), 0)
