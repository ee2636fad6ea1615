"""A generated 1,000-membrane model parses and runs (no timing: speed lives in bench/)."""

from __future__ import annotations

import random

from pytest_enps.psystem import loads
from pytest_enps.psystem._interp import reference_step
from pytest_enps.psystem.engine import Engine
from tests.psystem.helpers import identical


def generated(count: int, *, deep: bool = False) -> str:
    """``count`` enzymatic membranes with three programs each, flat under a skin or nested."""
    names = [f"m{i}" for i in range(count)]
    if deep:
        structure = "".join(f"[{n} " for n in names) + "".join(f"]{n} " for n in reversed(names))
    else:
        structure = "[m0 " + " ".join(f"[{n} ]{n}" for n in names[1:]) + " ]m0"
    blocks = []
    for i, name in enumerate(names):
        parent = 0 if not deep else max(i - 1, 0)
        blocks.append(
            f" {name} = {{\n  var = {{a{i}, b{i}}};\n  E = {{e{i}}};\n"
            f"  var0 = ({i % 7}, 1.5);\n  E0 = ({i % 3});\n"
            f"  pr = {{a{i} + 1 [e{i} -> ] 1|a{i} + 1|b{i}}};\n"
            f"  pr = {{2 * b{i} [e{i} -> ] 1|a{parent}}};\n"
            f"  pr = {{7 [e{i} -> ] 2|b{i} + 1|a{i}}};\n }};"
        )
    return (
        "big = {\n H = {"
        + ", ".join(names)
        + "};\n structure = "
        + structure
        + ";\n"
        + "\n".join(blocks)
        + "\n}\n"
    )


def _check(count: int, deep: bool) -> None:
    model = loads(generated(count, deep=deep), file="big.pep")
    assert len(model.membranes) == count
    assert len(model.programs) == 3 * count
    assert len(model.names) == 3 * count
    assert model.root.name == "m0"
    last = model.membrane(f"m{count - 1}")
    assert last.parent == (f"m{count - 2}" if deep else "m0")
    assert model.warnings == ()
    engine = Engine(model, seed=0)
    values = dict(model.initial_values)
    rng = random.Random(0)
    for _ in range(3):
        engine.step()
        reference_step(model, values, rng)
    actual = engine.values()
    assert all(identical(values[n], actual[n]) for n in model.names)
    assert actual != model.initial_values


def test_thousand_flat_membranes_parse_and_run() -> None:
    _check(1000, deep=False)


def test_three_hundred_nested_membranes_parse_and_run() -> None:
    _check(300, deep=True)


def test_thousand_nested_membranes_parse_and_run() -> None:
    _check(1000, deep=True)
