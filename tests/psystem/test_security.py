"""A `.pep` file is data: injection payloads are rejected or inert, generated code is clean."""

from __future__ import annotations

import ast
import keyword
import random
import re
from pathlib import Path

import pytest

from pytest_enps.errors import EnpsError, EnpsModelError, EnpsSyntaxError
from pytest_enps.psystem import load, loads
from pytest_enps.psystem._codegen import _audit, compile_model
from pytest_enps.psystem._interp import reference_step
from pytest_enps.psystem.engine import Engine
from tests.psystem.helpers import identical, one_membrane

PWNED = Path("/tmp/pwned")

EXPRESSION_PAYLOADS = [
    '__import__("os").system("touch {marker}")',
    "__import__('os').system('touch {marker}')",
    'eval("1")',
    "exec(a)",
    "compile(a)",
    'open("{marker}")',
    "getattr(a)",
    "a.__class__",
    "__builtins__",
    "__import__",
    "a.__class__.__mro__",
    "`touch {marker}`",
    "$(touch {marker})",
    "a; __import__",
    "a ; import os",
    "lambda: 0",
    "a if b else c",
    "[x for x in range(3)]",
    'f"{a}"',
    "a\x00",
    "a # ) -> 1|out}; }; }",
    "1 + 1\n ) ; import os",
    "__import__ ( os ) . system ( ls )",
    "globals()",
    "(lambda x: x)(a)",
    "a or b",
    "not a",
    "a is b",
    "a**b",
    "a//b",
    "a%b",
    "a and __import__",
]


@pytest.fixture
def marker(tmp_path: Path) -> Path:
    path = tmp_path / "pwned"
    assert not path.exists()
    return path


def _reject_or_inert(source: str) -> EnpsError | None:
    """Load and run a few steps; return the package error if any (nothing else may escape)."""
    try:
        Engine(loads(source, file="evil.pep"), on_error="nan").run(3)
    except EnpsError as error:
        return error
    return None


@pytest.mark.parametrize("payload", EXPRESSION_PAYLOADS, ids=range(len(EXPRESSION_PAYLOADS)))
def test_payload_in_production_is_rejected_at_parse_time(payload: str, marker: Path) -> None:
    pwned_before = PWNED.exists()
    source = one_membrane(payload.replace("{marker}", str(marker)))
    with pytest.raises((EnpsSyntaxError, EnpsModelError)) as info:
        loads(source, file="evil.pep")
    assert info.value.location is not None
    assert not marker.exists()
    assert PWNED.exists() == pwned_before


def test_comment_payload_is_plain_data(marker: Path) -> None:
    source = one_membrane("a") + f'# __import__("os").system("touch {marker}")\n'
    assert _reject_or_inert(source) is None
    assert not marker.exists()


# place -> (line of one_membrane() to replace, its replacement with the payload as {p})
PLACES = {
    "system-name": (0, "{p} = {{"),
    "h-list": (1, " H = {{m, {p}}};"),
    "structure": (2, " structure = [m {p} ]m;"),
    "var-list": (4, "   var = {{a, b, c, out, {p}}};"),
    "distribution": (5, "   pr = {{a -> 1|{p}}};"),
    "enzyme": (5, "   pr = {{a [{p} -> ] 1|out}};"),
    "var0": (6, "   var0 = (1, 2, 3, {p});"),
}
PLACE_PAYLOADS = [
    '__import__("os").system("touch {marker}")',
    "exec",
    "`id`",
    "x; import os",
    "a.b",
]


def _place(place: str, payload: str) -> str:
    lines = one_membrane("a").split("\n")
    index, template = PLACES[place]
    lines[index] = template.format(p=payload)
    return "\n".join(lines)


@pytest.mark.parametrize(
    "payload", PLACE_PAYLOADS, ids=["import", "exec", "backticks", "semi", "dot"]
)
@pytest.mark.parametrize("place", list(PLACES))
def test_payload_anywhere_is_rejected_or_inert(place: str, payload: str, marker: Path) -> None:
    error = _reject_or_inert(_place(place, payload.replace("{marker}", str(marker))))
    assert not marker.exists()
    if payload != "exec":
        # anything but a plain word is not a valid name anywhere
        assert isinstance(error, EnpsSyntaxError | EnpsModelError), place


def test_payload_in_file_name_is_inert(marker: Path) -> None:
    evil = f'__import__("os").system("touch {marker}")'
    model = loads(one_membrane("a + 1"), file=evil)
    engine = Engine(model)
    engine.step()
    assert engine.get("out") == 2.0
    assert evil not in compile_model(model).source
    assert not marker.exists()


def test_payload_in_file_path_is_inert(tmp_path: Path, marker: Path) -> None:
    path = tmp_path / f"$(touch {marker.name}); `touch {marker.name}`.pep"
    path.write_text(one_membrane("a % 1"))
    with pytest.raises(EnpsSyntaxError) as info:
        load(path)
    assert str(path) in info.value.one_line
    assert not marker.exists()


# --- identifiers that collide with names of the generated code, or with Python -------------

CLASHING = [
    "_fn0",
    "_fn1",
    "v0",
    "v1",
    "v2",
    "p0",
    "a0",
    "c0",
    "values",
    "range",
    "randint",
    "n",
    "_i",
    "_",
    "__builtins__",
    "__import__",
    "None",
    "True",
    "lambda",
    "import",
    "def",
    "exec",
    "eval",
    "print",
    "self",
    "os",
    "system",
    "__class__",
    "globals",
    "yield",
]


def _clash_model(names: list[str]) -> str:
    """One membrane per name; each program mixes its name with the next one."""
    blocks = []
    for i, name in enumerate(names):
        nxt = names[(i + 1) % len(names)]
        blocks.append(
            f" m{i} = {{\n   var = {{{name}}};\n   var0 = ({i + 1});\n"
            f"   pr = {{{name} * 2 + {nxt} - 1 -> 1|{nxt} + 2|{name}}};\n }};"
        )
    membranes = ", ".join(f"m{i}" for i in range(len(names)))
    inner = " ".join(f"[m{i} ]m{i}" for i in range(1, len(names)))
    return (
        f"s = {{\n H = {{{membranes}}};\n structure = [m0 {inner} ]m0;\n"
        + "\n".join(blocks)
        + "\n}\n"
    )


def test_names_clashing_with_generated_code_are_plain_data() -> None:
    model = loads(_clash_model(CLASHING))
    assert model.names == tuple(CLASHING)
    engine = Engine(model)
    values = dict(model.initial_values)
    rng = random.Random(0)
    for _ in range(5):
        engine.step()
        reference_step(model, values, rng)
        assert all(identical(values[n], engine.get(n)) for n in CLASHING), engine.values()
    # the state really moved, so the comparison is not trivial
    assert engine.values() != model.initial_values


@pytest.mark.parametrize("name", CLASHING)
def test_clashing_name_as_single_variable(name: str) -> None:
    source = (
        "s = {\n H = {m};\n structure = [m ]m;\n"
        f" m = {{ var = {{{name}, out}}; var0 = (4, 0); pr = {{{name} * 10 -> 1|out}}; }};\n}}\n"
    )
    engine = Engine(loads(source))
    engine.step()
    assert engine.values() == {name: 0, "out": 40.0}


def _generated_names(source: str) -> set[str]:
    return {node.id for node in ast.walk(ast.parse(source)) if isinstance(node, ast.Name)}


# names the code generator invents (t: temporaries, _share: the nan-mode share helper)
_GENERATED = re.compile(
    r"^(?:[vpact]\d+|_fn\d+|_share|_Nonfinite|_i|_s|_|values|n|randint|check|range)$"
)


USER_NAMES = ["speed_left", "distance", "payload", "secretName", "Ω_angle", "x1", "enzymeA"]


def test_generated_source_contains_no_user_identifier() -> None:
    source = (
        "robot = {\n H = {brain, legs};\n structure = [brain [legs ]legs ]brain;\n"
        " brain = {\n   var = {speed_left, distance, payload};\n   E = {enzymeA};\n"
        "   var0 = (1, 2, 3);\n   E0 = (5);\n"
        "   pr = {speed_left * distance + sin(payload) [enzymeA -> ] 1|secretName + 1|x1};\n"
        "   pr = {min((distance) (payload)) [enzymeA -> ] 1|Ω_angle};\n };\n"
        " legs = {\n   var = {secretName, Ω_angle, x1};\n"
        "   pr = {(secretName > 1) * Ω_angle + x1 / 2 -> 1|speed_left};\n"
        "   pr = {2 -> 1|x1};\n };\n}\n"
    )
    model = loads(source)
    assert set(model.names) == set(USER_NAMES)
    for mode in ("raise", "nan"):
        generated = compile_model(model, mode).source  # type: ignore[arg-type]
        for name in [*USER_NAMES, "robot", "brain", "legs"]:
            assert re.search(rf"(?<!\w){re.escape(name)}(?!\w)", generated) is None, name
        assert all(_GENERATED.match(n) for n in _generated_names(generated)), generated
        tree = ast.parse(generated)
        constants = [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)]
        assert all(type(c) in (int, float) for c in constants), constants
        assert not any(
            isinstance(n, ast.Attribute | ast.Import | ast.ImportFrom) for n in ast.walk(tree)
        )


def test_generated_source_for_clashing_names_uses_only_generated_names() -> None:
    generated = compile_model(loads(_clash_model(CLASHING))).source
    names = _generated_names(generated)
    assert all(_GENERATED.match(n) for n in names), names
    for name in CLASHING:
        if not _GENERATED.match(name) and not keyword.iskeyword(name):
            assert re.search(rf"(?<!\w){re.escape(name)}(?!\w)", generated) is None, name


def test_generated_code_runs_without_builtins() -> None:
    compiled = compile_model(loads(one_membrane("a + b")))
    assert compiled.run.__globals__["__builtins__"] == {"range": range}


@pytest.mark.parametrize(
    "source",
    ["import os\n", "x = os.system\n", "x = 'text'\n", "x = lambda: 0\n", "x = secret\n"],
    ids=["import", "attribute", "string", "lambda", "foreign-name"],
)
def test_audit_refuses_foreign_source(source: str) -> None:
    with pytest.raises(AssertionError):
        _audit(source, set())


def test_audit_accepts_generated_shapes() -> None:
    _audit("def _run(values, n, randint):\n    v0, = values\n    v0 = _fn0(v0)\n", {"_fn0"})


def test_reference_models_generate_clean_source(shared_dir: Path) -> None:
    paths = sorted((shared_dir / "reference").glob("pep/*/*.pep"))
    paths += sorted((shared_dir / "reference").glob("authors/*.pep"))
    checked = 0
    for path in paths:
        try:
            model = load(path)
        except EnpsError:
            continue
        generated = compile_model(model).source
        assert all(_GENERATED.match(n) for n in _generated_names(generated)), path
        for name in model.names:
            if not _GENERATED.match(name):
                assert re.search(rf"(?<!\w){re.escape(name)}(?!\w)", generated) is None, (
                    path,
                    name,
                )
        checked += 1
    assert checked >= 40


def test_nfkc_lookalike_names_stay_distinct() -> None:
    """Python would fold `ﬁ` into `fi` in source code; as data they are two variables."""
    source = (
        "s = {\n H = {m};\n structure = [m ]m;\n"
        " m = { var = {\ufb01, fi}; var0 = (1, 2); pr = {\ufb01 * 10 + fi -> 1|fi}; };\n}\n"
    )
    engine = Engine(loads(source))
    engine.step()
    assert engine.values() == {"\ufb01": 0, "fi": 12.0}
