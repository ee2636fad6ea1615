"""Every error class of issue 2: type, exact line and column, and a helpful message."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from pytest_enps.errors import (
    EnpsError,
    EnpsFileNotFoundError,
    EnpsInputError,
    EnpsModelError,
    EnpsRuntimeError,
    EnpsSyntaxError,
)
from pytest_enps.psystem import load, loads
from pytest_enps.psystem.engine import Engine
from tests.psystem.helpers import EXPR_COLUMN, EXPR_LINE, one_membrane


def check(
    source: str | bytes,
    kind: type[EnpsInputError],
    line: int,
    column: int,
    *fragments: str,
    strict: bool = False,
) -> EnpsInputError:
    """Loading ``source`` raises exactly ``kind`` at ``line:column`` with all ``fragments``."""
    with pytest.raises(EnpsError) as info:
        loads(source, file="bad.pep", strict=strict)
    error = info.value
    assert type(error) is kind, f"{type(error).__name__}: {error}"
    assert isinstance(error, EnpsInputError)
    assert error.location is not None
    assert (error.location.file, error.location.line, error.location.column) == (
        "bad.pep",
        line,
        column,
    ), error.one_line
    for fragment in fragments:
        assert fragment in error.message, f"{fragment!r} not in {error.message!r}"
    assert error.one_line == f"bad.pep:{line}:{column}: {error.message}"
    assert "\n" not in error.one_line
    return error


def check_caret(error: EnpsInputError, text: str) -> None:
    """``str(error)`` shows the source line and a caret under ``text``'s first character."""
    _, shown, caret = str(error).split("\n")
    assert caret.strip() == "^"
    assert shown[caret.index("^") :].startswith(text)


def expr_error(expr: str, kind: type[EnpsInputError], offset: int, *fragments: str) -> None:
    """An error in the production function of the one-membrane model, ``offset`` into it."""
    error = check(one_membrane(expr), kind, EXPR_LINE, EXPR_COLUMN + offset, *fragments)
    check_caret(error, expr[offset : offset + 1])


MEMBRANE = """\
s = {{
 H = {{m}};
 structure = [m ]m;
 m = {{ {body} }};
}}
"""
BODY_COLUMN = 8  # first column of {body} on line 4


def membrane(body: str) -> str:
    return MEMBRANE.format(body=body)


# --- tokens ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("expr", "offset", "char"),
    [
        ("a % 2", 2, "%"),
        ("a && b", 2, "&"),
        ("!a", 0, "!"),
        ("a @ b", 2, "@"),
        ("$a", 0, "$"),
        (".5 + a", 0, "."),
        ("a → b", 2, "→"),
        ("a\\b", 1, "\\"),
    ],
    ids=["percent", "and-and", "bang", "at", "dollar", "leading-dot", "unicode-arrow", "backslash"],
)
def test_unexpected_character(expr: str, offset: int, char: str) -> None:
    expr_error(expr, EnpsSyntaxError, offset, "unexpected character", repr(char))


@pytest.mark.parametrize(
    ("expr", "word"),
    [("1e3 + a", "1e3"), ("1. + a", "1."), ("1.5.2 + a", "1.5.2"), ("2x + a", "2x")],
    ids=["exponent", "trailing-dot", "two-dots", "digit-then-letter"],
)
def test_malformed_number(expr: str, word: str) -> None:
    expr_error(expr, EnpsSyntaxError, 0, f"malformed number `{word}`")


def test_unexpected_token_in_membrane() -> None:
    error = check(membrane("var = {x}; junk;"), EnpsSyntaxError, 4, 19, "unexpected `junk`", "`pr`")
    check_caret(error, "junk")


def test_tokens_after_the_system() -> None:
    source = membrane("var = {x};") + "extra\n"
    check(source, EnpsSyntaxError, 6, 1, "`extra`", "after the end of the system")


def test_tokens_before_the_system_name() -> None:
    check("junk s = {\n H = {m};\n}\n", EnpsSyntaxError, 1, 6, "expected `=`")


def test_column_counts_characters_after_non_ascii() -> None:
    source = "s = {\n H = {éé %};\n}"
    error = check(source, EnpsSyntaxError, 2, 10, "'%'")
    check_caret(error, "%")


def test_tabs_and_crlf_keep_columns() -> None:
    for newline, indent in (("\r\n", " "), ("\n", "\t")):
        source = newline.join(
            [
                "s = {",
                f"{indent}H = {{m}};",
                f"{indent}structure = [m ]m;",
                f"{indent}m = {{ var = {{x}}; pr = {{x % 1 -> 1|x}}; }};",
                "}",
                "",
            ]
        )
        check(source, EnpsSyntaxError, 4, 27, "'%'")


# --- functions ------------------------------------------------------------------------------


def test_unknown_function() -> None:
    expr_error("foo(a)", EnpsSyntaxError, 0, "unknown function `foo`")


def test_unknown_function_suggests_close_spelling() -> None:
    expr_error("sqr(a)", EnpsSyntaxError, 0, "unknown function `sqr`", "did you mean `sqrt`?")


def test_sing_loads_with_warning_naming_sign() -> None:
    """PeP reads `sing(x)` as `sin(x)` (its tokenizer splits `sin` + `g`): run it the same."""
    model = loads(one_membrane("sing(a)"), file="w.pep")
    assert len(model.warnings) == 1
    warning = model.warnings[0]
    assert "`sing`" in warning.message
    assert "did you mean `sign`?" in warning.message
    assert "`sin`" in warning.message
    assert (warning.location.line, warning.location.column) == (EXPR_LINE, EXPR_COLUMN)
    assert str(warning).startswith(f"w.pep:{EXPR_LINE}:{EXPR_COLUMN}: warning: ")
    engine = Engine(model)
    engine.step()
    assert engine.get("out") == math.sin(1)


def test_sing_is_an_error_under_strict() -> None:
    check(
        one_membrane("sing(a)"),
        EnpsModelError,
        EXPR_LINE,
        EXPR_COLUMN,
        "`sing`",
        "`sign`",
        "strict",
        strict=True,
    )


@pytest.mark.parametrize("expr", ["out(a)", "c (a + b)"], ids=["out", "c-space"])
def test_variable_followed_by_parenthesis(expr: str) -> None:
    with pytest.raises(EnpsSyntaxError) as info:
        loads(one_membrane(expr), file="bad.pep")
    message = info.value.message
    assert "unknown function" not in message
    assert "operator" in message


def test_comma_between_function_operands() -> None:
    expr_error("min(a, b)", EnpsSyntaxError, 5, "`,`", "min((a) (b))")


# --- expressions: operators and operands ------------------------------------------------------


@pytest.mark.parametrize(
    ("expr", "offset", "fragment"),
    [
        ("~~a", 0, "`~` has no operand"),
        ("- 2 + a", 0, "write `~` for unary minus"),
        ("2^-1", 2, "`-` needs an operand"),
        ("a +", 2, "`+` needs an operand"),
        ("+ a", 0, "`+` needs an operand"),
        ("a < > b", 4, "`>` needs an operand"),
    ],
    ids=[
        "double-negation",
        "leading-minus",
        "power-minus",
        "trailing-plus",
        "leading-plus",
        "lt-gt",
    ],
)
def test_operator_without_operand(expr: str, offset: int, fragment: str) -> None:
    expr_error(expr, EnpsSyntaxError, offset, fragment)


@pytest.mark.parametrize(
    ("expr", "offset"),
    [("a b", 2), ("a 2", 2), ("(a)(b)", 3), ("a sin(b)", 2)],
    ids=["two-names", "name-number", "two-groups", "name-then-call"],
)
def test_two_operands_without_operator(expr: str, offset: int) -> None:
    expr_error(expr, EnpsSyntaxError, offset, "two operands with no operator")


def test_two_operands_after_a_call_points_at_the_stray_operand() -> None:
    expr_error("abs(a) b", EnpsSyntaxError, 7, "two operands with no operator")


def test_empty_production() -> None:
    expr_error("()", EnpsSyntaxError, 0, "empty production function")


def test_semicolon_inside_an_expression() -> None:
    expr_error("a; b", EnpsSyntaxError, 1, "unexpected `;`")


# --- undeclared identifiers -------------------------------------------------------------------


def test_undeclared_identifier_in_production_suggests() -> None:
    expr_error(
        "2 * outt",
        EnpsModelError,
        4,
        "undeclared identifier `outt`",
        "production",
        "did you mean `out`?",
    )


def test_undeclared_identifier_in_distribution_suggests() -> None:
    source = membrane("var = {speed, out}; pr = {speed -> 1|outt};")
    error = check(
        source,
        EnpsModelError,
        4,
        45,
        "undeclared identifier `outt`",
        "repartition protocol",
        "did you mean `out`?",
    )
    check_caret(error, "outt")


def test_undeclared_enzyme_suggests() -> None:
    source = membrane("var = {x, out}; E = {e_left}; pr = {x [e_lef -> ] 1|out};")
    error = check(
        source,
        EnpsModelError,
        4,
        47,
        "undeclared identifier `e_lef`",
        "enzyme",
        "did you mean `e_left`?",
    )
    check_caret(error, "e_lef")


def test_undeclared_identifier_without_close_match_has_no_suggestion() -> None:
    error = check(one_membrane("zzzzzz"), EnpsModelError, EXPR_LINE, EXPR_COLUMN, "`zzzzzz`")
    assert "did you mean" not in error.message


# --- missing `;` -------------------------------------------------------------------------------


def test_missing_semicolon_after_var_list_before_pr() -> None:
    """PeP swallows the program into the variable list; we stop where the `;` belongs."""
    source = one_membrane("a").replace("var = {a, b, c, out};", "var = {a, b, c, out}")
    error = check(source, EnpsSyntaxError, 5, 24, "missing `;`", "`var` list", "found `pr`")
    assert str(error).split("\n")[2].index("^") == 4 + 23


def test_missing_semicolon_after_bare_var_list_before_pr() -> None:
    source = membrane("var = x, y pr = {x -> 1|y};")
    check(source, EnpsSyntaxError, 4, 18, "missing `;`", "found `pr`")


def test_missing_semicolon_after_program() -> None:
    source = one_membrane("a").replace("1|out};", "1|out}")
    check(source, EnpsSyntaxError, 6, 21, "missing `;` after the program", "found `var0`")


def test_missing_semicolon_after_h() -> None:
    source = membrane("var = {x};").replace("H = {m};", "H = {m}")
    check(source, EnpsSyntaxError, 2, 9, "missing `;` after the `H` list", "found `structure`")


def test_missing_semicolon_after_structure() -> None:
    source = membrane("var = {x};").replace("[m ]m;", "[m ]m")
    check(source, EnpsSyntaxError, 3, 19, "missing `;` after the membrane structure")


# --- unbalanced brackets ----------------------------------------------------------------------


def test_unclosed_parenthesis() -> None:
    expr_error("2*(a+1", EnpsSyntaxError, 2, "unbalanced `(`", "never closed")


def test_unopened_parenthesis() -> None:
    expr_error("2*a+1)", EnpsSyntaxError, 5, "unbalanced `)`")


def test_unclosed_nested_parenthesis_points_at_an_open_one() -> None:
    expr_error("((a + 1) * (b", EnpsSyntaxError, 11, "unbalanced `(`")


def test_unclosed_system_brace() -> None:
    source = membrane("var = {x};").removesuffix("}\n")
    check(source, EnpsSyntaxError, 1, 1, "`{` is never closed")


def test_extra_closing_brace() -> None:
    check(membrane("var = {x};") + "}\n", EnpsSyntaxError, 6, 1, "unexpected `}`")


def test_unclosed_structure_bracket() -> None:
    source = membrane("var = {x};").replace("[m ]m;", "[m ;")
    check(source, EnpsSyntaxError, 3, 17, "expected `]` to close membrane `m`")


def test_extra_structure_bracket() -> None:
    source = membrane("var = {x};").replace("[m ]m;", "[m ]m ]m;")
    check(source, EnpsSyntaxError, 3, 19, "found `]`")


def test_unclosed_program_brace() -> None:
    source = membrane("var = {x}; pr = {x -> 1|x;")
    check(source, EnpsSyntaxError, 4, 33, "found `;`")


def test_unclosed_var_list() -> None:
    source = membrane("var = {x, y; pr = {x -> 1|y};")
    check(source, EnpsSyntaxError, 4, 19, "expected `}` to close the `var` list")


# --- structure --------------------------------------------------------------------------------


def test_structure_missing() -> None:
    source = membrane("var = {x};").replace(" structure = [m ]m;\n", "")
    check(source, EnpsModelError, 2, 2, "missing `structure")


def test_structure_unknown_label() -> None:
    source = membrane("var = {x};").replace("[m ]m;", "[m [q ]q ]m;")
    error = check(source, EnpsModelError, 3, 18, "`q`", "not in H")
    check_caret(error, "q")


def test_structure_unknown_label_suggests() -> None:
    source = (
        "s = {\n H = {left, right};\n structure = [left [rigth ]rigth ]left;\n"
        " left = { var = {x}; };\n right = { var = {y}; };\n}\n"
    )
    check(source, EnpsModelError, 3, 21, "`rigth`", "did you mean `right`?")


def test_structure_places_membrane_twice() -> None:
    source = (
        "s = {\n H = {m, n};\n structure = [m [n ]n [n ]n ]m;\n"
        " m = { var = {x}; };\n n = { var = {z}; };\n}\n"
    )
    check(source, EnpsModelError, 3, 24, "`n` twice")


def test_structure_does_not_place_a_membrane() -> None:
    source = (
        "s = {\n H = {m, n};\n structure = [m ]m;\n m = { var = {x}; };\n n = { var = {z}; };\n}\n"
    )
    check(source, EnpsModelError, 2, 10, "`n`", "not placed")


def test_structure_mismatched_closing_label() -> None:
    source = (
        "s = {\n H = {m, n};\n structure = [m [n ]m ]n;\n"
        " m = { var = {x}; };\n n = { var = {z}; };\n}\n"
    )
    check(source, EnpsSyntaxError, 3, 21, "`]m` closes membrane `n`")


def test_structure_with_two_skins() -> None:
    source = (
        "s = {\n H = {m, n};\n structure = [m ]m [n ]n;\n"
        " m = { var = {x}; };\n n = { var = {y}; };\n}\n"
    )
    check(source, EnpsModelError, 3, 21, "outermost")


def test_structure_numeric_label() -> None:
    source = membrane("var = {x};").replace("[m ]m;", "[1 ]1;")
    check(source, EnpsSyntaxError, 3, 15, "labels must be names")


def test_membrane_listed_in_h_never_defined() -> None:
    source = "s = {\n H = {m, ghost};\n structure = [m [ghost ]ghost ]m;\n m = { var = {x}; };\n}\n"
    check(source, EnpsModelError, 2, 10, "`ghost`", "never defined")


def test_membrane_not_in_h() -> None:
    source = membrane("var = {x};").replace(" m = {", " q = {")
    check(source, EnpsSyntaxError, 4, 2, "`q` is not a membrane listed in H")


def test_h_missing() -> None:
    source = membrane("var = {x};").replace(" H = {m};\n", "")
    check(source, EnpsSyntaxError, 3, 2, "before `H`")


# --- duplicates -------------------------------------------------------------------------------


def test_duplicate_variable_across_membranes() -> None:
    source = (
        "s = {\n H = {m, n};\n structure = [m [n ]n ]m;\n"
        " m = { var = {x, y}; };\n n = { var = {x}; };\n}\n"
    )
    error = check(source, EnpsModelError, 5, 15, "`x` is declared twice", "line 4")
    check_caret(error, "x")


def test_variable_and_enzyme_with_the_same_name() -> None:
    check(membrane("var = {x}; E = {x};"), EnpsModelError, 4, 24, "`x` is declared twice")


def test_duplicate_membrane_definition() -> None:
    source = membrane("var = {x};").replace(" m = {", " m = { var = {y}; };\n m = {", 1)
    check(source, EnpsModelError, 5, 2, "`m` is defined twice", "line 4")


def test_duplicate_label_in_h() -> None:
    source = membrane("var = {x};").replace("H = {m};", "H = {m, m};")
    check(source, EnpsModelError, 2, 10, "listed twice in H")


def test_var_list_given_twice() -> None:
    check(membrane("var = {x}; var = {y};"), EnpsSyntaxError, 4, 19, "`var` is given twice")


# --- repartition coefficients ---------------------------------------------------------------


@pytest.mark.parametrize(
    ("rules", "offset", "fragment"),
    [
        ("1.5|x", 0, "`1.5` must be a whole number"),
        ("1|x + 0.5|y", 6, "`0.5` must be a whole number"),
        ("-1|x", 0, "cannot be negative"),
        ("~1|x", 0, "cannot be negative"),
        ("x", 0, "coefficient|variable"),
        ("0|x", 0, "sum to 0"),
    ],
    ids=["fraction", "second-fraction", "negative", "tilde", "no-coefficient", "zero-sum"],
)
def test_bad_repartition_coefficient(rules: str, offset: int, fragment: str) -> None:
    source = membrane(f"var = {{x, y}}; pr = {{x -> {rules}}};")
    kind = EnpsModelError if "sum" in fragment else EnpsSyntaxError
    check(source, kind, 4, 33 + offset, fragment)


def test_empty_repartition() -> None:
    check(membrane("var = {x}; pr = {x -> };"), EnpsSyntaxError, 4, 30, "empty repartition")


# --- initial values -------------------------------------------------------------------------


def test_more_initial_values_than_variables() -> None:
    error = check(
        membrane("var = {x, y}; var0 = (1, 2, 3);"),
        EnpsModelError,
        4,
        36,
        "`var0`",
        "3 values for 2 variables",
    )
    check_caret(error, "3")


def test_more_initial_enzyme_values_than_enzymes() -> None:
    check(
        membrane("var = {x}; E = {e}; E0 = (1, 2);"),
        EnpsModelError,
        4,
        37,
        "`E0`",
        "2 values for 1 enzymes",
    )


def test_initial_value_must_be_a_number() -> None:
    check(membrane("var = {x}; var0 = (y);"), EnpsSyntaxError, 4, 27, "expected a number")


def test_initial_value_with_tilde() -> None:
    check(membrane("var = {x}; var0 = (~3);"), EnpsSyntaxError, 4, 27, "with `-`")


def test_number_in_variable_list() -> None:
    check(membrane("var = {x, 3};"), EnpsSyntaxError, 4, 18, "found the number `3`")


# --- enzymes ------------------------------------------------------------------------------------


def test_program_without_enzyme_in_enzymatic_membrane() -> None:
    check(
        membrane("var = {x, y}; E = {e}; pr = {x -> 1|y};"),
        EnpsModelError,
        4,
        36,
        "no enzyme `[e -> ]`",
    )


def test_bad_enzyme_form() -> None:
    check(
        membrane("var = {x, out}; E = {e}; pr = {x [e] 1|out};"),
        EnpsSyntaxError,
        4,
        43,
        "expected `->`",
        "`[e -> ]`",
    )


def test_enzyme_in_non_enzymatic_membrane_warns() -> None:
    source = membrane("var = {x, y}; pr = {x [y -> ] 1|y};")
    model = loads(source)
    assert len(model.warnings) == 1
    assert "no `E` list" in model.warnings[0].message
    check(source, EnpsModelError, 4, 31, "no `E` list", strict=True)


# --- empty file and encoding ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("source", "line"),
    [("", 1), ("   \n\n", 3), ("# only a comment\n", 2), (b"", 1)],
    ids=["empty", "whitespace", "comment", "empty-bytes"],
)
def test_empty_file(source: str | bytes, line: int) -> None:
    check(source, EnpsSyntaxError, line, 1, "empty file")


def test_non_utf8_byte() -> None:
    check(b"s = {\n H = {m\xff};\n}", EnpsSyntaxError, 2, 8, "not UTF-8", "0xff")


def test_non_utf8_byte_on_first_line() -> None:
    check(b"\xc3(s = {", EnpsSyntaxError, 1, 1, "not UTF-8", "0xc3")


def test_non_utf8_column_counts_characters() -> None:
    check(" H = {éé".encode() + b"\xff};", EnpsSyntaxError, 1, 9, "not UTF-8")


def test_non_utf8_error_shows_the_line_with_a_caret() -> None:
    with pytest.raises(EnpsSyntaxError) as info:
        loads(b"s = {\n H = {m\xff};\n}", file="bad.pep")
    lines = str(info.value).split("\n")
    assert len(lines) == 3
    assert lines[2].index("^") == 4 + 7


def test_cr_only_line_endings_load_like_pep() -> None:
    text = "s = {\n # comment\n H = {m};\n structure = [m ]m;\n m = { var = {x}; };\n}\n"
    assert loads(text.replace("\n", "\r")).names == ("x",)


def test_lone_surrogate_in_text_is_located() -> None:
    check("s = {\n H = {m\udcff};\n}", EnpsSyntaxError, 2, 8)


def test_utf8_bom_is_accepted() -> None:
    model = loads("\ufeff" + membrane("var = {x};"))
    assert model.names == ("x",)


# --- distribution targets outside the neighbourhood ------------------------------------------

FAR = """\
s = {
 H = {m, n, k};
 structure = [m [n ]n [k ]k ]m;
 m = { var = {x}; };
 n = { var = {y}; pr = {2 -> 1|z}; };
 k = { var = {z}; };
}
"""


def test_distribution_to_a_sibling_warns() -> None:
    model = loads(FAR, file="far.pep")
    assert len(model.warnings) == 1
    warning = model.warnings[0]
    assert (warning.location.line, warning.location.column) == (5, 32)
    assert "`z`" in warning.message
    assert "`k`" in warning.message
    engine = Engine(model)
    engine.step()
    assert engine.get("z") == 2.0  # PeP ignores the structure: it still runs


def test_distribution_to_a_sibling_is_an_error_under_strict() -> None:
    check(FAR, EnpsModelError, 5, 32, "`z`", "strict", strict=True)


@pytest.mark.parametrize("target", ["x", "y", "w"], ids=["parent", "own", "child"])
def test_distribution_to_own_parent_or_child_is_fine(target: str) -> None:
    source = (
        "s = {\n H = {m, n, k};\n structure = [m [n [k ]k ]n ]m;\n m = { var = {x}; };\n"
        f" n = {{ var = {{y}}; pr = {{2 -> 1|{target}}}; }};\n k = {{ var = {{w}}; }};\n}}\n"
    )
    assert loads(source, strict=True).warnings == ()


# --- files ----------------------------------------------------------------------------------


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "nope.pep"
    with pytest.raises(EnpsFileNotFoundError) as info:
        load(path)
    assert str(path) in str(info.value)
    assert isinstance(info.value, FileNotFoundError)


def test_directory_instead_of_file(tmp_path: Path) -> None:
    with pytest.raises(EnpsFileNotFoundError, match="directory"):
        load(tmp_path)


def test_path_with_nul_byte() -> None:
    with pytest.raises(EnpsError):
        load("model\x00.pep")


def test_load_reports_the_path_in_locations(tmp_path: Path) -> None:
    path = tmp_path / "m.pep"
    path.write_text(one_membrane("a % 1"))
    with pytest.raises(EnpsSyntaxError) as info:
        load(path)
    assert info.value.one_line.startswith(f"{path}:{EXPR_LINE}:{EXPR_COLUMN + 2}: ")


# --- run time --------------------------------------------------------------------------------

RUNTIME = """\
s = {{
 H = {{m1, m2}};
 structure = [m1 [m2 ]m2 ]m1;
 m1 = {{
   var = {{c}};
   var0 = (3);
   pr = {{c - 1 -> 1|c}};
 }};
 m2 = {{
   var = {{y}};
   pr = {{{expr} -> 1|y}};
 }};
}}
"""


@pytest.mark.parametrize(
    ("expr", "kind"),
    [
        ("1 / c", "division by zero"),
        ("sqrt(~1 + c)", "domain error"),
        ("log(c)", "domain error"),
        ("cot(c)", "division by zero"),
        ("asin(2 - c)", "domain error"),
        ("(c - 1) ^ (1 / 3)", "domain error"),
    ],
    ids=[
        "division",
        "sqrt-negative",
        "log-zero",
        "cot-zero",
        "asin-out-of-domain",
        "complex-power",
    ],
)
def test_runtime_error_names_membrane_program_and_step(expr: str, kind: str) -> None:
    """c counts 3, 2, 1, 0: the failure happens at step 4, in membrane m2's program 1."""
    engine = Engine(loads(RUNTIME.format(expr=expr), file="rt.pep"))
    with pytest.raises(EnpsRuntimeError) as info:
        engine.run(10)
    message = str(info.value)
    assert message.startswith("rt.pep:11:9: "), message
    assert kind in message
    assert "membrane `m2` program 1" in message
    assert "at step 4" in message
    assert engine.steps == 3
    assert isinstance(info.value, ArithmeticError)


@pytest.mark.parametrize(
    "expr", ["sqrt(~1)", "log(0)", "1 / 0"], ids=["sqrt-minus-one", "log-zero", "div-zero"]
)
def test_runtime_error_at_first_step(expr: str) -> None:
    engine = Engine(loads(one_membrane(expr), file="op.pep"))
    with pytest.raises(EnpsRuntimeError, match=r"membrane `m` program 1 .* at step 1"):
        engine.step()
    assert engine.steps == 0


def test_runtime_error_leaves_state_of_last_completed_step() -> None:
    engine = Engine(loads(RUNTIME.format(expr="1 / c"), file="rt.pep"))
    with pytest.raises(EnpsRuntimeError):
        engine.run(10)
    assert engine.values() == {"c": 0.0, "y": 1 / 3 + 1 / 2 + 1.0}


GROWTH = """\
s = {{
 H = {{m}};
 structure = [m ]m;
 m = {{
   var = {{x, y}};
   var0 = ({x}, 0);
   pr = {{{expr} -> 1|x}};
 }};
}}
"""


def test_int_power_overflow_is_a_runtime_error() -> None:
    """x^2000 with x = 2 is an exact int too large for the float distribution."""
    engine = Engine(loads(GROWTH.format(x=2, expr="x^2000"), file="g.pep"))
    with pytest.raises(EnpsRuntimeError) as info:
        engine.step()
    message = str(info.value)
    assert "overflow" in message
    assert "membrane `m` program 1" in message
    assert "at step 1" in message


def test_float_overflow_by_repeated_multiplication() -> None:
    """x doubles 1e6-fold per step from 1.0: 1e306 at step 51, inf at step 52."""
    engine = Engine(loads(GROWTH.format(x=1.0, expr="x * 1000000"), file="g.pep"))
    with pytest.raises(EnpsRuntimeError) as info:
        engine.run(100)
    message = str(info.value)
    assert "overflow" in message
    assert "membrane `m` program 1" in message
    assert "at step 52" in message
    assert engine.steps == 51
    assert engine.get("x") == pytest.approx(1e306)


def test_nan_mode_continues_and_reports_nonfinite() -> None:
    engine = Engine(loads(GROWTH.format(x=1.0, expr="x * 1000000"), file="g.pep"), on_error="nan")
    engine.run(60)
    assert engine.steps == 60
    assert engine.get("x") == math.inf
    assert engine.nonfinite == {"x": 52}


def test_nan_mode_division_by_zero() -> None:
    engine = Engine(loads(RUNTIME.format(expr="1 / c"), file="rt.pep"), on_error="nan")
    engine.run(6)
    assert engine.steps == 6
    assert engine.get("y") == math.inf
    assert engine.nonfinite == {"y": 4}


@pytest.mark.parametrize("expr", ["sqrt(~1 + c)", "log(c)"], ids=["sqrt", "log"])
def test_nan_mode_domain_error_gives_nan(expr: str) -> None:
    engine = Engine(loads(RUNTIME.format(expr=expr), file="rt.pep"), on_error="nan")
    engine.run(6)
    assert math.isnan(engine.get("y"))
    assert engine.nonfinite == {"y": 4}


@pytest.mark.parametrize(
    "expr",
    [
        pytest.param("x^2000", id="share"),
        pytest.param("x^2000 * 0.5", id="times-float"),
        pytest.param("x^2000 + 0.5", id="plus-float"),
    ],
)
def test_nan_mode_int_overflow_continues(expr: str) -> None:
    engine = Engine(loads(GROWTH.format(x=2, expr=expr), file="g.pep"), on_error="nan")
    engine.run(3)
    assert engine.steps == 3
    assert engine.get("x") == math.inf
    assert engine.nonfinite == {"x": 1}


def test_nan_mode_int_overflow_in_division_gives_inf() -> None:
    engine = Engine(loads(GROWTH.format(x=2, expr="x^2000 / 3"), file="g.pep"), on_error="nan")
    engine.run(3)
    assert engine.get("x") == math.inf
    assert engine.nonfinite == {"x": 1}


def test_nan_mode_function_of_huge_int_follows_ieee() -> None:
    engine = Engine(loads(GROWTH.format(x=2, expr="atan(x^2000)"), file="g.pep"), on_error="nan")
    engine.step()
    assert engine.get("x") == math.pi / 2


MID_RUN = """s = {{
 H = {{m, k}};
 structure = [m [k ]k ]m;
 m = {{ var = {{x, y}}; var0 = ({big}, 1); pr = {{x * x -> 1|y}}; }};
 k = {{ var = {{z}}; pr = {{1 / y -> 1|z}}; }};
}}
""".format(big="1" + "0" * 200 + ".0")


def test_overflow_mid_run_is_reported_step_by_step() -> None:
    """y = 1e400 = inf at step 1 (then 1/inf brings everything back to finite at step 2)."""
    engine = Engine(loads(MID_RUN, file="mid.pep"))
    with pytest.raises(EnpsRuntimeError, match=r"membrane `m` program 1 .* at step 1"):
        engine.step()


def test_overflow_mid_run_is_reported_by_run_n() -> None:
    engine = Engine(loads(MID_RUN, file="mid.pep"))
    with pytest.raises(EnpsRuntimeError, match=r"membrane `m` program 1 .* at step 1"):
        engine.run(2)


def test_runtime_error_in_distribution_rolls_back_the_step() -> None:
    engine = Engine(loads(GROWTH.format(x=2, expr="x^2000"), file="g.pep"))
    with pytest.raises(EnpsRuntimeError):
        engine.step()
    assert engine.steps == 0
    assert engine.values() == {"x": 2, "y": 0}


def test_on_error_must_be_known() -> None:
    with pytest.raises(EnpsInputError, match="on_error"):
        Engine(loads(one_membrane("a")), on_error="ignore")  # type: ignore[arg-type]


def test_negative_steps_rejected() -> None:
    engine = Engine(loads(one_membrane("a")))
    with pytest.raises(EnpsInputError, match="steps"):
        engine.run(-1)


@pytest.mark.parametrize(
    ("name", "value", "fragment"),
    [
        ("outt", 1, "did you mean `out`?"),
        ("a", "1", "must be a number"),
        ("a", True, "must be a number"),
        ("a", math.nan, "finite"),
        ("a", math.inf, "finite"),
    ],
    ids=["unknown-name", "string", "bool", "nan", "inf"],
)
def test_set_rejects_bad_input(name: str, value: object, fragment: str) -> None:
    engine = Engine(loads(one_membrane("a")))
    with pytest.raises(EnpsInputError, match=fragment):
        engine.set(name, value)  # type: ignore[arg-type]


def test_get_unknown_name() -> None:
    engine = Engine(loads(one_membrane("a")))
    with pytest.raises(EnpsInputError, match="did you mean `out`"):
        engine.get("outt")


# --- no bare Python exception escapes, whatever the size of the input ---------------------------


def _loads_and_steps(source: str) -> float | None:
    """Load and run one step; the package's own errors are fine, nothing else is."""
    located: EnpsInputError | None = None
    try:
        engine = Engine(loads(source, file="big.pep"))
        engine.step()
    except (EnpsSyntaxError, EnpsModelError) as error:
        located = error
    except EnpsRuntimeError:
        return None
    if located is not None:
        assert located.location is not None
        assert located.location.line >= 1
        assert located.location.column >= 1
        return None
    return float(engine.get("out"))


def test_huge_integer_literal_in_production() -> None:
    _loads_and_steps(one_membrane("9" * 5000 + " + a"))


def test_huge_integer_initial_value() -> None:
    _loads_and_steps(one_membrane("a", a=int("1" + "0" * 10)).replace("10000000000", "9" * 5000))


def test_float_literal_rounding_to_infinity() -> None:
    _loads_and_steps(one_membrane("9" * 400 + ".5 + a"))


def test_infinite_initial_value_is_rejected_at_load() -> None:
    source = one_membrane("a", a=1.5).replace("(1.5,", "(" + "9" * 400 + ".5,")
    with pytest.raises(EnpsSyntaxError, match="beyond the float range") as info:
        loads(source, file="big.pep")
    assert info.value.location is not None
    assert info.value.location.line == 7


@pytest.mark.parametrize("terms", [150, 201])
def test_long_sum_within_limits(terms: int) -> None:
    assert _loads_and_steps(one_membrane(" + ".join(["a"] * terms))) == float(terms)


def test_sum_of_300_terms() -> None:
    assert _loads_and_steps(one_membrane(" + ".join(["a"] * 300))) == 300.0


@pytest.mark.xfail(
    reason="KNOWN LIMITATION: a production of 1000 summed terms (PeP runs it) is refused with "
    "the located error `expression nests more than 400 operations deep`",
    strict=True,
)
def test_sum_of_1000_terms() -> None:
    assert _loads_and_steps(one_membrane(" + ".join(["a"] * 1000))) == 1000.0


def test_chain_of_200_subtractions() -> None:
    assert _loads_and_steps(one_membrane("a" + " - ~1" * 200)) == 201.0


def test_deeply_nested_calls() -> None:
    value = _loads_and_steps(one_membrane("sin(" * 250 + "a" + ")" * 250))
    if value is not None:
        expected = 1.0
        for _ in range(250):
            expected = math.sin(expected)
        assert value == expected


def test_deeply_nested_parentheses_are_fine() -> None:
    assert _loads_and_steps(one_membrane("(" * 1000 + "a" + ")" * 1000)) == 1.0


ACCUMULATE = """\
s = {{
 H = {{m}};
 structure = [m ]m;
 m = {{ var = {{x, y}}; var0 = ({big}, {big}); pr = {{x * 17 -> 1|y}}; }};
}}
""".format(big="1" + "0" * 307 + ".0")


def test_overflow_in_distribution_names_variable_and_step() -> None:
    """1.7e308 is finite, but y = 1e307 + 1.7e308 is not."""
    engine = Engine(loads(ACCUMULATE, file="acc.pep"))
    with pytest.raises(EnpsRuntimeError) as info:
        engine.step()
    message = str(info.value)
    assert message.startswith("acc.pep")
    assert "overflow" in message
    assert "`y`" in message
    assert "step 1" in message
    assert engine.steps == 0
    assert engine.values() == {"x": 1e307, "y": 1e307}


def test_overflow_in_distribution_names_the_program() -> None:
    engine = Engine(loads(ACCUMULATE, file="acc.pep"))
    with pytest.raises(EnpsRuntimeError, match="membrane `m` program 1"):
        engine.step()


def test_reset_clears_nonfinite_report() -> None:
    engine = Engine(loads(ACCUMULATE, file="acc.pep"), on_error="nan")
    engine.run(2)
    assert engine.nonfinite == {"y": 1}
    engine.reset()
    assert engine.nonfinite == {}
    assert engine.values() == {"x": 1e307, "y": 1e307}


def test_runtime_error_is_located_with_a_caret() -> None:
    engine = Engine(loads(RUNTIME.format(expr="1 / c"), file="rt.pep"))
    with pytest.raises(EnpsRuntimeError) as info:
        engine.run(10)
    error = info.value
    location = error.location  # type: ignore[attr-defined]
    assert (location.file, location.line, location.column) == ("rt.pep", 11, 9)
    assert "\n" not in error.one_line  # type: ignore[attr-defined]
    shown = str(error).split("\n")
    assert shown[1].strip() == "pr = {1 / c -> 1|y};"
    assert shown[2].strip() == "^"


@pytest.mark.parametrize(
    ("expr", "expected"),
    [
        ("1 / 0", math.inf),
        ("~1 / 0", -math.inf),
        ("1 / tan(0)", math.inf),
        ("atan(1 / 0)", math.pi / 2),
        ("sqrt(~1)", math.nan),
    ],
    ids=["div", "neg-div", "one-over-tan", "atan-of-inf", "sqrt"],
)
def test_nan_mode_gives_ieee_values(expr: str, expected: float) -> None:
    engine = Engine(loads(one_membrane(expr), file="op.pep"), on_error="nan")
    engine.step()
    value = engine.get("out")
    assert value == expected or (math.isnan(expected) and math.isnan(value))


@pytest.mark.parametrize(
    ("expr", "expected"),
    [("cot(0)", math.inf), ("acot(0)", math.pi / 2), ("0 ^ ~1", math.inf), ("log(0)", -math.inf)],
    ids=["cot", "acot", "zero-power-negative", "log"],
)
def test_nan_mode_functions_give_ieee_values(expr: str, expected: float) -> None:
    engine = Engine(loads(one_membrane(expr), file="op.pep"), on_error="nan")
    engine.step()
    assert engine.get("out") == expected


FAILS_AT_4 = """\
s = {
 H = {m, g, r};
 structure = [m [g ]g [r ]r ]m;
 m = { var = {c}; pr = {c + 1 -> 1|c}; };
 g = { var = {big}; pr = {(c > 2.5) * 10^400 -> 1|big}; };
 r = {
   var = {k0, k1, k2};
   pr = {1 -> 1|k0}; pr = {1 -> 1|k1}; pr = {1 -> 1|k2};
 };
}
"""


def test_state_after_a_distribution_error_is_the_last_good_step() -> None:
    """An int too large for the share fails in the distribution of step 4; random draws too."""
    model = loads(FAILS_AT_4, file="f4.pep")
    engine = Engine(model, seed=5)
    with pytest.raises(EnpsRuntimeError, match=r"membrane `g` program 1 .* at step 4"):
        engine.run(10)
    good = Engine(model, seed=5)
    good.run(3)
    assert engine.steps == 3
    assert engine.values() == good.values()
    # and the failure is repeatable from there
    with pytest.raises(EnpsRuntimeError, match="at step 4"):
        engine.step()
    assert engine.values() == good.values()
