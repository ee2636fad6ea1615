"""Tokens of the ``.pep`` language, with positions.

Unlike PeP's tokenizer, identifiers are whole words: ``cost`` or ``min_a`` are identifiers, not
a function name followed by a stray suffix.  Numbers are PeP's: ``\\d+`` or ``\\d+.\\d+``, no
sign, no exponent.  Anything else is an error at its exact line and column.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from enum import Enum

from pytest_enps.errors import EnpsSyntaxError, Location

__all__ = ["Kind", "Token", "tokenize"]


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
        return "end of file" if self.kind is Kind.END else f"`{self.text}`"


_TOKEN = re.compile(
    r"""
    (?P<space>[ \t\r\f\v]+)
  | (?P<newline>\n)
  | (?P<comment>\#[^\n]*)
  | (?P<number>\d+(?:\.\d+)?)
  | (?P<name>[^\W\d]\w*)
  | (?P<symbol>->|==|!=|<=|>=|[=<>+\-~*/^|;,(){}\[\]])
    """,
    re.VERBOSE,
)
_WORD_CHAR = re.compile(r"[\w.]")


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
            raise EnpsSyntaxError(f"unexpected character {char!r}", location(pos))
        kind = match.lastgroup
        end = match.end()
        if kind == "newline":
            line, line_start = line + 1, end
        elif kind == "number":
            if end < len(text) and _WORD_CHAR.match(text, end):
                bad = re.match(r"[\w.]+", text[pos:])
                word = bad.group(0) if bad else text[pos:end]
                raise EnpsSyntaxError(
                    f"malformed number `{word}`: PeP numbers are digits with an optional "
                    "decimal part (no exponent, no leading or trailing `.`)",
                    location(pos),
                )
            tokens.append(Token(Kind.NUMBER, match.group(), location(pos)))
        elif kind == "name":
            tokens.append(Token(Kind.NAME, match.group(), location(pos)))
        elif kind == "symbol":
            tokens.append(Token(Kind.SYMBOL, match.group(), location(pos)))
        pos = end
    tokens.append(Token(Kind.END, "", location(pos)))
    return tokens
