"""Hypothesis fuzz of the parser: random text, token soups and mutated valid models.

Whatever the input, only the package's own errors may escape, and every syntax or model error
points at a real position of the text (line >= 1, column >= 1, inside the text).
"""

from __future__ import annotations

import contextlib
import re

from hypothesis import event, example, given
from hypothesis import strategies as st

from pytest_enps.errors import EnpsError, EnpsInputError, EnpsModelError, EnpsSyntaxError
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
    lines = text.removeprefix("\ufeff").split("\n")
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
