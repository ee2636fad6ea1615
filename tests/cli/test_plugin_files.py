"""The plugin's own files: a corpus entry that is not a regular file is a usage error (never
opened: a FIFO would block), and a full disk under the corpus and report writes is one line
each in the summary, never an INTERNALERROR, leaving no file behind."""

from __future__ import annotations

import errno
import os

import pytest

from tests.cli.walk import deadline
from tests.inprocess import project  # noqa: F401  (the paper project fixture)

pytest_plugins = ["pytester"]

FAILING = """
from pytest_enps.roads import EPUCK, AmbieGenGenome

def test_leaves_the_lane(drive):
    road = AmbieGenGenome.from_lists([[0, 9.5, 0.0], [2, 0.0, 38.0], [0, 5.0, 0.0]]).decode(EPUCK)
    assert drive(road).passed
"""
SEED = "3025039489"  # M1 leaves this road at this simulator seed


@pytest.mark.parametrize("kind", ["fifo", "folder"])
def test_a_corpus_entry_that_is_not_a_file_is_a_usage_error(
    project: pytest.Pytester,  # noqa: F811
    kind: str,
) -> None:
    corpus = project.path / "enps-corpus"
    corpus.mkdir()
    entry = corpus / "test_x--test_leaves_the_lane--m1--s0--0123456789ab.json"
    os.mkfifo(entry) if kind == "fifo" else entry.mkdir()
    project.makepyfile(test_x=FAILING)
    with deadline(60):
        result = project.runpytest(
            "--enps-builtin", "no", "--enps-model", "m1.pep", "--enps-report", "none"
        )
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    what = "a named pipe (FIFO), not a regular file" if kind == "fifo" else "is a folder"
    result.stderr.fnmatch_lines([f"ERROR: pytest-enps: corpus file *{entry.name}*{what}*"])
    assert "INTERNALERROR" not in result.stdout.str() + result.stderr.str()


def test_a_fifo_named_on_the_command_line_is_not_opened(
    project: pytest.Pytester,  # noqa: F811
) -> None:
    os.mkfifo(project.path / "pipe.pep")
    with deadline(60):
        result = project.runpytest("pipe.pep", "--enps-report", "none")
    # the plugin's configure (the suites of `pytest MODEL.pep`, hashed) must not open it;
    # pytest itself then refuses an argument that is not a file or folder
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines(["ERROR: not found: *pipe.pep"])
    assert "INTERNALERROR" not in result.stdout.str() + result.stderr.str()


def test_a_full_disk_under_corpus_and_report_is_one_line_each(
    project: pytest.Pytester,  # noqa: F811
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    project.makepyfile(test_x=FAILING)

    def no_space(fd: int) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", no_space)
    with deadline(120):
        result = project.runpytest("--enps-builtin", "no", "--enps-model", "m1.pep",
                                   "--enps-seed", SEED, "--enps-report", "rep")  # fmt: skip
    text = result.stdout.str() + result.stderr.str()
    assert "INTERNALERROR" not in text
    result.assert_outcomes(failed=1)
    full = [line for line in result.outlines if "No space left on device" in line]
    assert len(full) == 2, full  # the corpus road, the report
    assert "corpus road not written" in full[0]
    assert "enps-corpus" in full[0]
    assert not (project.path / "enps-corpus").exists()
    assert list((project.path / "rep").rglob("*")) == []  # chosen up front, left empty
