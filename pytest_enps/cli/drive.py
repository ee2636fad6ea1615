"""``enps drive``: one episode of a ``.pep`` controller on a road or scenario, judged, in one
line."""

from __future__ import annotations

import argparse
from typing import Any

from pytest_enps.cli._options import (
    add_model_options,
    all_or_nothing,
    input_file,
    number,
    number_help,
    output_file,
)
from pytest_enps.files import atomic_write
from pytest_enps.values import SEED

__all__ = ["register"]


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "drive", help="drive the E-puck with a P-system controller along a road"
    )
    add_model_options(parser)
    parser.add_argument(
        "--road",
        required=True,
        type=input_file,
        metavar="ROAD",
        help="road or scenario file (SBST JSON, points, .wbt, scenario JSON, ...)",
    )
    parser.add_argument(
        "--weights",
        metavar="W.txt",
        type=input_file,
        help="Weights.txt-format constants (default: the binding's)",
    )
    parser.add_argument(
        "--seed",
        type=number(SEED),
        default=0,
        metavar="N",
        help=number_help("simulator seed (IR noise)", SEED),
    )
    parser.add_argument("--no-noise", action="store_true", help="switch IR noise off")
    parser.add_argument(
        "--json",
        metavar="OUT.json",
        type=output_file,
        help="also write the run as JSON here (default: none)",
    )
    parser.add_argument(
        "--plot",
        metavar="OUT.svg",
        type=output_file,
        help="also draw the road and the trajectory here (default: none)",
    )
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from pytest_enps.psystem import load
    from pytest_enps.report.runplot import write_svg
    from pytest_enps.scenarios import read_scenario
    from pytest_enps.sim import Limits, drive
    from pytest_enps.sim.bindings import binding_for
    from pytest_enps.sim.episode import make_world

    model_path = args.model
    model = load(model_path)
    binding = binding_for(model_path, args.binding, args.weights)
    road = read_scenario(args.road)
    limits = Limits(oob_tolerance=args.oob_tolerance, noise=not args.no_noise)
    world = make_world(road)
    result = drive(
        world if not isinstance(world, str) else road,
        model,
        binding=binding,
        seed=args.seed,
        limits=limits,
    )
    # the files first, the verdict after: a full disk is then the command's only line
    with all_or_nothing(path for path in (args.json, args.plot) if path):
        if args.json:
            atomic_write(args.json, result.to_json())
        if args.plot:
            write_svg(args.plot, road, result, label=model_path.stem)
    print(result)
    return 0 if result.passed else 1
