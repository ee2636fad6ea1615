"""``enps envelope``: where a controller breaks, mapped over two parameters of the test.

``enps envelope MODEL... --x P --y P --out DIR`` maps PASS/FAIL over a grid, bisects the
boundary and writes a heat map per model, ``envelope.json`` and ``index.html``;
``--cell P=V ...`` replays one cell (the command each cell's JSON and the page give);
``--list`` lists the parameters.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from pytest_enps.cli._options import (
    HelpFormatter,
    add_binding,
    add_oob_tolerance,
    all_or_nothing,
    input_file,
    number,
    number_help,
    output_folder,
)
from pytest_enps.errors import EnpsInputError
from pytest_enps.files import check_output_path
from pytest_enps.values import SEED, Whole

__all__ = ["GRID", "ROUNDS", "register"]

#: Grid values per axis: 2 at least (a map), 64 at most (4,096 cells: minutes of CPU).
GRID = Whole(2, 64)
#: Bisection rounds per boundary crossing: 12 bracket it to 1/4096 of a cell.
ROUNDS = Whole(0, 12)

EXAMPLES = """\
examples:
  enps envelope --list
  enps envelope models/m2.pep models/m1.pep --x radius --y angle --grid 12 --out reports/env
  enps envelope models/m2.pep --x width --y cruise --range-x 0.084:0.25 --out reports/env-w
  enps envelope models/m2.pep --cell radius=0.1 angle=135.0 --seed 0     # replay one cell"""


def _parameter(text: str) -> str:
    from pytest_enps.envelope.parameters import parameter_named

    try:
        return parameter_named(text, "parameter").name
    except EnpsInputError as error:
        raise argparse.ArgumentTypeError(str(error).removeprefix("parameter: ")) from None


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "envelope", help="map PASS/FAIL over two test parameters (where a controller breaks)",
        description=__doc__, epilog=EXAMPLES, formatter_class=_Formatter,
    )  # fmt: skip
    parser.add_argument(
        "models", nargs="*", metavar="MODEL.pep", type=input_file,
        help="the controllers (one map each, side by side on the page)",
    )  # fmt: skip
    parser.add_argument("--x", metavar="PARAM", type=_parameter,
                        help="the parameter along x (see --list); required for a map")  # fmt: skip
    parser.add_argument("--y", metavar="PARAM", type=_parameter,
                        help="the parameter along y; required for a map")  # fmt: skip
    parser.add_argument("--grid", metavar="N", type=number(GRID), default=12,
                        help=number_help("values per axis", GRID))  # fmt: skip
    parser.add_argument(
        "--range-x",
        metavar="LO:HI",
        help="the range along x (default: the parameter's own, see --list)",
    )
    parser.add_argument(
        "--range-y", metavar="LO:HI", help="the range along y (default: the parameter's own)"
    )
    parser.add_argument(
        "--refine", metavar="K", type=number(ROUNDS), default=4,
        help=number_help("bisection rounds per boundary crossing", ROUNDS),
    )  # fmt: skip
    parser.add_argument(
        "--set", nargs="+", metavar="PARAM=VALUE", default=[],
        help="hold other parameters at these values (default: their defaults)",
    )  # fmt: skip
    parser.add_argument(
        "--cell", nargs="+", metavar="PARAM=VALUE",
        help="drive one cell and print its verdict (default: map the grid)",
    )  # fmt: skip
    parser.add_argument(
        "--seed", type=number(SEED), default=0, metavar="N",
        help=number_help("simulator seed (IR noise), the same for every cell", SEED),
    )  # fmt: skip
    add_oob_tolerance(parser)
    add_binding(parser)
    parser.add_argument("--weights", metavar="W.txt", type=input_file,
                        help="Weights.txt-format constants (default: the binding's)")  # fmt: skip
    parser.add_argument("--out", metavar="DIR", type=output_folder,
                        help="folder for the maps, envelope.json and index.html; required for a "
                        "map")  # fmt: skip
    parser.add_argument("--list", action="store_true", help="list the parameters and exit")
    parser.set_defaults(handler=run)


class _Formatter(argparse.RawDescriptionHelpFormatter, HelpFormatter):
    """The examples as written, each option's default at the end of its help."""


def _listing() -> str:
    from pytest_enps.envelope.parameters import PARAMETERS

    lines = []
    for p in PARAMETERS.values():
        mapped = f"mapped {p.short(p.low)}:{p.short(p.high)}"
        lines.append(f"{p.name:<15} {p.unit:<10} default {p.short(p.default)}, {mapped} "
                     f"(takes {p.limits.describe()})")  # fmt: skip
        lines.append(f"{'':<15} {p.description}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    if args.list:
        print(_listing())
        return 0
    from pytest_enps.envelope.parameters import parse_assignments

    fixed = parse_assignments(args.set, "--set")
    if args.cell is not None:
        return _replay(args, {**fixed, **parse_assignments(args.cell, "--cell")})
    if not args.models:
        raise EnpsInputError("name at least one MODEL.pep (or --list the parameters)")
    for flag, value in (("--x", args.x), ("--y", args.y), ("--out", args.out)):
        if value is None:
            raise EnpsInputError(f"{flag} is required for a map")
    if args.x == args.y:
        raise EnpsInputError(f"--x and --y are both {args.x!r}: map two parameters")
    for name in fixed:
        if name in (args.x, args.y):
            raise EnpsInputError(f"--set: {name} is an axis of the map")
    labels = [Path(m).stem for m in args.models]
    for label in labels:
        if labels.count(label) > 1:
            raise EnpsInputError(f"two models are both called {label!r}: rename one")
    try:  # before any work: a map's minutes are not lost to a folder it cannot write
        check_output_path(args.out, folder=True, writable=True)
    except EnpsInputError as error:
        raise EnpsInputError(f"--out: {error.one_line}") from None
    return _map(args, fixed, labels)


def _spec(args: argparse.Namespace, fixed: dict[str, float]) -> Any:
    from pytest_enps.envelope.mapping import Axis, EnvelopeSpec
    from pytest_enps.envelope.parameters import PARAMETERS, parse_range

    axes = []
    for name, text, flag in ((args.x, args.range_x, "--range-x"), (args.y, args.range_y,
                                                                    "--range-y")):  # fmt: skip
        p = PARAMETERS[name]
        lo, hi = (p.low, p.high) if text is None else parse_range(text, p, flag)
        count = int(hi - lo) + 1 if p.choices else args.grid  # a column per choice
        axes.append(Axis(name, lo, hi, count))
    return EnvelopeSpec(axes[0], axes[1], fixed, args.seed, args.refine, args.oob_tolerance)


def _runner(args: argparse.Namespace, model_path: Path, shown: tuple[str, ...]) -> Any:
    from pytest_enps.envelope.cells import Runner
    from pytest_enps.psystem import load
    from pytest_enps.sim import Limits
    from pytest_enps.sim.bindings import binding_for

    options: list[str] = []
    for flag, value in (("--binding", args.binding), ("--weights", args.weights)):
        if value is not None:
            options += [flag, str(value)]
    runner = Runner(load(model_path), str(model_path), binding_for(model_path, args.binding,
                    args.weights), args.seed, Limits(oob_tolerance=args.oob_tolerance),
                    options, shown)  # fmt: skip
    runner.check()
    return runner


def _map(args: argparse.Namespace, fixed: dict[str, float], labels: list[str]) -> int:
    from pytest_enps.envelope.mapping import map_envelope
    from pytest_enps.envelope.outputs import output_paths, write_envelope

    spec = _spec(args, fixed)
    runners = [_runner(args, m, (args.x, args.y)) for m in args.models]  # all checked first
    # the corners bound every cell and probe (each value goes into one perturbation or
    # obstacle, monotonically): a combination out of range is refused before any episode
    corners = [spec.point(x, y) for x in (spec.x.low, spec.x.high)
               for y in (spec.y.low, spec.y.high)]  # fmt: skip
    runners[0].check_points(corners, "a corner of the map")
    started = time.perf_counter()
    maps = [map_envelope(r, spec, label) for r, label in zip(runners, labels, strict=True)]
    with all_or_nothing(output_paths(args.out, labels), args.out):
        index = write_envelope(args.out, spec, maps, time.perf_counter() - started)
    for m in maps:
        counts = m.counts()
        failing = [c for c in m.cells if c.outcome in ("FAIL", "ERROR")]
        tally = ", ".join(f"{n} {o}" for o, n in sorted(counts.items()))
        print(f"{m.label}: {counts.get('FAIL', 0) + counts.get('ERROR', 0)} of "
              f"{len(spec.x.values) * len(spec.y.values)} cells fail ({tally}), "
              f"{len(m.crossings)} boundary crossings")  # fmt: skip
        if failing:
            worst = max(failing, key=lambda c: c.badness)
            print(f"  worst: {worst.outcome}: {worst.description}")
            print(f"  replay: {worst.replay}")
    print(f"wrote {index}")
    return 0


def _replay(args: argparse.Namespace, values: dict[str, float]) -> int:
    for flag, given in (("--x", args.x), ("--y", args.y), ("--out", args.out),
                        ("--range-x", args.range_x), ("--range-y", args.range_y)):  # fmt: skip
        if given is not None:
            raise EnpsInputError(f"--cell drives one cell: drop {flag}")
    if len(args.models) != 1:
        raise EnpsInputError(f"--cell drives one model; {len(args.models)} given")
    runner = _runner(args, args.models[0], ())
    runner.check_points([values], "--cell")
    cell = runner.run([values])[0]
    print(cell.outcome if cell.outcome == "PASS" else f"{cell.outcome}: {cell.description}")
    return 0 if cell.outcome == "PASS" else 1
