"""The closed loop's scheduled step (each program's reset and distribution fused under its
condition) against the phased step ``Engine.run`` takes: the same floats, signs of zero and
types, on random enzymatic models where programs read, consume and feed one another."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from pytest_enps.psystem import loads
from pytest_enps.psystem._codegen import compile_model
from pytest_enps.psystem.engine import Engine

VARIABLES = ["x0", "x1", "x2", "x3", "x4"]
ENZYMES = ["e0", "e1"]
NUMBERS = st.one_of(st.integers(-3, 3), st.sampled_from([0.0, -0.5, 0.25, 1.5, 2.75, -4.0]))


@st.composite
def models(draw: st.DrawFn, operators: tuple[str, ...] = ("+", "*", "-")) -> str:
    """A membrane of five variables and two enzymes with 2-6 programs (gated by an enzyme,
    a production over 1-3 variables or a constant, 1-3 rules to any variable or enzyme) and a child
    membrane with one program that reads and feeds the parent's variables.  The productions
    combine their variables with ``operators``."""
    programs = []
    for _ in range(draw(st.integers(2, 6))):
        refs = draw(st.lists(st.sampled_from(VARIABLES), min_size=1, max_size=3))
        ops = [draw(st.sampled_from(operators)) for _ in refs[1:]]
        production = refs[0] + "".join(
            f" {op} {ref}" for op, ref in zip(ops, refs[1:], strict=True)
        )
        constant = draw(st.sampled_from(["2", "0.5", "3"]))
        if draw(st.booleans()):
            production = f"{constant} * ({production})"
        elif draw(st.integers(0, 4)) == 0:  # no P object: it always runs, consumes nothing
            production = constant
        targets = st.sampled_from([*VARIABLES, *ENZYMES])  # an enzyme may be fed: read later
        rules = draw(st.lists(st.tuples(st.integers(1, 3), targets),
                              min_size=1, max_size=3, unique_by=lambda r: r[1]))  # fmt: skip
        gate = f" [{draw(st.sampled_from(ENZYMES))} -> ] "
        protocol = " + ".join(f"{c}|{t}" for c, t in rules)
        programs.append(f"pr = {{{production}{gate}{protocol}}};")
    values = ", ".join(repr(draw(NUMBERS)) for _ in VARIABLES)
    enzymes = ", ".join(repr(draw(NUMBERS)) for _ in ENZYMES)
    child = draw(st.sampled_from(VARIABLES))
    return f"""
f = {{
    H = {{m, c}};
    structure = [m [c ]c ]m;
    m = {{ var = {{{", ".join(VARIABLES)}}}; E = {{{", ".join(ENZYMES)}}};
          {" ".join(programs)} var0 = ({values}); E0 = ({enzymes}); }};
    c = {{ var = {{y}}; pr = {{y + 1 -> 1|y + 1|{child}}}; var0 = (0); }};
}}
"""


def _same(a: object, b: object) -> bool:
    """Bit-identical numbers: type, value, the sign of a zero, NaN equal to NaN."""
    if type(a) is not type(b):
        return False
    if isinstance(a, float) and isinstance(b, float):
        if math.isnan(a):
            return math.isnan(b)
        return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)
    return a == b


@settings(max_examples=60, deadline=None)
@given(models(), st.lists(NUMBERS, min_size=4, max_size=4))
def test_the_fused_closed_loop_step_equals_the_phased_step(source: str, inputs: list) -> None:
    model = loads(source, file="random.pep")
    fast, plain = Engine(model, on_error="nan"), Engine(model, on_error="nan")
    loop = fast.closed_loop(["x0"], ["x1", "x2"])
    for value in inputs:
        got = loop([value])
        plain.set("x0", value)
        plain.step()
        want = (plain.get("x1"), plain.get("x2"))
        assert all(_same(a, b) for a, b in zip(got, want, strict=True)), (got, want)
        assert all(_same(fast.get(n), plain.get(n)) for n in model.names), source
    assert fast.steps == plain.steps


def test_the_scheduled_step_tests_most_conditions_once_on_the_bench_model() -> None:
    # m2's gated programs: production, reset and distribution under one `if` each
    from pathlib import Path

    model = loads((Path(__file__).parents[2] / "models" / "m2.pep").read_text(), file="m2.pep")
    slots = {name: i for i, name in enumerate(model.names)}
    io = ([slots[f"s{i}"] for i in range(1, 7)], [slots["lw"], slots["rw"]])
    fused, phased = compile_model(model, io=io).source, compile_model(model).source
    gated = len({line.strip() for line in phased.splitlines() if line.strip().startswith("a")})
    tests = [line for line in fused.splitlines() if line.strip().startswith("if a")]
    assert gated > 10
    assert len(tests) < 1.5 * gated < len([x for x in phased.splitlines() if "if a" in x])
    assert "for _i" not in fused
