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
        "--enps-builtin",
        "no",
        "-v",
        "--enps-model",
        "m2.pep",
        "--enps-model",
        "m1.pep",
        "--enps-model",
        "other/m2.pep",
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
    result = project.runpytest("--enps-builtin", "no", "-s")
    result.assert_outcomes(passed=1)
    result.stdout.fnmatch_lines(["SEED 5 BUDGET 200 quick", "TOL 0.95"])
    result = project.runpytest(
        "--enps-builtin", "no", "-s", "--enps-seed", "9", "--enps-search-budget", "50"
    )
    result.stdout.fnmatch_lines(["SEED 9 BUDGET 50 50"])


def test_report_header_names_models_with_hash_and_seed(project: pytest.Pytester) -> None:
    result = project.runpytest("--enps-builtin", "no", "--enps-model", "m2.pep")
    result.stdout.re_match_lines(
        [
            r"enps: models m2 \([0-9a-f]{12}\)",
            r"enps: seed 0, search budget quick \(200 evaluations\), OOB tolerance 0.0",
        ]
    )


def test_without_a_model_the_model_tests_skip(project: pytest.Pytester) -> None:
    result = project.runpytest("--enps-builtin", "no", "-rs")
    result.assert_outcomes(skipped=1)
    result.stdout.fnmatch_lines(["*no model given (--enps-model or ini enps_models)*"])


def test_missing_model_is_a_usage_error(project: pytest.Pytester) -> None:
    result = project.runpytest("--enps-builtin", "no", "--enps-model", "nothere.pep")
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines(["ERROR: pytest-enps: *nothere.pep: no such file"])
    assert "Traceback" not in result.stderr.str() + result.stdout.str()


def test_malformed_model_is_a_usage_error_with_position(project: pytest.Pytester) -> None:
    project.makefile(".pep", bad=MODEL.replace("lw + 1", "lw + + 1"))
    result = project.runpytest("--enps-builtin", "no", "--enps-model", "bad.pep")
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines(["ERROR: pytest-enps: *bad.pep:4:38: `+` needs an operand*"])


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [
        ("--enps-seed", "x", "expected a whole number from 0 to 4294967295, got 'x'"),
        ("--enps-oob-tolerance", "2", "expected a decimal number in [[]0, 1), got '2'"),
        (
            "--enps-search-budget",
            "huge",
            "expected a whole number from 1 to 10000000 (evaluations) or one of*",
        ),
    ],
)
def test_bad_option_values_are_usage_errors(
    project: pytest.Pytester, option: str, value: str, message: str
) -> None:
    result = project.runpytest("--enps-builtin", "no", option, value)
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines([f"ERROR: {option}: {message}*"])


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--enps-seed", "-1"], "ERROR: --enps-seed: expected a whole number from 0 to*, got '-1'"),
        (
            ["--enps-workers", "0"],
            "ERROR: --enps-workers: expected a whole number from 1 to 1024, got '0'",
        ),
        (
            ["--enps-workers", "-3"],
            "ERROR: --enps-workers: expected a whole number from 1 to*, got '-3'",
        ),
        (
            ["--enps-oob-tolerance", "nan"],
            "ERROR: --enps-oob-tolerance: expected a decimal number in*",
        ),
        (["--enps-oob-tolerance", "1"], "ERROR: --enps-oob-tolerance: expected a decimal*"),
        (["--enps-weights", "none.txt"], "ERROR: --enps-weights: */none.txt: no such file"),
        (["--enps-binding", "none.toml"], "ERROR: --enps-binding: */none.toml: no such file"),
        (["--enps-corpus", "afile"], "ERROR: --enps-corpus: */afile: not a folder"),
        (["--enps-weights", "bad.txt"], "ERROR: pytest-enps: *bad.txt:2: cruiseSpeed = 'fast'*"),
        (["--enps-binding", "bad.toml"], "ERROR: pytest-enps: *bad.toml:1:8: invalid TOML*"),
    ],
)
def test_bad_files_and_numbers_are_one_line_usage_errors(
    project: pytest.Pytester, args: list[str], message: str
) -> None:
    (project.path / "afile").write_text("")
    (project.path / "bad.txt").write_text("weightLeft1 = 1\ncruiseSpeed = fast\n")
    (project.path / "bad.toml").write_text("[motors\nleft = 'lw'\n")
    result = project.runpytest("--enps-builtin", "no", "--enps-model", "m2.pep", *args)
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines([message])
    assert len([line for line in result.stderr.lines if line]) == 1  # one line, no traceback
    assert "Traceback" not in result.stdout.str()


def test_a_malformed_binding_beside_the_model_is_a_usage_error(project: pytest.Pytester) -> None:
    (project.path / "m2.toml").write_text("speed = 3\n")
    result = project.runpytest("--enps-builtin", "no", "--enps-model", "m2.pep")
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines(["ERROR: pytest-enps: *m2.toml: unknown key 'speed'*"])


SETTINGS_PROBE = """
def test_settings(enps_settings):
    s = enps_settings
    print("WEIGHTS", s.weights, "BINDING", s.binding)
    print("WORKERS", s.workers, "SCHEDULER", s.scheduler)
    print("CORPUS", s.corpus, "REPORT", s.report, s.report_given)
"""


def test_every_path_option_and_ini_key_is_read_and_resolved(
    project: pytest.Pytester, monkeypatch: pytest.MonkeyPatch
) -> None:
    project.makepyfile(test_probe=SETTINGS_PROBE)
    (project.path / "conf").mkdir()
    (project.path / "conf" / "w.txt").write_text("cruiseSpeed = 1.0\n")
    (project.path / "conf" / "b.toml").write_text("conversion = 'distance'\n")
    (project.path / "pytest.ini").write_text(
        "[pytest]\nenps_models = m2.pep\nenps_weights = conf/w.txt\nenps_binding = conf/b.toml\n"
        "enps_workers = 3\nenps_scheduler = tcp://127.0.0.1:8786\nenps_corpus = mycorpus\n"
        "enps_report = out\n"
    )
    root = project.path
    monkeypatch.chdir(project.mkdir("sub"))
    # Run from a sub-folder: ini values stay relative to the ini file's folder...
    # (the folder named holds the models: their suites are not what this test is about)
    result = project.runpytest("--enps-collect-pep", "no", "-s", str(root))
    result.stdout.fnmatch_lines(
        [
            f"*WEIGHTS {root}/conf/w.txt BINDING {root}/conf/b.toml",
            "WORKERS 3 SCHEDULER tcp://127.0.0.1:8786",
            f"CORPUS {root}/mycorpus REPORT {root}/out True",
        ]
    )
    # ... and options are relative to the invocation folder, and win.
    (root / "sub" / "w2.txt").write_text("cruiseSpeed = 1.0\n")
    options = project.runpytest("--enps-collect-pep", "no",
        "-s", str(root), "--enps-workers", "1", "--enps-corpus", "c", "--enps-report", "r",
        "--enps-weights", "w2.txt", "--enps-scheduler", "tcp://10.0.0.1:1",
    )  # fmt: skip
    options.stdout.fnmatch_lines(
        [f"*WEIGHTS {root}/sub/w2.txt BINDING {root}/conf/b.toml",
         "WORKERS 1 SCHEDULER tcp://10.0.0.1:1", f"CORPUS {root}/sub/c REPORT {root}/sub/r True"]
    )  # fmt: skip


def test_default_folders_are_beside_the_ini_file_or_in_the_invocation_folder(
    project: pytest.Pytester,
) -> None:
    project.makepyfile(test_probe=SETTINGS_PROBE)
    # A model given by absolute path elsewhere makes pytest's rootdir "/" (the common
    # ancestor of the arguments); the corpus and report must still land here.
    outside = project.mkdir("elsewhere") / "m2.pep"
    outside.write_text(MODEL)
    result = project.runpytest(
        "--enps-builtin", "no", "-s", "test_probe.py", "--enps-model", str(outside)
    )
    result.stdout.fnmatch_lines([f"CORPUS {project.path}/enps-corpus REPORT "
                                 f"{project.path}/reports False"])  # fmt: skip


def test_markers_list_no_unimplemented_enps_marker(project: pytest.Pytester) -> None:
    result = project.runpytest("--markers")
    assert "enps_search" not in result.stdout.str()


def test_help_does_not_import_the_heavy_dependencies(project: pytest.Pytester) -> None:
    project.makepyfile(
        probe="""
import subprocess, sys
code = ("import sys, pytest; pytest.main(['--help']); "
        "print('HEAVY', sorted(m for m in ('numpy', 'shapely', 'numba', 'scipy', 'deap') "
        "if m in sys.modules))")
print(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout)
"""
    )
    result = project.runpython(project.path / "probe.py")
    result.stdout.fnmatch_lines(["*--enps-model*", "HEAVY []"])


def test_report_header_of_a_model_file_suite(project: pytest.Pytester) -> None:
    result = project.runpytest("m2.pep", "--collect-only", "--enps-search-budget", "thorough")
    result.stdout.re_match_lines(
        [
            r"enps: lane-keeping suites of m2 \([0-9a-f]{12}\)",
            r"enps: seed 0, search budget thorough \(1000 evaluations\), OOB tolerance 0.0",
        ]
    )


def test_same_named_model_files_get_distinct_ids(project: pytest.Pytester) -> None:
    for folder in ("a", "b"):
        project.mkdir(folder)
        (project.path / folder / "m1.pep").write_text(MODEL)
    result = project.runpytest("a/m1.pep", "b/m1.pep", "--collect-only")
    result.stdout.re_match_lines([r"enps: lane-keeping suites of a/m1 \(\w+\), b/m1 \(\w+\)"])


def test_search_roads_knows_the_search_algorithms() -> None:
    # a twin of pytest_enps.search.ALGORITHMS, so that applying the decorator imports no DEAP
    from pytest_enps._plugin import searching
    from pytest_enps.search import ALGORITHMS

    assert searching._ALGORITHMS == ALGORITHMS
