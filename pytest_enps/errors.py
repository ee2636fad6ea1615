"""The package's exception hierarchy.

Every error the package raises on purpose derives from :class:`EnpsError`, and each also
subclasses the builtin it means (``ValueError`` for bad input, ``ArithmeticError`` for a model
that fails while running, ``FileNotFoundError`` for a missing file), so callers can catch
either.  ``str(error)`` is always one line, or one line plus a source excerpt with a caret
when the error has a position in a file.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "EnpsBindingError",
    "EnpsError",
    "EnpsFileNotFoundError",
    "EnpsInputError",
    "EnpsModelError",
    "EnpsOutputError",
    "EnpsRoadError",
    "EnpsRuntimeError",
    "EnpsSyntaxError",
    "Location",
    "is_interrupt",
]


@dataclass(frozen=True, slots=True)
class Location:
    """A position in a source file: 1-based line and column, plus the line's text."""

    file: str
    line: int
    column: int
    source_line: str = ""

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"

    def excerpt(self) -> str:
        """The offending source line with a caret under the column (empty without source)."""
        if not self.source_line:
            return ""
        text = self.source_line.rstrip("\r\n").expandtabs(1)
        caret = self.column - 1
        if len(text) > _EXCERPT:  # a megabyte line: show the part around the column
            start = max(0, min(caret - _EXCERPT // 2, len(text) - _EXCERPT))
            text, caret = text[start : start + _EXCERPT], caret - start
        return f"    {text}\n    {' ' * caret}^"


_EXCERPT = 160  # characters of a source line shown under an error


class EnpsError(Exception):
    """Root of every error raised by pytest-enps."""


class _Located(EnpsError):  # noqa: N818 (a base, never raised itself)
    """An error that may point at a position in a source file.

    ``location`` (when known) names ``file:line:column``; ``message`` is the bare message.
    """

    def __init__(self, message: str, location: Location | None = None) -> None:
        self.message = message
        self.location = location
        super().__init__(self._render())

    def _render(self) -> str:
        if self.location is None:
            return self.message
        return f"{self.location}: {self.message}"

    @property
    def one_line(self) -> str:
        """The message without the source excerpt, for command-line output."""
        return self._render()

    def __str__(self) -> str:
        excerpt = self.location.excerpt() if self.location else ""
        return f"{self._render()}\n{excerpt}" if excerpt else self._render()


class EnpsInputError(_Located, ValueError):
    """Bad input: a file, an option or a value that cannot be used."""


class EnpsSyntaxError(EnpsInputError):
    """A ``.pep`` file that does not follow the grammar."""


class EnpsModelError(EnpsInputError):
    """A ``.pep`` file that parses but does not describe a runnable P system."""


class EnpsRoadError(EnpsInputError):
    """A road file, genome or point list that cannot be read or turned into a road."""


class EnpsFileNotFoundError(EnpsError, FileNotFoundError):
    """A file named by the user does not exist or cannot be read."""

    def __init__(self, path: str, reason: str = "no such file") -> None:
        self.path = path
        super().__init__(f"{path}: {reason}")

    def __str__(self) -> str:
        return str(self.args[0])


class EnpsRuntimeError(_Located, ArithmeticError):
    """A model that fails while running (division by zero, overflow, domain error, NaN).

    Its location is the failing program's, so the message shows that program's line.
    """


class EnpsBindingError(EnpsInputError):
    """A binding (sensors → variables → motors) that does not fit its model or cannot be read."""


class EnpsOutputError(_Located, OSError):
    """An output file that cannot be written (disk full, permission denied, a folder in the
    way); the earlier file, if any, is left as it was."""


def is_interrupt(error: BaseException) -> bool:
    """Whether ``error`` is a Ctrl-C: a :class:`KeyboardInterrupt`, or an error raised while
    one was propagating (numba, for one, turns a KeyboardInterrupt that arrives inside its
    Python callbacks into ``SystemError``), found through the exception's chain."""
    seen: set[int] = set()
    link: BaseException | None = error
    while link is not None and id(link) not in seen:
        if isinstance(link, KeyboardInterrupt):
            return True
        seen.add(id(link))
        link = link.__cause__ or link.__context__
    return False
