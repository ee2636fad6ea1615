"""Closed-loop episodes: the E-puck world, bindings, Algorithm 1, the oracle and its runs."""

from pytest_enps.sim.batch import drive, drive_many
from pytest_enps.sim.bindings import Binding, read_binding, read_weights
from pytest_enps.sim.episode import Limits
from pytest_enps.sim.run import Run
from pytest_enps.sim.world import Obstacle, World

__all__ = [
    "Binding",
    "Limits",
    "Obstacle",
    "Run",
    "World",
    "drive",
    "drive_many",
    "read_binding",
    "read_weights",
]
