"""``enps report`` on a damaged campaign folder: one line naming the file and the key, exit 2,
no report written, for every file of the folder it reads."""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path

import pytest

from pytest_enps.cli import main


def _summary(change: Callable[[dict[str, object]], object]) -> Callable[[Path], str]:
    def damage(run: Path) -> str:
        path = run / "summary.json"
        document = json.loads(path.read_text())
        change(document["counterexamples"][0])
        path.write_text(json.dumps(document))
        return f"{path}: "

    return damage


def _minimal(text: str | bytes, expected: str) -> Callable[[Path], str]:
    def damage(run: Path) -> str:
        (path,) = (run / "counterexamples").glob("min.*.json")
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text)
        return f"{path}: {expected}"

    return damage


def _min_sim_seed(run: Path) -> str:
    _summary(lambda e: e.pop("seed"))(run)  # the entry's own seed wins: take it away
    (path,) = (run / "counterexamples").glob("min.*.json")
    document = json.loads(path.read_text())
    document["sim_seed"] = "x"
    path.write_text(json.dumps(document))
    return f"{path}: 'sim_seed' should be a whole number ≥ 0, got 'x'"


def _stats(run: Path) -> str:
    (run / "generation_stats.csv").write_bytes(b"generation,\xff\n")
    return f"{run / 'generation_stats.csv'}: not a UTF-8 text file (byte 11"


def _counts(text: str, expected: str) -> Callable[[Path], str]:
    """A property search's ``property.json`` (``@search_roads`` writes it) as ``text``."""

    def damage(run: Path) -> str:
        (run / "property.json").write_text(text)
        return f"{run / 'property.json'}: {expected}"

    return damage


COUNTS = {"property": "test_x", "checked": 8, "breaking": [1], "distinct": [1], "departed": 2,
          "departed_breaking": 1}  # fmt: skip
DAMAGES: dict[str, Callable[[Path], str]] = {
    "counts-not-an-object": _counts("[]", "not a property search's counts (a JSON object)"),
    "counts-missing-key": _counts(
        json.dumps(COUNTS).replace('"checked": 8, ', ""),
        "no 'checked': not a property search's counts",
    ),
    "counts-bad-ids": _counts(
        json.dumps({**COUNTS, "breaking": [1, -2]}),
        "'breaking' should be a list of test ids, got [1, -2]",
    ),
    "counts-bad-count": _counts(
        json.dumps({**COUNTS, "departed": True}), "'departed' should be a count, got True"
    ),
    "min-truncated": _minimal('{"road_points": [[0, 0], ', "not a readable JSON file ("),
    "min-empty": _minimal("", "not a readable JSON file (Expecting value"),
    "min-deep": _minimal("[" * 50_000, "not a readable JSON file (nested too deeply)"),
    "min-not-utf8": _minimal(b'{"a": "\xff"}', "not a UTF-8 text file (byte 7"),
    "min-not-an-object": _minimal("[1, 2]", "not a road document (a JSON object)"),
    "min-sim-seed": _min_sim_seed,
    "entry-seed": _summary(lambda e: e.__setitem__("seed", -3)),
    "entry-trail": _summary(lambda e: e.__setitem__("trail", "drop")),
    "entry-runs": _summary(lambda e: e.__setitem__("runs", 1.5)),
    "stats-not-utf8": _stats,
}
KEYS = {
    "entry-seed": "'counterexamples[0].seed' should be a simulator seed (a whole number ≥ 0), "
    "got -3",
    "entry-trail": "'counterexamples[0].trail' should be a list of step names, got 'drop'",
    "entry-runs": "'counterexamples[0].runs' should be a count, got 1.5",
}


@pytest.mark.parametrize("damage", list(DAMAGES))
def test_a_damaged_campaign_file_is_one_line_naming_it(
    damage: str, campaigns: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = Path(shutil.copytree(campaigns["nsga2"], tmp_path / "campaign"))
    expected = DAMAGES[damage](run) + KEYS.get(damage, "")
    out = tmp_path / "out"
    assert main(["report", str(run), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert err.startswith(f"enps: {expected}"), err
    assert not out.exists()
