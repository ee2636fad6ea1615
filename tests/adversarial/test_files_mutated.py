"""Mutated input files through the real command line, in-process (issue 14 "Done when").

Seven well-formed files (two models, three road formats, a binding, a weights file) are each
damaged in ~52 ways, generated deterministically: truncated, bytes flipped, NUL and bytes that
are not UTF-8 inserted, a BOM, CRLF and CR-only newlines, empty, a number made huge (400 and
5,000 digits, ``1e999``) or not plain (``1_0``, Unicode digits, `` 5``), nesting 5,000 deep, a
line (a key, a statement, a weight) duplicated, a junk line added, the lines reversed.  Each
runs through :func:`pytest_enps.cli.main` as a user would (``enps run``, ``enps road
convert``, ``enps drive``) and must end with no traceback, an expected exit status, at most
one line on stderr (exactly one when it fails on bad input), no file left behind that should
not be there, and within a few seconds (SIGALRM).  The module costs ~14 s of CPU.
"""

from __future__ import annotations

import json
import random
import re
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from pytest_enps.cli import main
from pytest_enps.roads import EPUCK, AmbieGenGenome, Road
from pytest_enps.roads.formats import road_text
from pytest_enps.sim.bindings import AUTHORS_SENSORS, AUTHORS_WEIGHTS
from tests.cli.walk import HangError, deadline

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="SIGALRM")

MODELS = Path(__file__).parents[2] / "models"
CASE_SECONDS = 20  # far above any case (the first drive loads compiled code from disk)

SMALL_MODEL = b"""# a small model: one membrane, two variables
small = {
    H = {m};
    structure = [m ]m;
    m = {
        var = {x, y};
        pr = {2 * x + 1 -> 1|x + 1|y};
        var0 = (1, 0.5);
    };
};
"""


def _binding() -> bytes:
    sensors = "".join(f'{variable} = "{sensor}"\n' for variable, sensor in AUTHORS_SENSORS)
    return (
        f'conversion = "distance"\nweights = "w.txt"\n[sensors]\n{sensors}'
        '[motors]\nleft = "lw"\nright = "rw"\n[constants]\ncruiseSpeed = 1.0\nweightLeft1 = 6.0\n'
        '[enzymes]\nvalue = 1000\nexclude = ["eds"]\n'
    ).encode()


def _weights() -> bytes:
    names = ", ".join(f"s{i}" for i in range(1, 7))
    values = "".join(f"{name} = {value:g}\n" for name, value in AUTHORS_WEIGHTS.items())
    return f"{names}\n{values}".encode()


GENOME = AmbieGenGenome.from_lists([[0, 30, 0], [2, 0, 50], [0, 25, 0], [1, 0, 30]])
ROAD = GENOME.decode(EPUCK)
BASES: dict[str, bytes] = {
    "pep-m1": (MODELS / "m1.pep").read_bytes(),
    "pep-small": SMALL_MODEL,
    "road-json": road_text(ROAD, "json").encode(),
    "road-sbst": road_text(ROAD, "sbst").encode(),
    "road-points": road_text(ROAD, "points").encode(),
    "binding": _binding(),
    "weights": _weights(),
}
SUFFIX = {"pep": ".pep", "road-json": ".json", "road-sbst": ".json", "road-points": ".txt"}
SUFFIX |= {"binding": ".toml", "weights": ".txt"}

_NUMBER = re.compile(rb"(?<![\w.])[0-9]+(?:\.[0-9]+)?")
_REPLACEMENTS = {
    "digits400": b"1" + b"0" * 400,
    "digits5000": b"9" * 5000,
    "exp999": b"1e999",
    "underscore": b"1_0",
    "arabic": "\u0663".encode(),
    "fullwidth": "\uff13".encode(),
    "spaced": b" 5",
    "nan": b"NaN",
}


def mutations(name: str, base: bytes) -> Iterator[tuple[str, bytes]]:
    """The damaged versions of ``base``: (label, bytes), the same on every run."""
    rng = random.Random(name)
    yield "empty", b""
    for i in range(1, 6):
        yield f"truncated{i}", base[: len(base) * i // 6]
    for i in range(8):
        at = rng.randrange(len(base))
        yield f"flip{i}", base[:at] + bytes([base[at] ^ rng.randrange(1, 256)]) + base[at + 1 :]
    for i in range(3):
        at = rng.randrange(len(base))
        yield f"nul{i}", base[:at] + b"\0" + base[at:]
    at = rng.randrange(len(base))
    yield "not-utf8", base[:at] + b"\xff\xfe" + base[at:]
    yield "bom", b"\xef\xbb\xbf" + base
    yield "crlf", base.replace(b"\n", b"\r\n")
    yield "cr", base.replace(b"\n", b"\r")
    numbers = list(_NUMBER.finditer(base))
    for i, match in enumerate(rng.sample(numbers, 3)):
        for label, text in _REPLACEMENTS.items():
            yield f"{label}{i}", base[: match.start()] + text + base[match.end() :]
    lines = base.split(b"\n")
    for i in range(3):
        at = rng.randrange(len(lines))
        yield f"duplicate{i}", b"\n".join(lines[: at + 1] + lines[at:])
    at = rng.randrange(len(lines))
    yield "junk-line", b"\n".join([*lines[:at], b"\x01 ~~ ][ }{ %%", *lines[at:]])
    yield "lines-reversed", b"\n".join(reversed(lines))
    for opener in (b"[", b"{", b"("):
        at = rng.randrange(len(lines))
        yield f"deep{opener.decode()}", b"\n".join([*lines[:at], opener * 5000, *lines[at:]])


@dataclass(frozen=True)
class Case:
    kind: str
    label: str
    data: bytes


def _cases() -> list[Case]:
    cases, seen = [], set(BASES.values())
    for kind, base in BASES.items():
        for label, data in mutations(kind, base):
            if data not in seen:  # a mutation that changes nothing, or repeats another
                seen.add(data)
                cases.append(Case(kind, label, data))
    return cases


CASES = _cases()


@pytest.fixture(scope="module")
def road_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A short straight road for the drive cases (an episode of ~600 steps)."""
    folder = tmp_path_factory.mktemp("road")
    path = folder / "straight.json"
    path.write_text(road_text(Road.from_points([(1.5, 1.2), (1.5, 1.6)], EPUCK), "json"))
    return path


def _command(case: Case, folder: Path, road: Path) -> tuple[list[str], Path | None]:
    """The command line reading the case's file, and the output it may write (or None)."""
    kind = case.kind.split("-")[0] if case.kind.startswith("pep") else case.kind
    path = folder / f"input{SUFFIX[kind]}"
    path.write_bytes(case.data)
    if kind == "pep":
        return ["run", str(path), "--steps", "3", "-v0"], None
    if kind.startswith("road"):
        out = folder / "out.json"
        return ["road", "convert", str(path), "-o", str(out)], out
    m1 = str(MODELS / "m1.pep")
    if kind == "binding":
        (folder / "w.txt").write_bytes(BASES["weights"])
        return ["drive", m1, "--road", str(road), "--binding", str(path), "--no-noise"], None
    return ["drive", m1, "--road", str(road), "--weights", str(path), "--no-noise"], None


def _run(argv: list[str]) -> int:
    try:
        return main(argv)
    except SystemExit as stop:  # argparse's own exit
        return int(stop.code or 0)


@pytest.mark.parametrize("case", CASES, ids=[f"{c.kind}-{c.label}" for c in CASES])
def test_a_damaged_file_is_one_line_and_leaves_nothing_behind(
    case: Case, tmp_path: Path, road_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv, output = _command(case, tmp_path, road_file)
    before = set(tmp_path.iterdir())
    with deadline(CASE_SECONDS):
        status = _run(argv)
    out, err = capsys.readouterr()
    shown = f"enps {' '.join(argv)}\n--- stdout\n{out[-500:]}\n--- stderr\n{err[-2000:]}"
    assert "Traceback" not in out + err, shown
    assert status in (0, 1, 2), shown
    lines = err.splitlines()
    if status == 2:
        assert len(lines) == 1, shown
        assert lines[0].startswith("enps: "), shown
        assert len(lines[0]) < 500, shown
    else:
        assert len(lines) <= 1, shown  # a runtime error (exit 1) is one line too
    left = set(tmp_path.iterdir()) - before
    expected = {output} if output is not None and status == 0 else set()
    assert left == expected, shown
    if output is not None and status == 0:
        assert json.loads(output.read_text())["format"] == "pytest-enps-road"


def test_the_corpus_is_as_large_as_promised() -> None:
    by_kind: dict[str, int] = {}
    for case in CASES:
        by_kind[case.kind] = by_kind.get(case.kind, 0) + 1
    assert len(CASES) >= 350
    assert min(by_kind.values()) >= 45
    # every mutation is a different file: no case is a copy of another, or of its base
    assert len({c.data for c in CASES}) == len(CASES)
    assert all(c.data != BASES[c.kind] for c in CASES)


def _spin_forever() -> None:
    while True:
        pass


def test_the_deadline_interrupts_a_hang() -> None:
    with deadline(0.05), pytest.raises(HangError):
        _spin_forever()
