"""Writing report files: atomically (a temporary name in the same folder, then a rename), so a
reader (a browser, CI's artifact upload) never sees a half-written page; output folders checked
before any work, so a bad ``--out`` is one line up front, not a traceback at the end."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from pytest_enps.errors import EnpsInputError
from pytest_enps.files import atomic_write, os_error_line

__all__ = ["atomic_write", "check_folder", "os_error_line", "prepare_folder", "swap_folder"]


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
