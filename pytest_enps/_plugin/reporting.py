"""The HTML report of a pytest session (``--enps-report DIR``, default ``reports/``).

Workers (or a plain run) attach plain data to each failing test's report: per failing road the
model, verdict, road JSON, replay command, the run itself (:meth:`Run.to_dict`) and the road
Hypothesis started shrinking from.  The controller collects every test's outcome per model and
writes the report once, at the end of the session; the terminal summary names it.  With
pytest-html and ``--html``, failing tests also carry extras: the road plot, the run JSON, links.
"""

from __future__ import annotations

import base64
import hashlib
import json
import os
import re
import shlex
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

if TYPE_CHECKING:
    from pytest_enps._plugin.driver import DriveRecord
    from pytest_enps._plugin.settings import EnpsSettings
    from pytest_enps.report import TestResult
    from pytest_enps.roads import Road
    from pytest_enps.sim import Run

__all__ = ["ReportWriter", "case_data", "closest_data", "html_extras", "row_name", "slug_of"]

_DISABLED = ("none", "off", "no", "false")
_HYPOTHESIS_SHRUNK = "Hypothesis shrank the first failing road it drew (left) to this one (right)."


def row_name(nodeid: str, model_id: str) -> str:
    """The table row of a test: its node id without the model's parameter id (the model is the
    column); for the built-in suite of ``pytest MODEL.pep``, the item name."""
    path, _, name = nodeid.partition("::")
    if path.endswith(".pep"):
        return name
    base, bracket, params = nodeid.partition("[")
    if not bracket:
        return nodeid
    params = params.removesuffix("]")
    for rest in (params.removeprefix(f"{model_id}-"), params.removesuffix(f"-{model_id}")):
        if rest != params:
            return f"{base}[{rest}]"
    return base if params == model_id else nodeid


def slug_of(nodeid: str, model_id: str, road_json: str) -> str:
    """The failure page's name: test, model and road (the same on workers and controller)."""
    from pytest_enps.report import case_slug

    digest = hashlib.sha256(road_json.encode()).hexdigest()[:8]
    return case_slug(row_name(nodeid, model_id), model_id, digest)


def case_data(
    record: DriveRecord,
    run: Run | None,
    original: DriveRecord | None,
    shrink: tuple[str, list[str]] | None = None,
) -> dict[str, Any]:
    """What a failure page needs, as plain (xdist-serialisable) data; ``original`` is the road
    Hypothesis started shrinking from, ``shrink`` a search minimisation's (road JSON, steps)."""
    if shrink is not None:
        return {**case_data(record, run, None), "original_road_json": shrink[0],
                "shrink_steps": shrink[1]}  # fmt: skip
    return {
        "model": record.model_id,
        "model_path": record.model_path,
        "outcome": record.outcome,
        "description": record.description,
        "road_json": record.road_json,
        "road_file": record.corpus_file,
        "replay": record.replay,
        "run": None if run is None else run.to_dict(),
        "original_road_json": (
            original.road_json if original is not None and original != record else None
        ),
    }


_CLOSEST_POINTS = 400  # of a closest call's trajectory shipped: plenty for a thumbnail


def closest_data(record: DriveRecord, run: Run, road: Any) -> dict[str, Any]:
    """A passing test's closest call (its drive with the least clearance) as plain data:
    the report shows the one nearest a border when nothing failed (``road``: a road or a
    scenario, located on the road it drives)."""
    import numpy as np

    from pytest_enps.report.closest import nearest_border
    from pytest_enps.search.objectives import run_badness

    keep = np.unique(np.linspace(0, len(run.poses) - 1, _CLOSEST_POINTS).round().astype(int))
    where = nearest_border(_drawn(road), run)
    return {
        "model": record.model_id,
        "road_json": record.road_json,
        "road_file": record.corpus_file,
        "replay": record.replay,
        "clearance": run.min_clearance,
        "badness": run_badness(run),
        "path": run.poses[keep, :2].tolist() if len(run.poses) else [],
        "where": list(where) if where is not None else None,
    }


def report_dir(config: pytest.Config) -> Path | None:
    """Where the report goes: ``--enps-report``/``enps_report`` or ``reports/`` under the root
    directory; None when switched off (``--enps-report none``: the bare word, not a folder
    that happens to be called ``none``)."""
    from pytest_enps._plugin.session import SETTINGS

    raw = config.getoption("enps_report", None) or config.getini("enps_report")
    if isinstance(raw, str) and raw.strip().lower() in _DISABLED:
        return None
    return config.stash[SETTINGS].report or config.rootpath / "reports"


def _check_destination(out: Path, explicit: bool) -> None:
    """A report folder that cannot be written is a usage error now, not a traceback after
    every test ran.  A chosen folder is created here; the default one only when there is a
    report to put in it (a project without lane-keeping tests keeps its folders as they are)."""
    from pytest_enps.errors import EnpsInputError
    from pytest_enps.report.files import check_folder, prepare_folder

    try:
        if explicit:
            prepare_folder(out)
        else:
            check_folder(out)
    except EnpsInputError as error:
        raise pytest.UsageError(f"pytest-enps: report folder: {error}") from None


def _crash_line(report: pytest.TestReport) -> str:
    """pytest's one-line reason of a failure (``RuntimeError: boom``)."""
    crash = getattr(report.longrepr, "reprcrash", None)
    message = getattr(crash, "message", None) or report.longreprtext.strip().splitlines()[-1:]
    text = message if isinstance(message, str) else " ".join(message)
    line = text.strip().splitlines()[0] if text.strip() else "failed"
    return line if len(line) <= 160 else line[:159] + "…"


def _road(road_json: str) -> Any:
    """The road (or scenario: its document in the corpus) a case drove."""
    from pytest_enps.roads.formats.project import project_road
    from pytest_enps.scenarios.io import is_scenario_document, scenario_of_document

    document = json.loads(road_json)
    if is_scenario_document(document):
        return scenario_of_document(Path("road.json"), document)
    return project_road(Path("road.json"), document, None, 1.0)


def _drawn(item: Any) -> Any:
    """The road a report draws for a road or scenario (obstacles: :func:`_obstacles`)."""
    return getattr(item, "driven_road", item)


def _obstacles(item: Any) -> Any:
    return item.solids() if hasattr(item, "solids") else ()


def _scenario(item: Any) -> Any:
    """The scenario a case drove, for its page; None for a plain road."""
    return item if hasattr(item, "solids") else None


def html_extras(config: pytest.Config, nodeid: str, cases: list[dict[str, Any]]) -> list[Any]:
    """pytest-html extras for a failing test (only with ``--html``): per road the plot as a
    base64 SVG image, the run JSON, and links to the report page and the road file."""
    html_path = config.getoption("htmlpath", None)
    if not html_path:
        return []
    from pytest_html import extras

    from pytest_enps.report.colours import model_colours
    from pytest_enps.report.roadplot import road_figure
    from pytest_enps.report.svg import svg_text
    from pytest_enps.sim.run import Run

    html_dir = Path(html_path).resolve().parent
    out = report_dir(config)
    found: list[Any] = []
    for case in cases:
        runs = {case["model"]: Run.from_dict(case["run"])} if case["run"] else {}
        road = _road(case["road_json"])
        figure = road_figure(_drawn(road), runs, model_colours(runs), size=3.6,
                             obstacles=_obstacles(road))  # fmt: skip
        svg = svg_text(figure, "html-extra")
        found.append(extras.svg(base64.b64encode(svg.encode()).decode(), name="road"))
        if case["run"]:
            found.append(extras.json(case["run"], name=f"run of {case['model']}"))
        if out is not None:
            slug = slug_of(nodeid, case["model"], case["road_json"])
            page = out / "cases" / f"{slug}.html"
            found.append(extras.url(os.path.relpath(page, html_dir), name="report page"))
        found.append(extras.url(os.path.relpath(case["road_file"], html_dir), name="road file"))
    return found


def _with_road(replay: str, planned: str, written: Path) -> str:
    """The driver's ``enps drive`` command with the road file it would have written on a
    failure (``planned``) swapped for the file the report writes; "" for another command
    (world options replayed from Python)."""
    from pytest_enps._plugin.driver import short_path

    words = shlex.split(replay)
    if words[:2] != ["enps", "drive"] or "--road" not in words:
        return ""
    at = words.index("--road") + 1
    if Path(words[at]).resolve() != Path(planned).resolve():
        return ""
    words[at] = short_path(written)
    return shlex.join(words)


def _what_failed(case: dict[str, Any]) -> tuple[str, str]:
    """A failing road's cell text and page verdict: what the test's property said (its
    assertion's first line) beside the drive's verdict; a drive that passed and broke the
    property is ``PASS, property failed``."""
    said = str(case.get("property") or "")
    if case["outcome"] == "PASS":
        return f"PASS, property failed: {said or 'the test failed on this run'}", (
            "PASS, property failed"
        )
    drive = str(case["description"] or case["outcome"])
    return (f"{drive}: {said}" if said else drive), str(case["outcome"])


def _example(longrepr: str) -> str | None:
    """Hypothesis's falsifying example (with its notes) from a failure's text."""
    match = re.search(r"^.*(Falsifying example|Failing test case).*$", longrepr, flags=re.MULTILINE)
    if match is None:
        return None
    return longrepr[match.start() :].strip() or None


class ReportWriter:
    """Collects every lane-keeping test's outcome; writes the report at the end of the session.
    Registered on the xdist controller (or a plain run) only."""

    def __init__(self, config: pytest.Config, out: Path, explicit: bool) -> None:
        _check_destination(out, explicit)
        self.config = config
        self.out = out
        self.explicit = explicit  # an explicit --enps-report writes even without enps tests
        self.started = time.monotonic()
        self.results: list[TestResult] = []
        self.models: dict[str, Path] = {}
        self.written: Path | None = None
        self.problem: str | None = None  # why the report could not be written
        self.searches: list[tuple[str, str]] = []  # (test and model, campaign folder)
        self.closest: list[tuple[str, dict[str, Any]]] = []  # (row, a passing test's closest)

    @property
    def settings(self) -> EnpsSettings:
        from pytest_enps._plugin.session import SETTINGS

        return self.config.stash[SETTINGS]

    def pytest_runtest_logreport(self, report: pytest.TestReport) -> None:
        properties = dict(report.user_properties)
        model = getattr(report, "enps_model", None)
        if model is None or report.skipped:
            return
        if report.when != "call":
            if report.failed:  # a fixture or teardown error: pytest's ERROR, in its cell
                self._add_plain(report, str(model), "ERROR", _crash_line(report))
            return
        model = str(model)
        row = row_name(report.nodeid, model)
        campaign = getattr(report, "enps_search", None)
        if campaign:
            self.searches.append((f"{row}, {model}", campaign))
        cases: list[dict[str, Any]] = getattr(report, "enps_cases", [])
        for case in cases:
            if case.get("model_path"):
                self.models.setdefault(case["model"], Path(case["model_path"]))
        path = getattr(report, "enps_model_path", None)
        if path:
            self.models.setdefault(model, Path(path))
        if report.passed:
            self._add_plain(report, model, "PASS", "")
            closest = getattr(report, "enps_closest", None)
            if closest:
                self.closest.append((row, closest))
        elif not cases:  # failed without a failing road to show (before or after driving)
            progress = properties.get("enps_progress")
            detail = _crash_line(report)
            if progress is not None:
                detail = f"{float(str(progress)):.0%}: {detail}"
            self._add_plain(report, model, "FAIL", detail)
        else:
            example = _example(report.longreprtext)
            for case in cases:
                self.results.append(self._failure(report.nodeid, row, case, example))

    def _add_plain(self, report: pytest.TestReport, model: str, status: str, detail: str) -> None:
        from pytest_enps.report import TestResult

        self.results.append(TestResult(row_name(report.nodeid, model), model, status, detail))

    def _others(self, road: Road, failing: str, seed: int) -> dict[str, Run]:
        """The other configured models driven on the failing road (same seed, binding,
        weights and tolerance as their tests), so the page compares them as Figure 1 does."""
        from pytest_enps.errors import EnpsError
        from pytest_enps.sim import Limits, drive
        from pytest_enps.sim.bindings import binding_for

        settings = self.settings
        limits = Limits(oob_tolerance=settings.oob_tolerance, record_variables=True)
        runs = {}
        for ident, model in zip(settings.model_ids, settings.models, strict=True):
            if ident == failing:
                continue
            try:
                binding = binding_for(model.path, settings.binding, settings.weights)
                runs[ident] = drive(road, model, binding=binding, seed=seed, limits=limits)
            except EnpsError:  # a model that cannot drive this road: its own test says so
                continue
        return runs

    def _failure(self, nodeid: str, row: str, case: dict[str, Any], example: str | None) -> Any:
        from pytest_enps.report import Case, Shrink, TestResult, model_colours
        from pytest_enps.sim.run import Run

        road = _road(case["road_json"])
        runs = {case["model"]: Run.from_dict(case["run"])} if case["run"] else {}
        seed = int(case["run"]["seed"]) if case["run"] else self.settings.seed
        runs.update(self._others(road, case["model"], seed))  # the failing model first: zoom
        original = case.get("original_road_json")
        status = case["outcome"] if case["outcome"] != "PASS" else "FAIL"
        detail, verdict = _what_failed(case)
        location = [f"defined at {case['location']}"] if case.get("location") else []
        page = Case(
            slug=slug_of(nodeid, case["model"], case["road_json"]),
            title=f"{row} on {case['model']}",
            road=_drawn(road), runs=runs, example=example, scenario=_scenario(road),
            notes=[f"test {nodeid}", *location, f"road file {case['road_file']}"],
            failure=case.get("failure"),
            replay=[case["replay"]],
            shrink=(
                Shrink(
                    _drawn(_road(original)), tuple(case.get("shrink_steps", ())),
                    _HYPOTHESIS_SHRUNK,
                )
                if original
                else None
            ),
            colours=model_colours(dict.fromkeys([*self.settings.model_ids, *runs])),
            verdict=verdict,
        )  # fmt: skip
        return TestResult(row, case["model"], status, detail, page)

    @pytest.hookimpl(trylast=True)
    def pytest_sessionfinish(self, session: pytest.Session) -> None:
        if not self.results and not self.explicit:
            return  # no lane-keeping test ran: leave the project's folders alone
        from pytest_enps.errors import EnpsError
        from pytest_enps.report.files import os_error_line

        try:
            self.written = self._write(session)
        except EnpsError as error:  # a campaign folder that is no longer readable, say
            self.problem = str(error).splitlines()[0]
        except OSError as error:  # the folder went away or the disk filled up
            self.problem = os_error_line(error, self.out)

    def _write(self, session: pytest.Session) -> Path:
        from pytest_enps.report import load_search_run, write_test_report
        from pytest_enps.report.metaline import generated_line
        from pytest_enps.report.page import plural
        from pytest_enps.report.search import campaign_times

        settings = self.settings
        models = {i: Path(m.path) for i, m in zip(settings.model_ids, settings.models, strict=True)}
        meta = {
            "command": " ".join(["pytest", *self.config.invocation_params.args]),
            "seed": settings.seed,
            "search budget": f"{settings.budget_name} ({plural(settings.budget, 'evaluation')})",
            "OOB tolerance": settings.oob_tolerance,
            "exit status": int(session.exitstatus),
        }
        duration = time.monotonic() - self.started
        # xdist delivers reports in completion order: sort so every run gives the same page
        # (tests by name, models in option order, then by name)
        rank = {model: i for i, model in enumerate(settings.model_ids)}
        results = sorted(self.results, key=lambda r: (
            r.test, rank.get(r.model, len(rank)), r.model, r.case.slug if r.case else "",
        ))  # fmt: skip
        campaigns = [
            load_search_run(folder, name)
            for name, folder in sorted(self.searches)
            if (Path(folder) / "summary.json").is_file()
        ]
        return write_test_report(
            self.out, results, models={**models, **dict(sorted(self.models.items()))}, meta=meta,
            generated=generated_line(campaign_times(campaigns), duration=duration),
            searches=campaigns, driven=self._driven(),
        )  # fmt: skip

    def _driven(self) -> list[Any]:
        """The tests' closest calls, nearest a border first (then by test and model: the
        same page whatever order xdist delivered them in)."""
        import numpy as np

        from pytest_enps.report.closest import CLOSEST_ROAD, DrivenCall

        road_file = self.out / CLOSEST_ROAD
        calls = []
        for row, data in self.closest:
            calls.append(DrivenCall(
                test=row, model=data["model"], road=_drawn(_road(data["road_json"])),
                road_json=data["road_json"], clearance=float(data["clearance"]),
                badness=float(data["badness"]),
                path=np.array(data["path"], dtype=float).reshape(-1, 2),
                where=tuple(data["where"]) if data["where"] else None,
                replay=_with_road(data["replay"], data["road_file"], road_file),
            ))  # fmt: skip
        return sorted(calls, key=lambda c: (c.clearance, c.test, c.model))

    @pytest.hookimpl(trylast=True)  # after the corpus lines
    def pytest_terminal_summary(self, terminalreporter: Any) -> None:
        if self.written is not None:
            terminalreporter.write_line(f"pytest-enps: HTML report written to {self.written}")
        elif self.problem is not None:
            terminalreporter.write_line(
                f"pytest-enps: could not write the HTML report: {self.problem}", yellow=True
            )
