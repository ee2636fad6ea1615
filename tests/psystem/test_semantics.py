"""PeP's step semantics, one rule at a time, plus a differential test against the interpreter."""

from __future__ import annotations

import math
import random
from collections import Counter

import pytest
from hypothesis import event, given
from hypothesis import strategies as st

from pytest_enps.errors import EnpsRuntimeError
from pytest_enps.psystem import loads
from pytest_enps.psystem._interp import reference_step
from pytest_enps.psystem.engine import Engine
from pytest_enps.psystem.model import Model
from tests.psystem.helpers import identical

Number = int | float


def system(*membranes: str, h: str | None = None, structure: str | None = None) -> str:
    """A system of membranes written as ``"name: body"``; the first is the skin."""
    names = [m.split(":", 1)[0].strip() for m in membranes]
    blocks = "\n".join(
        f" {n} = {{\n{m.split(':', 1)[1]}\n }};" for n, m in zip(names, membranes, strict=True)
    )
    if structure is None:
        inner = " ".join(f"[{n} ]{n}" for n in names[1:])
        structure = f"[{names[0]} {inner} ]{names[0]}"
    return f"s = {{\n H = {{{h or ', '.join(names)}}};\n structure = {structure};\n{blocks}\n}}\n"


def run(source: str, steps: int = 1, seed: int | None = 0) -> Engine:
    engine = Engine(loads(source, file="sem.pep"), seed=seed)
    engine.run(steps)
    return engine


# --- production, reset, distribution --------------------------------------------------------


def test_production_is_synchronous() -> None:
    """Two programs swapping values both read start-of-step values."""
    source = system(
        "m1: var = {x}; var0 = (1); pr = {y -> 1|x};",
        "m2: var = {y}; var0 = (2); pr = {x -> 1|y};",
    )
    engine = run(source)
    assert engine.values() == {"x": 2.0, "y": 1.0}


def test_consumed_variable_is_reset_before_distribution() -> None:
    engine = run(system("m: var = {x}; var0 = (5); pr = {x + 1 -> 1|x};"))
    assert engine.get("x") == 6.0
    engine.run(2)
    assert engine.get("x") == 8.0


def test_consumed_variable_reset_to_int_zero() -> None:
    engine = run(system("m: var = {x, y}; var0 = (5.5, 0); pr = {x -> 1|y};"))
    assert engine.get("x") == 0
    assert type(engine.get("x")) is int
    assert engine.get("y") == 5.5


def test_non_consumed_target_accumulates() -> None:
    engine = run(system("m: var = {acc}; var0 = (10); pr = {2 -> 1|acc};"), steps=3)
    assert engine.get("acc") == 16.0


def test_distribution_is_share_times_value() -> None:
    """Each target gets (c / Σc) · value, computed in exactly that order."""
    source = system("m: var = {x, a, b}; var0 = (3.39, 0, 0); pr = {x -> 5|a + 4|b};")
    engine = run(source)
    assert engine.get("a") == (5 / 9) * 3.39 == 1.8833333333333335
    assert engine.get("a") != 5 * 3.39 / 9
    assert engine.get("b") == (4 / 9) * 3.39
    assert engine.get("x") == 0


def test_distribution_without_plus_signs() -> None:
    """PeP's `+` between repartition terms is optional."""
    source = system("m: var = {x, a, b}; var0 = (6, 0, 0); pr = {x -> 1|a 2|b};")
    engine = run(source)
    assert (engine.get("a"), engine.get("b")) == (2.0, 4.0)


def test_variable_read_by_two_programs_gives_full_value_to_each() -> None:
    source = system(
        "m1: var = {x, a}; var0 = (4, 0); pr = {x -> 1|a};",
        "m2: var = {b}; pr = {x -> 1|b};",
    )
    engine = run(source)
    assert engine.values() == {"x": 0, "a": 4.0, "b": 4.0}


def test_distribution_follows_h_order() -> None:
    """Float additions into one target happen membrane by membrane in H order."""
    body = (
        "ma: var = {t}; var0 = (10000000000000000); pr = {1 -> 1|t};",
        "mb: var = {u}; pr = {~10000000000000000 -> 1|t};",
    )
    first_a = run(system(*body, h="ma, mb"))
    first_b = run(system(*body, h="mb, ma"))
    assert first_a.get("t") == 0.0  # (1e16 + 1) - 1e16: the 1 is rounded away
    assert first_b.get("t") == 1.0  # (1e16 - 1e16) + 1
    # CSV columns stay in file order whatever H says
    assert first_b.model.names == ("t", "u")


def test_short_var0_pads_with_int_zero() -> None:
    source = system("m: var = {x, y, z}; E = {e, f}; var0 = (5); E0 = (2);")
    engine = Engine(loads(source))
    assert engine.values() == {"x": 5, "y": 0, "z": 0, "e": 2, "f": 0}
    assert all(type(v) is int for v in engine.values().values())


def test_missing_var0_means_zero() -> None:
    engine = Engine(loads(system("m: var = {x, y};")))
    assert engine.values() == {"x": 0, "y": 0}


def test_negative_initial_values() -> None:
    engine = Engine(loads(system("m: var = {x, y}; var0 = (-2, -0.5);")))
    assert engine.values() == {"x": -2, "y": -0.5}


def test_membrane_without_programs_is_inert() -> None:
    engine = run(system("m: var = {x}; var0 = (7);"), steps=4)
    assert engine.get("x") == 7
    assert engine.steps == 4


# --- enzymes --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("enzyme", "fires"),
    [(1, False), (2, False), (2.5, True), (-1, False), (100, True)],
    ids=["below-min", "equal-to-min-does-not-fire", "above-min", "negative", "far-above"],
)
def test_enzymatic_program_fires_iff_enzyme_exceeds_min(enzyme: Number, fires: bool) -> None:
    source = system(
        f"m: var = {{x, y, out}}; E = {{e}}; var0 = (2, 3, 0); E0 = ({enzyme});"
        " pr = {x + y [e -> ] 1|out};"
    )
    engine = run(source)
    if fires:
        assert engine.values() == {"x": 0, "y": 0, "out": 5.0, "e": enzyme}
    else:
        assert engine.values() == {"x": 2, "y": 3, "out": 0, "e": enzyme}


@pytest.mark.parametrize("enzyme", [0, -5, 3], ids=["zero", "negative", "positive"])
def test_program_without_variables_always_fires(enzyme: int) -> None:
    source = system(f"m: var = {{out}}; E = {{e}}; E0 = ({enzyme}); pr = {{5 * 2 [e -> ] 1|out}};")
    engine = run(source, steps=2)
    assert engine.get("out") == 20.0
    assert engine.get("e") == enzyme


def test_enzyme_used_only_as_activator_is_not_consumed() -> None:
    source = system("m: var = {x, out}; E = {e}; var0 = (1, 0); E0 = (10); pr = {x [e -> ] 1|out};")
    engine = run(source)
    assert engine.get("e") == 10
    assert engine.get("out") == 1.0
    assert engine.get("x") == 0


def test_enzyme_inside_production_is_consumed_and_counts_in_min() -> None:
    """`x + e2` with e2 = 1 < e = 3 fires although x = 5 > e, and consumes e2."""
    source = system(
        "m: var = {x, out}; E = {e, e2}; var0 = (5, 0); E0 = (3, 1); pr = {x + e2 [e -> ] 1|out};"
    )
    engine = run(source)
    assert engine.values() == {"x": 0, "out": 6.0, "e": 3, "e2": 0}


def test_all_active_programs_of_an_enzymatic_membrane_run() -> None:
    source = system(
        "m: var = {x, y, a, b, c}; E = {e}; var0 = (1, 5, 0, 0, 0); E0 = (2);"
        " pr = {x [e -> ] 1|a}; pr = {2 * x [e -> ] 1|b}; pr = {y [e -> ] 1|c};"
    )
    engine = run(source)
    # x = 1 < 2 activates both x programs (each sees x = 1); y = 5 > 2 stays idle
    assert engine.values() == {"x": 0, "y": 5, "a": 1.0, "b": 2.0, "c": 0, "e": 2}


def test_activation_uses_start_of_step_enzyme_value() -> None:
    """m1 raises the enzyme this step; m2's program still sees the old value."""
    source = system(
        "m1: var = {k}; E = {e}; E0 = (0); pr = {10 [e -> ] 1|e};",
        "m2: var = {x, out}; E = {f}; var0 = (5, 0); pr = {x [e -> ] 1|out};",
    )
    engine = run(source)
    assert engine.get("e") == 10.0
    assert engine.get("out") == 0  # e was 0 at the start of step 1
    engine.step()
    assert engine.get("out") == 5.0


# --- global namespace -------------------------------------------------------------------------


def test_program_writes_into_another_membranes_variable() -> None:
    source = system(
        "m1: var = {x}; var0 = (1);",
        "m2: var = {y}; var0 = (4); pr = {y * 2 -> 1|x};",
    )
    engine = run(source)
    assert engine.values() == {"x": 9.0, "y": 0}


def test_program_reads_another_membranes_variable() -> None:
    source = system(
        "m1: var = {x, out}; var0 = (0, 0); pr = {y + 1 -> 1|out};",
        "m2: var = {y}; var0 = (4);",
    )
    engine = run(source)
    assert engine.values() == {"x": 0, "out": 5.0, "y": 0}


def test_activating_enzyme_declared_in_another_membrane() -> None:
    source = system(
        "m1: var = {x, out}; E = {own}; var0 = (3, 0); E0 = (100); pr = {x [far -> ] 1|out};",
        "m2: var = {z}; E = {far}; E0 = (1);",
    )
    engine = run(source)
    assert engine.get("out") == 0  # far = 1 is not > 3, although own = 100 would be
    engine.set("far", 4)
    engine.step()
    assert engine.get("out") == 3.0


# --- random choice ------------------------------------------------------------------------------

RANDOM_MEMBRANE = system(
    "m: var = {k0, k1, k2}; pr = {1 -> 1|k0}; pr = {1 -> 1|k1}; pr = {1 -> 1|k2};"
)


def _counts(engine: Engine) -> list[Number]:
    return [engine.get(f"k{i}") for i in range(3)]


def test_random_choice_runs_exactly_one_program_per_step() -> None:
    engine = run(RANDOM_MEMBRANE, steps=30)
    assert sum(_counts(engine)) == 30.0


def test_random_choice_is_uniform() -> None:
    steps = 3000
    counts = _counts(run(RANDOM_MEMBRANE, steps=steps, seed=12345))
    expected = steps / 3
    chi2 = sum((c - expected) ** 2 / expected for c in counts)
    assert chi2 < 13.8  # p = 0.001 for 2 degrees of freedom


def test_random_choice_follows_pep_randint_sequence() -> None:
    """Seeded runs draw random.Random(seed).randint(0, n - 1) once per step, like PeP."""
    rng = random.Random(7)
    expected = Counter(rng.randint(0, 2) for _ in range(200))
    counts = _counts(run(RANDOM_MEMBRANE, steps=200, seed=7))
    assert counts == [float(expected[i]) for i in range(3)]


def test_random_draws_follow_h_order_across_membranes() -> None:
    """Two random membranes, H = {b, a} but a defined first: b draws first each step."""
    source = system(
        "a: var = {a0, a1}; pr = {1 -> 1|a0}; pr = {1 -> 1|a1};",
        "b: var = {b0, b1, b2}; pr = {1 -> 1|b0}; pr = {1 -> 1|b1}; pr = {1 -> 1|b2};",
        h="b, a",
    )
    rng = random.Random(21)
    a_counts, b_counts = Counter[int](), Counter[int]()
    for _ in range(100):
        b_counts[rng.randint(0, 2)] += 1
        a_counts[rng.randint(0, 1)] += 1
    engine = run(source, steps=100, seed=21)
    assert [engine.get(f"a{i}") for i in range(2)] == [float(a_counts[i]) for i in range(2)]
    assert [engine.get(f"b{i}") for i in range(3)] == [float(b_counts[i]) for i in range(3)]


def test_single_program_membrane_draws_nothing() -> None:
    """A membrane with one program consumes no random number: the other's draws are unchanged."""
    alone = run(RANDOM_MEMBRANE, steps=60, seed=4).values()
    source = system(
        "m: var = {k0, k1, k2}; pr = {1 -> 1|k0}; pr = {1 -> 1|k1}; pr = {1 -> 1|k2};",
        "q: var = {w}; pr = {1 -> 1|w};",
        h="q, m",
    )
    together = run(source, steps=60, seed=4).values()
    assert {k: together[k] for k in alone} == alone
    assert together["w"] == 60.0


def test_random_choice_is_reproducible_with_seed() -> None:
    first = run(RANDOM_MEMBRANE, steps=100, seed=3).values()
    again = run(RANDOM_MEMBRANE, steps=100, seed=3).values()
    assert first == again


def test_random_choice_differs_across_seeds() -> None:
    runs = {tuple(run(RANDOM_MEMBRANE, steps=100, seed=s).values().values()) for s in range(5)}
    assert len(runs) > 1


def test_reset_reseeds_the_random_generator() -> None:
    engine = run(RANDOM_MEMBRANE, steps=50, seed=11)
    first = engine.values()
    engine.reset()
    assert engine.steps == 0
    assert engine.values() == {"k0": 0, "k1": 0, "k2": 0}
    engine.run(50)
    assert engine.values() == first


def test_no_random_draw_for_enzymatic_membrane() -> None:
    """An enzymatic membrane runs all active programs: no choice, so the seed does not matter."""
    source = system(
        "m: var = {k0, k1}; E = {e}; E0 = (1); pr = {1 [e -> ] 1|k0}; pr = {1 [e -> ] 1|k1};"
    )
    assert run(source, steps=10, seed=1).values() == run(source, steps=10, seed=2).values()
    assert run(source, steps=10).get("k0") == 10.0


def test_run_n_equals_n_single_steps_with_random_choice() -> None:
    batched = run(RANDOM_MEMBRANE, steps=40, seed=9)
    stepped = Engine(loads(RANDOM_MEMBRANE), seed=9)
    for _ in range(40):
        stepped.step()
    assert batched.values() == stepped.values()
    assert batched.steps == stepped.steps == 40


def test_trace_yields_initial_row_then_each_step() -> None:
    engine = Engine(loads(system("m: var = {x}; var0 = (1); pr = {x * 2 -> 1|x};")))
    rows = list(engine.trace(3))
    assert rows == [(0, [1]), (1, [2.0]), (2, [4.0]), (3, [8.0])]


# --- differential: compiled engine == reference interpreter -----------------------------------

NUMBERS = ["0", "1", "2", "3", "0.5", "1.5", "2.25", "10"]
INITIAL = ["0", "1", "2", "-1", "0.5", "-1.5", "3.25", "7"]
UNARY = ["sin", "cos", "abs", "sqrt", "log", "floor", "sign", "atan", "sind", "cosd", "log2"]
BINARY_FUNCTIONS = ["min", "max", "atan2", "atan2d"]
BINARY_OPS = ["+", "-", "*", "/", "<", ">", "<=", ">=", "==", "!="]


@st.composite
def expressions(
    draw: st.DrawFn,
    names: list[str],
    depth: int = 0,
    functions: list[str] = UNARY,
    pairs: list[str] = BINARY_FUNCTIONS,
) -> str:
    """A valid production function over ``names``, mixing bare chains and parentheses."""

    def atom() -> str:
        choice = draw(st.integers(0, 9 if depth < 2 else 3))
        if choice <= 1:
            return draw(st.sampled_from(NUMBERS))
        if choice <= 3:
            return draw(st.sampled_from(names))
        inner = draw(expressions(names, depth + 1, functions, pairs))
        if choice <= 5:
            return f"({inner})"
        if choice == 6:
            return f"~({inner})"
        if choice == 7:
            return f"{draw(st.sampled_from(functions))}({inner})"
        if choice == 8:
            other = draw(expressions(names, depth + 1, functions, pairs))
            return f"{draw(st.sampled_from(pairs))}(({inner}) ({other}))"
        return f"({inner}) ^ {draw(st.sampled_from(['0', '1', '2', '3']))}"

    parts = [atom()]
    for _ in range(draw(st.integers(0, 3))):
        parts += [draw(st.sampled_from(BINARY_OPS)), atom()]
    return " ".join(parts)


@st.composite
def random_models(
    draw: st.DrawFn,
    random_choice: bool = True,
    functions: list[str] = UNARY,
    pairs: list[str] = BINARY_FUNCTIONS,
) -> str:
    """A small valid model; ``random_choice=False`` keeps one program per plain membrane."""
    count = draw(st.integers(1, 3))
    variables = [[f"x{m}_{i}" for i in range(draw(st.integers(1, 3)))] for m in range(count)]
    enzymatic = [draw(st.booleans()) for _ in range(count)]
    enzymes = [
        [f"e{m}_{i}" for i in range(draw(st.integers(1, 2)))] if enzymatic[m] else []
        for m in range(count)
    ]
    all_vars = [v for vs in variables for v in vs]
    all_names = all_vars + [e for es in enzymes for e in es]
    all_enzymes = [e for es in enzymes for e in es]
    membranes = []
    for m in range(count):
        lines = [f"var = {{{', '.join(variables[m])}}};"]
        values = draw(st.lists(st.sampled_from(INITIAL), max_size=len(variables[m])))
        if values:
            lines.append(f"var0 = ({', '.join(values)});")
        if enzymatic[m]:
            lines.append(f"E = {{{', '.join(enzymes[m])}}};")
            e0 = draw(st.lists(st.sampled_from(INITIAL), max_size=len(enzymes[m])))
            if e0:
                lines.append(f"E0 = ({', '.join(e0)});")
        programs = 3 if enzymatic[m] or random_choice else 1
        for _ in range(draw(st.integers(0, programs))):
            production = draw(expressions(all_names, functions=functions, pairs=pairs))
            rules = draw(
                st.lists(
                    st.tuples(st.integers(1, 4), st.sampled_from(all_vars)), min_size=1, max_size=3
                )
            )
            distribution = " + ".join(f"{c}|{t}" for c, t in rules)
            arrow = f"[{draw(st.sampled_from(all_enzymes))} -> ]" if enzymatic[m] else "->"
            lines.append(f"pr = {{{production} {arrow} {distribution}}};")
        membranes.append(f"m{m}: " + " ".join(lines))
    return system(*membranes)


def _finite(value: Number) -> bool:
    return not isinstance(value, float) or math.isfinite(value)


def _compare_with_reference(model: Model, seed: int, steps: int) -> None:
    engine = Engine(model, seed=seed)
    values = dict(model.initial_values)
    rng = random.Random(seed)
    for step in range(1, steps + 1):
        try:
            reference_step(model, values, rng)
            failed = not all(_finite(v) for v in values.values())
        except (ArithmeticError, ValueError, TypeError):
            failed = True
        if failed:
            event("reference fails")
            # the reference fails (or goes non-finite) here: the engine reports this very step
            with pytest.raises(EnpsRuntimeError, match=f"at step {step}"):
                engine.step()
            return
        engine.step()
        event("step compared")
        actual = engine.values()
        for name in model.names:
            assert identical(values[name], actual[name]), (
                f"step {step} `{name}`: reference {values[name]!r}, engine {actual[name]!r}"
            )


@given(source=random_models(), seed=st.integers(0, 2**16))
def test_engine_equals_reference_interpreter(source: str, seed: int) -> None:
    model = loads(source, file="gen.pep")
    _compare_with_reference(model, seed, steps=6)


@given(source=random_models(), seed=st.integers(0, 2**16))
def test_run_in_one_go_equals_single_steps(source: str, seed: int) -> None:
    model = loads(source, file="gen.pep")
    stepped = Engine(model, seed=seed, on_error="nan")
    for _ in range(6):
        stepped.step()
    batched = Engine(model, seed=seed, on_error="nan")
    batched.run(6)
    for name in model.names:
        assert identical(stepped.get(name), batched.get(name)), name
