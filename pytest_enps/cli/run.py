"""enps run: run a .pep model and write its trace; also PeP's own command line.

``enps MODEL.pep -n 10 --csv`` behaves as ``pep.py MODEL.pep -n 10 --csv`` (a timestamped
CSV in the current folder), so scripts can switch over.  Unlike PeP, the number of steps
must be given: PeP runs forever without ``-n``.
"""

from __future__ import annotations

import argparse
import sys
import time
from contextlib import ExitStack, suppress
from pathlib import Path
from typing import TextIO

from pytest_enps.cli._options import input_file, number, number_help, output_file
from pytest_enps.errors import EnpsInputError, EnpsRuntimeError
from pytest_enps.files import atomic_writer
from pytest_enps.psystem import load
from pytest_enps.psystem.engine import Engine
from pytest_enps.psystem.model import Model
from pytest_enps.psystem.trace import TraceWriter
from pytest_enps.values import SEED, Whole

__all__ = ["register"]

_PEP_CSV = Path("<pep-timestamped>")  # not a str: argparse would check it as a path
EXIT_RUNTIME_ERROR = 1
#: A step costs microseconds to milliseconds: a billion steps is hours of trace, the most a
#: run is meant to take.
STEPS = Whole(0, 1_000_000_000)
#: Instances run together: each holds a row of every variable.
BATCH = Whole(1, 100_000)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = subparsers.add_parser(
        "run",
        help="run a .pep model and write its trace",
        description=__doc__.splitlines()[0] if __doc__ else None,
    )
    p.add_argument("model", type=input_file, help="the .pep file")
    p.add_argument(
        "--steps",
        "-n",
        type=number(STEPS),
        metavar="N",
        help=number_help("number of steps (required: PeP runs forever without)", STEPS),
    )
    p.add_argument(
        "--csv",
        nargs="?",
        const=_PEP_CSV,
        metavar="OUT.csv",
        type=output_file,
        help="write the trace here (without a file name: PeP's pep_DD-MM-YYYY_HH-MM-SS.csv; "
        "default: standard output)",
    )
    p.add_argument(
        "--format",
        choices=("csv", "pep"),
        default="csv",
        help="csv: step,<variables>,<enzymes> with repr floats; pep: PeP's own layout "
        "(default: %(default)s)",
    )
    p.add_argument(
        "--seed",
        type=number(SEED),
        default=0,
        metavar="N",
        help=number_help("seed of the random program choices", SEED),
    )
    p.add_argument(
        "--batch",
        type=number(BATCH),
        metavar="B",
        help=number_help(
            "run B independent instances together (adds an instance column; default: one instance)",
            BATCH,
        ),
    )
    p.add_argument("--strict", action="store_true", help="treat model warnings as errors")
    p.add_argument(
        "--on-error",
        choices=("raise", "nan"),
        default="raise",
        help="raise: stop at division by zero, overflow, domain errors; "
        "nan: let nan/inf propagate and report them (default: %(default)s)",
    )
    p.add_argument(
        "--step",
        action="store_true",
        dest="interactive",
        help="PeP's --step: print each state and wait for Enter",
    )
    p.add_argument("-v", "--debug", action="store_true", help="print the model before running")
    p.add_argument(
        "-v0", "--error", action="store_true", dest="quiet", help="print errors only (no warnings)"
    )
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    if args.steps is None:
        raise EnpsInputError("--steps N (or -n N) is required: PeP would run forever without it")
    if args.batch is not None and args.format == "pep":
        raise EnpsInputError("--format pep writes one instance; drop --batch")
    model = load(args.model, strict=args.strict)
    if not args.quiet:
        for warning in model.warnings:
            print(f"enps: {warning}", file=sys.stderr)
    if args.debug:
        print(describe(model), file=sys.stderr)
    with ExitStack() as stack:
        out = _open_output(args, stack)
        try:
            if args.batch is not None:
                _run_batch(model, args, out)
            else:
                _run_single(model, args, out)
        except EnpsRuntimeError as error:
            out.flush()
            print(f"enps: {error.one_line}", file=sys.stderr)
            return EXIT_RUNTIME_ERROR
    return 0


def _open_output(args: argparse.Namespace, stack: ExitStack) -> TextIO:
    if args.csv is None:
        return sys.stdout
    path = Path(time.strftime("pep_%d-%m-%Y_%H-%M-%S.csv") if args.csv == _PEP_CSV else args.csv)
    return stack.enter_context(atomic_writer(path, newline=""))


def _run_single(model: Model, args: argparse.Namespace, out: TextIO) -> None:
    engine = Engine(model, seed=args.seed, on_error=args.on_error)
    writer = TraceWriter(out, model.variable_names, model.enzyme_names, args.format)
    for step, values in engine.trace(args.steps):
        writer.row(step, values)
        if args.interactive:
            _pause(model, step, values)
    _report_nonfinite(engine.nonfinite, args.quiet)


def _run_batch(model: Model, args: argparse.Namespace, out: TextIO) -> None:
    from pytest_enps.psystem.batch import BatchEngine  # numpy: slow to import, batches only

    engine = BatchEngine(model, args.batch, seed=args.seed, on_error=args.on_error)
    writer = TraceWriter(out, model.variable_names, model.enzyme_names, instance_column=True)

    def emit() -> None:
        for instance, column in enumerate(engine.values().T):
            writer.row(engine.steps, column.tolist(), instance)

    emit()
    for _ in range(args.steps):
        engine.step()
        emit()
    _report_nonfinite(engine.nonfinite, args.quiet)


def _report_nonfinite(nonfinite: dict[str, int], quiet: bool) -> None:
    if quiet:
        return
    for name, step in sorted(nonfinite.items(), key=lambda item: item[1]):
        print(f"enps: warning: `{name}` is not finite from step {step} on", file=sys.stderr)


def _pause(model: Model, step: int, values: list[int | float]) -> None:
    state = ", ".join(f"{n} = {v}" for n, v in zip(model.names, values, strict=True))
    print(f"step {step}: {state}", file=sys.stderr)
    with suppress(EOFError):
        input()


def describe(model: Model) -> str:
    """A readable listing of the model: membranes, declarations and programs."""
    lines = [
        f"{model.name} ({model.path}, {len(model.membranes)} membranes, "
        f"{len(model.programs)} programs)"
    ]

    def walk(name: str, depth: int) -> None:
        membrane = model.membrane(name)
        pad = "  " * depth
        decl = ", ".join(f"{v}={model.declaration(v).initial}" for v in membrane.variables)
        enz = ", ".join(f"{e}={model.declaration(e).initial}" for e in membrane.enzymes)
        lines.append(f"{pad}[{name}] var: {decl or '-'}" + (f"; E: {enz}" if enz else ""))
        for p in membrane.programs:
            lines.append(f"{pad}  pr {p.index}: {p.source}")
        for child in membrane.children:
            walk(child, depth + 1)

    walk(model.root.name, 1)
    return "\n".join(lines)
