"""Ctrl-C is one line and status 130 however it arrives: numba turns a KeyboardInterrupt that
lands inside its Python callbacks (loading a cached kernel) into ``SystemError``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from pytest_enps.errors import is_interrupt

MODELS = Path(__file__).parents[2] / "models"


def _wrapped(chained: bool) -> SystemError:
    try:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as interrupt:
            if chained:
                raise SystemError("returned a result with an exception set") from interrupt
            raise SystemError("error return without exception set") from None
    except SystemError as error:
        return error


def test_an_interrupt_is_found_through_the_exception_chain() -> None:
    assert is_interrupt(KeyboardInterrupt())
    assert is_interrupt(_wrapped(chained=True))
    assert not is_interrupt(SystemError("a real one"))
    assert not is_interrupt(ValueError())
    looped = ValueError()
    looped.__context__ = RuntimeError()
    looped.__context__.__context__ = looped  # a cycle ends the walk
    assert not is_interrupt(looped)


def test_an_interrupt_wrapped_by_numba_is_one_line_and_status_130(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import pytest_enps.search
    from pytest_enps.cli import main

    def interrupted(*args: Any, **kwargs: Any) -> Any:
        raise _wrapped(chained=True)

    monkeypatch.setattr(pytest_enps.search, "search", interrupted)
    out = tmp_path / "out"
    command = ["search", str(MODELS / "m2.pep"), "--out", str(out), "--backend", "serial"]
    assert main(command) == 130
    error = capsys.readouterr().err
    assert error.startswith("enps: interrupted; "), error
    assert error.count("\n") == 1, error

    def broken(*args: Any, **kwargs: Any) -> Any:
        raise SystemError("a real one")

    monkeypatch.setattr(pytest_enps.search, "search", broken)
    with pytest.raises(SystemError, match="a real one"):  # not every SystemError is a Ctrl-C
        main(command)
