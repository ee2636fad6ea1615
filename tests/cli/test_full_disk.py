"""A full disk under every ``enps`` writer: one line naming the file, exit status 2, and
nothing left behind (no empty file, no temporary file, no half set of files).

Every write is made to fail with ``ENOSPC`` by failing ``os.fsync`` (which every atomic write
calls before its rename); one test mounts a real 256 kB tmpfs where the machine allows it.
"""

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
from tests.cli.walk import invoke

MODELS = Path(__file__).parents[2] / "models"
M2 = str(MODELS / "m2.pep")
FULL = "cannot write (No space left on device)"

# (argv with {road}/{out} placeholders, the file the one line must name)
WRITERS = [
    (["road", "convert", "{road}", "--to", "sbst", "-o", "{out}/road.json"], "road.json"),
    (["road", "convert", "{road}", "--to", "wbt", "-o", "{out}/road.wbt"], "road.wbt"),
    (["road", "plot", "{road}", "-o", "{out}/road.svg"], "road.svg"),
    (["road", "generate", "-n", "3", "--out", "{out}/roads"], "road_0001.json"),
    (["drive", M2, "--road", "{road}", "--json", "{out}/run.json"], "run.json"),
    (["drive", M2, "--road", "{road}", "--plot", "{out}/run.svg"], "run.svg"),
    (["run", M2, "-n", "5", "--csv", "{out}/trace.csv"], "trace.csv"),
    (["run", M2, "-n", "5", "--csv"], "pep_"),  # PeP's timestamped name, in the folder
    (["search", M2, "--out", "{out}/campaign", "--backend", "serial", "--population", "4",
      "--budget-evals", "4", "--minimise", "0"], "campaign"),
    (["shrink", str(MODELS / "m1.pep"), "--road", "{failing}", "--out", "{out}/min.json"],
     "min.json"),
]  # fmt: skip


def _no_space(fd: int) -> None:
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


@pytest.fixture(scope="module")
def inputs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    folder = tmp_path_factory.mktemp("inputs")
    assert main(["road", "generate", "-n", "1", "--seed", "3", "--out", str(folder)]) == 0
    # a road M1 leaves at the simulator seed it is stored with: shrink's minimal case
    failing = folder / "failing.json"
    from pytest_enps.roads import road_features
    from pytest_enps.roads.formats.sbst import sbst_document
    from pytest_enps.search.genomes import AmbieGenGenome

    genes = [[0, 9.5, 0.0], [2, 0.0, 38.0], [0, 5.0, 0.0]]  # the last gene is not drawn
    road = AmbieGenGenome.from_lists(genes).decode()
    document = sbst_document(road, 5, "FAIL", "drove off the road", road_features(road))
    document.update(genome={"type": "ambiegen", "genes": genes}, sim_seed=3025039489)
    failing.write_text(json.dumps(document), encoding="utf-8")
    return {"road": str(folder / "road_0001.json"), "failing": str(failing)}


def _argv(template: list[str], inputs: dict[str, str], out: Path) -> list[str]:
    return [word.format(out=out, **inputs) for word in template]


@pytest.mark.parametrize(("template", "named"), WRITERS, ids=lambda v: " ".join(v[:2]))
def test_a_full_disk_is_one_line_naming_the_file_and_leaves_nothing(
    template: list[str],
    named: str,
    inputs: dict[str, str],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    monkeypatch.chdir(out)
    monkeypatch.setattr(os, "fsync", _no_space)
    result = invoke(_argv(template, inputs, out), capsys, 60)
    assert result.status == 2, result
    assert result.err.count("\n") == 1, result
    assert result.err.startswith("enps: "), result
    assert named in result.err, result
    assert FULL in result.err, result
    assert result.out == "", result  # no verdict printed before the failure
    assert list(out.rglob("*")) == []  # no empty file, no temporary file, no empty folder


def test_a_full_disk_keeps_the_earlier_file(
    inputs: dict[str, str],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    earlier = tmp_path / "road.svg"
    earlier.write_text("earlier")
    (tmp_path / "roads").mkdir()
    (tmp_path / "roads" / "road_0001.json").write_text("mine")
    monkeypatch.setattr(os, "fsync", _no_space)
    assert main(["road", "plot", inputs["road"], "-o", str(earlier)]) == 2
    assert main(["road", "generate", "-n", "2", "--out", str(tmp_path / "roads")]) == 2
    assert earlier.read_text() == "earlier"
    assert [p.name for p in (tmp_path / "roads").iterdir()] == ["road_0001.json"]
    assert capsys.readouterr().err.count(FULL) == 2


@pytest.fixture
def small_tmpfs(tmp_path: Path) -> Iterator[Path]:
    """A real 256 kB tmpfs, where this process may mount one (root, a kernel that allows
    it); skipped elsewhere."""
    mount, umount = shutil.which("mount"), shutil.which("umount")
    folder = tmp_path / "small"
    folder.mkdir()
    if os.geteuid() != 0 or not mount or not umount:
        pytest.skip("mounting a tmpfs needs root and mount(8)")
    done = subprocess.run([mount, "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(folder)],
                          capture_output=True, text=True, check=False)  # fmt: skip
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.strip()}")
    try:
        yield folder
    finally:
        subprocess.run([umount, str(folder)], check=True)


def test_a_real_small_tmpfs(
    small_tmpfs: Path,
    inputs: dict[str, str],
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.chdir(small_tmpfs)
    filler = small_tmpfs / "filler"
    fd = os.open(filler, os.O_WRONLY | os.O_CREAT)
    try:  # fill the file system, then free 24 kB: the files below do not fit
        while os.write(fd, b"\0" * 4096):
            pass
    except OSError as error:
        full = error.errno
    finally:
        os.close(fd)
    assert full == errno.ENOSPC
    os.truncate(filler, filler.stat().st_size - 6 * 4096)
    cases = [
        (["road", "generate", "-n", "40", "--out", "roads"], "road_00"),
        (["run", M2, "-n", "3000", "--csv", "trace.csv"], "trace.csv"),
        (["road", "plot", inputs["road"], "-o", "road.svg"], "road.svg"),
    ]
    for argv, named in cases:
        result = invoke(argv, capsys, 120)
        assert result.status == 2, result
        assert result.err.count("\n") == 1, result
        assert named in result.err, result
        assert FULL in result.err, result
        assert sorted(p.name for p in small_tmpfs.iterdir()) == ["filler"], argv
