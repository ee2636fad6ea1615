"""The plugin's options, ini keys, model ids, header and usage errors, through pytester."""

from __future__ import annotations

import pytest

pytest_plugins = ["pytester"]

MODEL = """
m = {
    H = {s};
    structure = [s ]s;
    s = { var = {lw, rw}; pr = {lw + 1 -> 1|lw}; var0 = (0, 0); };
}
"""

PROBE = """
def test_probe(enps_model, enps_settings):
    print("MODEL", enps_model.path, enps_model.variable_names)
    print("SEED", enps_settings.seed, "BUDGET", enps_settings.budget, enps_settings.budget_name)
    print("TOL", enps_settings.oob_tolerance)
"""


@pytest.fixture
def project(pytester: pytest.Pytester) -> pytest.Pytester:
    pytester.makefile(".pep", m2=MODEL)
    pytester.makepyfile(test_probe=PROBE)
    return pytester


def test_each_model_parametrises_tests_with_file_stem_ids(project: pytest.Pytester) -> None:
    (project.path / "other").mkdir()
    (project.path / "other" / "m2.pep").write_text(MODEL)
    (project.path / "m1.pep").write_text(MODEL)
    result = project.runpytest(
        "-v", "--enps-model", "m2.pep", "--enps-model", "m1.pep", "--enps-model", "other/m2.pep"
    )
    result.assert_outcomes(passed=3)
    result.stdout.fnmatch_lines(
        [
            "*test_probe[[]m2[]] PASSED*",
            "*test_probe[[]m1[]] PASSED*",
            "*test_probe[[]other/m2[]] PASSED*",
        ]
    )


def test_options_override_ini_keys(project: pytest.Pytester) -> None:
    project.makeini("""
        [pytest]
        enps_models = m2.pep
        enps_seed = 5
        enps_search_budget = quick
        enps_oob_tolerance = 0.95
    """)
    result = project.runpytest("-s")
    result.assert_outcomes(passed=1)
    result.stdout.fnmatch_lines(["SEED 5 BUDGET 200 quick", "TOL 0.95"])
    result = project.runpytest("-s", "--enps-seed", "9", "--enps-search-budget", "50")
    result.stdout.fnmatch_lines(["SEED 9 BUDGET 50 50"])


def test_report_header_names_models_with_hash_and_seed(project: pytest.Pytester) -> None:
    result = project.runpytest("--enps-model", "m2.pep")
    result.stdout.re_match_lines(
        [
            r"enps: models m2 \([0-9a-f]{12}\)",
            r"enps: seed 0, search budget quick \(200 evaluations\), OOB tolerance 0.0",
        ]
    )


def test_without_a_model_the_model_tests_skip(project: pytest.Pytester) -> None:
    result = project.runpytest("-rs")
    result.assert_outcomes(skipped=1)
    result.stdout.fnmatch_lines(["*pass --enps-model PATH*"])


def test_missing_model_is_a_usage_error(project: pytest.Pytester) -> None:
    result = project.runpytest("--enps-model", "nothere.pep")
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines(["ERROR: pytest-enps: *nothere.pep: no such file"])
    assert "Traceback" not in result.stderr.str() + result.stdout.str()


def test_malformed_model_is_a_usage_error_with_position(project: pytest.Pytester) -> None:
    project.makefile(".pep", bad=MODEL.replace("lw + 1", "lw + + 1"))
    result = project.runpytest("--enps-model", "bad.pep")
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines(["ERROR: pytest-enps: *bad.pep:4:38: `+` needs an operand*"])


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [
        ("--enps-seed", "x", "expected a whole number"),
        ("--enps-oob-tolerance", "2", "expected a fraction between 0 and 1"),
        ("--enps-search-budget", "huge", "expected a positive number of evaluations"),
    ],
)
def test_bad_option_values_are_usage_errors(
    project: pytest.Pytester, option: str, value: str, message: str
) -> None:
    result = project.runpytest(option, value)
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines([f"ERROR: {option}: {message}*"])
