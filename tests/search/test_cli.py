"""``enps search`` and ``enps shrink`` with the real closed loop (tiny budgets), and their
one-line errors before any work starts."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from pytest_enps.cli import main
from pytest_enps.search.outputs import load_checkpoint

ROOT = Path(__file__).parents[2]
MODELS = ROOT / "models"


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--population", "10"], "multiple of 4"),
        (["--budget-evals", "-3"], "--budget-evals: expected a whole number from 1 to"),
        (["--time-budget", "nan"], "--time-budget: expected a decimal number in [0.001, "),
        (["--time-budget", "inf"], "expected a decimal number in [0.001, 3.1536e+07], got 'inf'"),
        (["--seed", "-1"], "--seed: expected a whole number from 0 to 4294967295, got '-1'"),
        (["--out", ""], "--out: '': not a usable path"),
        (["--scheduler", "tcp://127.0.0.1:1"], "cannot reach dask scheduler tcp://127.0.0.1:1"),
        # backends: contradicting or malformed options
        (["--backend", "serial", "--scheduler", "tcp://127.0.0.1:1"], "contradicts --backend"),
        (["--backend", "process", "--scheduler", "tcp://127.0.0.1:1"], "contradicts --backend"),
        (["--backend", "serial", "--workers", "3"], "--workers does not apply"),
        (["--workers", "0"], "--workers: expected a whole number from 1 to 1024, got '0'"),
        (
            ["--scheduler", "http://127.0.0.1:8786"],
            "--scheduler: expected a dask scheduler address",
        ),
        (["--scheduler", "127.0.0.1"], "a port from 1 to 65535), got '127.0.0.1'"),
        (["--scenario", "obstacles,wheels"], "--scenario: unknown scenario part 'wheels' in"),
        (["--scenario", "faults,faults"], "--scenario: scenario part repeated in"),
        (["--scenario", ""], "--scenario: expected obstacles, faults or obstacles,faults"),
    ],
)
def test_bad_arguments_fail_in_one_line_before_any_work(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    arguments: list[str],
    message: str,
) -> None:
    monkeypatch.chdir(tmp_path)  # `--out ""` would be this folder
    out = tmp_path / "out"
    status = main(["search", str(MODELS / "m1.pep"), "--out", str(out), *arguments])
    error = capsys.readouterr().err
    assert status == 2
    assert message in error
    assert error.count("\n") == 1
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


def test_unknown_model(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["search", str(tmp_path / "nope.pep"), "--out", str(tmp_path / "o")]) == 2
    assert "nope.pep: no such file" in capsys.readouterr().err


def test_search_then_shrink_with_the_closed_loop(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "m1"
    arguments = ["--population", "8", "--generations", "2", "--seed", "1", "--minimise", "1"]
    model = str(MODELS / "m1.pep")
    assert main(["search", model, "--out", str(out), "--backend", "serial", *arguments]) == 0
    line = capsys.readouterr().out
    assert "nsga2 on m1.pep: 16 tests" in line
    summary = json.loads((out / "summary.json").read_text())
    assert summary["failures"] > 0  # M1 fails most roads (the paper's finding)
    (counterexample,) = summary["counterexamples"]
    assert (out / "counterexamples" / f"min.{counterexample['test_id']:04d}.json").is_file()
    failing = out / f"test.{summary['distinct_failure_tests'][0]:04d}.json"
    minimal = tmp_path / "min.json"
    assert main(["shrink", model, "--road", str(failing), "--out", str(minimal)]) == 0
    report = json.loads(minimal.read_text())
    assert report["test_outcome"] == "FAIL"
    assert report["minimised"]["runs"] > 1
    assert report["minimised"]["after"]["segments"] <= report["minimised"]["before"]["segments"]
    # resuming a finished campaign changes nothing
    assert (
        main(["search", model, "--out", str(out), "--backend", "serial", "--resume", *arguments])
        == 0
    )
    again = json.loads((out / "summary.json").read_text())
    assert {k: v for k, v in again.items() if k != "timing"} == {
        k: v for k, v in summary.items() if k != "timing"
    }


def test_a_scenario_campaign_s_tests_replay_as_printed_to_the_same_verdict(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # M2 over roads and obstacles: seed 2's first random scenario collides with a box
    out = tmp_path / "m2"
    model = str(MODELS / "m2.pep")
    arguments = ["--population", "4", "--generations", "1", "--seed", "2", "--minimise", "0"]
    status = main(["search", model, "--out", str(out), "--backend", "serial",
                   "--scenario", "obstacles", *arguments])  # fmt: skip
    assert status == 0
    assert "nsga2 on m2.pep (roads, obstacles): 4 tests, 1 failures" in capsys.readouterr().out
    outcomes = set()
    for path in sorted(out.glob("test.*.json"))[:2]:  # test 1 fails, test 2 passes
        test = json.loads(path.read_text())
        outcomes.add(test["test_outcome"])
        replay = ["drive", model, "--road", str(path), "--seed", str(test["sim_seed"])]
        assert main(replay) == (1 if test["test_outcome"] == "FAIL" else 0)
        printed = capsys.readouterr().out
        verdict = "PASS" if test["test_outcome"] == "PASS" else f"FAIL: {test['description']}"
        assert printed.splitlines()[0] == verdict
    assert outcomes == {"PASS", "FAIL"}


def test_a_campaign_of_invalid_roads_only_reports_no_best_badness(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # seed 0's first road is invalid, and dominated rather than repaired: nothing ever ran
    arguments = ["--population", "4", "--budget-evals", "1", "--invalid", "dominate", "--seed", "0"]
    out = tmp_path / "out"
    assert main(["search", str(MODELS / "m1.pep"), "--out", str(out), "--backend", "serial",
                 *arguments]) == 0  # fmt: skip
    assert "1 tests, 0 failures (0 distinct), best badness none (no valid road)" in (
        capsys.readouterr().out
    )
    summary = json.loads((out / "summary.json").read_text())
    assert (summary["invalid"], summary["best_badness"]) == (1, None)


def test_the_progress_bar_is_drawn_after_the_campaign_checks_and_ends_at_the_first_budget(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    out = tmp_path / "out"
    command = ["search", str(MODELS / "m1.pep"), "--out", str(out), "--backend", "serial",
               "--population", "4", "--generations", "2", "--budget-evals", "100"]  # fmt: skip
    assert main([*command, "--minimise", "0"]) == 0
    bar = capsys.readouterr().err
    assert "8/8 [" in bar  # two generations of 4, not 100 evaluations
    assert main(command) == 2  # a used folder: its one-line error comes without a bar
    error = capsys.readouterr().err
    assert error.startswith("enps: ")
    assert error.count("\n") == 1
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False)
    quiet = [*command[:3], str(tmp_path / "quiet"), *command[4:8], "--generations", "1"]
    assert main([*quiet, "--minimise", "0"]) == 0
    assert capsys.readouterr().err == ""  # no bar when not on a terminal


def _enps(*arguments: str) -> subprocess.Popen[str]:
    """``enps`` in a process of its own (of this checkout), Ctrl-C not ignored."""
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    return subprocess.Popen(
        [sys.executable, "-m", "pytest_enps", *arguments], env=env, cwd=ROOT, text=True,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        # a shell starts background jobs with SIGINT ignored, and Python then keeps it so
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )  # fmt: skip


def _wait_for_generation(process: subprocess.Popen[str], out: Path, generation: int) -> None:
    deadline = time.monotonic() + 600  # a hang guard: the event is the checkpoint
    while time.monotonic() < deadline:
        assert process.poll() is None, process.communicate()
        state = load_checkpoint(out) if (out / "checkpoint.json").is_file() else None
        if state is not None and state["generation"] >= generation:
            return
        time.sleep(0.05)
    process.kill()
    raise AssertionError(f"no checkpoint of generation {generation} in 600 s")


def _campaign(out: Path) -> tuple[dict[str, Any], dict[str, bytes]]:
    """summary.json less its wall times, and every other file but the checkpoint, byte for byte
    (generation_stats.csv less its real-time columns)."""
    summary = json.loads((out / "summary.json").read_text())
    summary.pop("timing")
    files = {}
    for path in sorted(out.rglob("*")):
        name = str(path.relative_to(out))
        if path.is_dir() or name in ("summary.json", "checkpoint.json"):
            continue
        data = path.read_bytes()
        if name == "generation_stats.csv":
            data = re.sub(rb",[0-9.]+,[0-9.]+,([0-9.]+)\n", rb",\1\n", data)
        files[name] = data
    return summary, files


def test_a_killed_search_process_resumes_to_the_uninterrupted_result(tmp_path: Path) -> None:
    arguments = ["--backend", "serial", "--population", "8", "--generations", "5",
                 "--seed", "3", "--minimise", "1"]  # fmt: skip
    model = str(MODELS / "m1.pep")
    killed = tmp_path / "killed"
    process = _enps("search", model, "--out", str(killed), *arguments)
    _wait_for_generation(process, killed, 2)
    process.send_signal(signal.SIGKILL)
    process.communicate(timeout=600)
    assert not (killed / "summary.json").exists()  # it died mid-campaign
    assert main(["search", model, "--out", str(killed), "--resume", *arguments]) == 0
    assert main(["search", model, "--out", str(tmp_path / "whole"), *arguments]) == 0
    resumed, whole = _campaign(killed), _campaign(tmp_path / "whole")
    assert len(whole[1]) == 40 + 1 + 1  # the tests, the statistics, one counterexample
    assert resumed == whole


def test_ctrl_c_leaves_one_line_and_a_resumable_checkpoint(tmp_path: Path) -> None:
    out = tmp_path / "out"
    arguments = ["--backend", "serial", "--population", "8", "--seed", "1", "--minimise", "0"]
    model = str(MODELS / "m2.pep")
    process = _enps("search", model, "--out", str(out), "--generations", "1000", *arguments)
    _wait_for_generation(process, out, 1)
    process.send_signal(signal.SIGINT)
    _, error = process.communicate(timeout=600)
    assert process.returncode == 130, error
    held = re.fullmatch(
        r"enps: interrupted; (.*) holds generations 0-(\d+) \((\d+) tests\); "
        r"run the same command with --resume to continue\n",
        error,
    )
    assert held is not None, error
    assert held[1] == str(out / "checkpoint.json")
    state = load_checkpoint(out)
    assert state is not None
    assert (state["generation"], state["next_test_id"] - 1) == (int(held[2]) + 1, int(held[3]))
    finish = ["--generations", str(state["generation"] + 1), "--resume"]
    assert main(["search", model, "--out", str(out), *arguments, *finish]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["evaluations"] == int(held[3]) + 8


def test_the_cli_offers_the_search_s_algorithms_genomes_and_defaults() -> None:
    # twins of ALGORITHMS and GENOME_KINDS: registering `enps search` must not import DEAP
    from pytest_enps.cli import build_parser
    from pytest_enps.search import ALGORITHMS, GENOME_KINDS, NOVELTY_BASES, SearchConfig

    parser = build_parser()
    search_parser = parser._subparsers._group_actions[0].choices["search"]
    choices = {action.dest: action.choices for action in search_parser._actions}
    assert tuple(choices["algorithm"]) == ALGORITHMS
    assert tuple(choices["genome"]) == tuple(GENOME_KINDS)
    assert tuple(choices["novelty"]) == NOVELTY_BASES
    # and its defaults (which --help shows) are the search's own
    defaults = {action.dest: action.default for action in search_parser._actions}
    config = SearchConfig()
    shared = "algorithm population generations budget_evals time_budget seed genome "
    shared += "mutation_rate crossover_rate duplicate_threshold immigrants novelty"
    for name in shared.split():
        assert defaults[name] == getattr(config, name), name
    assert defaults["invalid"] == ("repair" if config.repair else "dominate")
