"""A campaign's output folder: a used folder is refused unless the campaign is resumed, so
two campaigns' test files never mix (summaries, plots and reports read every test file)."""

from __future__ import annotations

import pickle
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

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
        EnpsInputError, match=r"1 test\.\*\.json files\) but no checkpoint\.pkl to resume"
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


@pytest.mark.parametrize(
    ("damage", "reason"),
    [
        (lambda data: data[:100], "UnpicklingError: pickle data was truncated"),
        (lambda data: b"garbage\n", "ValueError"),
        (lambda data: pickle.dumps([1, 2]), "not a campaign checkpoint"),
    ],
    ids=["truncated", "garbage", "not-a-state"],
)
def test_a_damaged_checkpoint_is_a_one_line_error(
    tmp_path: Path,
    small: SearchConfig,
    synthetic: SyntheticEvaluator,
    damage: Callable[[bytes], bytes],
    reason: str,
) -> None:
    search(replace(small, generations=1), synthetic, tmp_path)
    checkpoint = tmp_path / "checkpoint.pkl"
    checkpoint.write_bytes(damage(checkpoint.read_bytes()))
    with pytest.raises(EnpsInputError, match=f"checkpoint.pkl: .*{reason}") as error:
        search(small, synthetic, tmp_path, resume=True)
    assert "\n" not in error.value.one_line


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
