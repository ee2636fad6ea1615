"""Minimal failing scenarios: a failing scenario made as simple as it can be while it still
fails the same way.

Greedy and deterministic, as the road minimiser (:mod:`.shrink`) it reuses: list every single
simplification step of the current scenario in a fixed order, keep those that give a valid,
strictly simpler scenario, run them in order (in small batches) and move to the first that
still fails the same way; stop when none does, so the result is locally minimal by
construction (no single step of it still fails).  The steps, in order:

1. drop each obstacle;
2. shrink each obstacle: every size to half (whole millimetres), then 1 mm less;
3. square each box to the road (angle 0, then half its angle), then move each obstacle out of
   the way: to its border, halfway there, 1 mm nearer;
4. reset each perturbation to its default, then halve its distance from the default (in whole
   quanta of :data:`QUANTA`, towards ``perturbations.SIMPLEST``), then one quantum nearer;
5. simplify the road (:func:`.shrink.simplifications`: the same obstacles, placed by fraction
   of the road, and perturbations on the simpler road).

Each step lowers (obstacles, total obstacle size, total angle, total gap to the borders,
perturbations, their distance from the defaults, the road's complexity) in that order, on
grids of whole quanta, so the loop ends.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsInputError, EnpsOutputError
from pytest_enps.roads import Road
from pytest_enps.scenarios import (
    NO_PERTURBATIONS,
    Box,
    Cylinder,
    Perturbations,
    Placed,
    Scenario,
    validate_scenario,
)
from pytest_enps.scenarios.perturbations import SIMPLEST
from pytest_enps.search.evaluation import Episode, Evaluator, SimEvaluator
from pytest_enps.search.objectives import failure_kind
from pytest_enps.search.scenario_genome import FAULT_GRID
from pytest_enps.search.shrink import _genome_of, check_seed, simplifications

__all__ = [
    "QUANTA",
    "MinimisedScenario",
    "minimise_failures",
    "minimise_scenario",
    "minimise_scenario_by",
    "scenario_counterexample_document",
    "scenario_steps",
]

_MM = 0.001
_ANGLE = 0.01  # rad
#: Per perturbation: the grid halving and easing move it on, towards ``SIMPLEST`` (the
#: scenario genome's, so a value a campaign found lies on it).
QUANTA = FAULT_GRID
_SIZES = {Box: ("length", "width"), Cylinder: ("radius",)}


@dataclass(frozen=True)
class MinimisedScenario:
    """A scenario minimisation's outcome: the simplest scenario found and its run."""

    scenario: Scenario
    episode: Episode
    failure: str
    seed: int
    runs: int
    trail: list[str] = field(default_factory=list)

    def report(self) -> dict[str, Any]:
        return {
            "failure": self.failure,
            "description": self.episode.description,
            "seed": self.seed,
            "runs": self.runs,
            "steps": len(self.trail),
            "trail": self.trail,
        }


def _grid(value: float, quantum: float) -> float:
    return round(round(value / quantum) * quantum, 9)


def _gap(ob: Placed, width: float) -> float:
    """How far the obstacle's across-the-road extent stays from its nearer border (m)."""
    return max(0.0, width / 2 - abs(ob.offset) - ob.across)


def _size(ob: Placed) -> float:
    return float(sum(getattr(ob, name) for name in _SIZES[type(ob)]))


def _obstacle_steps(scenario: Scenario) -> Iterator[tuple[str, Scenario]]:
    obstacles = list(scenario.obstacles)
    width = scenario.driven_road.width
    for i in range(len(obstacles)):
        yield f"drop obstacle {i}", scenario.with_obstacles(obstacles[:i] + obstacles[i + 1 :])
    for i, ob in enumerate(obstacles):
        for name in _SIZES[type(ob)]:
            size = getattr(ob, name)
            for smaller in (_grid(size / 2, _MM), _grid(size - _MM, _MM)):
                if _MM <= smaller < size:
                    changed = replace(ob, **{name: smaller})  # type: ignore[arg-type]
                    yield (
                        f"shrink obstacle {i} {name} to {smaller:g} m",
                        _with(scenario, i, changed),
                    )
    for i, ob in enumerate(obstacles):
        angle = getattr(ob, "angle", 0.0)
        for turned in (0.0, _grid(angle / 2, _ANGLE)):
            if abs(turned) < abs(angle):
                changed = replace(ob, angle=turned)  # type: ignore[arg-type]
                yield f"turn obstacle {i} to {turned:g} rad", _with(scenario, i, changed)
    for i, ob in enumerate(obstacles):
        gap = _gap(ob, width)
        side = 1.0 if ob.offset >= 0 else -1.0
        for nearer in (0.0, _grid(gap / 2, _MM), _grid(gap - _MM, _MM)):
            if 0.0 <= nearer < gap:
                offset = side * (width / 2 - ob.across - nearer)
                if abs(offset) <= 0.5:
                    changed = replace(ob, offset=round(offset, 9))
                    yield (
                        f"move obstacle {i} to {nearer:g} m from its border",
                        _with(scenario, i, changed),
                    )


def _with(scenario: Scenario, i: int, ob: Placed) -> Scenario:
    obstacles = list(scenario.obstacles)
    obstacles[i] = ob
    return scenario.with_obstacles(obstacles)


def _distance(p: Perturbations, name: str, road_width: float) -> float:
    """How far perturbation ``name`` is from its default, in its quanta."""
    value = getattr(p, name)
    if value is None or value == getattr(NO_PERTURBATIONS, name):
        return 0.0
    centre, quantum = SIMPLEST[name], QUANTA[name]
    return float(abs(value - (road_width if centre is None else centre)) / quantum)


def _perturbation_steps(scenario: Scenario) -> Iterator[tuple[str, Scenario]]:
    p = scenario.perturbations
    changed = p.changed()
    for name in changed:
        if name == "stuck_value" and "stuck_sensor" in changed:
            continue  # reset with its sensor
        reset = p.without(name)
        if name == "stuck_sensor":
            reset = reset.without("stuck_value")
        yield f"reset {name}", scenario.with_perturbations(reset)
    for name, value in changed.items():
        if name not in QUANTA:
            continue
        centre, quantum = SIMPLEST[name], QUANTA[name]
        centre = scenario.road.width if centre is None else centre
        towards = 1.0 if centre > value else -1.0
        half = round(centre + _grid((value - centre) / 2, quantum), 9)
        nearer = round(value + towards * quantum, 9)
        for label, moved in (("halve", half), ("ease", nearer)):
            options: dict[str, Any] = {name: moved}
            if (moved - centre) * (value - centre) >= 0 and abs(moved - centre) < abs(
                value - centre
            ):
                yield (
                    f"{label} {name} to {moved:g}",
                    scenario.with_perturbations(replace(p, **options)),
                )


def _complexity(scenario: Scenario) -> tuple[float, ...]:
    p, width = scenario.perturbations, scenario.driven_road.width
    changed = p.changed()
    return (
        len(scenario.obstacles),
        round(sum(_size(ob) for ob in scenario.obstacles), 9),
        round(sum(abs(getattr(ob, "angle", 0.0)) for ob in scenario.obstacles), 9),
        round(sum(_gap(ob, width) for ob in scenario.obstacles), 9),
        len(changed) - ("stuck_value" in changed and "stuck_sensor" in changed),
        round(sum(_distance(p, name, scenario.road.width) for name in QUANTA), 6),
    )


def scenario_steps(scenario: Scenario) -> list[tuple[str, Scenario]]:
    """Every single simplification step of ``scenario`` that gives a valid, strictly simpler
    scenario, in the order the minimiser tries them (the module docstring's)."""
    current = _complexity(scenario)
    steps = [
        (name, candidate)
        for name, candidate in (*_obstacle_steps(scenario), *_perturbation_steps(scenario))
        if _complexity(candidate) < current and validate_scenario(candidate).valid
    ]
    genome, genes = _genome_of(scenario.road)
    for name, road, _genes in simplifications(scenario.road, genome, genes):
        candidate = scenario.with_road(road)
        if validate_scenario(candidate).valid:
            steps.append((f"road: {name}", candidate))
    return steps


def minimise_scenario_by(
    scenario: Scenario,
    fails: Callable[[Sequence[Scenario]], Sequence[Any]],
    *,
    batch: int = 8,
    max_steps: int = 10_000,
) -> tuple[Scenario, list[str], int, Any]:
    """Greedy local minimisation of ``scenario`` under any oracle: ``fails(scenarios)`` gives,
    per scenario, a truthy value (the evidence) when it still fails.  Returns (scenario, trail
    of step names, oracle calls, evidence of the last failing step or None)."""
    trail: list[str] = []
    runs = 0
    evidence: Any = None
    current = scenario
    for _ in range(max_steps):
        candidates = scenario_steps(current)
        found = None
        for start in range(0, len(candidates), batch):
            chunk = candidates[start : start + batch]
            verdicts = fails([c[1] for c in chunk])
            runs += len(chunk)
            found = next(((n, c, v) for (n, c), v in zip(chunk, verdicts, strict=True) if v), None)
            if found:
                break
        if found is None:
            break
        name, current, evidence = found
        trail.append(name)
    return current, trail, runs, evidence


def minimise_scenario(
    scenario: Scenario | Any, evaluator: Evaluator, *, seed: int = 0, batch: int = 8
) -> MinimisedScenario:
    """The simplest scenario reachable from failing ``scenario`` (or road) by single steps
    that keep it failing the same way (outcome and failure kind, at simulator ``seed``)."""
    scenario = Scenario.of(scenario)
    check_seed(seed)
    verdict = validate_scenario(scenario)
    if not verdict.valid:
        raise EnpsInputError(f"the scenario is invalid ({verdict.reason}); nothing to minimise")
    if isinstance(evaluator, SimEvaluator):  # only the verdict matters here: no depth probe
        evaluator = replace(evaluator, depth_horizon=0.0)
    run: Any = evaluator.run
    (episode,) = run([scenario], [seed])
    if episode.outcome not in ("FAIL", "ERROR"):
        raise EnpsInputError(
            f"the scenario does not fail at simulator seed {seed} "
            f"({episode.outcome}: {episode.description}); nothing to minimise"
        )
    kind = (episode.outcome, failure_kind(episode.description))

    def same_failure(scenarios: Sequence[Scenario]) -> list[Episode | None]:
        episodes = run(list(scenarios), [seed] * len(scenarios))
        return [e if (e.outcome, failure_kind(e.description)) == kind else None for e in episodes]

    current, trail, runs, last = minimise_scenario_by(scenario, same_failure, batch=batch)
    return MinimisedScenario(current, last or episode, f"{kind[0]}: {kind[1]}", seed, runs + 1,
                             trail)  # fmt: skip


def scenario_counterexample_document(
    result: MinimisedScenario, source: str | None = None
) -> dict[str, Any]:
    """An SBST test document of the minimised scenario (its obstacles and perturbations in the
    extension field), with its run, seed and the minimisation's report."""
    from pytest_enps.roads import road_features
    from pytest_enps.roads.formats.sbst import EXTENSION, sbst_document
    from pytest_enps.scenarios.io import extension_document

    road = result.scenario.driven_road
    document = sbst_document(road, 1, result.episode.outcome, result.episode.description,
                             road_features(road))  # fmt: skip
    document[EXTENSION] = extension_document(result.scenario)
    document["sim_seed"] = result.seed
    document["minimised"] = {**result.report(), "source": source}
    return document


def minimise_failures(
    out: Path,
    records: Sequence[dict[str, Any]],
    distinct: Sequence[int],
    config: Any,
    evaluator: Evaluator,
) -> list[dict[str, Any]]:
    """Minimise the ``config.minimise`` worst distinct failures of a campaign into
    ``out/counterexamples/min.NNNN.json``: a road through the road minimiser, a scenario
    (obstacles, perturbations) through :func:`minimise_scenario`."""
    import json

    from pytest_enps.files import os_error_line, read_input_text
    from pytest_enps.roads import preset_named
    from pytest_enps.search.outputs import test_path, write_json
    from pytest_enps.search.shrink import counterexample_document, minimise, road_of_document

    preset = preset_named(config.preset)  # the campaign's world, not always the E-puck's
    by_id = {r["test_id"]: r for r in records}
    chosen = sorted(distinct, key=lambda t: (-by_id[t]["badness"], t))[: config.minimise]
    folder = out / "counterexamples"
    try:
        folder.mkdir(exist_ok=True)
    except OSError as error:  # a full disk (out of inodes), a file in the way
        raise EnpsOutputError(os_error_line(error, folder)) from None
    reports = []
    for test_id in chosen:
        path = test_path(out, test_id)
        document = json.loads(read_input_text(path))
        road = road_of_document(document, preset)
        seed = int(document.get("sim_seed", 0))
        source = f"test.{test_id:04d}.json"
        scenario = _scenario_of(path, document, road)
        if scenario is not None:  # a scenario campaign's: its obstacles and faults first
            found = minimise_scenario(scenario, evaluator, seed=seed)
            write_json(folder / f"min.{test_id:04d}.json",
                       scenario_counterexample_document(found, source))  # fmt: skip
            reports.append({"test_id": test_id, **found.report()})
            continue
        result = minimise(road, evaluator, seed=seed)
        write_json(folder / f"min.{test_id:04d}.json", counterexample_document(result, source))
        reports.append({"test_id": test_id, **result.report()})
    return reports


def _scenario_of(path: Path, document: dict[str, Any], road: Road) -> Any:
    """The scenario of a test document that carries obstacles or perturbations (on the road
    its genome decodes to), else None."""
    from pytest_enps.roads.formats.sbst import EXTENSION
    from pytest_enps.scenarios.io import scenario_of_document

    if EXTENSION not in document:
        return None
    scenario = scenario_of_document(path, document).with_road(road)
    return None if scenario.is_plain else scenario
