"""HTML reports: self-contained pages with matplotlib SVG plots, and their artifacts.

* :func:`write_test_report`: a pytest session (the plugin's ``--enps-report DIR``).
* :func:`write_search_report`: ``enps search`` output folders (``enps report RUN_DIR``).
* :func:`write_experiment_report`: the paper's experiment (``enps experiment``).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from pytest_enps.report.case import Case, Shrink, case_slug, write_case
    from pytest_enps.report.colours import PAPER_COLOURS, ROAD_GREY, model_colours
    from pytest_enps.report.experiment import write_experiment_report
    from pytest_enps.report.search import write_search_report
    from pytest_enps.report.searchdata import SearchRun, load_search_run
    from pytest_enps.report.suite import TestResult, write_test_report

# Loaded on first use (PEP 562): the plugin checks its report folder through
# ``pytest_enps.report.files`` in every pytest run, ``--help`` included, and must not pull in
# numpy, shapely and matplotlib there.
_HOMES = {
    "Case": "case",
    "Shrink": "case",
    "case_slug": "case",
    "write_case": "case",
    "PAPER_COLOURS": "colours",
    "ROAD_GREY": "colours",
    "model_colours": "colours",
    "write_experiment_report": "experiment",
    "write_search_report": "search",
    "SearchRun": "searchdata",
    "load_search_run": "searchdata",
    "TestResult": "suite",
    "write_test_report": "suite",
}


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{home}"), name)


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
