"""A campaign's checkpoint as plain data: JSON, read back key by key, never unpickled.

Campaign folders travel (CI artifacts, a colleague's results), and ``--resume`` reads whatever
``checkpoint.json`` a folder holds: a pickle there could run any code on resume.  So the state
is written as JSON with every part spelled out (the DEAP population as genes, fitness, crowding
distance, descriptor and nearest distances; the archive; the records; Python's ``random``
stream as its 625 words), and read back by a schema that checks each key and rebuilds the exact
Python values (tuples where the campaign keeps tuples, ints and floats as written: JSON keeps
``1`` and ``1.0`` apart and Python prints floats so they read back bit for bit), so a resumed
campaign goes on exactly as the uninterrupted one.  No numpy random state is kept: the search
draws only from its ``random.Random`` stream, and each simulator seed is derived from the
campaign seed and the test number.

A damaged checkpoint is one line naming the file and the key (``generation: expected a whole
number, got 'two'``).  A ``checkpoint.pkl`` of the versions before this format is refused
unread.
"""

from __future__ import annotations

import base64
import binascii
import json
import math
import struct
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from pytest_enps.errors import EnpsInputError
from pytest_enps.files import read_input_text

__all__ = [
    "CHECKPOINT_VERSION",
    "decode_checkpoint",
    "encode_checkpoint",
    "legacy_checkpoint_line",
]

#: The format written; 4 and below were pickles (``checkpoint.pkl``).
CHECKPOINT_VERSION = 5
_NON_FINITE = {"inf": math.inf, "-inf": -math.inf, "nan": math.nan}
#: A Mersenne Twister state: 624 words and the position in them (``random.getstate()[1]``).
_MT_WORDS = 625


def legacy_checkpoint_line(path: Path) -> str:
    """The one line refusing a pickle checkpoint of an older version, saying what to do."""
    return (
        f"{path}: a pickle checkpoint of an older pytest-enps, not read (unpickling a file can "
        "run code); resume it with the version that wrote it, or start the campaign again in "
        "an empty folder"
    )


def _number_out(value: float) -> float | str:
    # strict JSON has no infinity (DEAP gives the front's extremes an infinite crowding distance)
    if math.isfinite(value):
        return value
    return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")


def _floats_out(rows: Any) -> str:
    """Float64 values, little-endian, base64: exact, and ~100x faster to write and read than
    the 360,000 decimal numbers of a paper-sized campaign's archive."""
    if rows and isinstance(rows[0], float):  # one descriptor: struct is 3x faster than numpy
        raw = struct.pack(f"<{len(rows)}d", *rows)
    else:
        raw = np.asarray(rows, dtype="<f8").tobytes()
    return base64.b64encode(raw).decode("ascii")


def encode_checkpoint(state: Mapping[str, Any]) -> str:
    """The campaign state (as :mod:`.campaign` keeps it) as strict JSON text."""
    random_version, words, gauss_next = state["rng"]
    document = {
        "format": "pytest-enps campaign checkpoint",
        "version": state["version"],
        "config": state["config"],
        "evaluator": state["evaluator"],
        "judge": state["judge"],
        "random": {"version": random_version, "state": list(words), "gauss_next": gauss_next},
        "generation": state["generation"],
        "next_test_id": state["next_test_id"],
        "population": [
            {
                "genes": genes,
                "fitness": [_number_out(v) for v in values],
                "test_id": test_id,
                "crowding": _number_out(crowding),
                "descriptor": list(descriptor),
                "nearest": list(nearest),
            }
            for genes, values, test_id, crowding, descriptor, nearest in state["population"]
        ],
        "archive": {
            "rows": len(state["archive"]),
            "float64": _floats_out(state["archive"]),
        },
        "records": [
            {**r, "descriptor": None if r["descriptor"] is None else _floats_out(r["descriptor"])}
            for r in state["records"]
        ],
        "stats": state["stats"],
        "hypervolume": state["hypervolume"],
        "best_badness": state["best_badness"],
        "elapsed": state["elapsed"],
        "time_generation": state["time_generation"],
        "time_execution": state["time_execution"],
        "first_failure_seconds": state["first_failure_seconds"],
    }
    return json.dumps(document, allow_nan=False, separators=(",", ":")) + "\n"


class _Reader:
    """Checks one checkpoint document key by key; every failure is one line naming the key."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, key: str, message: str) -> NoReturn:
        raise EnpsInputError(f"{self.path}: {key}: {message}")

    def field(self, document: Mapping[str, Any], key: str, where: str = "") -> Any:
        name = f"{where}.{key}" if where else key
        if key not in document:
            self.fail(name, "missing")
        return document[key]

    def mapping(self, value: Any, key: str) -> dict[str, Any]:
        if not isinstance(value, dict):
            self.fail(key, f"expected an object, got {_shown(value)}")
        return value

    def array(self, value: Any, key: str) -> list[Any]:
        if not isinstance(value, list):
            self.fail(key, f"expected a list, got {_shown(value)}")
        return value

    def whole(self, value: Any, key: str, minimum: int | None = None) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(key, f"expected a whole number, got {_shown(value)}")
        if minimum is not None and value < minimum:
            self.fail(key, f"expected a whole number ≥ {minimum}, got {value}")
        return value

    def number(self, value: Any, key: str, *, finite: bool = True) -> float:
        """A JSON number kept as written (an int stays an int, as the campaign wrote it)."""
        if not finite and isinstance(value, str) and value in _NON_FINITE:
            return _NON_FINITE[value]
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.fail(key, f"expected a number, got {_shown(value)}")
        return value

    def text(self, value: Any, key: str) -> str:
        if not isinstance(value, str):
            self.fail(key, f"expected a string, got {_shown(value)}")
        return value

    def numbers(self, value: Any, key: str, *, finite: bool = True) -> tuple[float, ...]:
        items = self.array(value, key)
        return tuple(self.number(v, f"{key}[{i}]", finite=finite) for i, v in enumerate(items))

    def float64(self, value: Any, key: str, rows: int | None = None) -> list[Any]:
        """:func:`_floats_out`'s text as Python floats: ``rows`` tuples, or one flat list."""
        text = self.text(value, key)
        try:
            raw = base64.b64decode(text.encode("ascii"), validate=True)
        except (binascii.Error, UnicodeEncodeError):
            self.fail(key, "not base64 text")
        if len(raw) % 8:
            self.fail(key, f"{len(raw)} bytes, not a whole number of float64 values")
        values = np.frombuffer(raw, dtype="<f8")
        if not np.all(np.isfinite(values)):
            self.fail(key, "holds a value that is not finite")
        if rows is None:
            flat: list[Any] = values.tolist()
            return flat
        if rows < 0 or (len(values) % rows if rows else len(values)):
            self.fail(key, f"{len(values)} values do not make {rows} rows")
        return [tuple(row) for row in values.reshape(rows, -1).tolist()] if rows else []

    def each(self, value: Any, key: str, read: Callable[[Any, str], Any]) -> list[Any]:
        return [read(item, f"{key}[{i}]") for i, item in enumerate(self.array(value, key))]


def _shown(value: Any) -> str:
    text = json.dumps(value, allow_nan=True) if not isinstance(value, str) else repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


#: How deep genes nest: a scenario genome's AmbieGen states are lists in a list in a list.
_GENE_DEPTH = 3


def _genes(reader: _Reader, value: Any, key: str, depth: int = _GENE_DEPTH) -> list[Any]:
    """Any genome kind's genes: numbers (κ), lists of numbers (AmbieGen's states), or lists of
    those (a scenario genome's road, obstacles and faults), at most :data:`_GENE_DEPTH` deep."""
    genes = reader.array(value, key)
    if depth <= 1:
        return list(reader.numbers(genes, key))
    return [
        _genes(reader, gene, f"{key}[{i}]", depth - 1) if isinstance(gene, list) else
        reader.number(gene, f"{key}[{i}]")
        for i, gene in enumerate(genes)
    ]  # fmt: skip


def _random_state(reader: _Reader, value: Any) -> tuple[Any, ...]:
    document = reader.mapping(value, "random")
    version = reader.whole(reader.field(document, "version", "random"), "random.version")
    words = reader.array(reader.field(document, "state", "random"), "random.state")
    if len(words) != _MT_WORDS:
        reader.fail("random.state", f"expected {_MT_WORDS} numbers, got {len(words)}")
    state = tuple(reader.whole(w, f"random.state[{i}]", 0) for i, w in enumerate(words))
    if any(w >= 2**32 for w in state[:-1]) or state[-1] > _MT_WORDS - 1:
        reader.fail("random.state", "not a Mersenne Twister state")
    gauss = reader.field(document, "gauss_next", "random")
    gauss_next = None if gauss is None else reader.number(gauss, "random.gauss_next")
    return (version, state, gauss_next)


def _individual(reader: _Reader, value: Any, key: str) -> tuple[Any, ...]:
    item = reader.mapping(value, key)

    def part(name: str) -> Any:
        return reader.field(item, name, key)

    fitness = reader.numbers(part("fitness"), f"{key}.fitness", finite=False)
    if len(fitness) != 2:
        reader.fail(f"{key}.fitness", f"expected (badness, novelty), got {len(fitness)} numbers")
    return (
        _genes(reader, part("genes"), f"{key}.genes"),
        fitness,
        reader.whole(part("test_id"), f"{key}.test_id", 1),
        reader.number(part("crowding"), f"{key}.crowding", finite=False),
        reader.numbers(part("descriptor"), f"{key}.descriptor"),
        reader.numbers(part("nearest"), f"{key}.nearest"),
    )


_RECORD_TYPES = {
    "test_id": "whole",
    "outcome": "text",
    "description": "text",
    "valid": "flag",
    "repaired": "flag",
    "badness": "number",
    "novelty": "number",
    "sim_time": "number",
}
_OUTCOMES = ("PASS", "FAIL", "ERROR", "INVALID")


def _record(reader: _Reader, value: Any, key: str) -> dict[str, Any]:
    item = reader.mapping(value, key)
    record: dict[str, Any] = {}
    for name, kind in _RECORD_TYPES.items():
        raw = reader.field(item, name, key)
        where = f"{key}.{name}"
        if kind == "whole":
            record[name] = reader.whole(raw, where, 1)
        elif kind == "text":
            record[name] = reader.text(raw, where)
        elif kind == "flag":
            if not isinstance(raw, bool):
                reader.fail(where, f"expected true or false, got {_shown(raw)}")
            record[name] = raw
        else:
            record[name] = reader.number(raw, where)
    if record["outcome"] not in _OUTCOMES:
        reader.fail(f"{key}.outcome", f"expected one of {', '.join(_OUTCOMES)}")
    raw = reader.field(item, "descriptor", key)
    record["descriptor"] = None if raw is None else tuple(reader.float64(raw, f"{key}.descriptor"))
    return record


def _archive(reader: _Reader, value: Any) -> list[tuple[float, ...]]:
    archive = reader.mapping(value, "archive")
    rows = reader.whole(reader.field(archive, "rows", "archive"), "archive.rows", 0)
    return reader.float64(reader.field(archive, "float64", "archive"), "archive.float64", rows)


def _stats_row(reader: _Reader, value: Any, key: str) -> dict[str, Any]:
    row = reader.mapping(value, key)
    for name, cell in row.items():
        reader.number(cell, f"{key}.{name}")
    return row


def _settings(reader: _Reader, value: Any, key: str) -> dict[str, Any]:
    """``config`` and ``judge``: flat objects of plain values, compared with this run's."""
    settings = reader.mapping(value, key)
    for name, cell in settings.items():
        if isinstance(cell, dict | list):
            reader.fail(f"{key}.{name}", f"expected a plain value, got {_shown(cell)}")
    return settings


def decode_checkpoint(path: Path) -> dict[str, Any]:
    """The campaign state saved in ``path``, or a one-line error naming the file and key."""
    text = read_input_text(path)
    try:
        document = json.loads(text, parse_constant=_refuse_constant)
    except ValueError as error:  # JSONDecodeError, or a number JSON reads but Python cannot
        raise EnpsInputError(f"{path}: not a readable checkpoint ({error})") from None
    except RecursionError:
        raise EnpsInputError(f"{path}: not a readable checkpoint (nested too deeply)") from None
    reader = _Reader(path)
    if not isinstance(document, dict) or document.get("format") != (
        "pytest-enps campaign checkpoint"
    ):
        raise EnpsInputError(f"{path}: not a campaign checkpoint")

    def part(name: str) -> Any:
        return reader.field(document, name)

    version = reader.whole(part("version"), "version")
    if version != CHECKPOINT_VERSION:
        raise EnpsInputError(
            f"{path}: the checkpoint is of format {version}, this version of pytest-enps "
            f"resumes format {CHECKPOINT_VERSION}; cannot resume"
        )
    state: dict[str, Any] = {
        "version": version,
        "config": _settings(reader, part("config"), "config"),
        "evaluator": reader.text(part("evaluator"), "evaluator"),
        "judge": _settings(reader, part("judge"), "judge"),
        "rng": _random_state(reader, part("random")),
        "generation": reader.whole(part("generation"), "generation", 0),
        "next_test_id": reader.whole(part("next_test_id"), "next_test_id", 1),
        "population": reader.each(
            part("population"), "population", lambda v, k: _individual(reader, v, k)
        ),
        "archive": _archive(reader, part("archive")),
        "records": reader.each(part("records"), "records", lambda v, k: _record(reader, v, k)),
        "stats": reader.each(part("stats"), "stats", lambda v, k: _stats_row(reader, v, k)),
        "hypervolume": list(reader.numbers(part("hypervolume"), "hypervolume")),
        "best_badness": list(reader.numbers(part("best_badness"), "best_badness")),
        "elapsed": reader.number(part("elapsed"), "elapsed"),
        "time_generation": reader.number(part("time_generation"), "time_generation"),
        "time_execution": reader.number(part("time_execution"), "time_execution"),
    }
    first = part("first_failure_seconds")
    state["first_failure_seconds"] = (
        None if first is None else reader.number(first, "first_failure_seconds")
    )
    _check_consistent(reader, state)
    return state


def _refuse_constant(name: str) -> NoReturn:
    raise ValueError(f"{name} is not JSON")


def _check_consistent(reader: _Reader, state: dict[str, Any]) -> None:
    """The counters must agree with the lists they count: a resumed campaign trusts them to
    number its next tests and to know how many generations are done."""
    tests = len(state["records"])
    if state["next_test_id"] != tests + 1:
        reader.fail(
            "next_test_id",
            f"{state['next_test_id']} does not follow the {tests} tests recorded",
        )
    ids = [record["test_id"] for record in state["records"]]
    if ids != list(range(1, tests + 1)):
        reader.fail("records", "test numbers are not 1, 2, 3, ... in order")
    generation = state["generation"]
    for name in ("stats", "hypervolume", "best_badness"):
        if len(state[name]) != generation:
            reader.fail(name, f"{len(state[name])} entries for {generation} generations")
    for index, individual in enumerate(state["population"]):
        if individual[2] > tests:
            reader.fail(f"population[{index}].test_id", f"{individual[2]} was never run")
