"""HTML reports: self-contained pages with matplotlib SVG plots, and their artifacts.

* :func:`write_test_report`: a pytest session (the plugin's ``--enps-report DIR``).
* :func:`write_search_report`: ``enps search`` output folders (``enps report RUN_DIR``).
* :func:`write_experiment_report`: the paper's experiment (``enps experiment``).
"""

from pytest_enps.report.case import Case, Shrink, case_slug, write_case
from pytest_enps.report.colours import PAPER_COLOURS, ROAD_GREY, model_colours
from pytest_enps.report.experiment import write_experiment_report
from pytest_enps.report.search import write_search_report
from pytest_enps.report.searchdata import SearchRun, load_search_run
from pytest_enps.report.suite import TestResult, write_test_report

__all__ = [
    "PAPER_COLOURS",
    "ROAD_GREY",
    "Case",
    "SearchRun",
    "Shrink",
    "TestResult",
    "case_slug",
    "load_search_run",
    "model_colours",
    "write_case",
    "write_experiment_report",
    "write_search_report",
    "write_test_report",
]
