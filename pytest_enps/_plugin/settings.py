"""The plugin's settings: command-line options, each mirrored by an ini key (CLI wins).

Every value is checked here, at configure time, so a bad one stops pytest with a one-line
:class:`pytest.UsageError` naming the option (or ini key) and the value, before any test runs.
Relative paths are resolved where the user wrote them: an option's against the invocation
folder, an ini value's against the ini file's folder; the default corpus and report folders
live beside the ini file (or in the invocation folder without one), never in a root directory
pytest may have guessed from the arguments (``/`` for a model given by absolute path).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

from pytest_enps.errors import EnpsError, EnpsInputError
from pytest_enps.files import check_input_file, check_output_path, read_input_bytes
from pytest_enps.psystem import Model, load
from pytest_enps.values import (
    EVALUATIONS,
    FRACTION,
    SEED,
    WORKERS,
    Real,
    Whole,
    check_scheduler_address,
    shown,
)

__all__ = [
    "BUDGET_PRESETS",
    "DEFAULT_BUDGET",
    "EnpsSettings",
    "add_options",
    "budget_of",
    "model_ids",
    "read_settings",
]

# Named search budgets, in closed-loop evaluations.  `paper` is the paper's NSGA-II set-up:
# population 100 x 75 generations.
BUDGET_PRESETS = {"quick": 200, "thorough": 1_000, "paper": 7_500}
DEFAULT_BUDGET = "quick"

# (option, ini key, help, kind); kind is how the value is typed, read and checked
_OPTIONS: list[tuple[str, str, str, str]] = [
    ("--enps-model", "enps_models", "ENPS model (.pep) to test; repeat for several", "paths"),
    ("--enps-weights", "enps_weights", "Weights.txt-style file with the model's constants", "file"),
    ("--enps-binding", "enps_binding", "TOML binding: sensors -> variables -> motors", "file"),
    ("--enps-seed", "enps_seed", "seed of every random source (default 0)", "seed"),
    (
        "--enps-oob-tolerance",
        "enps_oob_tolerance",
        "fraction of the robot's footprint allowed off the road (default 0)",
        "fraction",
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
        "workers",
    ),
    (
        "--enps-scheduler",
        "enps_scheduler",
        "dask.distributed scheduler address for searches",
        "str",
    ),
    ("--enps-corpus", "enps_corpus", "folder of minimal failing roads, replayed first", "folder"),
    (
        "--enps-report",
        "enps_report",
        "folder for the HTML report (default reports/; 'none' writes none)",
        "path",
    ),
    (
        "--enps-builtin",
        "enps_builtin",
        "yes (default): each --enps-model also runs the built-in lane-keeping suite "
        "when no test paths are named; no: only your own tests",
        "switch",
    ),
    (
        "--enps-collect-pep",
        "enps_collect_pep",
        "yes (default): a folder named on the command line collects its .pep files as "
        "built-in suites; no: never",
        "switch",
    ),
    (
        "--enps-require-model",
        "enps_require_model",
        "no model given is a usage error (for CI), not skipped tests",
        "flag",
    ),
]
_METAVARS = {"file": "PATH", "folder": "DIR", "path": "DIR", "seed": "N", "workers": "N",
             "fraction": "FRACTION", "budget": "BUDGET", "str": "ADDRESS",
             "switch": "yes|no"}  # fmt: skip
_SWITCH = {"yes": True, "true": True, "on": True, "1": True,
           "no": False, "false": False, "off": False, "0": False}  # fmt: skip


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
    corpus: Path = Path("enps-corpus")
    # the report folder, default included (`none` switches it off); `report_given` says whether
    # the user chose it (an explicit report is written even when no lane-keeping test ran)
    report: Path = Path("reports")
    report_given: bool = False
    # `pytest MODEL.pep` suites given on the command line: resolved path -> (id, content hash);
    # ids are unique across these and `models`, so two same-named files never share a column
    suites: dict[Path, tuple[str, str]] = field(default_factory=dict)
    # the built-in suite of each --enps-model (`--enps-builtin`), `pytest DIR` collecting the
    # `.pep` files below DIR (`--enps-collect-pep`), no model an error (`--enps-require-model`)
    builtin: bool = True
    collect_pep: bool = True
    require_model: bool = False
    # whether test paths were named on the command line (else pytest collects its testpaths or
    # the invocation folder, and every --enps-model adds its built-in suite to what it collects)
    paths_named: bool = False

    def __repr__(self) -> str:
        # short: tests print their fixtures' values (a model's full repr is ~50 kB)
        return (
            f"EnpsSettings(models={list(self.model_ids)}, seed={self.seed}, "
            f"oob_tolerance={self.oob_tolerance}, budget={self.budget_name!r})"
        )


def add_options(parser: pytest.Parser) -> None:
    group = parser.getgroup("enps", "lane-keeping tests of ENPS controllers (pytest-enps)")
    for option, ini, text, kind in _OPTIONS:
        help_text = f"{text} ({_NUMBERS[kind].range_text()})" if kind in _NUMBERS else text
        if kind == "paths":
            group.addoption(option, action="append", default=[], dest=_dest(ini, kind),
                            metavar="PATH", help=help_text)  # fmt: skip
            parser.addini(ini, f"{help_text} (ini)", type="paths", default=[])
        elif kind == "flag":
            group.addoption(option, action="store_const", const="yes", dest=ini, default=None,
                            help=help_text)  # fmt: skip
            parser.addini(ini, f"{help_text} (ini: yes or no)", default=None)
        else:
            group.addoption(option, dest=ini, default=None, metavar=_METAVARS[kind],
                            help=help_text)  # fmt: skip
            parser.addini(ini, f"{help_text} (ini)", default=None)


def _dest(ini: str, kind: str) -> str:
    return ini.removesuffix("s") if kind == "paths" else ini


def default_base(config: pytest.Config) -> Path:
    """Where ini values and the default folders are relative to: the ini file's folder, or
    the invocation folder when there is no ini file."""
    return config.inipath.parent if config.inipath else config.invocation_params.dir


def read_settings(config: pytest.Config) -> EnpsSettings:
    """Options over ini values over defaults; bad values are a :class:`pytest.UsageError`."""
    raw: dict[str, Any] = {}
    for option, ini, _, kind in _OPTIONS:
        value = config.getoption(_dest(ini, kind))
        if kind == "paths":  # pytest resolves ini `paths` against the ini file itself
            cli = [config.invocation_params.dir / p for p in value]
            raw[ini] = cli or list(config.getini(ini))
            continue
        source, base = option, config.invocation_params.dir
        if value is None:
            value, source, base = config.getini(ini), ini, default_base(config)
        # an empty ini value is unset; an empty option (`--enps-seed=$UNSET`) is refused
        unset = value is None or (value == "" and source == ini)
        raw[ini] = None if unset else _convert(kind, str(value), source, base)
    models = tuple(_load(path) for path in raw["enps_models"])
    for model in models:
        _check_binding(model, raw)
    budget, budget_name = raw["enps_search_budget"] or (
        BUDGET_PRESETS[DEFAULT_BUDGET],
        DEFAULT_BUDGET,
    )
    paths = [Path(m.path) for m in models]
    ids = model_ids(paths, config.invocation_params.dir)
    base = default_base(config)
    builtin = raw["enps_builtin"] is not False
    paths_named = config.args_source is pytest.Config.ArgsSource.ARGS
    require = raw["enps_require_model"] is True
    return EnpsSettings(
        models=models,
        model_ids=ids,
        weights=raw["enps_weights"],
        binding=raw["enps_binding"],
        seed=raw["enps_seed"] if raw["enps_seed"] is not None else 0,
        oob_tolerance=raw["enps_oob_tolerance"] or 0.0,
        budget=budget,
        budget_name=budget_name,
        workers=raw["enps_workers"],
        scheduler=raw["enps_scheduler"],
        corpus=raw["enps_corpus"] or base / "enps-corpus",
        report=raw["enps_report"] or base / "reports",
        report_given=raw["enps_report"] is not None,
        suites=_suites(config, paths, ids, builtin and not paths_named),
        builtin=builtin,
        collect_pep=raw["enps_collect_pep"] is not False,
        require_model=require,
        paths_named=paths_named,
    )


def _suites(
    config: pytest.Config, paths: list[Path], ids: tuple[str, ...], builtin: bool
) -> dict[Path, tuple[str, str]]:
    """The built-in suites with their ids and hashes: the ``.pep`` files on the command line
    (``pytest MODEL.pep``), and with ``builtin`` every ``--enps-model``; a file also given as
    ``--enps-model`` keeps that id (and runs once); the others get ids unique among all."""
    given = [config.invocation_params.dir / arg.split("::")[0] for arg in config.args]
    given += paths if builtin else []
    known = {p.resolve(): i for p, i in zip(paths, ids, strict=True)}
    suites = []
    for path in given:
        if path.suffix == ".pep" and path.is_file() and path.resolve() not in suites:
            suites.append(path.resolve())
    new = [p for p in suites if p not in known]
    all_ids = model_ids([*paths, *new], config.invocation_params.dir)
    known.update(zip(new, all_ids[len(paths) :], strict=True))
    return {p: (known[p], _digest(p)) for p in suites}


def _digest(path: Path) -> str:
    try:
        return hashlib.sha256(read_input_bytes(path)).hexdigest()[:12]
    except EnpsError as error:
        raise pytest.UsageError(f"pytest-enps: {error}") from None


def budget_of(value: int | str) -> tuple[int, str]:
    """A budget as (evaluations, name): a preset name or a plain decimal number of
    evaluations in :data:`~pytest_enps.values.EVALUATIONS`' range."""
    if isinstance(value, str) and value in BUDGET_PRESETS:
        return BUDGET_PRESETS[value], value
    text = str(value) if isinstance(value, int | str) and not isinstance(value, bool) else ""
    try:
        count = EVALUATIONS.parse(text)
    except EnpsInputError:
        raise EnpsInputError(
            f"expected {EVALUATIONS.describe()} (evaluations) or one of "
            f"{', '.join(BUDGET_PRESETS)}, got {shown(str(value))}"
        ) from None
    return count, str(count)


# kind -> the numbers it takes, read as `enps` reads its options (pytest_enps.values)
_NUMBERS: dict[str, Whole | Real] = {"seed": SEED, "workers": WORKERS, "fraction": FRACTION}


def _convert(kind: str, text: str, source: str, base: Path) -> Any:
    """The typed value of option (or ini key) ``source``; relative paths against ``base``.
    Every check here is the one ``enps`` makes of its own options, so a value means the
    same in both; files are checked without being opened (a FIFO would block)."""
    if not text:
        raise pytest.UsageError(f"{source}: an empty value")
    try:
        if kind == "budget":
            return budget_of(text)
        if kind in _NUMBERS:
            return _NUMBERS[kind].parse(text)
        if kind == "str":
            return check_scheduler_address(text)
        if kind in ("switch", "flag"):
            if text.lower() not in _SWITCH:
                raise EnpsInputError(f"expected yes or no, got {shown(text)}")
            return _SWITCH[text.lower()]
        path = base / text
        if kind == "file":
            return check_input_file(path)
        return check_output_path(path, folder=True)
    except EnpsError as error:
        message = getattr(error, "one_line", str(error))
        raise pytest.UsageError(f"{source}: {message}") from None


def _check_binding(model: Model, raw: dict[str, Any]) -> None:
    """Read the binding and weights the model will run with (``--enps-binding`` or the
    ``MODEL.toml`` beside it, ``--enps-weights``), so a bad one is a usage error now, not a
    failure of every test later."""
    from pytest_enps.sim.bindings import binding_for

    try:
        binding_for(model.path, raw["enps_binding"], raw["enps_weights"])
    except EnpsError as error:
        message = getattr(error, "one_line", str(error))
        raise pytest.UsageError(f"pytest-enps: {message}") from None


def _load(path: Path) -> Model:
    try:
        return load(check_input_file(path))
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
