"""`.pep` inputs PeP reads differently from how they look, or crashes on (issue 14): each is a
located error, or a warning where PeP reads exactly what the text says."""

from __future__ import annotations

import sys
import time

import pytest

from pytest_enps.errors import EnpsModelError, EnpsSyntaxError
from pytest_enps.psystem import loads
from pytest_enps.psystem._lexer import MAX_NAME_LENGTH
from tests.psystem.helpers import EXPR_COLUMN, EXPR_LINE, one_membrane

LISTS = """s = {{
 H = {{m}};
 structure = [m ]m;
 m = {{
   var = {var};
   pr = {{a -> 1|b}};
   var0 = {var0};
 }};
}}
"""


def _error(source: str) -> EnpsSyntaxError | EnpsModelError:
    with pytest.raises((EnpsSyntaxError, EnpsModelError)) as caught:
        loads(source, file="x.pep")
    error = caught.value
    assert isinstance(error, EnpsSyntaxError | EnpsModelError)
    assert "\n" not in error.one_line
    assert len(str(error)) < 1000
    return error


@pytest.mark.parametrize(("digit", "name"), [("\u0663", "ARABIC-INDIC"), ("\uff13", "FULLWIDTH")])
def test_unicode_digits_are_located_errors_naming_the_digit(digit: str, name: str) -> None:
    error = _error(one_membrane(f"{digit} * a"))
    assert error.location is not None
    assert (error.location.line, error.location.column) == (EXPR_LINE, EXPR_COLUMN)
    assert f"({name} DIGIT THREE) is not an ASCII digit" in error.message
    assert "not an ASCII digit" in _error(one_membrane("a").replace("1|out", "\uff13|out")).message


def test_unicode_digits_inside_names_stay_names() -> None:
    model = loads(LISTS.format(var="{a, b\u0663}", var0="(1, 0)").replace("1|b}", "1|b\u0663}"))
    assert model.variable_names == ("a", "b\u0663")


def test_integers_up_to_the_largest_float_are_read_one_more_is_refused() -> None:
    largest = int(sys.float_info.max)  # 309 digits
    model = loads(LISTS.format(var="{a, b}", var0=f"({largest}, 0)"))
    assert model.initial_values["a"] == largest
    error = _error(LISTS.format(var="{a, b}", var0=f"({largest + 1}, 0)"))
    assert "(309 digits) is beyond the float range" in error.message
    assert error.location is not None
    assert (error.location.line, error.location.column) == (7, 12)
    assert "beyond the float range" in _error(one_membrane("1" + "0" * 320 + " * a")).message


@pytest.mark.parametrize(
    ("var0", "column", "message"),
    [
        ("(1 - 2, 0)", 14, "`1 - 2` in `var0`: initial values are literal numbers"),
        ("(1 -2)", 14, "`1 - 2` in `var0`"),
        ("(1,,2)", 14, "empty item in `var0`: PeP skips it"),
        ("(,1)", 12, "empty item in `var0`"),
    ],
)
def test_var0_that_pep_misreads_is_an_error(var0: str, column: int, message: str) -> None:
    error = _error(LISTS.format(var="{a, b, c}", var0=var0))
    assert message in error.message
    assert error.location is not None
    assert (error.location.line, error.location.column) == (
        7,
        column,
    )


def test_lists_that_pep_reads_as_written_load_with_a_warning() -> None:
    model = loads(LISTS.format(var="{a b}", var0="(1 2)"), file="x.pep")
    assert model.variable_names == ("a", "b")
    assert model.initial_values == {"a": 1, "b": 2}
    warnings = [(w.message, w.location.line, w.location.column) for w in model.warnings]
    assert warnings == [
        ("missing `,` between `a` and `b` in the `var` list (PeP reads them as two names)", 5, 13),
        (
            "missing `,` between `1` and `2` in the `var0` list (PeP reads them as two values)",
            7,
            14,
        ),
    ]
    empty = loads(LISTS.format(var="{a,, b}", var0="(1, 2)"))
    assert [w.message for w in empty.warnings] == ["empty item in the `var` list"]
    with pytest.raises(EnpsModelError, match="an error under --strict"):
        loads(LISTS.format(var="{a b}", var0="(1, 2)"), strict=True)
    # a trailing comma shifts nothing: no warning
    assert loads(LISTS.format(var="{a, b,}", var0="(1, 2,)")).warnings == ()


def test_a_ten_megabyte_identifier_is_refused_fast_in_one_short_line() -> None:
    started = time.process_time()
    error = _error(one_membrane("a * " + "q" * 10_000_000))
    assert time.process_time() - started < 5.0  # was 68 s in the suggestion
    assert f"is 10,000,000 characters long: at most {MAX_NAME_LENGTH}" in error.message
    assert len(error.one_line) < 200


def test_names_at_the_length_limit_are_read_and_not_suggested_for() -> None:
    longest = "v" * MAX_NAME_LENGTH
    assert "is 201 characters long" in _error(one_membrane("a * " + longest + "v")).message
    error = _error(one_membrane("a * " + longest))
    assert error.message == f"undeclared identifier `{longest}` in the production function"


TWO_MEMBRANES = """s = {
 H = {m, n};
 structure = [m [n ]n ]m;
 m = { var = {speedA, out}; pr = {speedC -> 1|out}; var0 = (0, 0); };
 n = { var = {speedB}; pr = {speedB -> 1|speedB}; var0 = (0); };
}
"""


def test_suggestions_prefer_the_membranes_own_names() -> None:
    message = _error(TWO_MEMBRANES).message
    assert message.endswith("(did you mean `speedA`?)")
    swapped = TWO_MEMBRANES.replace("speedC -> 1|out", "speedA -> 1|out").replace(
        "speedB -> 1|speedB", "speedC -> 1|speedB"
    )
    assert _error(swapped).message.endswith("(did you mean `speedB`?)")


def test_a_suggestion_among_many_names_stays_fast() -> None:
    names = [f"name{i}" for i in range(20_000)]
    source = (
        "s = { H = {m}; structure = [m ]m; m = { var = {"
        + ", ".join(names)
        + "}; pr = {nmae7 -> 1|name1}; }; }"
    )
    started = time.process_time()
    message = _error(source).message
    assert time.process_time() - started < 5.0
    assert "undeclared identifier `nmae7`" in message
