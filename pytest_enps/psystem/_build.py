"""From the raw parse to a checked :class:`Model`.

Everything PeP leaves to chance is settled here: membranes must match ``H`` and the
structure, names are declared once, every name a program uses is declared, initial values fit
their lists.  Things that run but look wrong become :class:`Diagnostic` warnings (errors under
``strict``).
"""

from __future__ import annotations

from pytest_enps.errors import EnpsModelError, Location
from pytest_enps.psystem._expr import suggest
from pytest_enps.psystem._lexer import Token
from pytest_enps.psystem._parser import RawMembrane, RawProgram, RawSystem, RawTree
from pytest_enps.psystem.model import (
    Declaration,
    Diagnostic,
    Membrane,
    Model,
    Program,
    Rule,
    iter_refs,
)

__all__ = ["build_model"]

Number = int | float


def build_model(raw: RawSystem, path: str, content_hash: str) -> Model:
    h = _check_h(raw)
    defined = _check_definitions(raw, h)
    parents, children = _check_structure(raw, h)
    declarations = _declarations(raw)
    by_name = {d.name: d for d in declarations}
    warnings = [Diagnostic(message, location) for message, location in raw.warnings]
    membranes: list[Membrane] = []
    for name_tok in h:
        raw_m = defined[name_tok.text]
        programs = tuple(
            _program(raw_p, raw_m, index, by_name, parents, children, warnings)
            for index, raw_p in enumerate(raw_m.programs, start=1)
        )
        membranes.append(
            Membrane(
                name=name_tok.text,
                variables=tuple(t.text for t in raw_m.variables or ()),
                enzymes=tuple(t.text for t in raw_m.enzymes or ()),
                programs=programs,
                parent=parents[name_tok.text],
                children=tuple(children[name_tok.text]),
                location=raw_m.name.location,
            )
        )
    return Model(
        name=raw.name.text,
        path=path,
        membranes=tuple(membranes),
        declarations=declarations,
        warnings=tuple(warnings),
        content_hash=content_hash,
    )


def _check_h(raw: RawSystem) -> list[Token]:
    if raw.h is None or raw.h_token is None:
        raise EnpsModelError("missing `H = {...};`: the list of membrane labels", raw.end.location)
    if not raw.h:
        raise EnpsModelError("`H` lists no membranes", raw.h_token.location)
    seen: dict[str, Token] = {}
    for tok in raw.h:
        if tok.text in seen:
            raise EnpsModelError(f"membrane `{tok.text}` is listed twice in H", tok.location)
        seen[tok.text] = tok
    return raw.h


def _check_definitions(raw: RawSystem, h: list[Token]) -> dict[str, RawMembrane]:
    defined: dict[str, RawMembrane] = {}
    for m in raw.membranes:
        if m.name.text in defined:
            first = defined[m.name.text].name.location
            raise EnpsModelError(
                f"membrane `{m.name.text}` is defined twice (first at line {first.line})",
                m.name.location,
            )
        defined[m.name.text] = m
    for tok in h:
        if tok.text not in defined:
            raise EnpsModelError(
                f"membrane `{tok.text}` is listed in H but never defined", tok.location
            )
    return defined


def _check_structure(
    raw: RawSystem, h: list[Token]
) -> tuple[dict[str, str | None], dict[str, list[str]]]:
    if raw.structure is None:
        raise EnpsModelError(
            "missing `structure = [...];`: the membrane tree (PeP crashes without it)",
            raw.h_token.location if raw.h_token else raw.end.location,
        )
    labels = {t.text for t in h}
    parents: dict[str, str | None] = {}
    children: dict[str, list[str]] = {t.text: [] for t in h}

    pending: list[tuple[RawTree, str | None]] = [(t, None) for t in reversed(raw.structure)]
    while pending:  # depth first, in file order, without recursion: structures nest deep
        tree, parent = pending.pop()
        name = tree.name.text
        if name not in labels:
            raise EnpsModelError(
                f"structure places `{name}`, which is not in H{suggest(name, labels)}",
                tree.name.location,
            )
        if name in parents:
            raise EnpsModelError(f"structure places membrane `{name}` twice", tree.name.location)
        parents[name] = parent
        if parent is not None:
            children[parent].append(name)
        pending.extend((child, name) for child in reversed(tree.children))
    if len(raw.structure) > 1:
        raise EnpsModelError(
            f"structure has {len(raw.structure)} outermost membranes; a P system has one skin",
            raw.structure[1].name.location,
        )
    for tok in h:
        if tok.text not in parents:
            raise EnpsModelError(
                f"membrane `{tok.text}` is in H but not placed in the structure", tok.location
            )
    return parents, children


def _declarations(raw: RawSystem) -> tuple[Declaration, ...]:
    """Variables of every membrane in file order, then enzymes likewise (PeP's CSV order)."""
    seen: dict[str, Token] = {}
    variables: list[Declaration] = []
    enzymes: list[Declaration] = []
    for m in raw.membranes:
        for kind, names, values, values_name, out in (
            ("variable", m.variables, m.var0, "var0", variables),
            ("enzyme", m.enzymes, m.e0, "E0", enzymes),
        ):
            initial = _initial_values(names, values, values_name, m)
            for tok, value in zip(names or (), initial, strict=True):
                if tok.text in seen:
                    first = seen[tok.text].location
                    raise EnpsModelError(
                        f"`{tok.text}` is declared twice (first at line {first.line}, column "
                        f"{first.column}); PeP would silently use the first",
                        tok.location,
                    )
                seen[tok.text] = tok
                out.append(Declaration(tok.text, m.name.text, kind, value, tok.location))  # type: ignore[arg-type]
    return tuple(variables + enzymes)


def _initial_values(
    names: list[Token] | None,
    values: list[tuple[Number, Token]] | None,
    what: str,
    m: RawMembrane,
) -> list[Number]:
    count = len(names or ())
    given = values or []
    if len(given) > count:
        extra = given[count][1]
        listed = "variables" if what == "var0" else "enzymes"
        raise EnpsModelError(
            f"`{what}` of membrane `{m.name.text}` has {len(given)} values for {count} {listed}",
            extra.location,
        )
    # Short lists pad with int 0, as PeP's Pobjects start at 0.
    return [v for v, _ in given] + [0] * (count - len(given))


def _program(
    raw: RawProgram,
    m: RawMembrane,
    index: int,
    by_name: dict[str, Declaration],
    parents: dict[str, str | None],
    children: dict[str, list[str]],
    warnings: list[Diagnostic],
) -> Program:
    name = m.name.text
    label = f"membrane `{name}` program {index}"
    # A misspelt name is most often one of the membrane's own (issue 13: suggest those first)
    own = [t.text for t in (*(m.variables or ()), *(m.enzymes or ()))]
    for ref in iter_refs(raw.production):
        _require_declared(ref.name, ref.location, "production function", by_name, own)
    enzyme = raw.enzyme.text if raw.enzyme else None
    if raw.enzyme is not None:
        _require_declared(raw.enzyme.text, raw.enzyme.location, "enzyme", by_name, own)
        if not m.enzymes:
            warnings.append(
                Diagnostic(
                    f"{label}: membrane has no `E` list, so PeP ignores the enzyme "
                    f"`{raw.enzyme.text}` and picks one program at random",
                    raw.enzyme.location,
                )
            )
            enzyme = None
        elif by_name[raw.enzyme.text].kind != "enzyme":
            warnings.append(
                Diagnostic(
                    f"{label}: `{raw.enzyme.text}` activates the program but is declared as a "
                    "variable, not in an `E` list",
                    raw.enzyme.location,
                )
            )
    rules: list[Rule] = []
    near = {name, *children[name]} | ({parents[name]} if parents[name] else set())
    for coefficient, coef_tok, target in raw.rules:
        _require_declared(target.text, target.location, "repartition protocol", by_name, own)
        home = by_name[target.text].membrane
        if home not in near:
            warnings.append(
                Diagnostic(
                    f"{label} sends to `{target.text}` of membrane `{home}`, which is neither its "
                    "own, its parent nor a child membrane (PeP ignores the structure)",
                    target.location,
                )
            )
        if coefficient == 0:
            warnings.append(Diagnostic(f"{label}: coefficient 0 sends nothing", coef_tok.location))
        rules.append(Rule(coefficient, target.text, target.location))
    program = Program(name, index, raw.production, enzyme, tuple(rules), raw.location, raw.source)
    if program.total == 0:
        raise EnpsModelError(
            f"{label}: repartition coefficients sum to 0 (PeP divides by their sum)",
            raw.rules[0][1].location,
        )
    if m.enzymes and enzyme is None and program.inputs:
        raise EnpsModelError(
            f"{label} has no enzyme `[e -> ]` but its membrane has enzymes; PeP cannot run it",
            raw.location,
        )
    return program


def _require_declared(
    name: str,
    location: Location,
    where: str,
    by_name: dict[str, Declaration],
    own: list[str],
) -> None:
    if name not in by_name:
        hint = suggest(name, by_name, own)
        raise EnpsModelError(f"undeclared identifier `{name}` in the {where}{hint}", location)
