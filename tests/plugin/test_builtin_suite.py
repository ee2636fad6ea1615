"""Which built-in suites a run collects: every ``--enps-model`` (or ini ``enps_models``) when no
test paths are named, the ``.pep`` files named or below a named folder, never one twice; and
what a run without a model says (through pytester)."""

from __future__ import annotations

import pytest

from tests.inprocess import MODELS, PROFILES

pytest_plugins = ["pytester"]

PROBE = """
def test_probe(enps_model):
    assert enps_model.variable_names

def test_plain():
    pass
"""


@pytest.fixture
def probed(project: pytest.Pytester) -> pytest.Pytester:
    project.makepyfile(test_probe=PROBE)
    return project


def _items(result: pytest.RunResult) -> list[str]:
    return sorted(line for line in result.stdout.lines if "::" in line and " " not in line)


def test_an_enps_model_adds_its_builtin_suite_to_the_users_tests(probed: pytest.Pytester) -> None:
    result = probed.runpytest("--enps-model", "m2.pep", "--collect-only", "-q")
    assert _items(result) == [
        "m2.pep::keeps_lane[hypothesis]",
        "m2.pep::keeps_lane[search]",
        "test_probe.py::test_plain",
        "test_probe.py::test_probe[m2]",
    ]  # m1.pep lies in the folder too: a model not given is not run


def test_the_ini_models_add_their_suites_too(probed: pytest.Pytester) -> None:
    probed.makeini("[pytest]\nenps_models = m1.pep m2.pep\n")
    result = probed.runpytest("--collect-only", "-q")
    assert [i for i in _items(result) if ".pep" in i] == [
        "m1.pep::keeps_lane[hypothesis]",
        "m1.pep::keeps_lane[search]",
        "m2.pep::keeps_lane[hypothesis]",
        "m2.pep::keeps_lane[search]",
    ]


@pytest.mark.parametrize("how", ["option", "ini"])
def test_the_builtin_suite_can_be_switched_off(probed: pytest.Pytester, how: str) -> None:
    if how == "ini":
        probed.makeini("[pytest]\nenps_builtin = no\n")
    off = ["--enps-builtin", "no"] if how == "option" else []
    result = probed.runpytest("--enps-model", "m2.pep", *off, "--collect-only", "-q")
    assert _items(result) == ["test_probe.py::test_plain", "test_probe.py::test_probe[m2]"]
    bad = probed.runpytest("--enps-model", "m2.pep", "--enps-builtin", "maybe")
    assert bad.ret == pytest.ExitCode.USAGE_ERROR
    bad.stderr.fnmatch_lines(["*--enps-builtin: expected yes or no, got 'maybe'"])


def test_a_model_given_positionally_and_as_an_option_runs_once(probed: pytest.Pytester) -> None:
    named = probed.runpytest("m2.pep", "--enps-model", "m2.pep", "--collect-only", "-q")
    assert _items(named) == ["m2.pep::keeps_lane[hypothesis]", "m2.pep::keeps_lane[search]"]
    # the folder holding it named too: collected once, with the option's id
    folder = probed.runpytest(".", "--enps-model", "m2.pep", "--collect-only", "-q")
    items = _items(folder)
    assert items.count("m2.pep::keeps_lane[search]") == 1
    assert "test_probe.py::test_probe[m2]" in items


def test_named_test_files_run_only_the_named_tests(probed: pytest.Pytester) -> None:
    result = probed.runpytest("test_probe.py", "--enps-model", "m2.pep", "--collect-only", "-q")
    assert _items(result) == ["test_probe.py::test_plain", "test_probe.py::test_probe[m2]"]


def test_a_named_folder_collects_its_pep_files_unless_switched_off(
    probed: pytest.Pytester,
) -> None:
    models = probed.mkdir("models")
    for name in ("m1.pep", "m2.pep"):
        (probed.path / name).rename(models / name)
    result = probed.runpytest("models", "--collect-only", "-q")
    assert _items(result) == [
        "models/m1.pep::keeps_lane[hypothesis]",
        "models/m1.pep::keeps_lane[search]",
        "models/m2.pep::keeps_lane[hypothesis]",
        "models/m2.pep::keeps_lane[search]",
    ]
    probed.makeini("[pytest]\nenps_collect_pep = false\n")
    off = probed.runpytest("models", "--collect-only", "-q")
    assert off.ret == pytest.ExitCode.NO_TESTS_COLLECTED


def test_skipped_for_want_of_a_model_is_one_summary_line(probed: pytest.Pytester) -> None:
    probed.makepyfile(test_more="def test_more(drive):\n    pass\n")
    result = probed.runpytest("-p", "no:cacheprovider")  # no -rs
    result.assert_outcomes(passed=1, skipped=2)
    result.stdout.fnmatch_lines(
        ["enps: 2 tests skipped: no model given (--enps-model or ini enps_models)"]
    )
    one = probed.runpytest("test_more.py")
    one.stdout.fnmatch_lines(["enps: 1 test skipped: no model given*"])
    with_model = probed.runpytest("test_probe.py", "--enps-model", "m2.pep")
    with_model.assert_outcomes(passed=2)
    assert not [line for line in with_model.stdout.lines if line.startswith("enps: 0")]
    assert not [line for line in with_model.stdout.lines if "skipped: no model" in line]


@pytest.mark.parametrize("how", ["option", "ini"])
def test_require_model_makes_a_missing_model_a_usage_error(
    probed: pytest.Pytester, how: str
) -> None:
    if how == "ini":
        probed.makeini("[pytest]\nenps_require_model = yes\n")
    flag = ["--enps-require-model"] if how == "option" else []
    result = probed.runpytest(*flag)
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines(
        ["ERROR: pytest-enps: --enps-require-model: no model given (--enps-model or ini*"]
    )
    given = probed.runpytest(*flag, "test_probe.py", "--enps-model", "m2.pep")
    given.assert_outcomes(passed=2)


def test_in_a_folder_with_only_the_model_the_card_command_runs_the_suite(
    pytester: pytest.Pytester,
) -> None:
    (pytester.path / "m2.pep").write_text((MODELS / "m2.pep").read_text())
    pytester.makeconftest(PROFILES)  # the inner run's few-examples profile
    result = pytester.runpytest(
        "--enps-model", "m2.pep", "--hypothesis-profile", "few", "--enps-search-budget", "12",
        "--enps-workers", "1", "-v",
    )  # fmt: skip
    result.assert_outcomes(passed=2)
    result.stdout.fnmatch_lines(["*m2.pep::keeps_lane[[]hypothesis[]] PASSED*",
                                 "*m2.pep::keeps_lane[[]search[]] PASSED*"])  # fmt: skip
