"""``enps drive``: one episode of a ``.pep`` controller on a road, judged, in one line."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsFileNotFoundError
from pytest_enps.files import atomic_write

__all__ = ["register"]


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "drive", help="drive the E-puck with a P-system controller along a road"
    )
    parser.add_argument("model", metavar="MODEL.pep")
    parser.add_argument("--road", required=True, help="road file (SBST JSON, points, .wbt, ...)")
    parser.add_argument("--weights", metavar="W.txt", help="Weights.txt-format constants")
    parser.add_argument(
        "--binding", metavar="B.toml", help="TOML binding (default: MODEL.toml if present)"
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--oob-tolerance", type=float, default=0.0, metavar="T")
    parser.add_argument("--no-noise", action="store_true", help="switch IR noise off")
    parser.add_argument("--json", metavar="OUT.json")
    parser.add_argument("--plot", metavar="OUT.svg")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from pytest_enps.psystem import load
    from pytest_enps.roads import read_road
    from pytest_enps.sim import Limits, drive
    from pytest_enps.sim.bindings import binding_for
    from pytest_enps.sim.episode import make_world
    from pytest_enps.sim.plot import write_svg

    model_path = Path(args.model)
    if not model_path.is_file():
        raise EnpsFileNotFoundError(str(model_path))
    model = load(model_path)
    binding = binding_for(model_path, args.binding, args.weights)
    road = read_road(args.road)
    limits = Limits(oob_tolerance=args.oob_tolerance, noise=not args.no_noise)
    world = make_world(road)
    result = drive(world if not isinstance(world, str) else road, model, binding=binding,
                   seed=args.seed, limits=limits)  # fmt: skip
    print(result)
    if args.json:
        atomic_write(args.json, result.to_json())
    if args.plot:
        write_svg(args.plot, road, result, label=model_path.stem)
    return 0 if result.passed else 1
