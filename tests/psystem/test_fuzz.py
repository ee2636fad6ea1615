"""Hypothesis fuzz of the parser: random text, token soups and mutated valid models.

Whatever the input, only the package's own errors may escape, and every syntax or model error
points at a real position of the text (line >= 1, column >= 1, inside the text).
"""

from __future__ import annotations

import contextlib
import re

from hypothesis import assume, event, example, given
from hypothesis import strategies as st

from pytest_enps.errors import (
    EnpsError,
    EnpsInputError,
    EnpsModelError,
    EnpsRuntimeError,
    EnpsSyntaxError,
)
from pytest_enps.psystem import loads
from pytest_enps.psystem.engine import Engine

VALID_MODELS = [
    """\
num_ps = {
    # membranes
    H = {m1, m2, m3};
    structure = [m1 [m2 ]m2 [m3 ]m3 ]m1;
    m1 = {
        var = {x_1, x_2, x_3};
        E = {e_1, e_2};
        pr = {2*x_1 + x_2 [e_1 -> ] 1|x_2 + 1|x_3 + 1|y_1};
        pr = {x_2 + 3*x_3 [e_1 -> ] 1|x_2 + 2|y_1};
        pr = {x_1 + 4*x_3 [e_2 -> ] 1|x_1 + 2|x_2};
        var0 = (2, 3, 4);
        E0 = (4, 1);
    };
    m2 = {
        var = {y_1, y_2};
        E = {f_1};
        pr = {y_1 + y_2 [f_1 -> ] 1|y_1 + 1|y_2 + 1|x_2};
        var0 = (3, 2);
        E0 = (5);
    };
    m3 = {
        var = {z_1, z_2};
        pr = {min((z_1) (z_2)) + sind 30 -> 1|z_1 + 1|z_2};
        pr = {(z_1 > 2) * abs(~z_2) ^ 2 -> 1|z_2};
        var0 = (2, 4.5);
    };
}
""",
    """\
ctrl = {
    H = {skin, sense, act};
    structure = [skin [sense ]sense [act ]act ]skin;
    skin = {
        var = {dist, speed};
        var0 = (0.5, 1);
    };
    sense = {
        var = {near, far};
        E = {en};
        E0 = (1);
        pr = {(dist < 0.3) * atan2((dist) (speed)) [en -> ] 1|near};
        pr = {sqrt(dist) - log(speed + 1) / 2 [en -> ] 2|far + 1|near};
    };
    act = {
        var = {left, right};
        pr = {near * max((left) (1.5)) -> 1|left 1|right};
    };
}
""",
]

_TOKEN = re.compile(r"\s+|#[^\n]*|\d+(?:\.\d+)?|\w+|->|==|!=|<=|>=|.", re.DOTALL)


def tokens_of(text: str) -> list[str]:
    """Tokens and the whitespace between them, so that joining gives the text back."""
    return _TOKEN.findall(text)


assert all("".join(tokens_of(m)) == m for m in VALID_MODELS)

VOCABULARY = [
    "H",
    "structure",
    "var",
    "E",
    "var0",
    "E0",
    "pr",
    "=",
    "{",
    "}",
    "(",
    ")",
    "[",
    "]",
    ";",
    ",",
    "->",
    "|",
    "+",
    "-",
    "~",
    "*",
    "/",
    "^",
    "<",
    ">",
    "<=",
    ">=",
    "==",
    "!=",
    "sin",
    "sind",
    "cos",
    "atan2",
    "min",
    "max",
    "sqrt",
    "log",
    "floor",
    "sign",
    "sing",
    "x",
    "y",
    "m",
    "e",
    "s",
    "0",
    "1",
    "2.5",
    "10",
    "#",
    "\n",
    " ",
    "\t",
    "\r\n",
]
CHARACTERS = st.characters(codec="utf-8") | st.sampled_from(list("{}[]();,|=->~<!#.\n\t\r é\x00"))


def check_robust(text: str) -> None:
    """Only EnpsError subclasses escape; located errors point inside ``text``."""
    error: EnpsInputError | None = None
    try:
        model = loads(text, file="fuzz.pep")
    except (EnpsSyntaxError, EnpsModelError) as caught:
        error = caught
    if error is not None:
        assert_located_inside(error, text)
        return
    # It loaded: compiling and running must not crash either.
    event("loaded")
    for mode in ("raise", "nan"):
        with contextlib.suppress(EnpsError):
            Engine(model, seed=0, on_error=mode).run(3)  # type: ignore[arg-type]


def assert_located_inside(error: EnpsInputError, text: str) -> None:
    location = error.location
    assert location is not None, error
    assert location.file == "fuzz.pep"
    # Universal newlines, as PeP reads files: \r\n, \r and \n all end a line.
    lines = re.split(r"\r\n|\r|\n", text.removeprefix("\ufeff"))
    assert 1 <= location.line <= len(lines), error.one_line
    line = lines[location.line - 1]
    assert 1 <= location.column <= len(line) + 1, error.one_line
    assert location.source_line == line
    assert error.message
    shown = str(error)
    assert shown.startswith(error.one_line)


@given(st.text(CHARACTERS, max_size=200))
@example("")
@example("s = {")
@example("s = { H = {m}; structure = [m ]m; m = { pr = {1 -> 1|x}; }; }")
def test_random_text(text: str) -> None:
    check_robust(text)


@given(st.lists(st.sampled_from(VOCABULARY), max_size=60))
def test_token_soup(soup: list[str]) -> None:
    check_robust(" ".join(soup))


@given(st.lists(st.sampled_from(VOCABULARY), max_size=40), st.sampled_from(VALID_MODELS))
def test_token_soup_inside_a_program(soup: list[str], model: str) -> None:
    """Random tokens in place of a production function, where the expression parser runs."""
    check_robust(model.replace("2*x_1 + x_2", " ".join(soup), 1))


MUTATIONS = ["delete", "duplicate", "swap", "insert-char", "replace", "truncate"]


@st.composite
def mutated_models(draw: st.DrawFn) -> str:
    tokens = tokens_of(draw(st.sampled_from(VALID_MODELS)))
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(MUTATIONS))
        i = draw(st.integers(0, len(tokens) - 1))
        if kind == "delete":
            del tokens[i]
        elif kind == "duplicate":
            tokens.insert(i, tokens[i])
        elif kind == "swap":
            j = draw(st.integers(0, len(tokens) - 1))
            tokens[i], tokens[j] = tokens[j], tokens[i]
        elif kind == "insert-char":
            token = tokens[i]
            at = draw(st.integers(0, len(token)))
            tokens[i] = token[:at] + draw(CHARACTERS) + token[at:]
        elif kind == "replace":
            tokens[i] = draw(st.sampled_from(VOCABULARY))
        else:
            del tokens[i:]
        if not tokens:
            break
    return "".join(tokens)


def test_valid_models_are_valid() -> None:
    """The fuzz seeds themselves load and run, so mutations start from valid input."""
    for text in VALID_MODELS:
        model = loads(text)
        Engine(model).run(5)


@given(mutated_models())
def test_mutated_models(text: str) -> None:
    check_robust(text)


@given(mutated_models())
def test_mutated_models_as_bytes(text: str) -> None:
    """Latin-1 bytes: non-ASCII characters become invalid UTF-8 and must be located."""
    data = text.encode("utf-8", "surrogatepass")
    mangled = text.encode("latin-1", "replace") if not text.isascii() else data
    error: EnpsInputError | None = None
    try:
        loads(mangled, file="fuzz.pep")
    except (EnpsSyntaxError, EnpsModelError) as caught:
        error = caught
    if error is not None:
        assert error.location is not None
        assert error.location.line >= 1
        assert error.location.column >= 1
        assert error.location.line <= mangled.count(b"\n") + 1


# --- engine fuzz: wild expressions never let a bare Python exception escape -------------------

WILD_ATOMS = ["x", "y", "e", "0", "1", "2", "3", "0.5", "10", "100", "1000"]
WILD_BINARY = ["+", "-", "*", "/", "<", ">", "==", "!=", "<=", ">="]
WILD_UNARY = [
    "sin",
    "cos",
    "tan",
    "cot",
    "acot",
    "asin",
    "acos",
    "atan",
    "sqrt",
    "abs",
    "log",
    "log10",
    "log2",
    "floor",
    "sign",
    "sind",
    "cosd",
    "tand",
    "cotd",
    "asind",
    "acosd",
    "atand",
    "acotd",
]
WILD_PAIR = ["min", "max", "atan2", "atan2d"]


@st.composite
def wild_expressions(draw: st.DrawFn, depth: int = 0) -> str:
    def atom() -> str:
        choice = draw(st.integers(0, 6 if depth < 3 else 1))
        if choice <= 1:
            return draw(st.sampled_from(WILD_ATOMS))
        inner = draw(wild_expressions(depth + 1))
        if choice == 2:
            return f"({inner})"
        if choice == 3:
            return f"~({inner})"
        if choice == 4:
            return f"{draw(st.sampled_from(WILD_UNARY))}({inner})"
        if choice == 5:
            # small exponents only: exact int powers of huge exponents take unbounded time
            return f"({inner}) ^ {draw(st.sampled_from(['0', '1', '2', '3', '0.5', '~1']))}"
        other = draw(wild_expressions(depth + 1))
        return f"{draw(st.sampled_from(WILD_PAIR))}(({inner}) ({other}))"

    parts = [atom()]
    for _ in range(draw(st.integers(0, 3))):
        parts += [draw(st.sampled_from(WILD_BINARY)), atom()]
    return " ".join(parts)


WILD_MODEL = """\
w = {{
 H = {{m, k}};
 structure = [m [k ]k ]m;
 m = {{
   var = {{x, y}};
   E = {{e}};
   var0 = ({x}, {y});
   E0 = ({e});
   pr = {{{p1} [e -> ] 1|x + 2|y}};
   pr = {{{p2} [e -> ] 1|y}};
 }};
 k = {{
   var = {{z}};
   pr = {{{p3} -> 1|z + 1|x}};
   pr = {{{p1} -> 3|e}};
 }};
}}
"""


@given(
    p1=wild_expressions(),
    p2=wild_expressions(),
    p3=wild_expressions(),
    start=st.tuples(*[st.sampled_from(["0", "1", "-1", "2.5", "-0.5", "7"])] * 3),
)
def test_engine_never_leaks_python_exceptions(
    p1: str, p2: str, p3: str, start: tuple[str, str, str]
) -> None:
    source = WILD_MODEL.format(p1=p1, p2=p2, p3=p3, x=start[0], y=start[1], e=start[2])
    model = loads(source, file="wild.pep")
    raising = Engine(model, seed=1)
    with contextlib.suppress(EnpsError):
        raising.run(8)
    quiet = Engine(model, seed=1, on_error="nan")
    try:
        quiet.run(8)  # on_error="nan": no exception at all
    except EnpsRuntimeError as error:
        # A known bug with its own strict xfail test (test_errors.py::
        # test_nan_mode_int_overflow_continues): exact ints too large for a float.
        assume("too large" not in str(error))
        raise
    assert quiet.steps == 8
    assert set(quiet.nonfinite) <= set(model.names)
