"""The model object tools inspect: membranes, tree, declarations, programs, positions."""

from __future__ import annotations

import pytest

from pytest_enps.errors import EnpsModelError
from pytest_enps.psystem import loads
from pytest_enps.psystem.model import Call, Model, Num, Ref

SOURCE = """\
robot = {
 H = {skin, left, right};
 structure = [skin [left ]left [right ]right ]skin;
 right = {
   var = {r1, r2};
   pr = {r1 + 1 -> 1|r2};
 };
 skin = {
   var = {s};
   E = {es};
   var0 = (4);
   E0 = (9);
   pr = {s * 2 [es -> ] 1|r1 + 3|l1};
   pr = {5 [es -> ] 1|s};
 };
 left = {
   var = {l1};
   E = {el};
 };
}
"""


@pytest.fixture(scope="module")
def model() -> Model:
    return loads(SOURCE, file="robot.pep")


def test_membranes_are_in_h_order(model: Model) -> None:
    assert [m.name for m in model.membranes] == ["skin", "left", "right"]


def test_tree(model: Model) -> None:
    assert model.root.name == "skin"
    assert model.membrane("skin").children == ("left", "right")
    assert model.membrane("left").parent == "skin"
    assert model.membrane("skin").parent is None
    with pytest.raises(KeyError):
        model.membrane("nose")


def test_declarations_are_in_file_order(model: Model) -> None:
    assert model.variable_names == ("r1", "r2", "s", "l1")
    assert model.enzyme_names == ("es", "el")
    assert model.names == ("r1", "r2", "s", "l1", "es", "el")
    assert model.initial_values == {"r1": 0, "r2": 0, "s": 4, "l1": 0, "es": 9, "el": 0}
    declaration = model.declaration("es")
    assert (declaration.membrane, declaration.kind, declaration.initial) == ("skin", "enzyme", 9)
    assert (declaration.location.line, declaration.location.column) == (10, 9)
    assert "s" in model
    assert "nose" not in model


def test_enzymatic_flag(model: Model) -> None:
    assert model.membrane("skin").enzymatic
    assert model.membrane("left").enzymatic  # an E list, even without programs
    assert not model.membrane("right").enzymatic


def test_programs(model: Model) -> None:
    assert [p.label for p in model.programs] == [
        "membrane `skin` program 1",
        "membrane `skin` program 2",
        "membrane `right` program 1",
    ]
    first = model.programs[0]
    assert first.enzyme == "es"
    assert first.inputs == ("s",)
    assert [(r.coefficient, r.target) for r in first.rules] == [(1, "r1"), (3, "l1")]
    assert first.total == 4
    assert (first.location.line, first.location.column) == (13, 9)
    assert (first.rules[1].location.line, first.rules[1].location.column) == (13, 34)
    assert model.programs[1].inputs == ()
    assert model.programs[2].enzyme is None


def test_production_tree(model: Model) -> None:
    production = model.programs[0].production
    assert isinstance(production, Call)
    assert production.op.symbol == "*"
    left, right = production.args
    assert isinstance(left, Ref)
    assert left.name == "s"
    assert (left.location.line, left.location.column) == (13, 10)
    assert isinstance(right, Num)
    assert right.value == 2
    assert type(right.value) is int


def test_inputs_are_unique_in_order_of_appearance() -> None:
    source = SOURCE.replace("pr = {r1 + 1 -> 1|r2};", "pr = {r2 * r1 + r2 - r1 -> 1|r2};")
    assert loads(source).membrane("right").programs[0].inputs == ("r2", "r1")


def test_model_records_file_and_hash() -> None:
    first = loads(SOURCE, file="a.pep")
    same = loads(SOURCE.encode(), file="b.pep")
    other = loads(SOURCE.replace("(4)", "(5)"), file="a.pep")
    assert first.path == "a.pep"
    assert first.name == "robot"
    assert first.content_hash == same.content_hash
    assert first.content_hash != other.content_hash


def test_variable_used_as_activator_warns() -> None:
    source = SOURCE.replace("[es -> ] 1|s", "[s -> ] 1|s")
    model = loads(source)
    assert len(model.warnings) == 1
    assert "declared as a variable" in model.warnings[0].message
    assert (model.warnings[0].location.line, model.warnings[0].location.column) == (14, 13)
    with pytest.raises(EnpsModelError, match="strict"):
        loads(source, strict=True)


def test_zero_coefficient_warns() -> None:
    source = SOURCE.replace("1|r1 + 3|l1", "0|r1 + 3|l1")
    model = loads(source)
    assert [w.message for w in model.warnings] == [
        "membrane `skin` program 1: coefficient 0 sends nothing"
    ]


def test_valid_model_has_no_warnings_and_passes_strict(model: Model) -> None:
    assert model.warnings == ()
    assert loads(SOURCE, strict=True).names == model.names


def test_lists_without_braces_or_commas() -> None:
    """PeP's lists take any separators: `var = x, y;`, `var0 = (1 2);`."""
    source = (
        "s = {\n H = m;\n structure = [m ]m;\n"
        " m = { var = x, y; var0 = (1 2); pr = {x -> 1|y}; };\n}\n"
    )
    model = loads(source)
    assert model.names == ("x", "y")
    assert model.initial_values == {"x": 1, "y": 2}
