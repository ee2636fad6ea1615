"""Reading JSON the user hands us: one function for every JSON reader in the package; and
the one way the package writes JSON (:func:`json_text`, :func:`write_json`).

Python's :func:`json.loads` alone accepts too much and fails badly on the rest: the last of
two equal keys silently wins, ``NaN`` and ``Infinity`` are numbers, ``1e999`` is ``inf``, an
integer of 400 digits overflows whatever float it is turned into, one of 5,000 digits raises
``ValueError`` and ``[`` × 10,000 raises ``RecursionError``.  :func:`load_json_file` (a file)
and :func:`parse_json_text` (text already read) refuse each of these with one line
``FILE:LINE:COLUMN: message``:

* nesting deeper than :data:`MAX_JSON_DEPTH` (found by a scan before parsing, so the parser
  never recurses that deep);
* a number that no float64 holds: an integer of more than :data:`MAX_INTEGER_DIGITS` digits,
  a decimal that overflows to infinity, or the non-standard ``NaN`` / ``Infinity``;
* an object with the same key twice.

The file is read through :func:`pytest_enps.files.read_input_text` (regular files only, size
cap, UTF-8); a leading byte-order mark is skipped, as RFC 8259 allows.  Errors are the
caller's :class:`~pytest_enps.errors.EnpsInputError` subclass (``error=EnpsRoadError`` for a
road, say), so each reader keeps its own kind.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from pytest_enps.errors import EnpsInputError, Location
from pytest_enps.files import MAX_INPUT_BYTES, atomic_write, read_input_text

__all__ = [
    "MAX_INTEGER_DIGITS",
    "MAX_JSON_DEPTH",
    "json_text",
    "load_json_file",
    "parse_json_text",
    "write_json",
]

#: Deepest nesting of lists and objects read: our own files nest less than 10 deep.
MAX_JSON_DEPTH = 100
#: Longest integer read: 308 digits is the float64 range (1.8e308), which every number in our
#: files ends up in (the 128-bit seeds and generator states of a campaign take 39).
MAX_INTEGER_DIGITS = 308

_STRING = re.compile(r'"(?:[^"\\\n]|\\.)*"')
_NUMBER = re.compile(r"-?[0-9]+(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?")
_CONSTANT = re.compile(r"-?\b(?:NaN|Infinity)\b")


class _Refused(Exception):  # noqa: N818 (a signal from the parser hooks, never shown)
    def __init__(self, message: str, pattern: re.Pattern[str] | None, key: str | None = None):
        super().__init__(message)
        self.message, self.pattern, self.key = message, pattern, key


def json_text(document: Any, *, indent: int | None = 2) -> str:
    """``document`` as strict JSON text ending in a newline: ``NaN`` or ``Infinity`` raise
    :class:`ValueError` instead of writing a file that no JSON reader (ours included) takes."""
    return json.dumps(document, indent=indent, allow_nan=False) + "\n"


def write_json(path: Path | str, document: Any, *, indent: int | None = 2) -> None:
    """Write :func:`json_text` of ``document`` to ``path`` atomically (campaigns write their
    thousands of test files with ``indent=None``)."""
    atomic_write(path, json_text(document, indent=indent))


def load_json_file(
    path: Path | str,
    *,
    error: type[EnpsInputError] = EnpsInputError,
    max_bytes: int = MAX_INPUT_BYTES,
) -> Any:
    """The JSON document in the regular file ``path``, or one ``error`` line locating the
    problem (see the module's docstring for what is refused)."""
    text = read_input_text(path, max_bytes=max_bytes)
    return parse_json_text(text, str(path), error=error)


def parse_json_text(text: str, file: str, *, error: type[EnpsInputError] = EnpsInputError) -> Any:
    """The JSON document in ``text`` (read from ``file``, which names it in errors)."""
    text = text.removeprefix("\ufeff")
    blank = _blank_strings(text)
    _check_depth(text, blank, file, error)
    try:
        return json.loads(
            text,
            object_pairs_hook=_unique_keys,
            parse_int=_integer,
            parse_float=_decimal,
            parse_constant=_constant,
        )
    except json.JSONDecodeError as failure:
        raise error(f"invalid JSON: {failure.msg}", _location(text, file, failure.pos)) from None
    except _Refused as refused:
        raise error(refused.message, _find(text, blank, file, refused)) from None
    except RecursionError:  # the scan bounds the depth: only a very deep caller gets here
        raise error(f"{file}: JSON nests too deep to read") from None


def _blank_strings(text: str) -> str:
    """``text`` with every string's content replaced by spaces (positions kept), so brackets,
    numbers and words inside strings are not mistaken for structure."""
    return _STRING.sub(lambda m: '"' + " " * (len(m.group()) - 2) + '"', text)


def _depths(blank: str) -> np.ndarray:
    # One byte per character (anything not ASCII becomes `?`), so indices stay positions.
    codes = np.frombuffer(blank.encode("ascii", "replace"), dtype=np.uint8)
    opens = (codes == 0x5B) | (codes == 0x7B)
    closes = (codes == 0x5D) | (codes == 0x7D)
    return np.cumsum(opens.astype(np.int32) - closes)


def _check_depth(text: str, blank: str, file: str, error: type[EnpsInputError]) -> None:
    if blank.count("[") + blank.count("{") <= MAX_JSON_DEPTH:
        return  # too few brackets to nest that deep: skip the scan
    depth = _depths(blank)
    too_deep = np.flatnonzero(depth > MAX_JSON_DEPTH)
    if too_deep.size:
        where = _location(text, file, int(too_deep[0]))
        raise error(f"JSON nests more than {MAX_JSON_DEPTH} levels deep", where)


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    document: dict[str, Any] = {}
    for key, value in pairs:
        if key in document:
            shown = json.dumps(key[:40] + ("..." if len(key) > 40 else ""))
            raise _Refused(f"key {shown} appears twice in one object", None, key)
        document[key] = value
    return document


def _integer(digits: str) -> int:
    if len(digits.lstrip("-")) > MAX_INTEGER_DIGITS:
        raise _Refused(
            f"integer of {len(digits.lstrip('-')):,} digits: at most {MAX_INTEGER_DIGITS} "
            "(the float range) are read",
            re.compile(rf"-?[0-9]{{{MAX_INTEGER_DIGITS + 1},}}"),
        )
    return int(digits)


def _decimal(literal: str) -> float:
    value = float(literal)
    if not math.isfinite(value):
        shown = literal if len(literal) <= 30 else literal[:27] + "..."
        raise _Refused(f"number {shown} is beyond the float range", _NUMBER)
    return value


def _constant(word: str) -> float:
    raise _Refused(f"{word} is not a JSON number (write a finite number)", _CONSTANT)


def _find(text: str, blank: str, file: str, refused: _Refused) -> Location | None:
    """Where the refused item is: only the error path pays for this search."""
    if refused.key is not None:
        return _duplicate_key(text, blank, file, refused.key)
    if refused.pattern is None:
        return None
    for match in refused.pattern.finditer(blank):
        if refused.pattern is not _NUMBER or not math.isfinite(float(match.group())):
            return _location(text, file, match.start())
    return None


def _duplicate_key(text: str, blank: str, file: str, key: str) -> Location | None:
    """The second of two equal keys of one object: equal key strings at one depth with no
    closing of that object between them."""
    depth = _depths(blank)
    seen: dict[int, int] = {}  # depth -> position of the last such key at that depth
    for match in _STRING.finditer(text):
        rest = blank[match.end() : match.end() + 200].lstrip()
        if not rest.startswith(":"):
            continue
        try:
            if json.loads(match.group()) != key:
                continue
        except ValueError:
            continue
        level = int(depth[match.start()])
        earlier = seen.get(level)
        if earlier is not None and int(depth[earlier : match.start()].min()) >= level:
            return _location(text, file, match.start())
        seen[level] = match.start()
    return None


def _location(text: str, file: str, pos: int) -> Location:
    line = text.count("\n", 0, pos) + 1
    start = text.rfind("\n", 0, pos) + 1
    end = text.find("\n", pos)
    source = text[start : end if end >= 0 else len(text)]
    # A line too long to show (a one-line file of megabytes) is named, not quoted.
    return Location(file, line, pos - start + 1, source if len(source) <= 200 else "")
