"""Figures of a candidate on a suite, the front and the recommended choice."""

from __future__ import annotations

import pytest

from pytest_enps.errors import EnpsInputError
from pytest_enps.tune.evaluate import Outcome
from pytest_enps.tune.objectives import Figures, check_objectives, choose, figures, front


def test_a_road_not_passed_counts_as_its_time_limit() -> None:
    result = figures([
        Outcome("PASS", 0.5, 30.0, 100.0, 0.01),
        Outcome("FAIL", 1.4, 10.0, 100.0, -0.002),
    ])  # fmt: skip
    assert result.roads == 2
    assert result.passed == 1
    assert result.time == pytest.approx(65.0)  # (30 + 100) / 2, not (30 + 10) / 2
    assert result.badness == pytest.approx(0.95)
    assert result.clearance == -0.002
    assert result.objective("failures") == 0.5
    assert result.objective("clearance") == 0.002  # maximised: its negative is minimised
    assert Figures.from_dict(result.to_dict()) == result


def test_an_empty_suite_has_no_figures() -> None:
    with pytest.raises(EnpsInputError, match="without roads"):
        figures([])


def _f(passed: int, badness: float, time: float) -> Figures:
    return Figures(10, passed, badness, time, 0.0)


def test_front_keeps_the_non_dominated_and_one_of_equals() -> None:
    results = [_f(5, 0.9, 50), _f(5, 0.8, 60), _f(5, 0.8, 60), _f(5, 1.0, 70), _f(5, 0.7, 80)]
    assert front(results, ["badness", "time"]) == [0, 1, 4]
    assert front(results, ["badness"]) == [4]


def test_choice_is_fewest_failures_then_the_objectives_in_order() -> None:
    results = [_f(9, 0.5, 40), _f(10, 0.6, 90), _f(10, 0.6, 80), _f(10, 0.55, 95)]
    assert choose(results, [0, 1, 2, 3], ["time", "badness"]) == 2
    assert choose(results, [0, 1, 2, 3], ["badness", "time"]) == 3
    assert choose(results, [0, 1], ["time"]) == 1  # fewer failures beat a faster time


def test_objective_names_are_checked() -> None:
    assert check_objectives(["time", "badness"]) == ("time", "badness")
    with pytest.raises(EnpsInputError, match="unknown objective 'speed'"):
        check_objectives(["speed"])
    with pytest.raises(EnpsInputError, match="named twice"):
        check_objectives(["time", "time"])
    with pytest.raises(EnpsInputError, match="no objective"):
        check_objectives([])
