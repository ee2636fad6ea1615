"""A campaign's output folder: a used folder is refused unless the campaign is resumed, so
two campaigns' test files never mix (summaries, plots and reports read every test file)."""

from __future__ import annotations

import copy
import json
import math
import os
import pickle
import shutil
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest

from pytest_enps.errors import EnpsInputError
from pytest_enps.search import SearchConfig, SimEvaluator, SyntheticEvaluator, search

MODELS = Path(__file__).parents[2] / "models"


def test_a_folder_of_another_campaign_is_refused_before_any_work(
    tmp_path: Path, small: SearchConfig, synthetic: SyntheticEvaluator
) -> None:
    search(small, synthetic, tmp_path)
    before = {p.name: p.stat().st_mtime_ns for p in tmp_path.iterdir()}
    expected = r"holds another campaign \(summary\.json, .* test\.\*\.json files\); resume it"
    with pytest.raises(EnpsInputError, match=expected):
        search(replace(small, generations=1), synthetic, tmp_path)
    assert {p.name: p.stat().st_mtime_ns for p in tmp_path.iterdir()} == before
    resumed = search(small, synthetic, tmp_path, resume=True)  # its own campaign: fine
    assert resumed.summary["evaluations"] == len(list(tmp_path.glob("test.*.json")))


def test_leftover_tests_without_a_checkpoint_cannot_be_resumed(
    tmp_path: Path, small: SearchConfig, synthetic: SyntheticEvaluator
) -> None:
    (tmp_path / "test.0001.json").write_text("{}")
    with pytest.raises(
        EnpsInputError, match=r"1 test\.\*\.json files\) but no checkpoint\.json to resume"
    ):
        search(small, synthetic, tmp_path, resume=True)
    with pytest.raises(EnpsInputError, match="not a folder"):
        search(small, synthetic, tmp_path / "test.0001.json")


def test_the_summary_records_how_the_simulator_judged(tmp_path: Path) -> None:
    evaluator = SimEvaluator.for_model(MODELS / "m2.pep", oob_tolerance=0.25)
    config = SearchConfig(population=4, generations=1, seed=0, minimise=0)
    settings = search(config, evaluator, tmp_path).summary["evaluator_settings"]
    assert settings == {
        "model_path": str((MODELS / "m2.pep").resolve()),
        "content_sha256": evaluator.content_sha256,
        "binding_path": None,
        "weights_path": None,
        "oob_tolerance": 0.25,
        "noise": True,
    }


@pytest.fixture(scope="module")
def two_generations(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two generations of the ``small`` campaign, copied by each test that damages it."""
    out = tmp_path_factory.mktemp("two_generations")
    config = SearchConfig(population=12, generations=2, seed=3)
    search(config, SyntheticEvaluator(threshold_deg=70.0), out)
    return out


def _edit(path: Path, change: Callable[[dict[str, Any]], object]) -> None:
    document = json.loads(path.read_text())
    change(document)
    path.write_text(json.dumps(document))


@pytest.mark.parametrize(
    ("damage", "reason"),
    [
        (lambda text: text[:100], r"not a readable checkpoint \(.*line 1 column 101"),
        (lambda text: "garbage\n", r"not a readable checkpoint \(Expecting value"),
        (lambda text: "[1, 2]", "not a campaign checkpoint$"),
        (lambda text: "[" * 100_000, r"not a readable checkpoint \(nested too deeply\)"),
        (lambda text: text.replace('"elapsed":', '"elapsed":NaN,"x":'), "NaN is not JSON"),
        (lambda text: text.replace('"version":5', '"version":4'), "is of format 4, this"),
    ],
    ids=["truncated", "garbage", "not-a-state", "deep", "nan", "older-format"],
)
def test_a_damaged_checkpoint_is_a_one_line_error(
    tmp_path: Path,
    small: SearchConfig,
    synthetic: SyntheticEvaluator,
    damage: Callable[[str], str],
    reason: str,
) -> None:
    search(replace(small, generations=1), synthetic, tmp_path)
    checkpoint = tmp_path / "checkpoint.json"
    checkpoint.write_text(damage(checkpoint.read_text()))
    with pytest.raises(EnpsInputError, match=f"checkpoint.json: .*{reason}") as error:
        search(small, synthetic, tmp_path, resume=True)
    assert "\n" not in error.value.one_line


def _set(key: str, value: object) -> Callable[[dict[str, Any]], object]:
    return lambda document: document.__setitem__(key, value)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (_set("generation", "two"), "generation: expected a whole number, got 'two'"),
        (_set("generation", 1.0), "generation: expected a whole number, got 1.0"),
        (_set("generation", 7), "stats: 2 entries for 7 generations"),
        (_set("next_test_id", -5), "next_test_id: expected a whole number ≥ 1, got -5"),
        (_set("next_test_id", 3), "next_test_id: 3 does not follow the 24 tests recorded"),
        (lambda d: d.pop("archive"), "archive: missing"),
        (lambda d: d["archive"].__setitem__("rows", 5), r"archive\.float64: \d+ values do not"),
        (lambda d: d["archive"].__setitem__("float64", "%%"), "archive.float64: not base64"),
        (
            lambda d: d["records"][3].__setitem__("descriptor", "AAAA"),
            r"records\[3\]\.descriptor: 3 bytes, not a whole number of float64",
        ),
        (
            lambda d: d["records"][3].__setitem__("descriptor", "AAAAAAAA+H8="),
            r"records\[3\]\.descriptor: holds a value that is not finite",
        ),
        (lambda d: d["random"]["state"].pop(), "random.state: expected 625 numbers, got 624"),
        (lambda d: d["random"]["state"].__setitem__(0, 2**32), "random.state: not a Mersenne"),
        (lambda d: d["random"].__setitem__("version", "3"), "random.version: expected a whole"),
        (lambda d: d["population"][2].__setitem__("fitness", [1]), r"population\[2\]\.fitness"),
        (
            lambda d: d["population"][0]["genes"][1].__setitem__(0, "x"),
            r"population\[0\]\.genes\[1\]\[0\]: expected a number, got 'x'",
        ),
        (
            lambda d: d["records"][5].__setitem__("valid", 1),
            r"records\[5\]\.valid: expected true or false, got 1",
        ),
        (lambda d: d["records"][5].__setitem__("outcome", "MAYBE"), r"records\[5\]\.outcome"),
        (lambda d: d["records"][5].__setitem__("test_id", 9), "records: test numbers are not"),
        (
            lambda d: d["population"][0].__setitem__("test_id", 99),
            r"population\[0\]\.test_id: 99 was never run",
        ),
        (lambda d: d["config"].__setitem__("seed", [3]), r"config\.seed: expected a plain"),
        (lambda d: d["stats"][0].__setitem__("test_failed", None), r"stats\[0\]\.test_failed"),
    ],
    ids=lambda value: value if isinstance(value, str) else "",
)
def test_a_checkpoint_with_a_bad_value_is_one_line_naming_file_and_key(
    tmp_path: Path,
    small: SearchConfig,
    synthetic: SyntheticEvaluator,
    two_generations: Path,
    change: Callable[[dict[str, Any]], object],
    message: str,
) -> None:
    shutil.copytree(two_generations, tmp_path, dirs_exist_ok=True)
    _edit(tmp_path / "checkpoint.json", change)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()}
    with pytest.raises(EnpsInputError, match=f"^{tmp_path / 'checkpoint.json'}: {message}"):
        search(small, synthetic, tmp_path, resume=True)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()} == before


class _Pwned:
    """The issue's reproducer: unpickling this runs a shell command."""

    def __init__(self, target: Path) -> None:
        self.target = target

    def __reduce__(self) -> tuple[Any, ...]:
        return (os.system, (f"touch {self.target}",))


@pytest.mark.parametrize("name", ["checkpoint.pkl", "checkpoint.json"])
def test_a_pickle_in_a_campaign_folder_runs_no_code(
    tmp_path: Path, small: SearchConfig, synthetic: SyntheticEvaluator, name: str
) -> None:
    pwned = tmp_path / "PWNED"
    out = tmp_path / "campaign"
    search(replace(small, generations=1), synthetic, out)
    (out / "checkpoint.json").unlink()
    (out / name).write_bytes(pickle.dumps(_Pwned(pwned)))
    with pytest.raises(EnpsInputError) as error:
        search(small, synthetic, out, resume=True)
    assert not pwned.exists()
    line = error.value.one_line
    assert "\n" not in line
    if name == "checkpoint.pkl":  # an old campaign's: refused unread, saying what to do
        assert line == (
            f"{out / name}: a pickle checkpoint of an older pytest-enps, not read (unpickling a "
            "file can run code); resume it with the version that wrote it, or start the "
            "campaign again in an empty folder"
        )
        with pytest.raises(EnpsInputError, match=r"holds another campaign .*checkpoint\.pkl"):
            search(small, synthetic, out)  # nor is a fresh campaign mixed into its folder
    else:
        assert line == f"{out / name}: not a UTF-8 text file (byte 0: invalid start byte)"
    assert not pwned.exists()


def test_the_checkpoint_reads_back_the_very_state_it_wrote(
    tmp_path: Path, small: SearchConfig, synthetic: SyntheticEvaluator
) -> None:
    from pytest_enps.search.campaign import _fresh_state
    from pytest_enps.search.outputs import load_checkpoint, save_checkpoint

    states: list[dict[str, Any]] = []
    search(small, synthetic, tmp_path, on_generation=lambda s: states.append(copy.deepcopy(s)))
    state = states[-1]
    assert any(math.isinf(saved[3]) for saved in state["population"])  # crowding: infinite
    assert any(isinstance(gene[0], int) for saved in state["population"] for gene in saved[0])
    save_checkpoint(tmp_path, state)
    # repr: equal values of the same types (1 is not 1.0, a tuple is not a list)
    assert repr(load_checkpoint(tmp_path)) == repr(state)
    fresh = _fresh_state(small, synthetic)
    save_checkpoint(tmp_path, fresh)
    assert repr(load_checkpoint(tmp_path)) == repr(fresh)
    assert json.loads((tmp_path / "checkpoint.json").read_text())["random"]["gauss_next"] is None


@pytest.mark.parametrize("damage", ["deleted", "truncated", "emptied", "a-folder"])
def test_resuming_with_a_test_file_lost_is_refused_naming_it(
    tmp_path: Path,
    small: SearchConfig,
    synthetic: SyntheticEvaluator,
    two_generations: Path,
    damage: str,
) -> None:
    # A lost test file cannot be written again (its road is not in the checkpoint), and a
    # campaign that went on would report a summary counting a test that is not there.
    shutil.copytree(two_generations, tmp_path, dirs_exist_ok=True)
    lost = tmp_path / "test.0017.json"
    if damage == "deleted":
        lost.unlink()
    elif damage == "truncated":
        lost.write_bytes(lost.read_bytes()[:50])
    elif damage == "emptied":
        lost.write_bytes(b"")
    else:
        lost.unlink()
        lost.mkdir()
    with pytest.raises(EnpsInputError) as error:
        search(small, synthetic, tmp_path, resume=True)
    line = error.value.one_line
    assert line.startswith(f"{lost}: ")
    assert line.endswith(
        "--resume needs the 24 tests the checkpoint counts: restore the file, "
        "or start the campaign again in an empty folder"
    )
    assert not (tmp_path / "test.0025.json").exists()  # nothing run


def test_resume_refuses_a_campaign_judged_otherwise(tmp_path: Path, small: SearchConfig) -> None:
    # Same model file name, other verdicts: resuming would mix two oracles in one campaign.
    config = replace(small, population=4, generations=1)
    model = tmp_path / "m1.pep"
    model.write_bytes((MODELS / "m1.pep").read_bytes())
    search(config, SimEvaluator.for_model(model), tmp_path / "out")
    loose = SimEvaluator.for_model(model, oob_tolerance=0.5)
    with pytest.raises(EnpsInputError, match=r"judged otherwise \(oob_tolerance 0\.0, not 0\.5\)"):
        search(replace(config, generations=2), loose, tmp_path / "out", resume=True)
    model.write_bytes(model.read_bytes() + b"\n")  # another file of the same name
    with pytest.raises(EnpsInputError, match=r"judged otherwise \(model '[0-9a-f]{64}', not"):
        search(replace(config, generations=2), SimEvaluator.for_model(model), tmp_path / "out",
               resume=True)  # fmt: skip
    moved = tmp_path / "elsewhere" / "m1.pep"  # the same model in another folder is fine
    moved.parent.mkdir()
    moved.write_bytes((MODELS / "m1.pep").read_bytes())
    summary = search(replace(config, generations=2), SimEvaluator.for_model(moved),
                     tmp_path / "out", resume=True).summary  # fmt: skip
    assert summary["generations"] == 2


def test_enps_search_resume_of_a_damaged_checkpoint_is_one_line_and_exit_2(
    tmp_path: Path, two_generations: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from pytest_enps.cli import main

    shutil.copytree(two_generations, tmp_path, dirs_exist_ok=True)
    _edit(tmp_path / "checkpoint.json", _set("generation", "two"))
    model = str(MODELS / "m1.pep")
    assert main(["search", model, "--out", str(tmp_path), "--resume", "--backend", "serial"]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"enps: {tmp_path / 'checkpoint.json'}: generation: expected a whole number, got 'two'\n"
    )
