"""The help a newcomer reads: ``enps`` alone and ``enps --help`` list every command on one
line with examples; no reST markup or internal names in any help; the package docstring
points to the fixtures, helpers, strategies and the command."""

from __future__ import annotations

import argparse
import re

import pytest

import pytest_enps
from pytest_enps.cli import build_parser, main


def _commands() -> dict[str, argparse.ArgumentParser]:
    """Every command's parser, ``road check`` and the like included."""
    found: dict[str, argparse.ArgumentParser] = {}

    def walk(parser: argparse.ArgumentParser, path: str) -> None:
        found[path] = parser
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, child in action.choices.items():
                    walk(child, f"{path} {name}".strip())

    walk(build_parser(), "")
    return found


def test_bare_enps_prints_the_help_and_succeeds(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([]) == 0
    bare = capsys.readouterr().out
    assert main(["--help"]) == 0
    assert capsys.readouterr().out == bare


def test_the_help_lists_each_command_on_one_line_and_gives_examples(
    capsys: pytest.CaptureFixture[str],
) -> None:
    main([])
    text = capsys.readouterr().out
    top = {name for name in _commands() if name and " " not in name}
    assert top >= {"drive", "search", "report", "experiment", "webots", "road"}
    for name in top:
        assert re.search(rf"^    {name} +\S.*$", text, flags=re.MULTILINE), name
    examples = text[text.index("examples:") :].splitlines()[1:]
    assert sum(line.strip().startswith("enps ") for line in examples) >= 3


@pytest.mark.parametrize("name", sorted(_commands()))
def test_no_help_has_rest_markup_or_internal_names(
    name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    text = _commands()[name].format_help()
    assert "``" not in text
    assert not re.search(r"\b\w+_command\b", text)


def test_a_group_without_its_command_shows_its_commands_not_a_variable(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["road"]) == 2
    err = capsys.readouterr().err
    assert "road_command" not in err
    assert err.strip().splitlines()[-1] == (
        "enps road: error: choose a command (check, convert, plot, generate)"
    )
    assert "convert" in err.splitlines()[0]  # the usage line names them


def test_the_package_docstring_points_to_where_to_start() -> None:
    doc = pytest_enps.__doc__ or ""
    for needed in ("--enps-model", "``drive``", "``enps_model``", "pytest_enps.testing",
                   "pytest_enps.strategies", "enps --help", "assert_keeps_lane"):  # fmt: skip
        assert needed in doc, needed


@pytest.mark.parametrize("words", [["road", "chek"], ["bogus"]])
def test_an_unknown_command_is_one_line_naming_no_variable(
    words: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(words) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert "invalid choice" in err
    assert "_command" not in err
