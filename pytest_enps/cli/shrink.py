"""``enps shrink``: turn a failing road into a simplest road that still fails the same way."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsFileNotFoundError, EnpsInputError

__all__ = ["register"]


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "shrink", help="minimise a failing road (drop, shorten, straighten segments)"
    )
    parser.add_argument("model", metavar="MODEL.pep")
    parser.add_argument("--road", required=True, metavar="FAILING.json", help="a road file")
    parser.add_argument("--out", required=True, metavar="MIN.json")
    parser.add_argument(
        "--seed", type=int, default=None, help="simulator seed (default: the test's sim_seed, or 0)"
    )
    parser.add_argument("--binding", metavar="B.toml")
    parser.add_argument("--oob-tolerance", type=float, default=0.0, metavar="T")
    parser.set_defaults(handler=run)


def _road_and_seed(path: Path) -> tuple[Any, int]:
    """A test file of ours keeps the genome and seed; any other road file gives points only."""
    from pytest_enps.roads import read_road
    from pytest_enps.search.shrink import road_of_document

    if not path.is_file():
        raise EnpsFileNotFoundError(str(path))
    if path.suffix.lower() == ".json":
        try:
            document = json.loads(path.read_text(encoding="utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as error:
            raise EnpsInputError(f"{path}: not JSON ({error})") from None
        if isinstance(document, dict) and "genome" in document and "road_points" in document:
            return road_of_document(document), int(document.get("sim_seed", 0))
    return read_road(path), 0


def run(args: argparse.Namespace) -> int:
    from pytest_enps.search import SimEvaluator, minimise
    from pytest_enps.search.outputs import write_json
    from pytest_enps.search.shrink import counterexample_document

    evaluator = SimEvaluator.for_model(args.model, args.binding, oob_tolerance=args.oob_tolerance)
    road, seed = _road_and_seed(Path(args.road))
    result = minimise(road, evaluator, seed=seed if args.seed is None else args.seed)
    write_json(Path(args.out), counterexample_document(result, str(args.road)))
    before, after = result.before, result.after
    print(
        f"{result.failure}: {before['segments']:g} → {after['segments']:g} segments, "
        f"length {before['length']:.3f} → {after['length']:.3f} m, turning "
        f"{before['total_turning_deg']:.1f} → {after['total_turning_deg']:.1f}°, "
        f"{result.runs} runs → {args.out}"
    )
    return 0
