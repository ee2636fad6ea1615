"""The one reader and the one writer of files: regular files only, bounded, atomic."""

from __future__ import annotations

import errno
import os
import threading
from pathlib import Path

import pytest

from pytest_enps.errors import EnpsError, EnpsFileNotFoundError, EnpsInputError, EnpsOutputError
from pytest_enps.files import atomic_write, atomic_writer, read_input_bytes, read_input_text


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def test_atomic_write_replaces_and_leaves_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "sub" / "out.txt"
    assert atomic_write(target, "one\n") == target
    atomic_write(target, b"two\n")
    assert target.read_bytes() == b"two\n"
    assert _leftovers(target.parent) == []


def test_a_full_disk_keeps_the_earlier_file_and_says_which(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "out.json"
    target.write_text("earlier")

    def no_space(fd: int) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", no_space)
    with pytest.raises(EnpsOutputError) as caught:
        atomic_write(target, "x" * 10_000)
    assert str(caught.value) == f"{target}: cannot write ({os.strerror(errno.ENOSPC)})"
    assert "\n" not in str(caught.value)
    assert target.read_text() == "earlier"
    assert _leftovers(tmp_path) == []


def test_an_error_inside_the_block_leaves_nothing(tmp_path: Path) -> None:
    target = tmp_path / "trace.csv"

    def interrupted_write() -> None:
        with atomic_writer(target, newline="") as handle:
            handle.write("step,x\n")
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        interrupted_write()
    assert list(tmp_path.iterdir()) == []


def test_a_folder_in_the_way_is_one_line(tmp_path: Path) -> None:
    (tmp_path / "taken").mkdir()
    with pytest.raises(EnpsOutputError, match=r"taken: cannot write"):
        atomic_write(tmp_path / "taken", "x")
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(EnpsOutputError, match=r"file/x\.json: cannot write"):
        atomic_write(blocker / "x.json", "x")


def test_a_real_small_tmpfs_fills_without_half_written_files(tmp_path: Path) -> None:
    mount = tmp_path / "small"
    mount.mkdir()
    if os.system(f"mount -t tmpfs -o size=64k tmpfs {mount} 2>/dev/null") != 0:
        pytest.skip("cannot mount a tmpfs here")
    try:
        (mount / "kept.txt").write_text("kept")
        with pytest.raises(EnpsOutputError, match="No space left"):
            atomic_write(mount / "kept.txt", "y" * 200_000)
        assert (mount / "kept.txt").read_text() == "kept"
        assert sorted(p.name for p in mount.iterdir()) == ["kept.txt"]
    finally:
        os.system(f"umount {mount}")


def test_reads_a_regular_file(tmp_path: Path) -> None:
    path = tmp_path / "m.pep"
    path.write_bytes("é\r\n".encode())
    assert read_input_bytes(path) == "é\r\n".encode()
    assert read_input_text(path) == "é\r\n"


def test_a_fifo_is_refused_at_once_not_waited_on(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe.pep"
    os.mkfifo(fifo)
    outcome: list[BaseException] = []
    reader = threading.Thread(target=lambda: _catch(outcome, fifo), daemon=True)
    reader.start()
    reader.join(timeout=60)  # a hang guard: a refused FIFO returns at once
    assert not reader.is_alive(), "reading a FIFO blocked"
    assert len(outcome) == 1
    assert isinstance(outcome[0], EnpsInputError)
    assert str(outcome[0]) == f"{fifo}: a named pipe (FIFO), not a regular file"


def _catch(outcome: list[BaseException], path: Path) -> None:
    try:
        read_input_bytes(path)
    except EnpsError as error:
        outcome.append(error)


def test_a_device_is_refused_before_reading() -> None:
    with pytest.raises(EnpsInputError, match=r"^/dev/zero: a device, not a regular file$"):
        read_input_bytes("/dev/zero")


def test_the_size_cap_is_checked_at_its_boundary(tmp_path: Path) -> None:
    path = tmp_path / "big.json"
    path.write_bytes(b"x" * 100)
    assert len(read_input_bytes(path, max_bytes=100)) == 100
    with pytest.raises(EnpsInputError, match=r"100 bytes, more than the 99 read at most"):
        read_input_bytes(path, max_bytes=99)


def test_missing_folder_and_bad_text_are_one_line(tmp_path: Path) -> None:
    with pytest.raises(EnpsFileNotFoundError, match=r"nope\.pep: no such file$"):
        read_input_bytes(tmp_path / "nope.pep")
    with pytest.raises(EnpsFileNotFoundError, match=r"is a folder, not a file$"):
        read_input_bytes(tmp_path)
    bad = tmp_path / "w.txt"
    bad.write_bytes(b"ok\n\xff\xfe")
    with pytest.raises(EnpsInputError, match=r"w\.txt: not a UTF-8 text file \(byte 3: "):
        read_input_text(bad)


def test_check_output_path_writable_asks_the_nearest_existing_folder_and_the_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from pytest_enps import files

    asked: list[Path] = []
    refused: set[Path] = set()

    def can_write(path: Path) -> bool:
        asked.append(path)
        return path not in refused

    monkeypatch.setattr(files, "_can_write", can_write)
    deep = tmp_path / "a" / "b" / "out"
    assert files.check_output_path(deep, folder=True, writable=True) == deep
    assert asked == [tmp_path]  # "a" does not exist yet: its would-be parent decides
    refused.add(tmp_path)
    with pytest.raises(EnpsInputError, match=rf"^{deep}: {tmp_path} is not writable$"):
        files.check_output_path(deep, folder=True, writable=True)
    files.check_output_path(deep, folder=True)  # without writable: not asked
    existing = tmp_path / "min.json"
    existing.write_text("{}")
    refused = {existing}
    asked.clear()
    with pytest.raises(EnpsInputError, match=rf"^{existing}: not writable$"):
        files.check_output_path(existing, writable=True)
    assert asked == [tmp_path, existing]  # the folder takes the rename, the file says keep me
    folder = tmp_path / "env"
    folder.mkdir()
    refused = {folder}
    with pytest.raises(EnpsInputError, match=rf"^{folder}: not writable$"):
        files.check_output_path(folder, folder=True, writable=True)
