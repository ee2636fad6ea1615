"""``enps webots``: a Webots project that drives the E-puck with a ``.pep`` model on a road."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from pytest_enps.cli._options import add_binding, input_file, number, number_help, output_folder
from pytest_enps.errors import EnpsInputError
from pytest_enps.values import SEED

__all__ = ["register"]


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "webots",
        help="write a Webots project: the road's world and a controller running the model",
        description="Write a Webots project: worlds/road.wbt (the road and an E-puck) and "
        "controllers/enps_controller/ (a Python controller that runs MODEL.pep with "
        "pytest-enps's engine and the binding enps drive would use, logging the GPS to "
        "gps.txt). Open worlds/road.wbt in Webots R2023b or later, with pytest-enps installed "
        "in the Python Webots runs.",
    )
    parser.add_argument("model", metavar="MODEL.pep", type=input_file, help="the controller")
    parser.add_argument("--road", required=True, type=input_file, metavar="ROAD",
                        help="road file (SBST JSON, project JSON, points)")  # fmt: skip
    parser.add_argument(
        "--out", required=True, type=output_folder, metavar="DIR",
        help="project folder (created; files of the same names are replaced)",
    )  # fmt: skip
    parser.add_argument("--weights", metavar="W.txt", type=input_file,
                        help="Weights.txt-format constants (default: the binding's)")  # fmt: skip
    add_binding(parser)
    parser.add_argument(
        "--seed", type=number(SEED), default=0, metavar="N",
        help=number_help("engine seed and the world's randomSeed", SEED),
    )  # fmt: skip
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from pytest_enps.psystem import load
    from pytest_enps.scenarios import read_scenario, validate_scenario
    from pytest_enps.sim.bindings import binding_for
    from pytest_enps.webots.project import write_project

    model_path = Path(args.model)
    model = load(model_path)  # a broken model is refused here, not in Webots
    binding = binding_for(model_path, args.binding, args.weights)
    binding.check(model.variable_names, model.enzyme_names, str(model_path))
    road = read_scenario(args.road)  # a road file, or a scenario's (its obstacles as solids)
    validity = validate_scenario(road)
    if not validity.valid:  # Webots would build it, but no run on it could be judged
        raise EnpsInputError(f"{args.road}: not a valid road ({validity})")
    world = write_project(args.out, model_path, road, binding, seed=args.seed)
    print(f"wrote {world} (open it in Webots)")
    return 0
