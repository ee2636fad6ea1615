"""``tune(...)``: rounds of tuning a model's constants on a training suite, each followed by a
search for roads the tuned controller fails on (those join the training suite), then the
held-out figures, the output files and the report.

Each optimiser generation is one batch of tasks on the executor (every candidate on every
training road), and the checkpoint (JSON) is written after it and after each round's search:
``resume=True`` continues a killed run, ending as an uninterrupted one would.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsInputError
from pytest_enps.search.executors import Executor, SerialExecutor
from pytest_enps.sim.episode import Limits
from pytest_enps.tune.config import TuneConfig
from pytest_enps.tune.evaluate import Outcome, evaluate_task, split_tasks
from pytest_enps.tune.objectives import Figures, choose, figures, front
from pytest_enps.tune.optimisers import CmaEs, Nsga2, Optimiser, optimiser_from_state
from pytest_enps.tune.outputs import (
    HELD_OUT_FAILURES,
    MAX_LISTED,
    SUMMARY,
    WEIGHTS,
    check_out,
    load_checkpoint,
    save_checkpoint,
    weights_text,
    write_front,
    write_json,
)
from pytest_enps.tune.params import Parameter, decode, encode
from pytest_enps.tune.plan import Plan, make_plan
from pytest_enps.tune.suite import SuiteRoad, campaign_suite, suite_from_data, suite_to_data

__all__ = ["TuneResult", "list_failures", "tune"]

CHECKPOINT_VERSION = 1
#: Tasks per worker and generation: a worker that drew short episodes takes the next task.
CHUNKS_PER_WORKER = 4


@dataclass
class TuneResult:
    """What :func:`tune` returns: the summary written to ``tune.json``, the chosen constants
    and where the files are."""

    out: Path
    summary: dict[str, Any]
    constants: dict[str, float] = field(default_factory=dict)

    @property
    def weights(self) -> Path:
        return self.out / WEIGHTS


def tune(
    model: str | Path,
    out: str | Path,
    *,
    config: TuneConfig | None = None,
    parameters: Sequence[Parameter] | None = None,
    binding: str | Path | None = None,
    weights: str | Path | None = None,
    corpus: Sequence[SuiteRoad] = (),
    campaigns: Sequence[str | Path] = (),
    executor: Executor | Callable[[], Executor] | None = None,
    resume: bool = False,
    on_generation: Callable[[dict[str, Any]], None] | None = None,
) -> TuneResult:
    """Tune ``model``'s constants (default: every constant its binding sets) and write the
    results to ``out``.  ``corpus``: failing roads to train on (with their seeds);
    ``campaigns``: ``enps search`` folders whose distinct failures join the training suite."""
    config = config or TuneConfig()
    out = Path(out)
    check_out(out, resume)
    plan = make_plan(model, config, parameters=parameters, binding=binding, weights=weights,
                     corpus=corpus, campaigns=campaigns)  # fmt: skip
    state = _resumed(out, plan, config) if resume else None
    state = state or _fresh(plan, config)
    out.mkdir(parents=True, exist_ok=True)
    started, cpu_started = time.perf_counter(), time.process_time()
    wall0, cpu0 = state["elapsed"], state["main_cpu"]

    def save() -> None:
        state["elapsed"] = wall0 + time.perf_counter() - started
        state["main_cpu"] = cpu0 + time.process_time() - cpu_started
        save_checkpoint(out, state)

    save()
    made = executor if executor is None or hasattr(executor, "map") else executor()
    runner: Executor = made or SerialExecutor()  # type: ignore[assignment]
    try:
        result = _rounds_and_outputs(out, plan, config, state, runner, save, on_generation)
    finally:
        if made is not executor:  # made here: closed here
            runner.close()
    return result


def _rounds_and_outputs(
    out: Path, plan: Plan, config: TuneConfig, state: dict[str, Any], executor: Executor,
    save: Callable[[], None], on_generation: Callable[[dict[str, Any]], None] | None,
) -> TuneResult:  # fmt: skip
    limits = Limits(oob_tolerance=config.oob_tolerance)
    while state["phase"] != "done":
        train = suite_from_data(state["train"], out / "checkpoint.json")
        if state["phase"] == "tune":
            _tune_round(state, plan, config, train, limits, executor, save, on_generation)
        if state["phase"] == "search":
            _search_round(state, plan, config, out, train, executor)
            save()
    chosen = state["rounds"][-1]["constants"]
    held = _held_out(plan, limits, chosen, executor, state)
    save()
    summary = _summary(plan, config, state, held)
    summary["timing"] = {
        "wall_seconds": state["elapsed"],
        # a serial executor's tasks ran in this process: their CPU is in main_cpu already
        "cpu_seconds": state["main_cpu"]
        + (0.0 if isinstance(executor, SerialExecutor) else state["worker_cpu"]),
        "search_wall_seconds": sum(r["search"]["wall_seconds"] for r in state["rounds"]),
    }
    _write_outputs(out, plan, config, state, summary, chosen)
    from pytest_enps.tune.report import write_tune_report

    write_tune_report(out, plan, config, summary, chosen, limits, state["history"],
                      state["rounds"][-1]["front"])  # fmt: skip
    return TuneResult(out, summary, dict(chosen))


def _fresh(plan: Plan, config: TuneConfig) -> dict[str, Any]:
    return {
        "kind": "enps-tune",
        "version": CHECKPOINT_VERSION,
        "settings": _settings(plan, config),
        "train": suite_to_data(plan.train),
        "phase": "tune",
        "round": 1,
        "optimiser": _optimiser(plan, config, plan.start, 1).state(),
        "history": [],
        "rounds": [],
        "elapsed": 0.0,
        "main_cpu": 0.0,  # this process's CPU seconds, and the workers' (summed over tasks)
        "worker_cpu": 0.0,
    }


def _settings(plan: Plan, config: TuneConfig) -> dict[str, Any]:
    """What a checkpoint must share with the run resuming it."""
    return {
        "config": config.resumable(),
        "model_sha256": plan.model.sha256,
        "constants": dict(plan.binding.constants),
        "parameters": [[p.name, p.lo, p.hi] for p in plan.parameters],
        "train": [entry.key for entry in plan.train],
        "held_out": [entry.key for entry in plan.held_out],
    }


_SETTING_NAMES = {
    "model_sha256": "model file",
    "constants": "binding or weights",
    "train": "training suite (corpus, campaigns or random roads)",
    "held_out": "held-out suite",
    "search_budget": "search budget",
    "train_random": "number of random training roads",
    "campaign_limit": "campaign limit",
    "oob_tolerance": "OOB tolerance",
}


def _resumed(out: Path, plan: Plan, config: TuneConfig) -> dict[str, Any] | None:
    state = load_checkpoint(out)
    if state is None:
        return None
    if state.get("version") != CHECKPOINT_VERSION:
        raise EnpsInputError(f"{out / 'checkpoint.json'}: made by another version of enps tune")
    saved, wanted = state.get("settings", {}), _settings(plan, config)
    for key, value in wanted.items():
        if saved.get(key) != value:
            differs = key
            if key == "config":
                differs = next(k for k in value if saved.get(key, {}).get(k) != value[k])
            name = _SETTING_NAMES.get(differs, differs)
            raise EnpsInputError(
                f"{out / 'checkpoint.json'}: made with another {name}; "
                "run the same command as the checkpoint's, or choose an empty folder"
            )
    return state


def _optimiser(plan: Plan, config: TuneConfig, start: list[float], round_: int) -> Optimiser:
    seed = config.seed * 1000 + round_
    if config.algorithm == "cma-es":
        return CmaEs(start, config.sigma, config.generation_size, seed)
    return Nsga2(start, config.generation_size, seed)


def evaluate(
    plan: Plan, limits: Limits, candidates: Sequence[dict[str, float]],
    suite: Sequence[SuiteRoad], executor: Executor,
) -> tuple[list[Figures], list[list[Outcome]], float]:  # fmt: skip
    """Each candidate's figures on ``suite`` (and its outcomes, road by road), with the CPU
    seconds the workers spent."""
    parts = executor.workers * CHUNKS_PER_WORKER
    tasks = split_tasks(plan.model, plan.binding, limits, candidates, suite, parts)
    results = executor.map(evaluate_task, tasks)
    per_candidate: list[list[Outcome]] = [[] for _ in candidates]
    # tasks are in candidate order, each candidate's chunks in road order
    chunks_each = len(tasks) // max(len(candidates), 1)
    for index, (outcomes, _) in enumerate(results):
        per_candidate[index // chunks_each].extend(outcomes[0])
    spent = sum(seconds for _, seconds in results)
    return [figures(o) for o in per_candidate], per_candidate, spent


def _tune_round(
    state: dict[str, Any], plan: Plan, config: TuneConfig, train: list[SuiteRoad],
    limits: Limits, executor: Executor, save: Callable[[], None],
    on_generation: Callable[[dict[str, Any]], None] | None,
) -> None:  # fmt: skip
    optimiser = optimiser_from_state(state["optimiser"])
    history = state["history"]
    while len(history) < config.generations * optimiser.population:
        points = optimiser.ask()
        candidates = [decode(plan.parameters, p) for p in points]
        results, _, spent = evaluate(plan, limits, candidates, train, executor)
        optimiser.tell(points, [[r.objective(n) for n in config.objectives] for r in results])
        for point, values, result in zip(points, candidates, results, strict=True):
            history.append({"candidate": len(history) + 1, "unit": point, "constants": values,
                            "train": result.to_dict()})  # fmt: skip
        state["optimiser"] = optimiser.state()
        state["worker_cpu"] += spent
        save()
        if on_generation is not None:
            best = choose([Figures.from_dict(h["train"]) for h in history],
                          list(range(len(history))), config.objectives)  # fmt: skip
            on_generation({"round": state["round"], "evaluations": len(history),
                           "total": config.generations * optimiser.population,
                           "best": history[best]["train"]})  # fmt: skip
    results = [Figures.from_dict(h["train"]) for h in history]
    nondominated = front(results, config.objectives)
    best = choose(results, nondominated, config.objectives)
    state["rounds"].append({
        "round": state["round"], "train_roads": len(train), "evaluations": len(history),
        "constants": history[best]["constants"], "candidate": history[best]["candidate"],
        "train": history[best]["train"],
        "front": [{**history[i], "recommended": i == best} for i in nondominated],
    })  # fmt: skip
    state["phase"] = "search"


def _search_round(
    state: dict[str, Any], plan: Plan, config: TuneConfig, out: Path, train: list[SuiteRoad],
    executor: Executor,
) -> None:  # fmt: skip
    """Search roads against this round's choice; its distinct failures join the training
    suite, and the next round starts from the choice (or the run ends)."""
    from pytest_enps.search import SearchConfig, SimEvaluator, search
    from pytest_enps.search.outputs import CHECKPOINT

    record = state["rounds"][-1]
    folder = out / f"round-{record['round']}"
    weights = folder / WEIGHTS
    from pytest_enps.files import atomic_write

    atomic_write(
        weights,
        weights_text(plan.binding.input_names, {**plan.binding.constants, **record["constants"]}),
    )
    evaluator = SimEvaluator.for_model(
        plan.model_path, plan.binding_path, oob_tolerance=config.oob_tolerance, weights=weights
    )
    campaign = folder / "search"
    search_config = SearchConfig(population=config.search_population,
                                 budget_evals=config.search_budget,
                                 seed=config.seed * 1000 + record["round"])  # fmt: skip
    result = search(search_config, evaluator, campaign, executor=executor,
                    resume=(campaign / CHECKPOINT).is_file())  # fmt: skip
    found = campaign_suite(campaign, config.campaign_limit)
    known = {entry.key for entry in train}
    added = [entry for entry in found if entry.key not in known]
    record["search"] = {
        "folder": str(campaign.relative_to(out)), "tests": result.summary["evaluations"],
        "failures": result.summary["failures"],
        "distinct_failures": result.summary["distinct_failures"], "added": len(added),
        "wall_seconds": result.summary["timing"]["elapsed_seconds"],
    }  # fmt: skip
    if not result.summary["failures"] or record["round"] >= config.rounds:
        state["phase"] = "done"
        return
    state["train"] = state["train"] + suite_to_data(added)
    state["round"] += 1
    state["history"] = []
    start = [min(max(u, 0.0), 1.0) for u in encode(plan.parameters, record["constants"])]
    state["optimiser"] = _optimiser(plan, config, start, state["round"]).state()
    state["phase"] = "tune"


def _held_out(
    plan: Plan, limits: Limits, chosen: dict[str, float], executor: Executor,
    state: dict[str, Any],
) -> dict[str, Any]:  # fmt: skip
    original = {p.name: float(plan.binding.constants[p.name]) for p in plan.parameters}
    results, outcomes, spent = evaluate(plan, limits, [original, chosen], plan.held_out, executor)
    state["worker_cpu"] += spent
    return {
        "roads": len(plan.held_out),
        "original": results[0].to_dict(),
        "tuned": results[1].to_dict(),
        "verdicts": {
            "original": [o.outcome for o in outcomes[0]],
            "tuned": [o.outcome for o in outcomes[1]],
        },
    }


def _summary(
    plan: Plan, config: TuneConfig, state: dict[str, Any], held: dict[str, Any]
) -> dict[str, Any]:
    last = state["rounds"][-1]
    return {
        "model": str(plan.model_path),
        "model_sha256": plan.model.sha256,
        "binding": str(plan.binding_path) if plan.binding_path else plan.binding.source,
        "algorithm": config.algorithm,
        "config": config.to_dict(),
        "parameters": [
            {
                "name": p.name,
                "lo": p.lo,
                "hi": p.hi,
                "original": float(plan.binding.constants[p.name]),
                "tuned": float(last["constants"][p.name]),
            }
            for p in plan.parameters
        ],
        "recommendation": "fewest training failures, then the objectives in the order given "
        f"({', '.join(config.objectives)}), then the earliest evaluated",
        "train_roads": len(state["train"]),
        "rounds": [{k: v for k, v in r.items() if k != "front"} for r in state["rounds"]],
        "held_out": held,
    }


def list_failures(
    out: Path, plan: Plan, verdicts: Sequence[str], weights: Path | None, oob_tolerance: float
) -> list[dict[str, Any]]:
    """Write the first :data:`MAX_LISTED` held-out roads whose verdict is not a pass to
    ``out/held-out-failures/``; each with the ``enps drive`` command that replays it."""
    from pytest_enps.files import atomic_write
    from pytest_enps.roads.formats import road_text

    listed = []
    failing = [i for i, v in enumerate(verdicts) if v != "PASS"][:MAX_LISTED]
    for index in failing:
        entry = plan.held_out[index]
        road = out / HELD_OUT_FAILURES / f"road-{index:03d}.json"
        atomic_write(road, road_text(entry.road, "json"))
        replay = plan.replay(road, entry.seed, weights, oob_tolerance)
        listed.append({"road": index, "outcome": verdicts[index], "replay": replay})
    return listed


def _write_outputs(
    out: Path, plan: Plan, config: TuneConfig, state: dict[str, Any], summary: dict[str, Any],
    chosen: dict[str, float],
) -> None:  # fmt: skip
    from pytest_enps.files import atomic_write

    constants = {**plan.binding.constants, **chosen}
    atomic_write(out / WEIGHTS, weights_text(plan.binding.input_names, constants))
    write_front(out, state["rounds"][-1]["front"], plan.names)
    held = summary["held_out"]
    listed = list_failures(out, plan, held["verdicts"]["tuned"], out / WEIGHTS,
                           config.oob_tolerance)  # fmt: skip
    held["tuned_failures"] = listed
    write_json(out / SUMMARY, summary)
