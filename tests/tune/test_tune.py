"""``tune(...)`` end to end on the paper's M1 at tiny budgets: the files, the figures they
claim, determinism across backends, resume, and the adversarial rounds."""

from __future__ import annotations

import json
import shlex
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest

from pytest_enps.cli import main
from pytest_enps.search.executors import ProcessExecutor
from pytest_enps.sim import drive_many
from pytest_enps.sim.bindings import binding_for, read_weights
from pytest_enps.tune import Parameter, TuneConfig, tune
from pytest_enps.tune.plan import make_plan
from pytest_enps.tune.run import list_failures
from pytest_enps.tune.suite import HELD_OUT_STREAM, random_suite

MODELS = Path(__file__).parents[2] / "models"
M1 = MODELS / "m1.pep"
#: Scales the authors' weights and cruise speed: a small search space where the issue's
#: "weights × 3, cruise × 0.5" lies, so a few generations find passing constants.
FEW = [Parameter("cruiseSpeed", 0.2, 1.5), Parameter("weightLeft1", 2.0, 30.0),
       Parameter("weightRight4", 2.0, 30.0)]  # fmt: skip
TINY = TuneConfig(budget=16, population=4, train_random=3, held_out=4, search_budget=8, grid=1)

NO_GRID = replace(TINY, grid=0)  # the report's road pages cost more than the tuning here


def _strip(summary: dict[str, Any]) -> dict[str, Any]:
    """The summary without its wall and CPU times (the only figures that may differ)."""
    rounds = [{**r, "search": {k: v for k, v in r["search"].items() if k != "wall_seconds"}}
              for r in summary["rounds"]]  # fmt: skip
    config = {k: v for k, v in summary["config"].items() if k != "grid"}
    return {**{k: v for k, v in summary.items() if k != "timing"}, "rounds": rounds,
            "config": config}  # fmt: skip


@pytest.fixture(scope="module")
def tuned(tmp_path_factory: pytest.TempPathFactory) -> Any:
    out = tmp_path_factory.mktemp("tuned")
    return tune(M1, out, config=TINY, parameters=FEW)


def test_the_run_writes_its_files(tuned: Any) -> None:
    out = tuned.out
    for name in ("Weights.txt", "front.json", "front.csv", "tune.json", "checkpoint.json",
                 "index.html", "round-1/Weights.txt", "round-1/search/summary.json"):  # fmt: skip
        assert (out / name).is_file(), name
    assert json.loads((out / "tune.json").read_text()) == json.loads(json.dumps(tuned.summary))
    front = json.loads((out / "front.json").read_text())
    assert sum(row["recommended"] for row in front) == 1
    assert len((out / "front.csv").read_text().splitlines()) == len(front) + 1
    page = (out / "index.html").read_text()
    for part in ("Held-out suite: before and after", "Front (last round)", "Constants",
                 "Original and tuned on the same roads", "weightLeft1"):  # fmt: skip
        assert part in page
    assert len(list((out / "cases").glob("*.html"))) == 1


def test_the_weights_file_holds_the_choice_and_every_other_constant(tuned: Any) -> None:
    values = read_weights(tuned.weights)
    assert {k: values[k] for k in tuned.constants} == tuned.constants
    assert values["weightLeft2"] == 4.0  # not tuned: the authors' value, kept
    assert tuned.constants == {p["name"]: p["tuned"] for p in tuned.summary["parameters"]}
    for p, parameter in zip(tuned.summary["parameters"], FEW, strict=True):
        assert parameter.lo <= p["tuned"] <= parameter.hi


def test_the_held_out_figures_are_what_the_weights_file_drives(tuned: Any) -> None:
    held = random_suite(4, 0, HELD_OUT_STREAM)
    runs = {label: drive_many([e.road for e in held], M1, binding=binding_for(M1, None, w),
                              seeds=[e.seed for e in held])
            for label, w in (("original", None), ("tuned", tuned.weights))}  # fmt: skip
    figures = tuned.summary["held_out"]
    for label, label_runs in runs.items():
        assert figures["verdicts"][label] == [r.outcome for r in label_runs]
        assert figures[label]["passed"] == sum(r.passed for r in label_runs)
    # the authors' weights fail these curved roads; the tuned ones pass more of them
    assert figures["tuned"]["passed"] > figures["original"]["passed"]
    assert [f["road"] for f in figures["tuned_failures"]] == [
        i for i, r in enumerate(runs["tuned"]) if not r.passed
    ]


def test_each_listed_failure_is_a_file_and_a_command_that_replays_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan = make_plan(M1, TuneConfig(train_random=1, held_out=3))
    held = plan.held_out
    runs = drive_many([e.road for e in held], M1, seeds=[e.seed for e in held])
    verdicts = [r.outcome for r in runs]
    assert "PASS" not in verdicts  # the authors' weights fail these curved roads
    listed = list_failures(tmp_path, plan, verdicts, None, 0.0)
    assert [f["road"] for f in listed] == [0, 1, 2]
    for entry, run in zip(listed, runs, strict=True):
        command = shlex.split(entry["replay"])
        assert command[:2] == ["enps", "drive"]
        assert Path(command[command.index("--road") + 1]).is_file()
        assert main(command[1:]) == 1  # fails again, the same way
        assert capsys.readouterr().out.strip() == str(run)


def test_rounds_search_the_choice_and_train_on_its_failures(tmp_path: Path) -> None:
    config = TuneConfig(budget=8, population=4, train_random=2, held_out=2, search_budget=8,
                        rounds=2, grid=0)  # fmt: skip
    # a single slow cruise-speed parameter: the search finds failures of round 1's choice
    result = tune(M1, tmp_path, config=config, parameters=[Parameter("cruiseSpeed", 0.8, 1.2)])
    first, second = result.summary["rounds"]
    assert first["search"]["failures"] > 0
    assert second["train_roads"] == first["train_roads"] + first["search"]["added"]
    assert first["search"]["added"] == min(first["search"]["distinct_failures"], 20)
    assert (tmp_path / "round-2" / "search" / "summary.json").is_file()


def test_same_seed_same_run_on_a_process_pool(tuned: Any, tmp_path: Path) -> None:
    pool = ProcessExecutor(2)
    try:
        again = tune(M1, tmp_path, config=NO_GRID, parameters=FEW, executor=pool)
    finally:
        pool.close()
    assert _strip(again.summary) == _strip(tuned.summary)
    assert again.weights.read_text() == tuned.weights.read_text()


class _StopError(Exception):
    pass


def test_a_killed_run_resumes_to_the_same_result(tuned: Any, tmp_path: Path) -> None:
    def stop_after_two(update: dict[str, Any]) -> None:
        if update["evaluations"] == 8:
            raise _StopError

    with pytest.raises(_StopError):
        tune(M1, tmp_path, config=NO_GRID, parameters=FEW, on_generation=stop_after_two)
    assert json.loads((tmp_path / "checkpoint.json").read_text())["history"][-1]["candidate"] == 8
    resumed = tune(M1, tmp_path, config=NO_GRID, parameters=FEW, resume=True)
    assert _strip(resumed.summary) == _strip(tuned.summary)


def test_resume_refuses_other_settings(tuned: Any) -> None:
    from pytest_enps.errors import EnpsInputError

    other = TuneConfig(budget=16, population=4, train_random=3, held_out=4, search_budget=8,
                       seed=1)  # fmt: skip
    with pytest.raises(EnpsInputError, match="made with another seed"):
        tune(M1, tuned.out, config=other, parameters=FEW, resume=True)
    with pytest.raises(EnpsInputError, match="made with another parameters"):
        tune(M1, tuned.out, config=TINY, parameters=FEW[:2], resume=True)
