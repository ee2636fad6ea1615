"""Statements of a ``.pep`` file: the system, ``H``, ``structure``, membranes, programs.

The grammar is PeP's (``../shared/docs/pep.md`` §1.2) with its silent acceptances turned
into located errors: a missing ``;`` no longer swallows the next program, junk tokens inside a
membrane are not ignored, a fractional repartition coefficient is not accepted.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pytest_enps.errors import EnpsSyntaxError, Location
from pytest_enps.psystem._expr import parse_expression, parse_number
from pytest_enps.psystem._lexer import Kind, Token
from pytest_enps.psystem.model import Expr

__all__ = ["RawMembrane", "RawProgram", "RawSystem", "RawTree", "parse_tokens"]

Number = int | float
_LIST_KEYWORDS = frozenset({"var", "E", "var0", "E0", "pr"})


@dataclass
class RawProgram:
    production: Expr
    enzyme: Token | None
    rules: list[tuple[int, Token, Token]]  # (coefficient, its token, target)
    location: Location
    source: str


@dataclass
class RawMembrane:
    name: Token
    variables: list[Token] | None = None
    enzymes: list[Token] | None = None
    var0: list[tuple[Number, Token]] | None = None
    e0: list[tuple[Number, Token]] | None = None
    programs: list[RawProgram] = field(default_factory=list)


@dataclass
class RawTree:
    name: Token
    children: list[RawTree]


@dataclass
class RawSystem:
    name: Token
    end: Token
    h: list[Token] | None = None
    h_token: Token | None = None
    structure: list[RawTree] | None = None
    membranes: list[RawMembrane] = field(default_factory=list)
    warnings: list[tuple[str, Location]] = field(default_factory=list)
    labels: set[str] = field(default_factory=set)  # the names in H, for quick membership


class _Parser:
    def __init__(self, tokens: list[Token]) -> None:
        self.tokens = tokens
        self.i = 0
        self.warnings: list[tuple[str, Location]] = []
        self.declared = _declared_names(tokens)

    # -- token helpers -------------------------------------------------------------------
    @property
    def tok(self) -> Token:
        return self.tokens[self.i]

    def peek(self, offset: int = 1) -> Token:
        return self.tokens[min(self.i + offset, len(self.tokens) - 1)]

    def at_end(self) -> bool:
        return self.tok.kind is Kind.END

    def at(self, text: str) -> bool:
        return self.tok.kind is Kind.SYMBOL and self.tok.text == text

    def advance(self) -> Token:
        tok = self.tok
        self.i += 1
        return tok

    def expect(self, text: str, context: str) -> Token:
        if not self.at(text):
            raise EnpsSyntaxError(
                f"expected `{text}` {context}, found {self.tok.describe()}", self.tok.location
            )
        return self.advance()

    def expect_semicolon(self, context: str) -> None:
        if self.at(";"):
            self.advance()
            return
        prev = self.tokens[self.i - 1].location
        # Point just after the previous token: that is where the `;` belongs.
        after = Location(
            prev.file, prev.line, prev.column + len(self.tokens[self.i - 1].text), prev.source_line
        )
        raise EnpsSyntaxError(f"missing `;` after {context} (found {self.tok.describe()})", after)

    def expect_name(self, context: str) -> Token:
        if self.tok.kind is not Kind.NAME:
            raise EnpsSyntaxError(
                f"expected a name {context}, found {self.tok.describe()}", self.tok.location
            )
        return self.advance()

    # -- the system ----------------------------------------------------------------------
    def system(self) -> RawSystem:
        if self.tok.kind is Kind.END:
            raise EnpsSyntaxError("empty file: expected `name = { ... }`", self.tok.location)
        name = self.expect_name("for the P system (a file starts with `name = {`)")
        self.expect("=", "after the system name")
        self.expect("{", "to open the system")
        system = RawSystem(name=name, end=name)
        while not self.at("}"):
            if self.at_end():
                raise EnpsSyntaxError("the system's `{` is never closed", name.location)
            self.statement(system)
        system.end = self.advance()
        if self.at(";"):
            self.advance()
        if not self.at_end():
            raise EnpsSyntaxError(
                f"unexpected {self.tok.describe()} after the end of the system", self.tok.location
            )
        system.warnings = self.warnings
        return system

    def statement(self, system: RawSystem) -> None:
        head = self.expect_name("(a statement: `H = ...`, `structure = ...` or a membrane)")
        self.expect("=", f"after `{head.text}`")
        if head.text == "H":
            if system.h is not None:
                raise EnpsSyntaxError("`H` is defined twice", head.location)
            system.h, system.h_token = self.name_list("H"), head
            system.labels = {t.text for t in system.h}
        elif head.text == "structure":
            if system.structure is not None:
                raise EnpsSyntaxError("`structure` is defined twice", head.location)
            system.structure = self.structure()
        else:
            system.membranes.append(self.membrane(head, system))

    def name_list(self, what: str) -> list[Token]:
        names: list[Token] = []
        closer = self.open_list()
        separated = True  # at the start and after a `,`: an item may come
        while True:
            tok = self.tok
            if tok.kind is Kind.NAME:
                if tok.text in _LIST_KEYWORDS and self.peek().text == "=":
                    break  # a statement follows: the `;` is missing
                if not separated:
                    self.missing_comma(names[-1], tok, what, "names")
                names.append(self.advance())
                separated = False
            elif tok.kind is Kind.SYMBOL and tok.text == ",":
                if separated:
                    # PeP skips the empty item; names do not shift, so it reads what was meant
                    self.warnings.append((f"empty item in the `{what}` list", tok.location))
                self.advance()
                separated = True
            elif tok.kind is Kind.NUMBER:
                raise EnpsSyntaxError(
                    f"expected a name in the `{what}` list, found the number `{tok.text}`",
                    tok.location,
                )
            else:
                break
        self.close_list(closer, what)
        self.expect_semicolon(f"the `{what}` list")
        return names

    def value_list(self, what: str) -> list[tuple[Number, Token]]:
        """Initial values: literal numbers, separated by `,`.  PeP collects every number up to
        the `;` and negates one directly after `-`, so `(1 - 2, 0)` is three values to it and
        `(1,,2)` is two: where that shifts values off the variables they look meant for, this
        is an error."""
        values: list[tuple[Number, Token]] = []
        closer = self.open_list()
        separated = True
        while True:
            tok = self.tok
            if tok.kind is Kind.NUMBER or (self.at("-") and self.peek().kind is Kind.NUMBER):
                if not separated and tok.text == "-":
                    raise EnpsSyntaxError(
                        f"`{values[-1][1].text} - {self.peek().text}` in `{what}`: initial values "
                        "are literal numbers, not expressions (PeP reads two values, "
                        f"{values[-1][1].text} and -{self.peek().text}); separate them with `,`",
                        tok.location,
                    )
                if not separated:
                    self.missing_comma(values[-1][1], tok, what, "values")
                sign = -1 if self.at("-") else 1
                if sign < 0:
                    self.advance()
                num = self.advance()
                values.append((sign * parse_number(num), num))
                separated = False
            elif self.at("~"):
                raise EnpsSyntaxError(
                    f"write negative initial values with `-` in `{what}` (PeP reads `~3` as 3)",
                    tok.location,
                )
            elif self.at(","):
                if separated:
                    raise EnpsSyntaxError(
                        f"empty item in `{what}`: PeP skips it, so every later value would "
                        "land on the variable before the one it is written for",
                        tok.location,
                    )
                self.advance()
                separated = True
            elif tok.kind is Kind.NAME:
                if tok.text in _LIST_KEYWORDS and self.peek().text == "=":
                    break
                raise EnpsSyntaxError(
                    f"expected a number in `{what}`, found `{_shown(tok.text)}` (initial values "
                    "are literal numbers)",
                    tok.location,
                )
            else:
                break
        self.close_list(closer, what)
        self.expect_semicolon(f"the `{what}` list")
        return values

    def missing_comma(self, before: Token, after: Token, what: str, items: str) -> None:
        """PeP reads `{a b}` as `{a, b}`: the same list, so a warning, not an error."""
        self.warnings.append(
            (
                f"missing `,` between `{_shown(before.text)}` and `{_shown(after.text)}` in the "
                f"`{what}` list (PeP reads them as two {items})",
                after.location,
            )
        )

    def open_list(self) -> str | None:
        for opener, closer in (("{", "}"), ("(", ")")):
            if self.at(opener):
                self.advance()
                return closer
        return None

    def close_list(self, closer: str | None, what: str) -> None:
        if closer is None:
            return
        if not self.at(closer):
            raise EnpsSyntaxError(
                f"expected `{closer}` to close the `{what}` list, found {self.tok.describe()}",
                self.tok.location,
            )
        self.advance()

    def structure(self) -> list[RawTree]:
        trees: list[RawTree] = []
        while self.at("["):
            trees.append(self.tree())
        if not trees:
            raise EnpsSyntaxError(
                f"expected `[` to start the membrane structure, found {self.tok.describe()}",
                self.tok.location,
            )
        self.expect_semicolon("the membrane structure")
        return trees

    def tree(self) -> RawTree:
        """``[label children... ]label``, with an explicit stack: structures nest deep."""
        open_trees: list[RawTree] = []
        while True:
            if self.at("["):
                self.advance()
                if self.tok.kind is Kind.NUMBER:
                    raise EnpsSyntaxError(
                        f"membrane labels must be names, found `{self.tok.text}`",
                        self.tok.location,
                    )
                name = self.expect_name("after `[` (the membrane's label)")
                node = RawTree(name, [])
                if open_trees:
                    open_trees[-1].children.append(node)
                open_trees.append(node)
                continue
            if not open_trees:
                raise EnpsSyntaxError(
                    f"expected `[` to open a membrane, found {self.tok.describe()}",
                    self.tok.location,
                )
            node = open_trees[-1]
            self.expect("]", f"to close membrane `{node.name.text}`")
            if self.tok.kind is Kind.NAME:
                closing = self.advance()
                if closing.text != node.name.text:
                    raise EnpsSyntaxError(
                        f"`]{closing.text}` closes membrane `{node.name.text}` (opened at line "
                        f"{node.name.location.line})",
                        closing.location,
                    )
            open_trees.pop()
            if not open_trees:
                return node

    # -- membranes -----------------------------------------------------------------------
    def membrane(self, head: Token, system: RawSystem) -> RawMembrane:
        if system.h is None:
            raise EnpsSyntaxError(
                f"membrane `{head.text}` is defined before `H` lists the membranes", head.location
            )
        if head.text not in system.labels:
            raise EnpsSyntaxError(
                f"`{head.text}` is not a membrane listed in H (nor `H` or `structure`)",
                head.location,
            )
        self.expect("{", f"to open membrane `{head.text}`")
        membrane = RawMembrane(name=head)
        while not self.at("}"):
            if self.tok.kind is Kind.END:
                raise EnpsSyntaxError(f"membrane `{head.text}` is never closed", head.location)
            self.membrane_statement(membrane)
        self.advance()
        if self.at(";"):
            self.advance()
        return membrane

    def membrane_statement(self, membrane: RawMembrane) -> None:
        tok = self.tok
        if tok.kind is not Kind.NAME or tok.text not in _LIST_KEYWORDS:
            raise EnpsSyntaxError(
                f"unexpected {tok.describe()} in membrane `{membrane.name.text}`: expected "
                "`var`, `E`, `var0`, `E0` or `pr`",
                tok.location,
            )
        self.advance()
        self.expect("=", f"after `{tok.text}`")
        if tok.text == "pr":
            membrane.programs.append(self.program())
            return
        attr = {"var": "variables", "E": "enzymes", "var0": "var0", "E0": "e0"}[tok.text]
        if getattr(membrane, attr) is not None:
            raise EnpsSyntaxError(
                f"`{tok.text}` is given twice in membrane `{membrane.name.text}`", tok.location
            )
        lst = (self.name_list if tok.text in ("var", "E") else self.value_list)(tok.text)
        setattr(membrane, attr, lst)

    def program(self) -> RawProgram:
        open_brace = self.expect("{", "to open the program")
        start = self.i
        production, self.i = parse_expression(
            self.tokens, self.i, frozenset({"->", "["}), self.warnings, self.declared
        )
        if self.tok.kind is Kind.END:
            raise EnpsSyntaxError("program never reaches `->`", open_brace.location)
        enzyme = None
        if self.at("["):
            self.advance()
            enzyme = self.expect_name("inside `[ ... -> ]` (the enzyme)")
            self.expect("->", "after the enzyme (write `[e -> ]`)")
            self.expect("]", "to close `[e -> ]`")
        else:
            self.advance()  # `->`
        rules = self.distribution()
        end = self.expect("}", "to close the program")
        source = _text_between(self.tokens[start], self.tokens[self.i - 2])
        self.expect_semicolon("the program")
        del end
        return RawProgram(production, enzyme, rules, open_brace.location, source)

    def distribution(self) -> list[tuple[int, Token, Token]]:
        rules: list[tuple[int, Token, Token]] = []
        while not self.at("}"):
            if rules and self.at("+"):
                self.advance()
            tok = self.tok
            if tok.kind is Kind.NUMBER:
                if "." in tok.text:
                    raise EnpsSyntaxError(
                        f"repartition coefficient `{tok.text}` must be a whole number",
                        tok.location,
                    )
                coefficient = self.advance()
            elif self.at("-") or self.at("~"):
                raise EnpsSyntaxError("repartition coefficients cannot be negative", tok.location)
            elif tok.kind is Kind.END:
                raise EnpsSyntaxError("the program is never closed with `}`", tok.location)
            else:
                raise EnpsSyntaxError(
                    f"expected a repartition term `coefficient|variable`, found {tok.describe()}",
                    tok.location,
                )
            self.expect("|", f"after the coefficient `{coefficient.text}`")
            target = self.expect_name("after `|` (the variable receiving the share)")
            rules.append((int(parse_number(coefficient)), coefficient, target))
        if not rules:
            raise EnpsSyntaxError(
                "empty repartition protocol: the produced value must go somewhere",
                self.tok.location,
            )
        return rules


def _shown(text: str) -> str:
    """A name or number as quoted in a message: a 10 MB identifier is not printed whole."""
    return text if len(text) <= 40 else f"{text[:30]}... ({len(text):,} characters)"


def _declared_names(tokens: list[Token]) -> frozenset[str]:
    """Names in ``var``/``E`` lists, found in one pass before parsing, so an expression can
    tell a variable followed by ``(`` (a missing operator) from an unknown function."""
    names: set[str] = set()
    i = 0
    while i < len(tokens) - 1:
        if tokens[i].text in ("var", "E") and tokens[i + 1].text == "=":
            i += 2
            while i < len(tokens) and tokens[i].text != ";" and tokens[i].kind is not Kind.END:
                if tokens[i].kind is Kind.NAME:
                    names.add(tokens[i].text)
                i += 1
        i += 1
    return frozenset(names)


def _text_between(first: Token, last: Token) -> str:
    """The source text from ``first`` to ``last`` inclusive, on one line."""
    a, b = first.location, last.location
    if a.line == b.line:
        return a.source_line[a.column - 1 : b.column - 1 + len(last.text)]
    head = a.source_line[a.column - 1 :].strip()
    tail = b.source_line[: b.column - 1 + len(last.text)].strip()
    return f"{head} ... {tail}" if b.line > a.line + 1 else f"{head} {tail}"


def parse_tokens(tokens: list[Token]) -> RawSystem:
    return _Parser(tokens).system()
