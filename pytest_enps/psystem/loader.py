"""Reading ``.pep`` files: bytes → text → tokens → raw statements → checked model."""

from __future__ import annotations

import hashlib
from pathlib import Path

from pytest_enps.errors import EnpsModelError, EnpsSyntaxError, Location
from pytest_enps.files import read_input_bytes
from pytest_enps.psystem._build import build_model
from pytest_enps.psystem._lexer import tokenize
from pytest_enps.psystem._parser import parse_tokens
from pytest_enps.psystem.model import Model

__all__ = ["load", "loads"]


def load(path: str | Path, *, strict: bool = False) -> Model:
    """Read and check the ``.pep`` file at ``path``.

    Raises :class:`~pytest_enps.errors.EnpsSyntaxError` or
    :class:`~pytest_enps.errors.EnpsModelError` naming ``file:line:column``, or
    :class:`~pytest_enps.errors.EnpsFileNotFoundError` / :class:`~pytest_enps.errors.EnpsInputError`
    (missing, a FIFO or device, over the size cap).  With ``strict``, warnings are errors.
    """
    path = Path(path)
    data = read_input_bytes(path)  # a regular file under the size cap, or one error line
    return loads(data, file=str(path), strict=strict)


def loads(source: str | bytes, *, file: str = "<string>", strict: bool = False) -> Model:
    """Parse and check ``.pep`` source text (or UTF-8 bytes)."""
    # surrogatepass: a lone surrogate becomes bytes that fail to decode, with a position
    data = source.encode("utf-8", "surrogatepass") if isinstance(source, str) else source
    text = _decode(data, file)
    raw = parse_tokens(tokenize(text, file))
    model = build_model(raw, file, hashlib.sha256(data).hexdigest()[:12])
    if strict and model.warnings:
        first = model.warnings[0]
        raise EnpsModelError(f"{first.message} (an error under --strict)", first.location)
    return model


def _decode(data: bytes, file: str) -> str:
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        before = data[: error.start]
        line_start = before.rfind(b"\n") + 1
        line_end = data.find(b"\n", error.start)
        line_bytes = data[line_start : line_end if line_end >= 0 else len(data)]
        column = len(before[line_start:].decode("utf-8")) + 1  # in characters, as elsewhere
        raise EnpsSyntaxError(
            f"not UTF-8: byte 0x{data[error.start]:02x} cannot be decoded",
            Location(file, before.count(b"\n") + 1, column, line_bytes.decode("utf-8", "replace")),
        ) from None
    # Universal newlines, as PeP's open(): CR-only files have lines too.
    return text.removeprefix("\ufeff").replace("\r\n", "\n").replace("\r", "\n")
