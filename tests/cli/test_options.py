"""Every option of every ``enps`` subcommand: help text with its default and range, no reST
markup or internal names in help, and a bad value of each kind refused in one line, exit 2."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from pytest_enps.cli import build_parser, main
from pytest_enps.cli._options import HelpFormatter
from tests.cli.walk import Option, bad_files, invoke, options, subcommands

OPTIONS = options()
DESTS = {option.action.dest for option in OPTIONS}


def _help_of(option: Option) -> str:
    formatter = HelpFormatter("enps")
    return formatter._expand_help(option.action) if option.action.help else ""


def test_the_walk_sees_every_subcommand() -> None:
    found = {" ".join(command) for command, _ in subcommands()}
    assert {"drive", "experiment", "report", "run", "search", "shrink"} <= found
    assert {"road check", "road convert", "road plot", "road generate"} <= found
    assert len(OPTIONS) > 60


@pytest.mark.parametrize("option", OPTIONS, ids=str)
def test_every_option_has_help_that_shows_its_default(option: Option) -> None:
    text = _help_of(option)
    assert text.strip(), f"{option}: no help"
    if option.flag is not None:
        # an option's default is shown (`default: off` for a flag), or it is required
        assert re.search(r"\bdefault\b|\brequired\b", text), f"{option}: {text!r}"
    if option.spec is not None:  # a number's range is stated
        assert option.spec.range_text() in text, f"{option}: {text!r}"


PARSERS = dict(subcommands())


@pytest.mark.parametrize("command", list(PARSERS), ids=" ".join)
def test_help_has_no_rest_markup_or_internal_names(command: tuple[str, ...]) -> None:
    text = PARSERS[command].format_help()
    assert "``" not in text
    internal = {dest for dest in DESTS if "_" in dest}  # road_command, oob_tolerance, ...
    assert not [name for name in internal if re.search(rf"\b{name}\b", text)]
    assert "%(" not in text


def test_a_missing_road_subcommand_names_the_choices_not_a_variable(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["road"]) == 2
    err = capsys.readouterr().err  # the group's help, then one line naming its commands
    assert err.endswith("enps road: error: choose a command (check, convert, plot, generate)\n")
    assert "road_command" not in err


def _bad_values(option: Option, tmp: Path) -> dict[str, str]:
    if option.spec is not None:
        return {"negative": "-1", "underscore": "1_0", "blank": " 5", "unicode": "٣"}
    if option.kind in ("input_file", "output_file", "output_folder"):
        return bad_files(tmp, option.kind)
    if option.kind == "scheduler_address":
        return {"no port": "127.0.0.1", "scheme": "http://h:1", "port": "h:70000"}
    if option.kind == "scenario_parts":
        return {"unknown part": "obstacles,wheels", "repeated": "faults,faults", "blank": " "}
    if option.action.choices is not None:
        return {"unknown choice": "no-such-choice"}
    return {}


CHECKED = [option for option in OPTIONS if option.kind or option.action.choices is not None]


@pytest.mark.parametrize("option", CHECKED, ids=str)
def test_bad_values_are_one_line_naming_the_option_exit_2(
    option: Option, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    values = _bad_values(option, tmp_path)
    assert values, f"{option}: no bad value known for this kind"
    before = sorted(tmp_path.rglob("*"))
    for label, value in values.items():
        result = invoke(option.argv(value), capsys)
        assert result.status == 2, (label, result)
        assert result.out == ""
        assert result.err.startswith("enps: "), (label, result)
        assert result.err.count("\n") == 1, (label, result)
        assert option.flag is None or option.flag in result.err, (label, result.err)
        assert "Traceback" not in result.err
    assert sorted(tmp_path.rglob("*")) == before  # nothing created


def test_every_typed_option_of_a_kind_is_checked() -> None:
    # an option taking a number, a file or an address without one of the checking types
    # would let `1_0` or a FIFO through: every such option uses one
    loose = [
        str(option)
        for option in OPTIONS
        if option.action.type in (int, float, Path) and option.action.nargs != 0
    ]
    assert loose == ["enps report RUN_DIR"]  # checked by the report itself (a folder)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["drive", "m.pep", "--road", "r.json", "--seed", "-1"], "enps: --seed: expected"),
        (["road", "generate", "-n", "-1", "--out", "o"], "enps: -n: expected a whole number"),
        (["run", "m.pep", "-n", "1_0"], "enps: --steps/-n: expected a whole number from 0"),
        (["search", "m.pep", "--out", "o", "--workers", "10**21"], "enps: --workers: expected"),
        (
            ["search", "m.pep", "--out", "o", "--budget-evals", "1" + "0" * 30],
            "enps: --budget-evals: expected",
        ),
    ],
)
def test_the_issue_reproducers(
    argv: list[str],
    message: str,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.chdir(tmp_path)
    for name in ("m.pep", "r.json"):  # only their kind is checked before the bad value
        (tmp_path / name).write_text("")
    assert main(argv) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.pep", "r.json"]
    error = capsys.readouterr().err
    assert error.startswith(message)
    assert error.count("\n") == 1


def test_help_exits_zero_and_states_ranges(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["search", "--help"]) == 0
    text = capsys.readouterr().out
    assert "--workers N" in text
    assert "(1-1024)" in text
    assert "--seed N" in text
    assert "(0-4294967295)" in text
    assert build_parser().prog == "enps"
