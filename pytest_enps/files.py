"""Reading the user's files and writing the package's own: the one place for both.

Every output goes through :func:`atomic_write` (or :func:`atomic_writer` for a stream): a
temporary file in the target's folder, flushed and fsynced, then renamed over the target, and
removed on any failure.  A reader (a browser, CI's artifact upload, a resumed campaign) never sees
a half-written file, and a full disk leaves the earlier file as it was, never an empty one.

Every input goes through :func:`read_input_bytes` / :func:`read_input_text`: only regular files
(a FIFO would block forever, ``/dev/zero`` would fill memory), at most :data:`MAX_INPUT_BYTES`,
checked before reading.  Both kinds of failure are one-line :class:`~pytest_enps.errors.EnpsError`
subclasses naming the file.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import BinaryIO, Literal, TextIO, overload

from pytest_enps.errors import EnpsFileNotFoundError, EnpsInputError, EnpsOutputError

__all__ = [
    "MAX_INPUT_BYTES",
    "atomic_write",
    "atomic_writer",
    "os_error_line",
    "read_input_bytes",
    "read_input_text",
]

#: The largest input file read (64 MiB): far above any model, road, corpus or campaign file
#: (the paper's campaign summary is ~1 MB), far below what would exhaust memory.
MAX_INPUT_BYTES = 64 * 1024 * 1024


def os_error_line(error: OSError, fallback: Path | str) -> str:
    """``PATH: reason`` for an OS error: the file it names (a rename's destination rather than
    the temporary file it came from), else ``fallback``."""
    where = next((f for f in (error.filename2, error.filename) if f is not None), fallback)
    return f"{where}: {error.strerror or error}"


def _temporary_name(path: Path) -> Path:
    # A name of this process's own (not mkstemp's 0600 file): the output gets the usual umask
    # permissions, and two processes writing one file never share a temporary file.
    return path.with_name(f".{path.name}.{os.getpid()}.tmp")


@overload
@contextmanager
def atomic_writer(
    path: Path | str, mode: Literal["w"] = "w", *, newline: str | None = None
) -> Iterator[TextIO]: ...
@overload
@contextmanager
def atomic_writer(
    path: Path | str, mode: Literal["wb"], *, newline: str | None = None
) -> Iterator[BinaryIO]: ...
@contextmanager
def atomic_writer(
    path: Path | str, mode: Literal["w", "wb"] = "w", *, newline: str | None = None
) -> Iterator[TextIO] | Iterator[BinaryIO]:
    """A handle on a temporary file that replaces ``path`` when the block ends without error.

    Text is UTF-8.  The folder is created.  An :class:`OSError` (disk full, permission
    denied, a folder in the way) becomes one :class:`EnpsOutputError` naming ``path``; any
    exception, Ctrl-C included, removes the temporary file and leaves ``path`` untouched.
    """
    target = Path(path)
    tmp = _temporary_name(target)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        encoding = None if mode == "wb" else "utf-8"
        with open(tmp, mode, encoding=encoding, newline=newline) as handle:
            yield handle  # type: ignore[misc]  # open()'s type follows ``mode``, as the overloads say
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    except OSError as error:
        _remove(tmp)
        reason = error.strerror or str(error)
        raise EnpsOutputError(f"{target}: cannot write ({reason})") from None
    except BaseException:
        _remove(tmp)
        raise


def _remove(tmp: Path) -> None:
    # The temporary file may never have existed (its folder could not be made): nothing to do.
    with suppress(OSError):
        tmp.unlink()


def atomic_write(path: Path | str, data: str | bytes) -> Path:
    """Write ``data`` (text as UTF-8, newlines as given) to ``path`` atomically; returns it."""
    raw = data.encode("utf-8") if isinstance(data, str) else data
    with atomic_writer(path, "wb") as handle:
        handle.write(raw)
    return Path(path)


def read_input_bytes(path: Path | str, *, max_bytes: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of the regular file ``path``, or a one-line error naming it.

    Missing, a folder, unreadable: :class:`EnpsFileNotFoundError`; a FIFO, a device or a
    socket, or a file over ``max_bytes``: :class:`EnpsInputError` saying what it is.  The
    file is opened without blocking, so a FIFO with no writer is refused, not waited on.
    """
    name = str(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise EnpsFileNotFoundError(name) from None
    except IsADirectoryError:
        raise EnpsFileNotFoundError(name, "is a folder, not a file") from None
    except PermissionError:
        raise EnpsFileNotFoundError(name, "permission denied") from None
    except OSError as error:
        raise EnpsFileNotFoundError(name, error.strerror or "cannot be read") from None
    except ValueError:  # a NUL byte in the name
        raise EnpsFileNotFoundError(repr(name), "is not a valid path") from None
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode):
        os.close(fd)
        if stat.S_ISDIR(info.st_mode):
            raise EnpsFileNotFoundError(name, "is a folder, not a file")
        raise EnpsInputError(f"{name}: {_kind(info.st_mode)}, not a regular file")
    with os.fdopen(fd, "rb") as handle:
        if info.st_size > max_bytes:
            raise EnpsInputError(
                f"{name}: {info.st_size:,} bytes, more than the {max_bytes:,} read at most"
            )
        try:
            data = handle.read(max_bytes + 1)
        except OSError as error:
            raise EnpsFileNotFoundError(name, error.strerror or "cannot be read") from None
    if len(data) > max_bytes:  # grew while being read
        raise EnpsInputError(f"{name}: more than the {max_bytes:,} bytes read at most")
    return data


def read_input_text(path: Path | str, *, max_bytes: int = MAX_INPUT_BYTES) -> str:
    """The UTF-8 text of the regular file ``path`` (universal newlines not applied), or a
    one-line error naming it and, for bytes that are not UTF-8, their offset."""
    data = read_input_bytes(path, max_bytes=max_bytes)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise EnpsInputError(
            f"{path}: not a UTF-8 text file (byte {error.start}: {error.reason})"
        ) from None


def _kind(mode: int) -> str:
    if stat.S_ISFIFO(mode):
        return "a named pipe (FIFO)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "a special file"
