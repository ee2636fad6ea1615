"""``enps shrink``: turn a failing road into a simplest road that still fails the same way;
a failing scenario (obstacles, perturbations) into a simplest scenario
(:mod:`pytest_enps.search.shrink_scenario`).

Every input is checked before the first run (model, road file, seed, ``--out``), so a typo
never costs a minimisation; errors about the road name its file.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from pytest_enps.cli._options import add_model_options, input_file, number, number_help, output_file
from pytest_enps.errors import EnpsInputError
from pytest_enps.files import check_output_path, read_input_text
from pytest_enps.values import SEED

__all__ = ["register"]


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "shrink", help="minimise a failing road (drop, shorten, straighten segments)"
    )
    add_model_options(parser)
    parser.add_argument(
        "--road",
        required=True,
        type=input_file,
        metavar="FAILING.json",
        help="a road or scenario file: a campaign's test.NNNN.json, a corpus file, SBST, "
        "project or scenario JSON, points",
    )
    parser.add_argument(
        "--out",
        required=True,
        metavar="MIN.json",
        type=output_file,
        help="where the minimal road goes (SBST JSON with its genome)",
    )
    parser.add_argument(
        "--seed",
        type=number(SEED),
        metavar="N",
        default=None,
        help=number_help("simulator seed", SEED)
        + " (default: the file's sim_seed, a corpus file's s<seed>, or 0)",
    )
    parser.set_defaults(handler=run)


def _road_and_seed(path: Path) -> tuple[Any, int | None]:
    """The road, and the seed it failed at when the file says (a test document's
    ``sim_seed``, a corpus file's name): only then does it fail again the same way."""
    from pytest_enps.roads import read_road
    from pytest_enps.search.shrink import check_seed, road_of_document

    document: Any = None
    if path.suffix.lower() == ".json":
        try:
            document = json.loads(read_input_text(path))
        except RecursionError:
            raise EnpsInputError(f"{path}: not JSON (nested too deeply)") from None
        except ValueError as error:  # a syntax error, or an integer of thousands of digits
            raise EnpsInputError(f"{path}: not JSON ({error})") from None
    if isinstance(document, dict) and "genome" in document and "road_points" in document:
        road = road_of_document(document)  # a test of ours: its genome, repaired as it ran
    else:
        road = read_road(path)
    if isinstance(document, dict) and "sim_seed" in document:
        return road, check_seed(document["sim_seed"], "its sim_seed")
    from pytest_enps._plugin.corpus import parse_corpus_name

    corpus = parse_corpus_name(path.stem)  # <test>--<model>--s<seed>--<hash>: its seed
    return road, corpus[2] if corpus else None


def _check_out(out: Path, road: Path) -> None:
    """Refuse an ``--out`` that cannot be written, before the minimisation's runs."""
    folder = out.parent
    if not out.is_dir() and not folder.is_dir():
        raise EnpsInputError(f"--out {out}: the folder {folder} does not exist")
    try:
        check_output_path(out, writable=True)
    except EnpsInputError as error:
        raise EnpsInputError(f"--out {error.one_line}") from None
    if out.exists() and out.resolve() == road.resolve():
        raise EnpsInputError(f"--out {out}: is the failing road itself; write elsewhere")


def _scenario(path: Path) -> tuple[Any, int] | None:
    """The file's scenario and seed (its ``sim_seed``, else 0) when it has obstacles or
    perturbations; None for a plain road (the road minimiser's)."""
    from pytest_enps.jsonfiles import load_json_file
    from pytest_enps.scenarios.io import is_scenario_document, scenario_of_document

    if path.suffix.lower() != ".json":
        return None
    try:
        document = load_json_file(path)
    except EnpsInputError:  # not JSON: the road reader says so, as before scenarios
        return None
    if not is_scenario_document(document):
        return None
    scenario = scenario_of_document(path, document)
    if scenario.is_plain:
        return None
    from pytest_enps.search.shrink import check_seed, road_of_document

    if "genome" in document:  # a campaign's test: its road as its genome decodes (repaired)
        scenario = scenario.with_road(road_of_document(document))

    return scenario, check_seed(document.get("sim_seed", 0), "its sim_seed")


def _shrink_scenario(
    found: tuple[Any, int], evaluator: Any, seed: int | None, path: Path, out: Path
) -> int:
    from pytest_enps.search.outputs import write_json
    from pytest_enps.search.shrink_scenario import (
        minimise_scenario,
        scenario_counterexample_document,
    )

    scenario, file_seed = found
    chosen = file_seed if seed is None else seed
    result = minimise_scenario(scenario, evaluator, seed=chosen)
    write_json(out, scenario_counterexample_document(result, str(path)))
    before, after = scenario, result.scenario
    changed = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                        for k, v in after.perturbations.changed().items())  # fmt: skip
    print(
        f"{result.failure}: {len(before.obstacles)} → {len(after.obstacles)} obstacles, "
        f"{len(before.perturbations.changed())} → {len(after.perturbations.changed())} "
        f"perturbations ({changed or 'none'}), {result.runs} runs at seed {chosen} → {out}"
    )
    return 0


def run(args: argparse.Namespace) -> int:
    from pytest_enps.search import SimEvaluator, minimise
    from pytest_enps.search.outputs import write_json
    from pytest_enps.search.shrink import check_seed, counterexample_document

    road_path, out = Path(args.road), Path(args.out)
    evaluator = SimEvaluator.for_model(args.model, args.binding, oob_tolerance=args.oob_tolerance)
    seed = None if args.seed is None else check_seed(args.seed, "--seed")
    _check_out(out, road_path)
    try:
        scenario = _scenario(road_path)
        if scenario is not None:
            return _shrink_scenario(scenario, evaluator, seed, road_path, out)
        road, file_seed = _road_and_seed(road_path)
        seed = seed if seed is not None else (file_seed or 0)
        result = minimise(road, evaluator, seed=seed)
    except EnpsInputError as error:  # about the road: say which file
        if str(road_path) in error.one_line:
            raise
        raise EnpsInputError(f"{road_path}: {error.one_line}") from None
    # the folder went away or filled up during the runs: one line naming the file (main's)
    write_json(out, counterexample_document(result, str(args.road)))
    before, after = result.before, result.after
    print(
        f"{result.failure}: {before['segments']:g} → {after['segments']:g} segments, "
        f"length {before['length']:.3f} → {after['length']:.3f} m, turning "
        f"{before['total_turning_deg']:.1f} → {after['total_turning_deg']:.1f}°, "
        f"{result.runs} runs at seed {seed} → {args.out}"
    )
    return 0
