"""Tuning a model's constants from its test results (the paper's first future work): CMA-ES
for one objective, NSGA-II for several, measured on a training suite of corpus failures,
search counterexamples and random roads, with adversarial rounds and a held-out suite.

``tune(model, out, ...)`` runs it; ``enps tune`` is its command line.
"""

from pytest_enps.tune.config import DEFAULT_BUDGET, TuneConfig
from pytest_enps.tune.objectives import OBJECTIVES, Figures
from pytest_enps.tune.params import Parameter, parse_parameter
from pytest_enps.tune.run import TuneResult, tune
from pytest_enps.tune.suite import SuiteRoad, campaign_suite, random_suite

__all__ = [
    "DEFAULT_BUDGET",
    "OBJECTIVES",
    "Figures",
    "Parameter",
    "SuiteRoad",
    "TuneConfig",
    "TuneResult",
    "campaign_suite",
    "parse_parameter",
    "random_suite",
    "tune",
]
