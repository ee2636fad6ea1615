"""The paper's experiment (§4): search for roads, pick diverse ones, drive every model on each.

The authors ran AmbieGen's NSGA-II, looked at the plotted roads and "chose different roads based
on the number of curves and their angle" before driving both controllers on them in Webots.
:func:`run_experiment` does the same without the eyeballing: one campaign per model (each hunts
its own model's failures), every valid road of every campaign pooled, :func:`select_diverse`
picking one road per (turns, total-turning) cell, and every model driven on every chosen road
in one batched lockstep run per model.  A straight road of the chosen roads' median length is
added first as the control on which both models pass.

Everything is seeded: the same seed and preset give the same roads, runs and pass rates.
The output folder belongs to the experiment: a new run into the folder of an earlier one
replaces that run's files (campaigns, pages, ``experiment.json``, ``index.html``); a folder
holding anything else is refused before any work.
"""

from __future__ import annotations

import json
import shutil
import statistics
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pytest_enps.errors import EnpsFileNotFoundError, EnpsInputError
from pytest_enps.roads import EPUCK, Road, road_features, validate
from pytest_enps.search.campaign import SearchConfig
from pytest_enps.sim import Limits, Run

__all__ = [
    "CURVED_TURNING_DEG",
    "OWNED",
    "PRESETS",
    "ExperimentConfig",
    "ExperimentResult",
    "Pick",
    "earlier_files",
    "pass_rates",
    "run_experiment",
    "select_diverse",
    "straight_control",
    "write_summary",
]

#: Search settings per preset: (population, generations incl. generation 0).
PRESETS: dict[str, tuple[int, int]] = {"quick": (20, 5), "standard": (40, 15), "paper": (100, 75)}
#: A road counts as curved for the pass-rate table when its turns add up to at least this.
CURVED_TURNING_DEG = 90.0
#: Width of a total-turning cell for the diversity selection, degrees.
ANGLE_BIN_DEG = 60.0
#: Roads with more turns than this share the last cell column.
MAX_TURNS_BIN = 6


@dataclass(frozen=True)
class Pick:
    """A chosen road, where it came from and the two features it was chosen by."""

    label: str
    road: Road
    source: str  # "control" or "<model label>/test.NNNN.json"
    turns: int
    total_turning_deg: float

    @property
    def curved(self) -> bool:
        return self.total_turning_deg >= CURVED_TURNING_DEG


@dataclass(frozen=True)
class ExperimentConfig:
    models: Mapping[str, Path]  # label -> .pep, in display order
    out: Path
    seed: int = 0
    preset: str = "quick"
    population: int | None = None  # overrides the preset's
    generations: int | None = None  # overrides the preset's
    roads: int = 12
    backend: str = "process"
    workers: int | None = None
    scheduler: str | None = None
    oob_tolerance: float = 0.0
    record_variables: bool = True

    def __post_init__(self) -> None:
        if self.preset not in PRESETS:
            known = ", ".join(PRESETS)
            raise EnpsInputError(f"unknown preset {self.preset!r} (known: {known})")
        if not self.models:
            raise EnpsInputError("the experiment needs at least one model")
        if self.roads < 1:
            raise EnpsInputError(f"--roads must be at least 1, got {self.roads}")
        for name in ("population", "generations"):
            value = getattr(self, name)
            if value is not None and value < 1:
                raise EnpsInputError(f"--{name} must be at least 1, got {value}")
        if not 0.0 <= self.oob_tolerance <= 1.0:
            raise EnpsInputError(
                f"--oob-tolerance must be a fraction between 0 and 1, got {self.oob_tolerance:g}"
            )
        for path in self.models.values():
            if not Path(path).is_file():
                raise EnpsFileNotFoundError(str(path))
        self.search_config()  # a bad population or generation count fails before any work
        earlier_files(Path(self.out))  # a file, or a folder of other things, fails here too

    def search_config(self) -> SearchConfig:
        population, generations = self.budget
        return SearchConfig(population=population, generations=generations, seed=self.seed)

    @property
    def budget(self) -> tuple[int, int]:
        """(population, generations) of each model's campaign."""
        population, generations = PRESETS[self.preset]
        return (
            population if self.population is None else self.population,
            generations if self.generations is None else self.generations,
        )


@dataclass
class ExperimentResult:
    picks: list[Pick]
    runs: dict[str, list[Run]]  # model label -> one run per pick
    searches: dict[str, Path]  # model label -> campaign output dir
    meta: dict[str, Any] = field(default_factory=dict)  # a function of the config alone
    timing: dict[str, float] = field(default_factory=dict)  # wall clock: varies run to run


#: What an experiment writes into its folder (and a new run there replaces).
OWNED = ("experiment.json", "index.html", "search", "cases")


def earlier_files(out: Path) -> list[Path]:
    """The files of an earlier experiment in ``out``, which a new run replaces; an
    :class:`EnpsInputError` when ``out`` is a file or holds anything an experiment does not
    write (nothing of the user's is ever deleted)."""
    from pytest_enps.report.files import check_folder

    check_folder(out)
    if not out.is_dir():
        return []
    entries = sorted(p for p in out.iterdir() if not p.name.startswith("."))
    foreign = [p.name for p in entries if p.name not in OWNED]
    if foreign:
        listed = ", ".join(foreign[:3]) + (", …" if len(foreign) > 3 else "")
        raise EnpsInputError(
            f"{out}: holds files an experiment did not write ({listed}); choose an empty or "
            "new folder"
        )
    return entries


def _clear(entries: Sequence[Path]) -> None:
    for entry in entries:
        if entry.is_dir():
            shutil.rmtree(entry)
        else:
            entry.unlink()


def _cell(pick: Pick) -> tuple[int, int]:
    return min(pick.turns, MAX_TURNS_BIN), int(pick.total_turning_deg // ANGLE_BIN_DEG)


def select_diverse(candidates: Sequence[Pick], count: int) -> list[Pick]:
    """Up to ``count`` roads spread over (number of turns, total turning) cells.

    Candidates are grouped by cell; within a cell they keep their given order (so the first
    campaign's earliest test wins, deterministically).  Each round takes one road per cell, the
    cells taken turn count by turn count (the gentlest cell of every turn count, then the next
    gentlest of each, ...), until ``count`` are chosen: every occupied cell is represented
    before any cell gets a second road.  The result is ordered by turns, then turning.
    Geometrically identical roads (a child equal to its parent, the same road found by two
    campaigns) count once.
    """
    cells: dict[tuple[int, int], list[Pick]] = {}
    seen: set[bytes] = set()
    for pick in candidates:
        key = np.round(pick.road.control_points, 9).tobytes()
        if key in seen:
            continue
        seen.add(key)
        cells.setdefault(_cell(pick), []).append(pick)
    # one column of cells per number of turns, gentlest first; visiting the columns side by
    # side spreads the picks over the turn counts before it spreads them over the angles
    columns: dict[int, list[tuple[int, int]]] = {}
    for cell in sorted(cells):
        columns.setdefault(cell[0], []).append(cell)
    order = [
        column[rank]
        for rank in range(max(len(column) for column in columns.values()))
        for column in columns.values()
        if rank < len(column)
    ]
    chosen: list[Pick] = []
    depth = 0
    while len(chosen) < count and any(len(group) > depth for group in cells.values()):
        for cell in order:
            if len(cells[cell]) > depth and len(chosen) < count:
                chosen.append(cells[cell][depth])
        depth += 1
    return sorted(chosen, key=lambda p: (p.turns, p.total_turning_deg, p.source))


def straight_control(length: float) -> Road:
    """A straight epuck-preset road of ``length`` metres (clamped to the map), mid-map."""
    size = EPUCK.map_size
    usable = min(max(length, 1.01 * EPUCK.min_length), 0.9 * size)
    y = size / 2
    x0 = (size - usable) / 2
    road = Road.from_points([(x0, y), (x0 + usable, y)], EPUCK)
    verdict = validate(road)
    if not verdict:  # only a preset far from the epuck one could get here
        raise EnpsInputError(f"the straight control road is {verdict}")
    return road


def pass_rates(picks: Sequence[Pick], runs: Mapping[str, Sequence[Run]]) -> dict[str, Any]:
    """Per model: passes over all roads and over the curved ones, and the straight control."""
    table: dict[str, Any] = {}
    for label, model_runs in runs.items():
        rows = list(zip(picks, model_runs, strict=True))
        curved = [run for pick, run in rows if pick.curved]
        control = [run for pick, run in rows if pick.source == "control"]
        table[label] = {
            "roads": len(rows),
            "passed": sum(run.passed for _, run in rows),
            "curved_roads": len(curved),
            "curved_passed": sum(run.passed for run in curved),
            "curved_pass_rate": (sum(r.passed for r in curved) / len(curved)) if curved else None,
            "control": control[0].outcome if control else None,
        }
    return table


def _candidates(label: str, out: Path) -> list[Pick]:
    """The valid roads of one campaign's test files, with the features they were judged by
    (the files carry them; a file without them gets them computed)."""
    from pytest_enps.files import read_input_text
    from pytest_enps.search.shrink import road_of_document

    picks: list[Pick] = []
    for path in sorted(out.glob("test.*.json")):
        document = json.loads(read_input_text(path))  # this campaign's own test files
        if not document.get("is_valid", False):
            continue
        road = road_of_document(document)
        features = document.get("features") or road_features(road)
        picks.append(
            Pick(
                label="",
                road=road,
                source=f"{label}/{path.name}",
                turns=int(features["turns"]),
                total_turning_deg=float(features["total_turning_deg"]),
            )
        )
    return picks


def run_experiment(
    config: ExperimentConfig, *, log: Callable[[str], None] = lambda _: None
) -> ExperimentResult:
    """Search with every model, pick ``config.roads`` diverse roads plus the straight control,
    drive every model on every pick.  Campaign outputs go to ``out/search/<label>/``."""
    from pytest_enps.psystem import load
    from pytest_enps.report.files import prepare_folder
    from pytest_enps.search.campaign import search
    from pytest_enps.search.evaluation import SimEvaluator
    from pytest_enps.search.executors import make_executor
    from pytest_enps.sim.batch import drive_many

    started = time.monotonic()
    earlier = earlier_files(config.out)
    population, generations = config.budget
    searches: dict[str, Path] = {}
    candidates: list[Pick] = []
    # the backend first: an unreachable scheduler must not cost the earlier run's results
    executor = make_executor(config.backend, config.workers, config.scheduler)
    try:
        _clear(earlier)  # the earlier run's campaigns would mix with these
        prepare_folder(config.out)
        for label, path in config.models.items():
            out = config.out / "search" / label
            evaluator = SimEvaluator.for_model(path, oob_tolerance=config.oob_tolerance)
            settings = config.search_config()
            log(f"searching with {label} ({population} × {generations}) → {out}")
            search(settings, evaluator, out, executor=executor)
            searches[label] = out
            candidates += _candidates(label, out)
    finally:
        executor.close()
    if not candidates:
        raise EnpsInputError("the searches produced no valid road to drive on")
    chosen = select_diverse(candidates, config.roads)
    median_length = statistics.median(pick.road.length for pick in chosen)
    control = straight_control(median_length)
    picks = [Pick("straight", control, "control", 0, 0.0)]
    for index, pick in enumerate(chosen, start=1):
        turns = f"{pick.turns} turn{'' if pick.turns == 1 else 's'}"
        name = f"road {index:02d} ({turns}, {pick.total_turning_deg:.0f}° total turning)"
        picks.append(Pick(name, pick.road, pick.source, pick.turns, pick.total_turning_deg))
    limits = Limits(oob_tolerance=config.oob_tolerance, record_variables=config.record_variables)
    seeds = [config.seed * 1000 + index for index in range(len(picks))]
    runs: dict[str, list[Run]] = {}
    for label, path in config.models.items():
        log(f"driving {label} on {len(picks)} roads")
        runs[label] = drive_many([p.road for p in picks], load(path), seeds=seeds, limits=limits)
    meta = {
        "seed": config.seed,
        "preset": config.preset,
        "population": population,
        "generations": generations,
        "evaluations_per_model": population * generations,
        "oob_tolerance": config.oob_tolerance,
        "candidates": len(candidates),
        "pass_rates": pass_rates(picks, runs),
    }
    timing = {"elapsed_seconds": round(time.monotonic() - started, 1)}
    return ExperimentResult(picks, runs, searches, meta, timing)


def write_summary(result: ExperimentResult, out: Path) -> Path:
    """``experiment.json``: the picks (features, source) and every model's verdict on each;
    the wall-clock time in a ``timing`` block (as in ``summary.json``), the rest a function
    of the configuration."""
    from pytest_enps.search.outputs import write_json

    document = {
        **result.meta,
        "timing": result.timing,
        "roads": [
            {
                "label": pick.label,
                "source": pick.source,
                "turns": pick.turns,
                "total_turning_deg": round(pick.total_turning_deg, 3),
                "length": round(pick.road.length, 6),
                "curved": pick.curved,
                "outcomes": {
                    label: {"outcome": runs[i].outcome, "description": runs[i].description}
                    for label, runs in result.runs.items()
                },
            }
            for i, pick in enumerate(result.picks)
        ],
    }
    out.mkdir(parents=True, exist_ok=True)
    path = out / "experiment.json"
    write_json(path, document)  # every number here is finite: counts, features, lengths
    return path
