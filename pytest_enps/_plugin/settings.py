"""The plugin's settings: command-line options, each mirrored by an ini key (CLI wins)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

from pytest_enps.errors import EnpsError
from pytest_enps.psystem import Model, load

__all__ = ["BUDGET_PRESETS", "DEFAULT_BUDGET", "EnpsSettings", "add_options", "read_settings"]

# Named search budgets, in closed-loop evaluations.  `paper` is the paper's NSGA-II set-up:
# population 100 x 75 generations.
BUDGET_PRESETS = {"quick": 200, "thorough": 1_000, "paper": 7_500}
DEFAULT_BUDGET = "quick"

# (option, ini key, help, kind); kind is how the ini value is typed and read
_OPTIONS: list[tuple[str, str, str, str]] = [
    ("--enps-model", "enps_models", "ENPS model (.pep) to test; repeat for several", "paths"),
    ("--enps-weights", "enps_weights", "Weights.txt-style file with the model's constants", "path"),
    ("--enps-binding", "enps_binding", "TOML binding: sensors -> variables -> motors", "path"),
    ("--enps-seed", "enps_seed", "seed of every random source (default 0)", "int"),
    (
        "--enps-oob-tolerance",
        "enps_oob_tolerance",
        "fraction of the robot's footprint allowed off the road (default 0)",
        "float",
    ),
    (
        "--enps-search-budget",
        "enps_search_budget",
        f"search budget: a number of evaluations or one of {', '.join(BUDGET_PRESETS)}",
        "budget",
    ),
    (
        "--enps-workers",
        "enps_workers",
        "worker processes for searches (default: one per core)",
        "int",
    ),
    (
        "--enps-scheduler",
        "enps_scheduler",
        "dask.distributed scheduler address for searches",
        "str",
    ),
    ("--enps-corpus", "enps_corpus", "folder of minimal failing roads, replayed first", "path"),
    (
        "--enps-report",
        "enps_report",
        "folder for the HTML report (default reports/; 'none' writes none)",
        "path",
    ),
]


@dataclass(frozen=True)
class EnpsSettings:
    models: tuple[Model, ...] = ()
    model_ids: tuple[str, ...] = ()
    weights: Path | None = None
    binding: Path | None = None
    seed: int = 0
    oob_tolerance: float = 0.0
    budget: int = BUDGET_PRESETS[DEFAULT_BUDGET]
    budget_name: str = DEFAULT_BUDGET
    workers: int | None = None
    scheduler: str | None = None
    corpus: Path | None = None
    report: Path | None = None
    extra: dict[str, Any] = field(default_factory=dict)


def add_options(parser: pytest.Parser) -> None:
    group = parser.getgroup("enps", "lane-keeping tests of ENPS controllers (pytest-enps)")
    for option, ini, help_text, kind in _OPTIONS:
        dest = ini.removesuffix("s") if kind == "paths" else ini
        if kind == "paths":
            group.addoption(
                option, action="append", default=[], dest=dest, metavar="PATH", help=help_text
            )
            parser.addini(ini, f"{help_text} (ini)", type="paths", default=[])
        else:
            metavar = {
                "path": "PATH",
                "int": "N",
                "float": "FRACTION",
                "budget": "BUDGET",
                "str": "ADDRESS",
            }[kind]
            group.addoption(option, dest=dest, default=None, metavar=metavar, help=help_text)
            parser.addini(ini, f"{help_text} (ini)", default=None)


def read_settings(config: pytest.Config) -> EnpsSettings:
    """Options over ini values over defaults; bad values are a :class:`pytest.UsageError`."""
    raw: dict[str, Any] = {}
    for option, ini, _, kind in _OPTIONS:
        dest = ini.removesuffix("s") if kind == "paths" else ini
        value = config.getoption(dest)
        if kind == "paths":
            cli = [config.invocation_params.dir / p for p in value]
            raw[ini] = cli or list(config.getini(ini))
            continue
        source = option
        if value is None:
            value, source = config.getini(ini), ini
        raw[ini] = None if value in (None, "") else _convert(kind, str(value), source, config)
    models = tuple(_load(path) for path in raw["enps_models"])
    budget, budget_name = raw["enps_search_budget"] or (
        BUDGET_PRESETS[DEFAULT_BUDGET],
        DEFAULT_BUDGET,
    )
    return EnpsSettings(
        models=models,
        model_ids=model_ids([Path(m.path) for m in models], config.invocation_params.dir),
        weights=raw["enps_weights"],
        binding=raw["enps_binding"],
        seed=raw["enps_seed"] if raw["enps_seed"] is not None else 0,
        oob_tolerance=raw["enps_oob_tolerance"] or 0.0,
        budget=budget,
        budget_name=budget_name,
        workers=raw["enps_workers"],
        scheduler=raw["enps_scheduler"],
        corpus=raw["enps_corpus"],
        report=raw["enps_report"],
    )


def _convert(kind: str, text: str, source: str, config: pytest.Config) -> Any:
    try:
        if kind == "int":
            return int(text)
        if kind == "float":
            value = float(text)
            if not 0.0 <= value <= 1.0:
                raise ValueError
            return value
        if kind == "budget":
            if text in BUDGET_PRESETS:
                return BUDGET_PRESETS[text], text
            count = int(text)
            if count < 1:
                raise ValueError
            return count, str(count)
        if kind == "path":
            return config.invocation_params.dir / text
        return text
    except ValueError:
        expected = {
            "int": "a whole number",
            "float": "a fraction between 0 and 1",
            "budget": f"a positive number of evaluations or one of {', '.join(BUDGET_PRESETS)}",
        }[kind]
        raise pytest.UsageError(f"{source}: expected {expected}, got {text!r}") from None


def _load(path: Path) -> Model:
    try:
        return load(path)
    except EnpsError as error:
        message = getattr(error, "one_line", str(error))
        raise pytest.UsageError(f"pytest-enps: {message}") from None


def model_ids(paths: list[Path], base: Path) -> tuple[str, ...]:
    """Test ids for the models: the file stem, or where stems clash the path relative to
    ``base`` without the suffix (``m2``, ``other/m2``); the same file twice gets ``-N``."""
    stems = [p.stem for p in paths]

    def relative(p: Path) -> str:
        try:
            return p.resolve().relative_to(base.resolve()).with_suffix("").as_posix()
        except ValueError:
            return p.resolve().with_suffix("").as_posix()

    ids = [relative(p) if stems.count(p.stem) > 1 else p.stem for p in paths]
    return tuple(f"{x}-{i}" if ids.count(x) > 1 else x for i, x in enumerate(ids))
