"""A full disk under ``enps search``, ``enps shrink`` and ``enps experiment``: one line naming
the file, exit status 2, no temporary or half-written file left, and (for a campaign) a
checkpoint that still resumes once there is room again.

The disk fills for real on a small tmpfs where this machine lets the tests mount one, and by
``OSError(ENOSPC)`` injected at the n-th write everywhere."""

from __future__ import annotations

import errno
import json
import os
import shutil
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest

from pytest_enps.cli import main
from pytest_enps.search.outputs import load_checkpoint

MODELS = Path(__file__).parents[2] / "models"
NO_SPACE = os.strerror(errno.ENOSPC)
SEARCH = ["--population", "4", "--generations", "2", "--backend", "serial", "--minimise", "0"]
#: The minimal M1 failure of test_shrink: few shrink runs.
FAILING_GENES = [[0, 9.5, 0.0], [2, 0.0, 38.0], [0, 5.0, 0.0]]  # the last gene is not drawn
FAILING_SEED = 3025039489


def _leftovers(folder: Path) -> list[str]:
    """Temporary or partial files anywhere under ``folder``."""
    return sorted(
        str(path.relative_to(folder))
        for path in folder.rglob("*")
        if path.name.startswith(".") or path.suffix in (".tmp", ".partial")
    )


def _full_after(monkeypatch: pytest.MonkeyPatch, writes: int) -> None:
    """Every atomic write after the first ``writes`` fails as a full disk does (at fsync, once
    the data is in the temporary file)."""
    done = [0]
    real = os.fsync

    def fsync(fd: int) -> None:
        done[0] += 1
        if done[0] > writes:
            raise OSError(errno.ENOSPC, NO_SPACE)
        real(fd)

    monkeypatch.setattr(os, "fsync", fsync)  # the module the atomic writer calls


def _one_line(capsys: pytest.CaptureFixture[str], folder: Path) -> str:
    """The error line, after an experiment's progress lines (``searching with``, ``driving``)."""
    *progress, err = capsys.readouterr().err.splitlines()
    assert all(line.startswith(("searching with ", "driving ")) for line in progress), progress
    assert err.startswith(f"enps: {folder}"), err
    assert err.endswith(f": cannot write ({NO_SPACE})"), err
    return err


@pytest.mark.parametrize("writes", [0, 4, 7])
def test_a_search_on_a_full_disk_stops_in_one_line_and_resumes_later(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], writes: int
) -> None:
    # 0: the first checkpoint; 4: a test file of generation 0; 7: the statistics after it
    out = tmp_path / "out"
    command = ["search", str(MODELS / "m1.pep"), "--out", str(out), *SEARCH]
    _full_after(monkeypatch, writes)
    assert main(command) == 2
    _one_line(capsys, out)
    assert _leftovers(tmp_path) == []
    monkeypatch.undo()  # room again: nothing was lost, the campaign goes on
    if writes == 0:
        assert not out.exists() or not any(out.iterdir())
        return
    assert load_checkpoint(out) is not None
    assert main([*command, "--resume"]) == 0
    assert json.loads((out / "summary.json").read_text())["evaluations"] == 8


def test_shrink_on_a_full_disk_is_one_line_and_writes_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from pytest_enps.roads import AmbieGenGenome
    from pytest_enps.roads.formats import road_text

    road = AmbieGenGenome.from_lists(FAILING_GENES).decode()
    (tmp_path / "failing.json").write_text(road_text(road, "json"))
    out = tmp_path / "min.json"
    _full_after(monkeypatch, 0)
    arguments = ["--road", str(tmp_path / "failing.json"), "--seed", str(FAILING_SEED)]
    assert main(["shrink", str(MODELS / "m1.pep"), *arguments, "--out", str(out)]) == 2
    assert capsys.readouterr().err == f"enps: {out}: cannot write ({NO_SPACE})\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["failing.json"]


@pytest.mark.parametrize("writes", [0, 9])
def test_an_experiment_on_a_full_disk_is_one_line_and_leaves_no_partial_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], writes: int
) -> None:
    out = tmp_path / "paper"
    arguments = ["--population", "4", "--generations", "1", "--roads", "1", "--backend", "serial"]
    _full_after(monkeypatch, writes)
    assert (
        main(["experiment", "--models", str(MODELS / "m1.pep"), "--out", str(out), *arguments]) == 2
    )
    _one_line(capsys, out)
    assert _leftovers(tmp_path) == []


@pytest.fixture
def small_tmpfs(tmp_path: Path) -> Iterator[Path]:
    """A 96 kB tmpfs (skipped where mounting is not allowed)."""
    mount = tmp_path / "small"
    mount.mkdir()
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=96k", "tmpfs", str(mount)], capture_output=True
    )
    if done.returncode != 0:
        pytest.skip("cannot mount a tmpfs here")
    try:
        yield mount
    finally:
        subprocess.run(["umount", str(mount)], check=True)


def test_a_search_that_fills_a_real_tmpfs_loses_nothing(
    small_tmpfs: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = small_tmpfs / "out"
    command = ["search", str(MODELS / "m1.pep"), *SEARCH[:2], "--generations", "30", *SEARCH[4:]]
    assert main([*command, "--out", str(out)]) == 2
    _one_line(capsys, out)
    assert _leftovers(small_tmpfs) == []
    state = load_checkpoint(out)  # the last checkpoint is whole, and resumes with room again
    assert state is not None
    assert state["generation"] >= 1
    moved = Path(shutil.copytree(out, tmp_path / "moved"))
    finish = ["--generations", str(state["generation"] + 1), "--resume"]
    assert main([*command[:2], *SEARCH[:2], *finish, *SEARCH[4:], "--out", str(moved)]) == 0
    summary = json.loads((moved / "summary.json").read_text())
    assert summary["generations"] == state["generation"] + 1
