from __future__ import annotations

import csv
import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest

from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import validate
from pytest_enps.search import SearchConfig, SyntheticEvaluator, search
from pytest_enps.search.outputs import STATS_COLUMNS


def _tests(out: Path) -> dict[str, Any]:
    return {p.name: json.loads(p.read_text()) for p in sorted(out.glob("test.*.json"))}


def _result(out: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    summary = json.loads((out / "summary.json").read_text())
    summary.pop("timing")
    return summary, _tests(out)


def test_outputs(tmp_path: Path, small: SearchConfig, synthetic: SyntheticEvaluator) -> None:
    result = search(small, synthetic, tmp_path)
    summary = result.summary
    assert summary["evaluations"] == len(list(tmp_path.glob("test.*.json")))
    assert summary["evaluations"] <= 12 * 4
    assert summary["failures"] > 0
    assert 0 < summary["distinct_failures"] <= summary["failures"]
    assert len(summary["hypervolume"]) == 4
    assert summary["hypervolume"] == sorted(summary["hypervolume"])  # cumulative front
    assert summary["pareto_front"]
    assert summary["evaluations_to_first_failure"] >= 1
    rows = list(csv.DictReader((tmp_path / "generation_stats.csv").open()))
    assert [int(r["generation"]) for r in rows] == [0, 1, 2, 3]
    assert list(rows[0])[1:] == list(STATS_COLUMNS)
    assert int(rows[-1]["test_generated"]) == summary["evaluations"]
    test = json.loads((tmp_path / "test.0001.json").read_text())
    for key in ("is_valid", "road_points", "interpolated_points", "id", "test_outcome",
                "description", "features", "genome", "badness", "novelty", "sim_seed"):  # fmt: skip
        assert key in test
    assert test["id"] == 1
    assert test["test_outcome"] in ("PASS", "FAIL")


def test_same_seed_same_campaign(tmp_path: Path, small: SearchConfig, synthetic) -> None:  # type: ignore[no-untyped-def]
    search(small, synthetic, tmp_path / "a")
    search(small, synthetic, tmp_path / "b")
    search(replace(small, seed=4), synthetic, tmp_path / "c")
    seen: list[tuple[int, int, int]] = []  # what is on disk when each generation is reported

    def on_disk(state: dict[str, Any]) -> None:
        rows = list(csv.DictReader((tmp_path / "d" / "generation_stats.csv").open()))
        tests = len(list((tmp_path / "d").glob("test.*.json")))
        seen.append((state["generation"], len(rows), tests - state["next_test_id"] + 1))

    search(small, synthetic, tmp_path / "d", on_generation=on_disk)
    assert _result(tmp_path / "a") == _result(tmp_path / "b") == _result(tmp_path / "d")
    assert _result(tmp_path / "a") != _result(tmp_path / "c")
    assert seen == [(1, 1, 0), (2, 2, 0), (3, 3, 0), (4, 4, 0)]  # each generation's files


class _KilledError(Exception):
    pass


def test_resume_ends_like_an_uninterrupted_run(tmp_path: Path, synthetic) -> None:  # type: ignore[no-untyped-def]
    config = SearchConfig(population=8, generations=6, seed=11, minimise=1)
    search(config, synthetic, tmp_path / "whole")

    def kill_after_two(state: dict[str, Any]) -> None:
        if state["generation"] == 2:
            raise _KilledError

    with pytest.raises(_KilledError):
        search(config, synthetic, tmp_path / "killed", on_generation=kill_after_two)
    assert not (tmp_path / "killed" / "summary.json").exists()
    resumed = search(config, synthetic, tmp_path / "killed", resume=True)
    assert resumed.summary["generations"] == 6
    assert _result(tmp_path / "whole") == _result(tmp_path / "killed")


def test_resume_refuses_other_settings(tmp_path: Path, small: SearchConfig, synthetic) -> None:  # type: ignore[no-untyped-def]
    search(replace(small, generations=1), synthetic, tmp_path)
    other = replace(small, seed=99, immigrants=0.25)
    with pytest.raises(
        EnpsInputError, match=r"other settings \(seed 3, not 99; immigrants 0\.5, not 0\.25\)$"
    ):
        search(other, synthetic, tmp_path, resume=True)


def test_a_checkpoint_from_before_the_novelty_setting_resumes_as_archive_novelty(
    tmp_path: Path, small: SearchConfig, synthetic: SyntheticEvaluator
) -> None:
    from pytest_enps.search.outputs import load_checkpoint, save_checkpoint

    search(replace(small, generations=2), synthetic, tmp_path)
    state = load_checkpoint(tmp_path)
    assert state is not None
    del state["config"]["novelty"]
    save_checkpoint(tmp_path, state)
    with pytest.raises(EnpsInputError, match=r"novelty 'archive', not 'population'\)$"):
        search(replace(small, novelty="population"), synthetic, tmp_path, resume=True)
    resumed = search(small, synthetic, tmp_path, resume=True)
    assert resumed.summary["generations"] == 4


class _DyingError(Exception):
    pass


class _Dying(SyntheticEvaluator):
    """The same label (so the same campaign) as a plain synthetic evaluator, but it dies
    after running ``survive`` roads: a campaign stopped in the middle of generation 0."""

    survive: int

    def run(self, roads, seeds):  # type: ignore[no-untyped-def]
        if object.__getattribute__(self, "survive") < len(roads):
            raise _DyingError
        object.__setattr__(self, "survive", self.survive - len(roads))
        return super().run(roads, seeds)


def test_a_campaign_stopped_in_generation_0_resumes(tmp_path: Path, synthetic) -> None:  # type: ignore[no-untyped-def]
    config = SearchConfig(population=8, generations=3, seed=4)
    search(config, synthetic, tmp_path / "whole")
    dying = _Dying(threshold_deg=synthetic.threshold_deg)
    object.__setattr__(dying, "survive", 0)
    with pytest.raises(_DyingError):
        search(config, dying, tmp_path / "stopped")
    assert (tmp_path / "stopped" / "checkpoint.json").is_file()  # saved before any work
    with pytest.raises(EnpsInputError, match="holds another campaign"):
        search(config, synthetic, tmp_path / "stopped")
    search(config, synthetic, tmp_path / "stopped", resume=True)
    assert _result(tmp_path / "whole") == _result(tmp_path / "stopped")


def test_tests_of_a_generation_killed_before_its_checkpoint_are_dropped(
    tmp_path: Path, synthetic: SyntheticEvaluator
) -> None:
    # Killed while writing generation 2's test files: its checkpoint still says 2 generations.
    config = SearchConfig(population=8, generations=3, seed=6)
    saved: dict[int, bytes] = {}

    def keep_checkpoint(state: dict[str, Any]) -> None:
        saved[state["generation"]] = (tmp_path / "checkpoint.json").read_bytes()

    search(config, synthetic, tmp_path, on_generation=keep_checkpoint)
    (tmp_path / "summary.json").unlink()
    (tmp_path / "checkpoint.json").write_bytes(saved[2])
    assert len(list(tmp_path.glob("test.*.json"))) == 24
    summary = search(replace(config, generations=2), synthetic, tmp_path, resume=True).summary
    assert summary["evaluations"] == 16
    assert sorted(p.name for p in tmp_path.glob("test.*.json"))[-1] == "test.0016.json"
    assert len(list(tmp_path.glob("test.*.json"))) == 16


def test_evaluation_budget_is_exact(tmp_path: Path, synthetic) -> None:  # type: ignore[no-untyped-def]
    config = SearchConfig(population=8, budget_evals=21, seed=2)
    summary = search(config, synthetic, tmp_path).summary
    assert summary["evaluations"] == 21
    assert sorted(p.name for p in tmp_path.glob("test.*.json"))[-1] == "test.0021.json"


def test_a_campaign_cut_short_in_generation_0_cannot_be_extended(
    tmp_path: Path, synthetic: SyntheticEvaluator
) -> None:
    config = SearchConfig(population=8, budget_evals=5, seed=2)
    assert search(config, synthetic, tmp_path).summary["evaluations"] == 5
    with pytest.raises(EnpsInputError, match="generation 0 was cut to 5 roads by its evaluation"):
        search(replace(config, budget_evals=13), synthetic, tmp_path, resume=True)
    assert search(config, synthetic, tmp_path, resume=True).summary["evaluations"] == 5


def test_time_budget_stops(tmp_path: Path) -> None:
    slow = SyntheticEvaluator(threshold_deg=70.0, delay=0.01)
    config = SearchConfig(population=8, time_budget=0.2, seed=2)
    summary = search(config, slow, tmp_path).summary
    assert 1 <= summary["generations"] < 10


def test_random_search_baseline(tmp_path: Path, small: SearchConfig, synthetic) -> None:  # type: ignore[no-untyped-def]
    summary = search(replace(small, algorithm="random"), synthetic, tmp_path).summary
    assert summary["algorithm"] == "random"
    assert summary["evaluations"] == 12 * 4  # fresh genomes every generation


class _Recording(SyntheticEvaluator):
    runs: list[int]

    def run(self, roads, seeds):  # type: ignore[no-untyped-def]
        assert all(validate(road).valid for road in roads)
        object.__getattribute__(self, "runs").append(len(roads))
        return super().run(roads, seeds)


def test_invalid_roads_never_run_and_are_counted(tmp_path: Path) -> None:
    evaluator = _Recording(threshold_deg=70.0)
    object.__setattr__(evaluator, "runs", [])
    config = SearchConfig(population=12, generations=3, seed=5, repair=False)
    summary = search(config, evaluator, tmp_path).summary
    assert summary["invalid"] > 0
    assert sum(evaluator.runs) == summary["valid"] == summary["evaluations"] - summary["invalid"]
    invalid = [t for t in _tests(tmp_path).values() if t["test_outcome"] == "INVALID"]
    assert len(invalid) == summary["invalid"]
    assert all(t["badness"] == -1.0 and t["novelty"] == 0.0 for t in invalid)


def test_repair_turns_invalid_roads_into_valid_ones(tmp_path: Path, small, synthetic) -> None:  # type: ignore[no-untyped-def]
    summary = search(small, synthetic, tmp_path).summary
    assert summary["invalid"] == 0
    assert summary["repaired"] > 0


def test_kappa_genome_plugs_in(tmp_path: Path, synthetic) -> None:  # type: ignore[no-untyped-def]
    config = SearchConfig(population=8, generations=2, genome="kappa", seed=1)
    summary = search(config, synthetic, tmp_path).summary
    assert summary["evaluations"] > 8
    assert json.loads((tmp_path / "test.0001.json").read_text())["genome"]["type"] == "kappa"


def test_nsga2_beats_random_on_the_synthetic_controller(tmp_path: Path) -> None:
    # Nothing fails: the search must climb towards the sharpest turns, random search only samples.
    # Without repair (an invalid road scores as INVALID) the climb is the algorithm's alone, and
    # the test costs a fifth of the CPU: the greedy repair decodes every prefix of a genome.
    hard = SyntheticEvaluator(threshold_deg=88.0, window=0.3)
    means = {}
    for algorithm in ("nsga2", "random"):
        best = []
        for seed in range(5):  # one seed at this tiny budget is a coin toss
            config = SearchConfig(algorithm=algorithm, population=16, generations=8, seed=seed,
                                  repair=False)  # fmt: skip
            summary = search(config, hard, tmp_path / f"{algorithm}-{seed}").summary
            best.append(summary["best_badness"])
        means[algorithm] = sum(best) / len(best)
    assert means["nsga2"] > means["random"]


def test_the_global_random_stream_is_left_alone(tmp_path: Path, small, synthetic) -> None:  # type: ignore[no-untyped-def]
    import random

    random.seed(1234)
    before = random.getstate()
    search(small, synthetic, tmp_path)
    assert random.getstate() == before


def test_survivors_novelty_is_rescored_against_the_grown_archive(tmp_path: Path, synthetic) -> None:  # type: ignore[no-untyped-def]
    config = SearchConfig(population=12, generations=5, seed=2)
    result = search(config, synthetic, tmp_path)
    born = {t["id"]: t["novelty"] for t in _tests(tmp_path).values()}
    now = {ind.test_id: ind.fitness.values[1] for ind in result.population if ind.descriptor}
    assert all(now[i] <= born[i] + 1e-12 for i in now)  # the archive only grows
    assert any(now[i] < born[i] for i in now)
    # kept current incrementally, they are what the whole final archive gives
    from pytest_enps.search.objectives import Archive
    from pytest_enps.search.outputs import load_checkpoint

    state = load_checkpoint(tmp_path)
    assert state is not None
    alive = [ind for ind in result.population if ind.descriptor]
    full = Archive(state["archive"]).novelty_of_members([ind.descriptor for ind in alive])
    assert [ind.fitness.values[1] for ind in alive] == pytest.approx(full, abs=1e-9)


def _descriptors(tests: list[dict[str, Any]]) -> list[tuple[float, ...]]:
    from pytest_enps.search.genomes import AMBIEGEN
    from pytest_enps.search.objectives import descriptor

    return [descriptor(AMBIEGEN.decode(t["genome"]["genes"])) for t in tests]


@pytest.mark.parametrize("algorithm", ["random", "nsga2"])
def test_population_novelty_is_measured_against_the_population_a_road_joins(
    tmp_path: Path, synthetic: SyntheticEvaluator, algorithm: str
) -> None:
    from pytest_enps.search.objectives import Archive

    config = SearchConfig(
        algorithm=algorithm, population=12, generations=4, seed=3, novelty="population"
    )
    search(config, synthetic, tmp_path)
    tests = [t for t in _tests(tmp_path).values() if t["is_valid"]]
    descriptors = _descriptors(tests)
    earlier: list[tuple[float, ...]] = []
    previous: list[tuple[float, ...]] = []
    for generation in range(4):
        mine = [i for i, t in enumerate(tests) if t["generation"] == generation]
        batch = [descriptors[i] for i in mine]
        # against its generation's other roads alone (generation 0)
        alone = Archive([]).novelty(batch)
        # against everything run so far: an upper bound of the distances, so a lower bound
        everything = Archive(list(earlier)).novelty(batch)
        got = [tests[i]["novelty"] for i in mine]
        if generation == 0:
            assert got == pytest.approx(alone, abs=1e-9)
        elif algorithm == "random":  # its parents are the generation before
            assert got == pytest.approx(Archive(list(previous)).novelty(batch), abs=1e-9)
        else:  # against the parents and the other children: a subset of everything
            assert all(g >= e - 1e-12 for g, e in zip(got, everything, strict=True))
            assert got != pytest.approx(alone, abs=1e-9)
        earlier += batch
        previous = batch
