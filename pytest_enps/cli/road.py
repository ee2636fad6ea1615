"""``enps road``: check, convert, plot and generate roads."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from pytest_enps.files import atomic_write
from pytest_enps.roads import (
    FORMATS,
    PRESETS,
    Road,
    preset_named,
    read_road,
    road_features,
    validate,
    write_road,
)
from pytest_enps.roads.formats import UNITS
from pytest_enps.roads.generate import GENOME_KINDS, random_roads
from pytest_enps.roads.plot import road_svg

__all__ = ["register"]


def _add_input(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("road", type=Path, help="road file (SBST JSON, point text, project JSON)")
    _add_preset(parser)
    parser.add_argument(
        "--units",
        choices=UNITS,
        default="metres",
        help="coordinates in the preset's metres (default) or raw AmbieGen units",
    )


def _add_preset(parser: argparse.ArgumentParser, default: str | None = None) -> None:
    parser.add_argument(
        "--preset",
        choices=sorted(PRESETS),
        default=default,
        help="world of the road (default: the file's own, else epuck)",
    )


def _read(args: argparse.Namespace) -> Road:
    preset = preset_named(args.preset) if args.preset else None
    return read_road(args.road, preset, args.units)


def _check(args: argparse.Namespace) -> int:
    road = _read(args)
    validity, features = validate(road), road_features(road)
    if args.json:
        report: dict[str, Any] = {
            "file": str(args.road),
            "preset": road.preset.name,
            "valid": validity.valid,
            "reason": validity.reason,
            "features": features,
        }
        print(json.dumps(report, indent=2))
        return 0
    print(validity)
    for name, value in features.items():
        print(f"  {name:<18} {value:.6g}")
    return 0


def _convert(args: argparse.Namespace) -> int:
    road = _read(args)
    options = {"controller": args.controller} if args.to == "wbt" else {}
    write_road(road, args.output, args.to, **options)
    print(f"wrote {args.output} ({args.to}, {validate(road)})")
    return 0


def _plot(args: argparse.Namespace) -> int:
    road = _read(args)
    atomic_write(args.output, road_svg(road))
    print(f"wrote {args.output}")
    return 0


def _generate(args: argparse.Namespace) -> int:
    preset = preset_named(args.preset)
    args.out.mkdir(parents=True, exist_ok=True)
    suffix = {"json": "json", "sbst": "json", "points": "txt", "wbt": "wbt"}[args.format]
    for index, road in enumerate(random_roads(args.genome, args.n, args.seed, preset), start=1):
        path = args.out / f"road_{index:04d}.{suffix}"
        options: dict[str, Any] = {"test_id": index} if args.format == "sbst" else {}
        write_road(road, path, args.format, **options)
    print(
        f"wrote {args.n} valid {args.genome} roads ({preset.name}) to {args.out}", file=sys.stderr
    )
    return 0


def register(subparsers: Any) -> None:
    """Add ``enps road`` and its subcommands."""
    road = subparsers.add_parser("road", help="check, convert, plot and generate roads")
    commands = road.add_subparsers(dest="road_command", required=True)

    check = commands.add_parser("check", help="print VALID or INVALID: <reason> and the features")
    _add_input(check)
    check.add_argument("--json", action="store_true", help="print a JSON report instead")
    check.set_defaults(handler=_check)

    convert = commands.add_parser("convert", help="write a road in another format")
    _add_input(convert)
    convert.add_argument("--to", choices=FORMATS, required=True, help="output format")
    convert.add_argument("-o", "--output", type=Path, required=True, help="output file")
    convert.add_argument(
        "--controller", default="enps_controller", help="E-puck controller name (wbt)"
    )
    convert.set_defaults(handler=_convert)

    plot = commands.add_parser("plot", help="draw a road as SVG")
    _add_input(plot)
    plot.add_argument("-o", "--output", type=Path, required=True, help="output .svg file")
    plot.set_defaults(handler=_plot)

    generate = commands.add_parser("generate", help="write N valid random roads")
    generate.add_argument("--genome", choices=GENOME_KINDS, default="ambiegen")
    generate.add_argument("--seed", type=int, default=0, help="random seed (reproducible)")
    generate.add_argument("-n", type=int, default=10, help="number of roads")
    generate.add_argument("--out", type=Path, required=True, help="output directory")
    generate.add_argument("--format", choices=FORMATS, default="json", help="file format")
    _add_preset(generate, default="epuck")
    generate.set_defaults(handler=_generate)
