"""Start-up: a command imports what it runs, not what every other command needs."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[2]
CHECK = """
import sys
from pytest_enps.cli import main
status = main({argv!r})
print(status, *sorted(m for m in {heavy!r} if m in sys.modules))
"""


@pytest.mark.parametrize(
    ("argv", "heavy"),
    [
        (["run", "models/m2.pep", "-n", "1"], ["numpy", "numba", "pytest_enps.search"]),
        (["drive", "--help"], ["numpy", "pytest_enps.sim", "pytest_enps.search", "scipy"]),
    ],
)
def test_a_command_does_not_import_what_it_does_not_run(argv: list[str], heavy: list[str]) -> None:
    done = subprocess.run(
        [sys.executable, "-c", CHECK.format(argv=argv, heavy=heavy)],
        cwd=ROOT, capture_output=True, text=True, check=True,
    )  # fmt: skip
    assert done.stdout.splitlines()[-1] == "0"  # status 0, and none of them imported


def test_the_whole_parser_still_lists_every_command() -> None:
    from pytest_enps.cli import _commands, build_parser

    text = build_parser().format_help()
    assert len(_commands()) > 5
    assert all(f"    {name} " in text for name in _commands())


def test_one_command_s_parser_reports_a_usage_error_as_the_whole_parser(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from pytest_enps.cli import build_parser, main

    assert main(["run", "models/m2.pep", "--steps", "x"]) == 2
    alone = capsys.readouterr().err
    with pytest.raises(SystemExit):
        build_parser().parse_args(["run", "models/m2.pep", "--steps", "x"])
    assert alone == capsys.readouterr().err
    assert "--steps" in alone
