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

from pytest_enps.errors import EnpsError, EnpsFileNotFoundError, EnpsInputError, EnpsOutputError

__all__ = [
    "MAX_INPUT_BYTES",
    "atomic_write",
    "atomic_writer",
    "check_input_file",
    "check_output_path",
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
    with _unreadable_as(name):
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    info = os.fstat(fd)
    try:
        _refuse_unreadable(name, info, max_bytes)
    except EnpsError:
        os.close(fd)
        raise
    with os.fdopen(fd, "rb") as handle:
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


@contextmanager
def _unreadable_as(name: str) -> Iterator[None]:
    """The OS's refusal to open or stat ``name`` as one :class:`EnpsFileNotFoundError`."""
    try:
        yield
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


def _refuse_unreadable(name: str, info: os.stat_result, max_bytes: int) -> None:
    """The one-line error for a file that is not a regular file of at most ``max_bytes``."""
    if stat.S_ISDIR(info.st_mode):
        raise EnpsFileNotFoundError(name, "is a folder, not a file")
    if not stat.S_ISREG(info.st_mode):
        raise EnpsInputError(f"{name}: {_kind(info.st_mode)}, not a regular file")
    if info.st_size > max_bytes:
        raise EnpsInputError(
            f"{name}: {info.st_size:,} bytes, more than the {max_bytes:,} read at most"
        )


def check_input_file(path: Path | str, *, max_bytes: int = MAX_INPUT_BYTES) -> Path:
    """Refuse ``path`` as :func:`read_input_bytes` would, without opening it (``stat`` only,
    so a FIFO is not even opened): for checking every input before any work starts."""
    name = _shown_path(str(path))
    with _unreadable_as(name):
        info = os.stat(path)
        if not os.access(path, os.R_OK):
            raise PermissionError
    _refuse_unreadable(name, info, max_bytes)
    return Path(path)


def check_output_path(path: Path | str, *, folder: bool = False, writable: bool = False) -> Path:
    """Refuse an output path that cannot be created, without creating anything: empty, a
    name longer than the file system takes, a folder where a file is wanted (or a file where
    a folder is), a file where one of its parent folders should be; with ``writable``, also
    one this process may not write (see :func:`_refuse_unwritable`).  For checking every
    output before the work whose results it would lose."""
    name = _shown_path(str(path))
    if not name or "\0" in name:
        raise EnpsInputError(f"{name!r}: not a usable path")
    target = Path(path)
    ancestor = next((p for p in target.absolute().parents if _exists(p)), Path("/"))
    limit = _name_max(ancestor)
    for part in target.parts:
        if len(os.fsencode(part)) > limit:
            raise EnpsInputError(
                f"{name}: a name of {len(os.fsencode(part))} bytes; this file system "
                f"takes at most {limit}"
            )
    if _exists(target) and target.is_dir() != folder:
        what = "is a folder; name the file to write" if target.is_dir() else "not a folder"
        raise EnpsInputError(f"{name}: {what}")
    for parent in target.parents:
        if _exists(parent):
            if not parent.is_dir():
                raise EnpsInputError(f"{name}: {parent} is a file, not a folder")
            break
    if writable:
        _refuse_unwritable(target, name)
    return target


def _can_write(path: Path) -> bool:
    """May this process write ``path`` (a folder: create files in it)?"""
    return os.access(path, os.W_OK | os.X_OK if path.is_dir() else os.W_OK)


def _refuse_unwritable(target: Path, name: str) -> None:
    """The nearest folder that exists on the way to ``target`` must take new files (an atomic
    write renames into it), and an existing file is not overwritten unless it may be
    written (its read-only bit says "keep me")."""
    folder = next(p for p in (target, *target.absolute().parents) if _exists(p) and p.is_dir())
    for place in (folder, target) if _exists(target) and folder != target else (folder,):
        if not _can_write(place):
            where = "not writable" if place == target else f"{place} is not writable"
            raise EnpsInputError(f"{name}: {where}")


def _shown_path(name: str, limit: int = 200) -> str:
    """A path as a one-line message shows it: a name too long to use is cut (what is wrong
    with it follows, and must stay on the line)."""
    return name if len(name) <= limit else f"{name[: limit - 20]}…{name[-19:]}"


def _exists(path: Path) -> bool:
    try:
        os.stat(path)
    except OSError:
        return False
    return True


def _name_max(folder: Path) -> int:
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError):  # not a POSIX system, or the folder went away
        return 255


def _kind(mode: int) -> str:
    if stat.S_ISFIFO(mode):
        return "a named pipe (FIFO)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "a special file"
