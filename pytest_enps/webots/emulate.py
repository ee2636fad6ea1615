"""Run a project's controller, unchanged, on pytest-enps's 2D world (no Webots needed).

The controller script is executed as Webots would start it (as ``__main__``, in its own
folder), with :mod:`pytest_enps.webots.controller_api` importable as ``controller``.  The
world is the project's road (``worlds/road.json``, the road of ``worlds/road.wbt``, with a
scenario's obstacles) with the
world file's random seed; the simulation stops after ``steps`` basic time steps (by default
the time ``enps drive`` allows on that road, plus the first step, which only samples).
"""

from __future__ import annotations

import os
import re
import runpy
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from pytest_enps.errors import EnpsInputError
from pytest_enps.files import read_input_text
from pytest_enps.roads.formats.webots import DEFAULT_CONTROLLER
from pytest_enps.scenarios import read_scenario
from pytest_enps.sim import Limits
from pytest_enps.sim.world import World
from pytest_enps.webots import controller_api
from pytest_enps.webots.project import CONTROLLER_FILE

__all__ = ["run_controller", "world_seed"]

_SEED = re.compile(r"^\s*randomSeed\s+(\d+)\s*$", flags=re.MULTILINE)


def world_seed(world_file: Path) -> int:
    """``WorldInfo.randomSeed`` of a ``.wbt`` file (Webots' default 0 when absent)."""
    found = _SEED.search(read_input_text(world_file))
    return int(found.group(1)) if found else 0


@contextmanager
def _as_webots_would(folder: Path) -> Iterator[None]:
    """``controller`` importable and the controller's folder as working folder, then both
    restored."""
    saved_module = sys.modules.get("controller")
    saved_cwd = Path.cwd()
    sys.modules["controller"] = controller_api
    os.chdir(folder)
    try:
        yield
    finally:
        os.chdir(saved_cwd)
        if saved_module is None:
            sys.modules.pop("controller", None)
        else:
            sys.modules["controller"] = saved_module


def run_controller(
    project: Path, *, steps: int | None = None, noise: bool = True
) -> tuple[controller_api.Simulation, int]:
    """Run ``project``'s controller; the simulation (poses, one per basic time step) and the
    controller's exit status."""
    project = project.resolve()  # the controller runs in its own folder
    worlds = project / "worlds"
    script = project / "controllers" / DEFAULT_CONTROLLER / CONTROLLER_FILE
    for needed in (worlds / "road.json", worlds / "road.wbt", script):
        if not needed.is_file():
            raise EnpsInputError(f"{needed}: missing (not a project written by enps webots?)")
    world = World.from_scenario(read_scenario(worlds / "road.json"))  # obstacles and all
    if steps is None:
        steps = round(Limits().time_limit(world.spine.length) / world.robot.time_step) + 1
    simulation = controller_api.Simulation(world, world_seed(worlds / "road.wbt"), steps, noise)
    controller_api.install(simulation)
    with _as_webots_would(script.parent):
        try:
            runpy.run_path(str(script), run_name="__main__")
            status = 0
        except SystemExit as done:
            status = done.code if isinstance(done.code, int) else 1
    return simulation, status
