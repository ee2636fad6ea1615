"""The corpus: minimal failing roads as road JSON files, meant to be committed.

A failing test's roads are written here (by the xdist controller only) as
``<test>--<model>--s<seed>--<hash>.json`` (:func:`~.driver.corpus_name`), and on later runs
every corpus road is replayed first, at the simulator seed it failed at: as an explicit
Hypothesis example (``@example``: run before generation, never shrunk again) for ``@given``
tests whose only strategy is ``road``, by the search before it searches for
``@search_roads`` tests, and as its own test in the built-in suite of ``pytest MODEL.pep``.
"""

from __future__ import annotations

import re
from contextlib import suppress
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

from pytest_enps.errors import EnpsOutputError
from pytest_enps.files import atomic_write, check_input_file, read_input_text

if TYPE_CHECKING:
    from pytest_enps.roads import Road
    from pytest_enps.scenarios import Scenario

__all__ = [
    "CorpusRoad",
    "add_corpus_examples",
    "parse_corpus_name",
    "read_corpus",
    "write_corpus_file",
]

_SEED = re.compile(r"s(\d+)")


@dataclass(frozen=True)
class CorpusRoad:
    """One corpus file: its road, the test prefix and model id it was found by, and the
    simulator seed it failed at (None for a file named without one, e.g. written by hand)."""

    path: Path
    road: Road | Scenario  # a scenario file's scenario; a plain one's road
    prefix: str
    model: str
    seed: int | None


def parse_corpus_name(stem: str) -> tuple[str, str, int | None] | None:
    """(prefix, model, seed) of a corpus file name, or None when it is not one."""
    parts = stem.split("--")
    if len(parts) >= 4 and (seed := _SEED.fullmatch(parts[-2])):
        return "--".join(parts[:-3]), parts[-3], int(seed.group(1))
    if len(parts) >= 3:
        return "--".join(parts[:-2]), parts[-2], None
    return None


def read_corpus(corpus: Path) -> list[CorpusRoad]:
    """Every corpus file, in name order (deterministic for xdist's identical collection); a
    file that is not a road is a usage error naming it (never silently skipped)."""
    from pytest_enps.errors import EnpsError
    from pytest_enps.scenarios import read_scenario

    if not corpus.is_dir():
        return []
    found = []
    for path in sorted(corpus.glob("*.json")):
        parsed = parse_corpus_name(path.stem)
        if parsed is None:
            raise pytest.UsageError(
                f"pytest-enps: {path}: not a corpus file name (<test>--<model>--s<seed>--<hash>"
                ".json); rename or remove it"
            )
        try:
            # a FIFO named x.json is not opened; a plain road stays a Road
            scenario = read_scenario(check_input_file(path))
            road = scenario.road if scenario.is_plain else scenario
        except EnpsError as error:
            message = getattr(error, "one_line", str(error))
            where = "" if str(path) in message else f"{path}: "
            raise pytest.UsageError(f"pytest-enps: corpus file {where}{message}") from None
        found.append(CorpusRoad(path, road, *parsed))
    return found


def write_corpus_file(path: Path, road_json: str) -> bool:
    """Write ``road_json`` atomically; False when an identical file is already there."""
    if path.is_file() and read_input_text(path) == road_json:
        return False
    made = not path.parent.exists()
    try:
        atomic_write(path, road_json)
    except EnpsOutputError:  # a full disk: no empty corpus folder left either
        if made:
            with suppress(OSError):
                path.parent.rmdir()
        raise
    return True


def add_corpus_examples(item: pytest.Function, roads: list[CorpusRoad]) -> int:
    """Add ``roads`` as explicit examples of the ``@given`` test ``item``; when its ``@given``
    has strategies besides ``road`` an example cannot be complete, so the item gets a
    warning naming the roads it does not replay instead."""
    function: Any = item.obj
    handle = getattr(function, "hypothesis", None)
    given_kwargs = getattr(handle, "_given_kwargs", None)
    if handle is None or not roads or getattr(function, "_enps_corpus_added", False):
        return 0  # parametrised items share one function object: add the examples once
    function._enps_corpus_added = True
    if not given_kwargs or set(given_kwargs) != {"road"}:
        others = ", ".join(sorted(set(given_kwargs or {}) - {"road"})) or "positional ones"
        names = ", ".join(r.path.name for r in roads)
        told = "corpus road" if len(roads) == 1 else "corpus roads"
        item.warn(
            pytest.PytestWarning(
                f"pytest-enps: {told} {names} not replayed: @given of {item.originalname}"
                f" has strategies besides road= ({others}); replay them with the commands in "
                "the failure, or add @example(...) with every argument"
            )
        )
        return 0
    from hypothesis import example

    for entry in roads:
        example(road=entry.road)(function)
    return len(roads)
