"""A Webots project for one model on one road (``enps webots``)::

    OUT/worlds/road.wbt                          the road and an E-puck running enps_controller
    OUT/worlds/road.json                         the same road, as pytest-enps reads it
    OUT/controllers/enps_controller/
        enps_controller.py                       the controller (pytest-enps's engine)
        MODEL.pep, binding.toml                  the model and the binding it runs with

The binding file is the binding ``enps drive`` would use for the same options (``--binding``,
``MODEL.toml`` beside the model, ``--weights``), written out in full: the project does not
depend on files outside it.
"""

from __future__ import annotations

import json
import re
from importlib import resources
from pathlib import Path

from pytest_enps.errors import EnpsInputError
from pytest_enps.files import atomic_write, read_input_bytes
from pytest_enps.report.files import check_folder
from pytest_enps.roads.formats import road_text
from pytest_enps.roads.formats.webots import DEFAULT_CONTROLLER, vrml_comment, webots_world
from pytest_enps.roads.road import Road
from pytest_enps.scenarios import Scenario, scenario_text
from pytest_enps.sim.bindings import Binding

__all__ = ["CONTROLLER_FILE", "binding_toml", "controller_source", "write_project"]

CONTROLLER_FILE = f"{DEFAULT_CONTROLLER}.py"
_SETTING = re.compile(r"^(MODEL_FILE|BINDING_FILE|SEED) = .*$", flags=re.MULTILINE)


def _toml(value: str) -> str:
    # JSON's escapes (\", \\, \n, \uXXXX) are all TOML basic-string escapes
    return json.dumps(value)


def binding_toml(binding: Binding) -> str:
    """``binding`` as the TOML that :func:`~pytest_enps.sim.bindings.read_binding` reads back
    to an equal binding (every field written, none left to the defaults)."""
    lines = [
        f"# {vrml_comment(binding.source)}, written out by pytest-enps",
        f"conversion = {_toml(binding.conversion)}",
        "",
        "[sensors]  # P-system variable = E-puck sensor",
        *(f"{_toml(variable)} = {_toml(sensor)}" for variable, sensor in binding.sensors),
        "",
        "[motors]",
        f"left = {_toml(binding.left)}",
        f"right = {_toml(binding.right)}",
        "",
        "[constants]",
        *(f"{_toml(name)} = {float(value)!r}" for name, value in binding.constants.items()),
        "",
        "[enzymes]",
        f"value = {float(binding.enzyme_value)!r}",
        f"exclude = [{', '.join(_toml(e) for e in sorted(binding.excluded_enzymes))}]",
    ]
    return "\n".join(lines) + "\n"


def controller_source(model_file: str, seed: int) -> str:
    """The controller script with its settings filled in (Python literals: ``repr``)."""
    template = resources.files("pytest_enps.webots").joinpath(CONTROLLER_FILE).read_text("utf-8")
    values = {"MODEL_FILE": model_file, "BINDING_FILE": "binding.toml", "SEED": seed}
    text, count = _SETTING.subn(lambda m: f"{m.group(1)} = {values[m.group(1)]!r}", template)
    assert count == len(values), "the controller template lost a setting line"
    return text


def write_project(
    out: Path, model: Path, road: Road | Scenario, binding: Binding, seed: int = 0
) -> Path:
    """Write the project into ``out`` (created; files already there of the same names are
    replaced, others left alone); returns the world file's path.  A scenario's obstacles
    become solids of the world; its perturbations other than the road width have no Webots
    form and are refused."""
    if seed < 0:
        raise EnpsInputError(f"seed must be >= 0, got {seed}")
    scenario = Scenario.of(road)
    unsupported = sorted(set(scenario.perturbations.changed()) - {"road_width"})
    if unsupported:
        raise EnpsInputError(
            f"the scenario's perturbation {unsupported[0]} has no Webots form (only obstacles "
            "and road_width do): drop it for a Webots project"
        )
    check_folder(out)
    world = webots_world(scenario.driven_road, random_seed=seed, obstacles=scenario.solids())
    controllers = out / "controllers" / DEFAULT_CONTROLLER
    source = read_input_bytes(model)
    atomic_write(controllers / model.name, source)
    atomic_write(controllers / "binding.toml", binding_toml(binding))
    atomic_write(controllers / CONTROLLER_FILE, controller_source(model.name, seed))
    atomic_write(out / "worlds" / "road.json", scenario_text(scenario, "json")
                 if not scenario.is_plain else road_text(scenario.road, "json"))  # fmt: skip
    return atomic_write(out / "worlds" / "road.wbt", world)
