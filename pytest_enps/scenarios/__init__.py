"""Scenarios: a road plus obstacles plus perturbations (the issue's harder tests).

Layered above roads and the robot and below the simulator: :mod:`pytest_enps.sim` builds a
world from a :class:`Scenario` (``drive``, ``drive_many`` and ``enps drive`` take one
wherever they take a road).  Obstacles are placed in the road's own terms (:mod:`.obstacles`),
perturbations are each off by default (:mod:`.perturbations`), a scenario is valid only when
the robot can get past its obstacles (:func:`validate_scenario`).
"""

from pytest_enps.scenarios.io import (
    SCENARIO_TAG,
    read_scenario,
    scenario_document,
    scenario_text,
    write_scenario,
)
from pytest_enps.scenarios.obstacles import OBSTACLE_RANGES, Box, Cylinder, Placed
from pytest_enps.scenarios.perturbations import (
    NO_PERTURBATIONS,
    PERTURBATION_RANGES,
    Perturbations,
)
from pytest_enps.scenarios.scenario import DEFAULT_MARGIN, Scenario, validate_scenario
from pytest_enps.scenarios.solids import Obstacle

__all__ = [
    "DEFAULT_MARGIN",
    "NO_PERTURBATIONS",
    "OBSTACLE_RANGES",
    "PERTURBATION_RANGES",
    "SCENARIO_TAG",
    "Box",
    "Cylinder",
    "Obstacle",
    "Perturbations",
    "Placed",
    "Scenario",
    "read_scenario",
    "scenario_document",
    "scenario_text",
    "validate_scenario",
    "write_scenario",
]
