"""Parameters: parsing NAME=LO:HI, default ranges, checks against binding and model, and the
unit-cube map (reflection at the bounds)."""

from __future__ import annotations

import pytest

from pytest_enps.errors import EnpsInputError
from pytest_enps.sim.bindings import AUTHORS_WEIGHTS
from pytest_enps.tune.params import (
    Parameter,
    check_parameters,
    decode,
    default_parameters,
    encode,
    parse_parameter,
)


def test_parse_a_parameter() -> None:
    assert parse_parameter("cruiseSpeed=0.2:3") == Parameter("cruiseSpeed", 0.2, 3.0)
    assert parse_parameter(" weightLeft1=-1e1:-0.5 ") == Parameter("weightLeft1", -10.0, -0.5)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("cruiseSpeed=1:1", "LO must be below HI"),  # the boundary: equal is refused
        ("cruiseSpeed=2:1", "LO must be below HI"),
        ("cruiseSpeed=0:inf", "bounds must be finite"),
        ("cruiseSpeed=nan:1", "bounds must be finite"),
        ("cruiseSpeed=0:x", "'x' is not a number"),
        ("cruiseSpeed", "expected NAME=LO:HI"),
        ("cruiseSpeed=0", "expected NAME=LO:HI"),
        ("3x=0:1", "'3x' is not a constant's name"),
    ],
)
def test_bad_parameters_are_one_line(text: str, message: str) -> None:
    with pytest.raises(EnpsInputError, match=message) as raised:
        parse_parameter(text)
    assert "\n" not in str(raised.value)


def test_just_below_is_fine() -> None:
    assert parse_parameter("a=0.999999:1").lo == 0.999999


def test_default_ranges_keep_the_sign_and_span_five_times() -> None:
    found = {p.name: p for p in default_parameters({**AUTHORS_WEIGHTS, "zero": 0.0})}
    assert found["weightLeft1"] == Parameter("weightLeft1", 0.0, 30.0)
    assert found["weightLeft4"] == Parameter("weightLeft4", -30.0, 0.0)
    assert found["cruiseSpeed"] == Parameter("cruiseSpeed", 0.0, 5.0)
    assert found["zero"] == Parameter("zero", -1.0, 1.0)
    assert list(found)[:2] == ["weightLeft1", "weightLeft2"]  # the binding's order


def test_checks_name_the_offending_parameter() -> None:
    constants = {"cruiseSpeed": 1.0, "extra": 2.0}
    variables = ["cruiseSpeed", "lw"]
    check_parameters([Parameter("cruiseSpeed", 0, 2)], constants, variables, "m.pep")
    with pytest.raises(EnpsInputError, match="unknown parameter 'lw'"):
        check_parameters([Parameter("lw", 0, 1)], constants, variables, "m.pep")
    with pytest.raises(EnpsInputError, match=r"model m\.pep has no constant 'extra'"):
        check_parameters([Parameter("extra", 0, 1)], constants, variables, "m.pep")
    with pytest.raises(EnpsInputError, match="cruiseSpeed is named twice"):
        check_parameters([Parameter("cruiseSpeed", 0, 1)] * 2, constants, variables, "m.pep")
    with pytest.raises(EnpsInputError, match="no parameter to tune"):
        check_parameters([], constants, variables, "m.pep")


def test_the_cube_map_reflects_at_the_bounds() -> None:
    params = [Parameter("a", -2.0, 2.0)]
    assert encode(params, {"a": 1.0}) == [0.75]
    for unit, value in [(0.75, 1.0), (0.0, -2.0), (1.0, 2.0), (1.25, 1.0), (-0.25, -1.0),
                        (2.25, -1.0), (3.0, 2.0)]:  # fmt: skip
        assert decode(params, [unit])["a"] == pytest.approx(value)
