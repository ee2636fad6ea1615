"""Adversarial option values: hundreds of mutated values given to every ``enps`` subcommand
and every pytest-enps option (and ini key), generated from the parsers themselves.

Every case must end in one line and exit status 2 (a pytest ``UsageError``, exit 4, for the
plugin), no traceback, no INTERNALERROR, no file left behind, within a deadline.  The cases run
in this process (``pytest_enps.cli.main`` with capsys, pytester in-process) so the module
stays within a few seconds of CPU.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import pytest_enps.sim.bindings  # noqa: F401  (loaded once, outside pytester's inner runs)
from pytest_enps._plugin.settings import _OPTIONS, _convert
from pytest_enps.values import EVALUATIONS, FRACTION, SEED, WORKERS, Real, Whole
from tests.cli.walk import (
    Option,
    bad_files,
    deadline,
    invoke,
    number_mutations,
    options,
)

pytest_plugins = ["pytester"]

MODELS = Path(__file__).parents[2] / "models"
OPTIONS = options()
DEADLINE = 10.0  # seconds per case; a case that blocks (a FIFO opened) fails here

ADDRESSES = ["nonsense", "127.0.0.1", "127.0.0.1:", ":8786", "http://127.0.0.1:8786",
             "tcp://127.0.0.1:0", "tcp://127.0.0.1:70000", "tcp://127.0.0.1:8786 ",
             " tcp://127.0.0.1:8786", "tcp://127.0.0.1:８７８６", "tcp://-bad-:1", "tcp://h:1/x",
             "tcp://" + "h" * 300 + ":1", ""]  # fmt: skip


def _choice_mutations(choices: list[str]) -> list[str]:
    """A real choice with the slips that argparse's exact match must refuse."""
    real = str(choices[0])
    return [real.upper(), f"{real} ", f" {real}", real[:-1], real + "\0", "", "*"]


def _values(option: Option, tmp: Path) -> list[str]:
    if option.spec is not None:
        return number_mutations(option.spec)
    if option.kind in ("input_file", "output_file", "output_folder"):
        return list(bad_files(tmp, option.kind).values())
    if option.kind == "scheduler_address":
        return ADDRESSES
    if option.kind == "scenario_parts":  # --scenario: parts of a scenario, comma-separated
        return ["OBSTACLES", "obstacles,", ",faults", "obstacles;faults", "faults\0", "", "*"]
    if option.action.choices is not None:
        return _choice_mutations(list(option.action.choices))
    return []


MUTATED = [option for option in OPTIONS if option.kind or option.action.choices is not None]


def _listing(folder: Path) -> list[Path]:
    return sorted(folder.rglob("*"))


@pytest.mark.parametrize("option", MUTATED, ids=str)
def test_mutated_cli_values_are_one_line_and_exit_2(
    option: Option,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.chdir(tmp_path)  # a relative output would land here: none may
    values = _values(option, tmp_path)
    before = _listing(tmp_path)
    for value in values:
        result = invoke(option.argv(value), capsys, DEADLINE)
        case = (str(option), value[:60], result.err[:300])
        assert result.status == 2, case
        assert result.out == "", case
        assert result.err.startswith("enps: "), case
        assert result.err.count("\n") == 1, case
        assert len(result.err) < 400, case  # a 5,000-digit value is not echoed whole
        assert option.flag is None or option.flag in result.err, case
        assert "Traceback" not in result.err, case
    assert _listing(tmp_path) == before


def test_the_cli_cases_number_in_the_hundreds(tmp_path: Path) -> None:
    count = sum(len(_values(option, tmp_path)) for option in MUTATED)
    assert count >= 500, count
    kinds = {option.kind for option in MUTATED}
    assert kinds >= {"number", "input_file", "output_file", "output_folder", "scheduler_address"}


# Values that parse but that the subcommand itself must refuse, before any work: the check
# runs in the handler, and must be one line too.
@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["search", "{m2}", "--out", "o", "--population", "6"], "multiple of 4"),
        (["search", "{m2}", "--out", "o", "--backend", "serial", "--workers", "3"],
         "--workers does not apply"),
        (["search", "{m2}", "--out", "o", "--scheduler", "tcp://127.0.0.1:1", "--backend",
          "serial"], "contradicts --backend serial"),
        (["experiment", "--models", "{m2}", "--out", "o", "--preset", "huge"], "unknown preset"),
        (["experiment", "--models", "{m2}", "{m2}", "--out", "o"], "both called 'm2'"),
        (["run", "{m2}", "-n", "1", "--batch", "2", "--format", "pep"], "drop --batch"),
        (["run", "{m2}"], "--steps N (or -n N) is required"),
    ],
)  # fmt: skip
def test_values_refused_by_the_subcommand_are_one_line(
    argv: list[str],
    message: str,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.chdir(tmp_path)
    result = invoke([word.format(m2=MODELS / "m2.pep") for word in argv], capsys, DEADLINE)
    assert result.status == 2, result
    assert message in result.err, result
    assert result.err.count("\n") == 1, result
    assert _listing(tmp_path) == []


# ---------------------------------------------------------------------------- the plugin

MODEL = """
m = {
    H = {s};
    structure = [s ]s;
    s = { var = {lw, rw}; pr = {lw + 1 -> 1|lw}; var0 = (0, 0); };
}
"""
_SPECS: dict[str, Whole | Real] = {
    "seed": SEED,
    "workers": WORKERS,
    "fraction": FRACTION,
    "budget": EVALUATIONS,
}


def _plugin_values(kind: str, tmp: Path) -> list[str]:
    if kind in _SPECS:
        return number_mutations(_SPECS[kind])
    if kind == "str":
        return [address for address in ADDRESSES if address]  # empty means "not given"
    if kind in ("file", "paths"):
        return [v for v in bad_files(tmp, "input_file").values() if v and "\0" not in v]
    if kind == "switch":
        return ["maybe", "ja", "2", "y e s", "yes" * 200, "\u0131yes"]
    if kind == "flag":
        return []  # takes no value on the command line; its ini values are checked as switches
    return [v for v in bad_files(tmp, "output_folder").values() if v]


def _plugin_cases(tmp: Path) -> list[tuple[str, str, str]]:
    cases = []
    for option, ini, _, kind in _OPTIONS:
        for value in _plugin_values(kind, tmp):
            if "\0" not in value:  # pytest's own argv cannot hold a NUL either
                cases.append((option, ini, value))
    return cases


@pytest.fixture
def project(pytester: pytest.Pytester) -> pytest.Pytester:
    pytester.makefile(".pep", m2=MODEL)
    return pytester


def _usage_error(project: pytest.Pytester, *args: str) -> str:
    try:
        with deadline(DEADLINE):
            project.parseconfigure(*args)
    except pytest.UsageError as error:
        return str(error)
    pytest.fail(f"accepted: {args}")


def test_mutated_plugin_values_are_refused_by_the_settings_check(tmp_path: Path) -> None:
    # every case through the check read_settings applies to each option and ini key...
    cases = _plugin_cases(tmp_path)
    assert len(cases) >= 150, len(cases)
    kinds = {option: kind for option, _, _, kind in _OPTIONS}
    for option, _, value in cases:
        if kinds[option] == "paths":
            continue  # models are loaded, not converted: through pytest below
        with deadline(DEADLINE), pytest.raises(pytest.UsageError) as raised:
            _convert(kinds[option], value, option, tmp_path)
        message = str(raised.value)
        assert message.startswith(f"{option}: "), (value[:60], message)
        assert "\n" not in message
        assert len(message) < 400, message


def test_mutated_plugin_options_are_one_line_usage_errors(project: pytest.Pytester) -> None:
    # ...and a share of them (each option's first values) through a real pytest configure
    cases = _plugin_cases(project.path)
    sample = [case for i, case in enumerate(cases) if i % 3 == 0]
    assert {option for option, _, _ in sample} == {o for o, _, _, k in _OPTIONS if k != "flag"}
    before = _listing(project.path)
    for option, _, value in sample:
        message = _usage_error(project, f"{option}={value}")
        case = (option, value[:60], message[:300])
        assert "\n" not in message, case
        assert option in message or "pytest-enps:" in message, case
        assert len(message) < 400, case
    assert _listing(project.path) == before


def test_mutated_ini_values_are_one_line_usage_errors_naming_the_key(
    project: pytest.Pytester,
) -> None:
    numbers = [(o, i, k) for o, i, _, k in _OPTIONS if k in _SPECS]
    for _, ini, kind in numbers:
        for value in number_mutations(_SPECS[kind])[:8]:
            if "\n" in value or value != value.strip() or not value:
                continue  # an ini file strips blanks, ends lines, and takes "" as unset
            project.makeini(f"[pytest]\n{ini} = {value}\n")
            message = _usage_error(project)
            assert message.startswith(f"{ini}: expected"), (ini, value, message)
            assert "\n" not in message


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--enps-report", "r" * 300], "--enps-report: *rrrrr: a name of 300 bytes*"),
        (["--enps-scheduler", "nonsense"], "--enps-scheduler: expected a dask scheduler address*"),
        (["--enps-workers", "10**21"], "--enps-workers: expected a whole number from 1 to 1024*"),
        (["--enps-search-budget", "1" + "0" * 30], "--enps-search-budget: expected a whole*"),
        (["--enps-model", "pipe.pep"], "*pipe.pep: a named pipe (FIFO), not a regular file"),
        (["--enps-model", "/dev/zero"], "*/dev/zero: a device, not a regular file"),
        (["--enps-seed", "1_0"], "--enps-seed: expected a whole number from 0 to *, got '1_0'"),
        (["--enps-seed="], "--enps-seed: an empty value"),  # `--enps-seed=$UNSET`
        (["--enps-report="], "--enps-report: an empty value"),
    ],
)
def test_a_whole_pytest_run_with_a_bad_option_is_one_usage_error_line(
    project: pytest.Pytester, args: list[str], message: str
) -> None:
    os.mkfifo(project.path / "pipe.pep")
    project.makepyfile(test_nothing="def test_nothing():\n    pass\n")
    with deadline(DEADLINE):
        result = project.runpytest(*args)
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    errors = [line for line in result.errlines if line.strip()]
    assert len(errors) == 1, errors
    result.stderr.fnmatch_lines([f"ERROR: {message}"])
    assert "INTERNALERROR" not in "\n".join(result.outlines + result.errlines)
    assert sorted(p.name for p in project.path.iterdir()) == [
        "m2.pep",
        "pipe.pep",
        "test_nothing.py",
    ]
