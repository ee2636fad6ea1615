from __future__ import annotations

import pytest

from pytest_enps.errors import (
    EnpsError,
    EnpsFileNotFoundError,
    EnpsInputError,
    EnpsRuntimeError,
    EnpsSyntaxError,
    Location,
)


def test_errors_subclass_root_and_the_builtin_they_mean() -> None:
    assert issubclass(EnpsSyntaxError, EnpsError)
    assert issubclass(EnpsSyntaxError, ValueError)
    assert issubclass(EnpsRuntimeError, ArithmeticError)
    assert issubclass(EnpsFileNotFoundError, FileNotFoundError)


def test_located_error_names_position_and_shows_caret() -> None:
    loc = Location("m.pep", 3, 7, "  x = {a b};\n")
    error = EnpsSyntaxError("expected `;`", loc)
    assert error.one_line == "m.pep:3:7: expected `;`"
    lines = str(error).splitlines()
    assert lines[0] == "m.pep:3:7: expected `;`"
    assert lines[1] == "      x = {a b};"
    assert lines[2].index("^") == 4 + 6


def test_unlocated_error_is_just_the_message() -> None:
    error = EnpsInputError("population must be a multiple of 4, got 10")
    assert str(error) == "population must be a multiple of 4, got 10"
    with pytest.raises(ValueError, match="multiple of 4"):
        raise error
