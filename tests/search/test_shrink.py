from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pytest_enps.cli import main
from pytest_enps.cli.shrink import _road_and_seed
from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import AmbieGenGenome, KappaGenome, Road, road_features, validate
from pytest_enps.roads.formats.sbst import sbst_document
from pytest_enps.search import SimEvaluator, SyntheticEvaluator, minimise
from pytest_enps.search.objectives import failure_kind
from pytest_enps.search.shrink import simplifications

MODELS = Path(__file__).parents[2] / "models"

FAILS_ON_SHARP_TURNS = SyntheticEvaluator(threshold_deg=70.0)

#: Two straights, a sharp right, a gentle left and more straights: fails at the right turn.
FAILING = AmbieGenGenome.from_lists(
    [[0, 12, 0], [2, 0, 20], [0, 9, 0], [1, 0, 75], [0, 20, 0], [2, 0, 15], [0, 14, 0]]
).decode()


def _fails_the_same_way(road: Road, kind: str) -> bool:
    (episode,) = FAILS_ON_SHARP_TURNS.run([road], [0])
    return f"{episode.outcome}: {failure_kind(episode.description)}" == kind


def test_minimised_road_is_locally_minimal_and_simpler() -> None:
    assert validate(FAILING).valid
    result = minimise(FAILING, FAILS_ON_SHARP_TURNS)
    assert result.failure == "FAIL: drove off the road"
    assert validate(result.road).valid
    assert _fails_the_same_way(result.road, result.failure)
    assert result.after["segments"] < result.before["segments"]
    assert result.after["length"] < result.before["length"]
    assert result.after["total_turning_deg"] <= result.before["total_turning_deg"]
    steps = simplifications(result.road, result.genome, result.genes)
    assert steps, "there were steps to try"
    for name, candidate, _genes in steps:
        assert not _fails_the_same_way(candidate, result.failure), name


def test_minimiser_is_deterministic_and_counts_runs() -> None:
    first, second = minimise(FAILING, FAILS_ON_SHARP_TURNS), minimise(FAILING, FAILS_ON_SHARP_TURNS)
    assert first.genes == second.genes
    assert first.runs == second.runs
    assert first.runs > first.steps >= 1
    assert first.report()["trail"] == first.trail


def test_points_only_roads_are_minimised_too() -> None:
    road = Road.from_points(FAILING.points)
    result = minimise(road, FAILS_ON_SHARP_TURNS)
    assert result.genome == "points"
    assert len(result.road.points) < len(road.points)
    for name, candidate, _genes in simplifications(result.road, result.genome, result.genes):
        assert not _fails_the_same_way(candidate, result.failure), name


def test_kappa_roads_are_minimised_through_their_genome() -> None:
    road = KappaGenome.of([0.0, 0.04, 0.06, 0.06, 0.06, 0.02, 0, 0, -0.01, 0, 0, 0]).decode()
    assert validate(road).valid
    result = minimise(road, FAILS_ON_SHARP_TURNS)
    assert result.genome == "kappa"
    assert sum(abs(k) for k in result.genes) < sum(abs(k) for k in road.genome.kappas)
    for name, candidate, _genes in simplifications(result.road, result.genome, result.genes):
        assert not _fails_the_same_way(candidate, result.failure), name


def test_a_passing_road_is_an_error() -> None:
    straight = AmbieGenGenome.from_lists([[0, 25, 0], [0, 25, 0]]).decode()
    with pytest.raises(EnpsInputError, match="does not fail"):
        minimise(straight, FAILS_ON_SHARP_TURNS)


# --- the real closed loop: failures M1 produced in `enps search models/m1.pep --population 8
# --generations 3 --seed 1` (tests 4, 7 and 15), at the simulator seed each failed at.
M1_FAILURES = [
    ([[2, 0, 75], [0, 17, 0], [0, 16, 0], [0, 11, 0], [2, 0, 65], [2, 0, 34], [2, 0, 59],
      [1, 0, 74]], 3549136632),
    ([[0, 17, 0], [1, 0, 31], [1, 0, 72], [1, 0, 12], [0, 27, 0], [1, 0, 27], [2, 0, 26],
      [0, 13, 0], [1, 0, 60]], 4245214700),
    ([[0, 17, 0], [0, 29, 0], [2, 0, 29], [0, 5, 0], [2, 0, 79], [0, 23, 0], [1, 0, 42],
      [0, 7, 0], [1, 0, 48], [0, 6, 0], [2, 0, 17]], 3861980557),
]  # fmt: skip


@pytest.fixture(scope="module")
def m1() -> SimEvaluator:
    return SimEvaluator.for_model(MODELS / "m1.pep")


@pytest.mark.parametrize(("genes", "seed"), M1_FAILURES, ids=["test4", "test7", "test15"])
def test_real_m1_failures_minimise_to_locally_minimal_roads(
    m1: SimEvaluator, genes: list[list[float]], seed: int
) -> None:
    road = AmbieGenGenome.from_lists(genes).decode()
    result = minimise(road, m1, seed=seed)
    assert result.failure == "FAIL: drove off the road"
    assert result.after["segments"] < result.before["segments"]
    assert result.after["length"] < result.before["length"]
    steps = simplifications(result.road, result.genome, result.genes)
    assert steps, "there were steps to try"
    episodes = m1.run([road] + [step[1] for step in steps], [seed] * (len(steps) + 1))
    assert episodes[0].outcome == "FAIL"  # (the full road, as a control of the oracle)
    (again,) = m1.run([result.road], [seed])
    assert f"{again.outcome}: {failure_kind(again.description)}" == result.failure
    for (name, _road, _genes), episode in zip(steps, episodes[1:], strict=True):
        kind = f"{episode.outcome}: {failure_kind(episode.description)}"
        assert kind != result.failure, f"step {name!r} of the result still fails"


# --- `enps shrink`: every road file a user may pass, and bad input in one line.
#: A minimal M1 failure (from test 5 of the campaign above): the shrink runs are few.  The last
#: gene is AmbieGen's undrawn last move.
MINIMAL_FAILING = [[0, 9.5, 0.0], [2, 0.0, 38.0], [0, 5.0, 0.0]]
MINIMAL_SEED = 3025039489


def _test_document(path: Path, genes: list[list[float]], seed: Any, stored: Any = None) -> Path:
    """A campaign's test.NNNN.json: SBST fields plus genome and simulator seed (``stored``
    genes in the genome instead of ``genes``, to write a broken file)."""
    road = AmbieGenGenome.from_lists(genes).decode()
    document = sbst_document(road, 5, "FAIL", "drove off the road at 79 %", road_features(road))
    document.update(genome={"type": "ambiegen", "genes": stored or genes}, sim_seed=seed)
    path.write_text(json.dumps(document), encoding="utf-8")
    return path


def _shrink(*arguments: str) -> int:
    return main(["shrink", str(MODELS / "m1.pep"), *arguments])


def test_shrink_a_campaign_test_file_at_its_seed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    failing = _test_document(tmp_path / "test.0005.json", MINIMAL_FAILING, MINIMAL_SEED)
    out = tmp_path / "min.json"
    assert _shrink("--road", str(failing), "--out", str(out)) == 0
    line = capsys.readouterr().out
    assert f"runs at seed {MINIMAL_SEED} → {out}" in line
    document = json.loads(out.read_text())
    assert document["test_outcome"] == "FAIL"
    assert document["sim_seed"] == MINIMAL_SEED
    assert document["minimised"]["source"] == str(failing)
    # the output is a road file `enps shrink` and `enps drive` read back
    assert _shrink("--road", str(out), "--out", str(tmp_path / "again.json")) == 0


def test_every_road_format_is_read_with_the_seed_it_failed_at(tmp_path: Path) -> None:
    from pytest_enps.roads.formats import road_text

    road = AmbieGenGenome.from_lists(MINIMAL_FAILING).decode()
    test_file = _test_document(tmp_path / "test.0005.json", MINIMAL_FAILING, MINIMAL_SEED)
    corpus = tmp_path / f"keeps_lane--m1--s{MINIMAL_SEED}--08b358c18ded.json"
    corpus.write_text(road_text(road, "json"), encoding="utf-8")
    sbst = tmp_path / "sbst.json"
    sbst.write_text(road_text(road, "sbst", test_id=1, outcome="FAIL"), encoding="utf-8")
    points = tmp_path / "road.txt"
    points.write_text(road_text(road, "points"), encoding="utf-8")
    expected = {test_file: MINIMAL_SEED, corpus: MINIMAL_SEED, sbst: None, points: None}
    for path, seed in expected.items():
        read, read_seed = _road_and_seed(path)
        assert read_seed == seed, path.name
        assert np.allclose(read.points, road.points, atol=1e-6), path.name
    assert _road_and_seed(test_file)[0].genome is not None  # minimised through its genome


def test_a_corpus_file_is_shrunk_at_the_seed_in_its_name(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from pytest_enps.roads.formats import road_text

    road = AmbieGenGenome.from_lists(MINIMAL_FAILING).decode()
    corpus = tmp_path / f"keeps_lane--m1--s{MINIMAL_SEED}--08b358c18ded.json"
    corpus.write_text(road_text(road, "json"), encoding="utf-8")
    assert _shrink("--road", str(corpus), "--out", str(tmp_path / "min.json")) == 0
    assert f"at seed {MINIMAL_SEED}" in capsys.readouterr().out


def _bad_inputs(tmp: Path) -> list[tuple[list[str], str]]:
    good = _test_document(tmp / "test.0005.json", MINIMAL_FAILING, MINIMAL_SEED)
    (tmp / "not.json").write_text('{"road_points": [[0, 0],', encoding="utf-8")
    (tmp / "list.json").write_text("[1, 2]", encoding="utf-8")
    straight = [[0, 25.0, 0.0], [0, 25.0, 0.0]]  # M1 drives a straight road to its end
    cases = [
        (["--road", str(tmp / "nothere.json")], "nothere.json: no such file"),
        (["--road", str(tmp)], "is a folder, not a file"),
        (["--road", str(tmp / "not.json")], "not.json: not JSON"),
        (["--road", str(tmp / "list.json")], "list.json: JSON without 'road_points'"),
        (["--road", str(_test_document(tmp / "g.json", MINIMAL_FAILING, 1, [[0, "x", 0]]))],
         "genes do not decode"),
        (["--road", str(good), "--seed", "-1"], "--seed: expected a whole number from 0 to"),
        (["--road", str(_test_document(tmp / "s.json", MINIMAL_FAILING, -5))], "got -5"),
        (["--road", str(_test_document(tmp / "p.json", straight, 0))],
         "does not fail at simulator seed 0"),
        (["--road", str(_test_document(tmp / "i.json", [[0, 5.0, 0.0]], 0))], "is invalid"),
    ]  # fmt: skip
    weird = _test_document(tmp / "w.json", MINIMAL_FAILING, 1)
    document = json.loads(weird.read_text())
    document["genome"]["type"] = "weird"
    weird.write_text(json.dumps(document), encoding="utf-8")
    cases.append((["--road", str(weird)], "genome type 'weird' is not"))
    return [([*arguments, "--out", str(tmp / "min.json")], message) for arguments, message in cases]


BAD_INPUTS = 10


@pytest.mark.parametrize("case", range(BAD_INPUTS))
def test_bad_road_files_fail_in_one_line_naming_the_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], case: int
) -> None:
    cases = _bad_inputs(tmp_path)
    assert len(cases) == BAD_INPUTS
    arguments, message = cases[case]
    assert _shrink(*arguments) == 2
    error = capsys.readouterr().err
    assert message in error
    assert error.count("\n") == 1
    road = arguments[arguments.index("--road") + 1]
    assert road in error or "--seed" in error
    assert not (tmp_path / "min.json").exists()


@pytest.mark.parametrize(
    ("out", "message"),
    [
        ("{tmp}", "is a folder; name the file to write"),
        ("{tmp}/missing/min.json", "the folder {tmp}/missing does not exist"),
        ("{tmp}/test.0005.json", "is the failing road itself"),
    ],
)
def test_an_unusable_out_is_refused_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], out: str, message: str
) -> None:
    failing = _test_document(tmp_path / "test.0005.json", MINIMAL_FAILING, MINIMAL_SEED)
    before = failing.read_text()
    assert _shrink("--road", str(failing), "--out", out.format(tmp=tmp_path)) == 2
    error = capsys.readouterr().err
    assert message.format(tmp=tmp_path) in error
    assert error.count("\n") == 1
    assert failing.read_text() == before


def test_an_out_this_process_may_not_write_is_refused_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    failing = _test_document(tmp_path / "test.0005.json", MINIMAL_FAILING, MINIMAL_SEED)
    # as root every folder is writable: the shared check itself, with access refused
    monkeypatch.setattr("pytest_enps.files._can_write", lambda path: False)
    assert _shrink("--road", str(failing), "--out", str(tmp_path / "min.json")) == 2
    error = capsys.readouterr().err
    assert error == f"enps: --out {tmp_path / 'min.json'}: {tmp_path} is not writable\n"
