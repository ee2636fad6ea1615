"""Writing report files: atomically (a temporary name in the same folder, then a rename), so a
reader (a browser, CI's artifact upload) never sees a half-written page; output folders checked
before any work, so a bad ``--out`` is one line up front, not a traceback at the end."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from pytest_enps.errors import EnpsInputError

__all__ = ["atomic_write", "check_folder", "os_error_line", "prepare_folder", "swap_folder"]


def atomic_write(path: Path, data: str | bytes) -> Path:
    """Write ``data`` (text as UTF-8) to ``path``, creating its folder; returns ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    # A name of this process's own (not mkstemp's 0600 file): the page gets the usual umask
    # permissions, and two processes writing one report never share a temporary file.
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_bytes(raw)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def os_error_line(error: OSError, fallback: Path) -> str:
    """``PATH: reason`` for an OS error: the file it names (a rename's destination rather than
    the temporary file it came from), else ``fallback``."""
    where = next((f for f in (error.filename2, error.filename) if f is not None), fallback)
    return f"{where}: {error.strerror or error}"


def check_folder(path: Path) -> None:
    """Refuse an output folder that is a file or lies under one, without creating anything."""
    if path.exists() and not path.is_dir():
        raise EnpsInputError(f"{path}: not a folder")
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise EnpsInputError(f"{path}: {parent} is not a folder")
            return


def prepare_folder(path: Path) -> Path:
    """Create the output folder and write (then remove) a file in it: a folder that cannot
    take the report fails here, before the work whose results it would have lost."""
    check_folder(path)
    probe = path / f".enps-probe.{os.getpid()}"
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as error:
        raise EnpsInputError(f"cannot write to {os_error_line(error, path)}") from None
    return path


def swap_folder(fresh: Path, target: Path) -> None:
    """Put the folder ``fresh`` in ``target``'s place (whatever ``target`` held goes), so a
    folder rebuilt from scratch never keeps a file of an earlier report."""
    old = target.with_name(f".{target.name}.old.{os.getpid()}")
    if target.exists():
        os.replace(target, old)
    os.replace(fresh, target)
    shutil.rmtree(old, ignore_errors=True)
