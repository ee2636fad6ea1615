"""Tokens of the ``.pep`` language, with positions.

Unlike PeP's tokenizer, identifiers are whole words: ``cost`` or ``min_a`` are identifiers, not
a function name followed by a stray suffix.  Numbers are PeP's: ``\\d+`` or ``\\d+.\\d+``, no
sign, no exponent, and ASCII digits only: PeP's Python 3 tokenizer reads ``٣`` (Arabic-Indic
three) or ``３`` (full-width) as 3, its Python 2 branch (the one pep_controller runs on the
robot) rejects them, so a file's meaning would depend on the PeP it meets.  Identifiers are at
most :data:`MAX_NAME_LENGTH` characters, so every message quoting one stays one short line.
Anything else is an error at its exact line and column.
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass
from enum import Enum

from pytest_enps.errors import EnpsSyntaxError, Location

__all__ = ["MAX_NAME_LENGTH", "Kind", "Token", "tokenize"]

#: Longest identifier read: the authors' longest is 12 characters.
MAX_NAME_LENGTH = 200


class Kind(Enum):
    NUMBER = "number"
    NAME = "name"
    SYMBOL = "symbol"
    END = "end of file"


@dataclass(frozen=True, slots=True)
class Token:
    kind: Kind
    text: str
    location: Location

    def describe(self) -> str:
        if self.kind is Kind.END:
            return "end of file"
        return f"`{self.text}`" if len(self.text) <= 40 else f"`{self.text[:30]}...`"


_TOKEN = re.compile(
    r"""
    (?P<space>[ \t\r\f\v]+)
  | (?P<newline>\n)
  | (?P<comment>\#[^\n]*)
  | (?P<number>[0-9]+(?:\.[0-9]+)?)
  | (?P<name>[^\W\d]\w*)
  | (?P<symbol>->|==|!=|<=|>=|[=<>+\-~*/^|;,(){}\[\]])
    """,
    re.VERBOSE,
)
_WORD_CHAR = re.compile(r"[\w.]")
_MALFORMED = re.compile(r"[\w.]{1,40}")


def tokenize(text: str, file: str) -> list[Token]:
    lines = text.split("\n")
    tokens: list[Token] = []
    line, line_start, pos = 1, 0, 0

    def location(at: int) -> Location:
        return Location(file, line, at - line_start + 1, lines[line - 1])

    while pos < len(text):
        match = _TOKEN.match(text, pos)
        if match is None:
            char = text[pos]
            if unicodedata.category(char) == "Nd":
                raise EnpsSyntaxError(
                    f"{char!r} ({unicodedata.name(char, 'a digit')}) is not an ASCII digit: PeP "
                    "reads it as a number only under Python 3 (pep_controller's Python 2 PeP "
                    "cannot read it); write 0-9",
                    location(pos),
                )
            raise EnpsSyntaxError(f"unexpected character {char!r}", location(pos))
        kind = match.lastgroup
        end = match.end()
        if kind == "newline":
            line, line_start = line + 1, end
        elif kind == "number":
            if end < len(text) and _WORD_CHAR.match(text, end):
                bad = _MALFORMED.match(text, pos)
                word = bad.group(0) if bad else text[pos:end]
                raise EnpsSyntaxError(
                    f"malformed number `{word}`: PeP numbers are digits with an optional "
                    "decimal part (no exponent, no leading or trailing `.`)",
                    location(pos),
                )
            tokens.append(Token(Kind.NUMBER, match.group(), location(pos)))
        elif kind == "name":
            if end - pos > MAX_NAME_LENGTH:
                raise EnpsSyntaxError(
                    f"identifier `{text[pos : pos + 30]}...` is {end - pos:,} characters long: "
                    f"at most {MAX_NAME_LENGTH}",
                    location(pos),
                )
            tokens.append(Token(Kind.NAME, match.group(), location(pos)))
        elif kind == "symbol":
            tokens.append(Token(Kind.SYMBOL, match.group(), location(pos)))
        pos = end
    tokens.append(Token(Kind.END, "", location(pos)))
    return tokens
