"""``enps road``: check, convert, plot and generate roads."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from pytest_enps.cli._options import (
    all_or_nothing,
    input_file,
    number,
    number_help,
    output_file,
    output_folder,
)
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
from pytest_enps.values import SEED, Whole

__all__ = ["register"]

#: Roads one ``enps road generate`` writes: each takes milliseconds; a million is a typo.
ROADS = Whole(1, 100_000)


def _add_input(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "road", type=input_file, help="road file (SBST JSON, point text, project JSON)"
    )
    _add_preset(parser)
    parser.add_argument(
        "--units",
        choices=UNITS,
        default="metres",
        help="coordinates in the preset's metres or raw AmbieGen units (default: %(default)s)",
    )


def _add_preset(parser: argparse.ArgumentParser, default: str | None = None) -> None:
    parser.add_argument(
        "--preset",
        choices=sorted(PRESETS),
        default=default,
        help=f"world of the road (default: {default or 'the file’s own, else epuck'})",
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
    else:
        print(validity)
        for name, value in features.items():
            print(f"  {name:<18} {value:.6g}")
    return 0 if validity.valid else 1  # a gate for CI: 1 INVALID (2 is bad input)


def _convert(args: argparse.Namespace) -> int:
    road = _read(args)
    options = {"controller": args.controller} if args.to == "wbt" else {}
    write_road(road, args.output, args.to, **options)
    print(f"wrote {args.output} ({args.to}, {validate(road)})")
    return 0


def _plot(args: argparse.Namespace) -> int:
    road = _read(args)
    from pytest_enps.roads.plot import road_svg  # xml and its urllib: not for every start

    atomic_write(args.output, road_svg(road))
    print(f"wrote {args.output}")
    return 0


def _generate(args: argparse.Namespace) -> int:
    preset = preset_named(args.preset)
    suffix = {"json": "json", "sbst": "json", "points": "txt", "wbt": "wbt"}[args.format]
    paths = [args.out / f"road_{index:04d}.{suffix}" for index in range(1, args.n + 1)]
    with all_or_nothing(paths, args.out):  # a full disk half-way leaves no half set of roads
        args.out.mkdir(parents=True, exist_ok=True)
        roads = random_roads(args.genome, args.n, args.seed, preset)
        for index, (path, road) in enumerate(zip(paths, roads, strict=True), start=1):
            options: dict[str, Any] = {"test_id": index} if args.format == "sbst" else {}
            write_road(road, path, args.format, **options)
    print(
        f"wrote {args.n} valid {args.genome} roads ({preset.name}) to {args.out}", file=sys.stderr
    )
    return 0


def register(subparsers: Any) -> None:
    """Add ``enps road`` and its subcommands."""
    road = subparsers.add_parser("road", help="check, convert, plot and generate roads")
    commands = road.add_subparsers(
        dest="road_command", required=True, metavar="{check,convert,plot,generate}"
    )

    check = commands.add_parser("check", help="print VALID or INVALID: <reason> and the features")
    _add_input(check)
    check.add_argument("--json", action="store_true", help="print a JSON report instead")
    check.set_defaults(handler=_check)

    convert = commands.add_parser("convert", help="write a road in another format")
    _add_input(convert)
    convert.add_argument("--to", choices=FORMATS, required=True, help="output format")
    convert.add_argument("-o", "--output", type=output_file, required=True, help="output file")
    convert.add_argument(
        "--controller", default="enps_controller", help="E-puck controller name (wbt)"
    )
    convert.set_defaults(handler=_convert)

    plot = commands.add_parser("plot", help="draw a road as SVG")
    _add_input(plot)
    plot.add_argument("-o", "--output", type=output_file, required=True, help="output .svg file")
    plot.set_defaults(handler=_plot)

    generate = commands.add_parser("generate", help="write N valid random roads")
    generate.add_argument("--genome", choices=GENOME_KINDS, default="ambiegen", help="road genome")
    generate.add_argument(
        "--seed",
        type=number(SEED),
        default=0,
        metavar="N",
        help=number_help("random seed (reproducible)", SEED),
    )
    generate.add_argument(
        "-n",
        type=number(ROADS),
        default=10,
        metavar="N",
        help=number_help("number of roads", ROADS),
    )
    generate.add_argument(
        "--out", type=output_folder, required=True, metavar="DIR", help="output folder (created)"
    )
    generate.add_argument("--format", choices=FORMATS, default="json", help="file format")
    _add_preset(generate, default="epuck")
    generate.set_defaults(handler=_generate)
