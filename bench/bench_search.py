"""Search benchmarks and experiments (issue 5's targets), reproducible from one command each.

    python bench/bench_search.py paper   [--repeats 3]            # 100 × 75 NSGA-II on m2.pep
    python bench/bench_search.py scaling [--repeats 3]            # LocalCluster: 1 vs 2 workers
    python bench/bench_search.py compare [--seeds 5]              # NSGA-II vs random, M1 and M2
    python bench/bench_search.py compare --synthetic              # same, synthetic controllers
    python bench/bench_search.py compare --duplicate-threshold 0  # without near-duplicate removal
    python bench/bench_search.py compare --immigrants 0           # AmbieGen's plain NSGA-II
    python bench/bench_search.py compare --novelty population     # novelty as AmbieGen's
    python bench/bench_search.py objective [--roads 40]           # what varies across roads
    python bench/bench_search.py scenarios --seeds 10 --population 100 --generations 75 \
        --scenario obstacles,faults --models m2.pep               # issue 16's search targets
    python bench/bench_search.py scenario-cost [--repeats 3]      # CPU/evaluation: scenario vs road
    python bench/bench_search.py scenario-rate --scenario obstacles,faults,realistic --roads 600
    python bench/bench_search.py scenario-ends --roads 40         # M2 at the realistic ends
    python bench/bench_search.py                                  # all three, small sizes

Sizes are options (``--population``, ``--generations``); every campaign is seeded, so re-running
a command repeats the same campaigns and only the wall times move.  Times are medians of
``--repeats`` runs; on a shared or loaded machine they say so only if you note it.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from _util import ROOT, write_results

from pytest_enps.roads import validate
from pytest_enps.search import (
    Evaluator,
    SearchConfig,
    SimEvaluator,
    SyntheticEvaluator,
    make_executor,
    search,
)
from pytest_enps.search.objectives import hypervolume_2d

MODELS = ROOT / "models"


#: Stand-ins with a slope to climb (fail on turn clusters), for ``compare --synthetic``.
SYNTHETIC = {
    "synthetic-70deg": SyntheticEvaluator(threshold_deg=70.0, window=0.3),
    "synthetic-88deg": SyntheticEvaluator(threshold_deg=88.0, window=0.3),
}


def _campaign(
    model: str, config: SearchConfig, backend: str, workers: int | None
) -> tuple[float, dict[str, Any]]:
    evaluator: Evaluator = (
        SYNTHETIC[model] if model in SYNTHETIC else SimEvaluator.for_model(MODELS / model)
    )
    executor = make_executor(backend, workers)
    try:
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            summary = search(config, evaluator, out, executor=executor).summary
            seconds = time.perf_counter() - start
            if config.genome == "ambiegen" and model not in SYNTHETIC and not config.scenario:
                summary["common_hypervolume"] = _common_hypervolume(Path(out), config.preset)
            return seconds, summary
    finally:
        executor.close()


def _common_hypervolume(out: Path, preset_name: str) -> float:
    """The final hypervolume with every test's novelty measured on one basis at the end (its
    distance to its nearest neighbours among all the campaign's other tests) instead of at its
    birth: birth novelty favours whatever ran first into an empty archive."""
    from pytest_enps.roads import preset_named
    from pytest_enps.search.genomes import AMBIEGEN
    from pytest_enps.search.objectives import Archive, descriptor, hypervolume_2d

    preset = preset_named(preset_name)
    tests = [json.loads(path.read_text()) for path in sorted(out.glob("test.*.json"))]
    valid = [t for t in tests if t["is_valid"]]
    descriptors = [descriptor(AMBIEGEN.decode(t["genome"]["genes"], preset)) for t in valid]
    # row by row: the whole campaign against itself at once is 7,500² × 48 floats at 100 × 75
    novelty = Archive(descriptors).novelty_of_members(descriptors)
    return hypervolume_2d([(t["badness"], n) for t, n in zip(valid, novelty, strict=True)])


def paper(args: argparse.Namespace) -> dict[str, Any]:
    """The paper's configuration on M2 with the default backend (process pool, 1 per core)."""
    config = SearchConfig(population=args.population, generations=args.generations, seed=0)
    times = []
    for repeat in range(args.repeats):
        seconds, summary = _campaign("m2.pep", config, "process", None)
        times.append(seconds)
        print(f"  paper run {repeat + 1}: {seconds:.1f} s, {summary['evaluations']} episodes")
    result = {
        "population": args.population,
        "generations": args.generations,
        "episodes": summary["evaluations"],
        "median_seconds": statistics.median(times),
        "runs_seconds": times,
    }
    print(f"paper configuration: median {result['median_seconds']:.1f} s over {args.repeats}")
    return result


def _timed_batch(task: Any) -> tuple[Any, float]:
    """``evaluate_batch`` plus the CPU seconds the worker spent on it."""
    from pytest_enps.search import evaluate_batch

    started = time.process_time()
    return evaluate_batch(task), time.process_time() - started


class _CPUTimed:
    """An executor that also records each batch's worker CPU time, so a run on a busy machine
    still shows what an idle one would take: per generation, the slowest batch's CPU time."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner
        self.batches: list[list[float]] = []
        self.workers, self.label = inner.workers, inner.label

    def map(self, fn: Any, batches: Any) -> list[Any]:
        out = self.inner.map(_timed_batch, batches)
        self.batches.append([seconds for _, seconds in out])
        return [results for results, _ in out]

    def close(self) -> None:
        self.inner.close()


def scaling(args: argparse.Namespace) -> dict[str, Any]:
    """Same campaign on a LocalCluster of 1 and of 2 workers (a generation cut into
    ``CHUNKS_PER_WORKER`` batches per worker): wall times, and the workers' CPU time in total
    and per worker (the total over the workers, or the slowest batch of a generation when that
    is longer, summed over generations): what an idle machine's wall time would approach."""
    config = SearchConfig(population=args.population, generations=args.generations, seed=0)
    evaluator = SimEvaluator.for_model(MODELS / "m2.pep")
    runs: dict[int, list[tuple[float, float, float]]] = {1: [], 2: []}
    for _ in range(args.repeats):
        for workers in (1, 2):  # interleaved, so a change in the other load hits both
            executor = _CPUTimed(make_executor("dask", workers))
            try:
                with tempfile.TemporaryDirectory() as out:
                    start = time.perf_counter()
                    search(config, evaluator, out, executor=executor)
                    wall = time.perf_counter() - start
            finally:
                executor.close()
            total = sum(sum(batch) for batch in executor.batches)
            per_worker = sum(max(max(b), sum(b) / workers) for b in executor.batches)
            runs[workers].append((wall, total, per_worker))
            print(f"  {workers} worker(s): wall {wall:.1f} s, worker CPU {total:.1f} s, "
                  f"per worker {per_worker:.1f} s", flush=True)  # fmt: skip
    medians = {w: [statistics.median(r[i] for r in runs[w]) for i in range(3)] for w in runs}
    speedup = medians[1][0] / medians[2][0]
    bound = medians[1][2] / medians[2][2]
    print(f"LocalCluster 2 vs 1 workers (medians of {args.repeats}): wall {medians[1][0]:.1f} → "
          f"{medians[2][0]:.1f} s, speed-up {speedup:.2f}×; CPU per worker "
          f"{medians[1][2]:.1f} → {medians[2][2]:.1f} s, {bound:.2f}×")  # fmt: skip
    return {"population": args.population, "generations": args.generations,
            "runs": runs, "medians": medians, "speedup": speedup, "cpu_bound": bound}  # fmt: skip


def compare(args: argparse.Namespace) -> dict[str, Any]:
    """NSGA-II vs random search at equal budget, per model, over ``--seeds`` seeds."""
    rows: dict[str, Any] = {}
    models = tuple(SYNTHETIC) if args.synthetic else tuple(args.models)
    for model in models:
        for algorithm in ("nsga2", "random"):
            per_seed = []
            for seed in range(args.first_seed, args.first_seed + args.seeds):
                # Equal budget in evaluations: NSGA-II drops children identical to their parent,
                # so at equal generations it would run fewer episodes than random search.
                config = SearchConfig(
                    algorithm=algorithm, population=args.population,
                    budget_evals=args.population * args.generations, seed=seed,
                    duplicate_threshold=args.duplicate_threshold, immigrants=args.immigrants,
                    novelty=args.novelty,
                )  # fmt: skip
                seconds, s = _campaign(model, config, "process", None)
                per_seed.append({
                    "seed": seed, "failures": s["failures"],
                    "distinct_failures": s["distinct_failures"], "best_badness": s["best_badness"],
                    "final_hypervolume": s["final_hypervolume"],
                    "common_hypervolume": s.get("common_hypervolume"),
                    "evaluations_to_first_failure": s["evaluations_to_first_failure"],
                    "time_to_first_failure": s["timing"]["time_to_first_failure_seconds"],
                    "evaluations": s["evaluations"],
                    "seconds": seconds,
                    "front": [[r["badness"], r["novelty"]] for r in s["pareto_front"]],
                })  # fmt: skip
            rows[f"{model} {algorithm}"] = per_seed
            print(f"  {model} {algorithm}: " + _line(per_seed), flush=True)
        campaigns = rows[f"{model} nsga2"] + rows[f"{model} random"]
        for campaign, value in zip(campaigns, _normalised_hypervolumes(campaigns), strict=True):
            campaign["normalised_hypervolume"] = value
    print(_table(rows))
    for model in models:
        nsga2, rand = rows[f"{model} nsga2"], rows[f"{model} random"]
        wins = {
            key: sum(a[key] > b[key] for a, b in zip(nsga2, rand, strict=True))
            for key in ("best_badness", "final_hypervolume", "normalised_hypervolume")
        }
        n = len(nsga2)
        print(
            f"{model}: NSGA-II strictly better on best badness {wins['best_badness']}/{n} seeds, "
            f"on final hypervolume {wins['final_hypervolume']}/{n}, "
            f"on normalised hypervolume {wins['normalised_hypervolume']}/{n}"
        )
    return rows


def scenarios(args: argparse.Namespace) -> dict[str, Any]:
    """Issue 16's targets on the scenario space: per seed, NSGA-II and random search at the
    same budget in evaluations, whether each found a failure, how many distinct ones and
    after how many evaluations the first; then the summary against the targets (NSGA-II
    finds failures on every seed, more distinct ones than random on >= 80 % of the seeds,
    a median time to first failure at least 2x shorter).  A campaign without a failure
    counts as budget + 1 evaluations to its first."""
    rows: dict[str, Any] = {}
    budget = args.population * args.generations
    for model in args.models:
        # seed by seed, NSGA-II then random search, and the JSON rewritten after each campaign
        # (``--json``): a long run cut short keeps every finished pair
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            for algorithm in ("nsga2", "random"):
                config = SearchConfig(
                    algorithm=algorithm, population=args.population, budget_evals=budget,
                    seed=seed, scenario=args.scenario, immigrants=args.immigrants,
                )  # fmt: skip
                seconds, s = _campaign(model, config, "process", args.workers)
                first = s["evaluations_to_first_failure"]
                rows.setdefault(f"{model} {algorithm}", []).append({
                    "seed": seed, "found": s["failures"] > 0, "failures": s["failures"],
                    "distinct_failures": s["distinct_failures"],
                    "evaluations_to_first_failure": first,
                    "first_failure_or_budget": budget + 1 if first is None else first,
                    "evaluations": s["evaluations"], "invalid": s["invalid"],
                    "repaired": s["repaired"], "seconds": round(seconds, 2),
                    "episodes_per_second": round(s["evaluations"] / seconds, 3),
                })  # fmt: skip
                print(f"  {model} {algorithm} seed {seed}: failures {s['failures']}, distinct "
                      f"{s['distinct_failures']}, first failure at {first}, "
                      f"{seconds:.1f} s", flush=True)  # fmt: skip
                if args.json:
                    write_results(args.json, {"scenarios": rows, "partial": True})
        print(_scenario_verdict(model, rows[f"{model} nsga2"], rows[f"{model} random"]))
    return rows


def scenario_cost(args: argparse.Namespace) -> dict[str, Any]:
    """CPU seconds per evaluation of a scenario campaign (``--scenario``) against a road-only
    one, serial and in this process (so ``process_time`` is all of it), the same seed and size,
    alternating, after one warm-up of each; the ratio of each pair, and their median."""
    budget = args.population * args.generations
    configs = {
        "roads": SearchConfig(population=args.population, budget_evals=budget, seed=0),
        "scenario": SearchConfig(population=args.population, budget_evals=budget, seed=0,
                                 scenario=args.scenario),
    }  # fmt: skip
    evaluator = SimEvaluator.for_model(MODELS / "m2.pep")

    def cpu_per_evaluation(config: SearchConfig) -> float:
        with tempfile.TemporaryDirectory() as out:
            started = time.process_time()
            summary = search(config, evaluator, out, executor=make_executor("serial")).summary
            return (time.process_time() - started) / summary["evaluations"]

    for config in configs.values():
        cpu_per_evaluation(replace(config, budget_evals=args.population))
    rows: dict[str, Any] = {"roads": [], "scenario": [], "ratio": []}
    for repeat in range(args.repeats):
        road, scenario = (cpu_per_evaluation(configs[k]) for k in ("roads", "scenario"))
        rows["roads"].append(road)
        rows["scenario"].append(scenario)
        rows["ratio"].append(scenario / road)
        print(f"  run {repeat + 1}: roads {1000 * road:.1f} ms, scenario {1000 * scenario:.1f} ms "
              f"of CPU an evaluation, {scenario / road:.2f}x", flush=True)  # fmt: skip
    rows["median_ratio"] = statistics.median(rows["ratio"])
    print(
        f"m2.pep, {budget} evaluations a campaign: a scenario evaluation ({args.scenario}) "
        f"costs {rows['median_ratio']:.2f}x a road-only one (median of {args.repeats})"
    )
    return rows


def _drive_counted(scenarios: list[Any], label: str) -> dict[str, Any]:
    """M2 on ``scenarios`` (simulator seeds 0, 1, ...): how many fail, and how."""
    from collections import Counter

    from pytest_enps.psystem import load
    from pytest_enps.sim.batch import drive_many

    model = load(MODELS / "m2.pep")
    runs = []
    for start in range(0, len(scenarios), 50):
        chunk = scenarios[start : start + 50]
        runs += drive_many(chunk, model, seeds=list(range(start, start + len(chunk))))
    kinds = Counter(r.description.split(" at ")[0] for r in runs if r.outcome == "FAIL")
    failures = sum(kinds.values())
    print(f"  {label}: {failures}/{len(runs)} fail ({100 * failures / len(runs):.2f} %) "
          f"{dict(kinds)}", flush=True)  # fmt: skip
    return {"scenarios": len(runs), "failures": failures, "kinds": dict(kinds)}


def scenario_rate(args: argparse.Namespace) -> dict[str, Any]:
    """How often a random scenario of ``--scenario`` (drawn and repaired as a campaign's
    generation 0 is, from ``random.Random(--first-seed)``) fails M2: ``--roads`` of them."""
    import random

    from pytest_enps.roads import EPUCK
    from pytest_enps.scenarios import validate_scenario
    from pytest_enps.search.scenario_genome import search_kind

    kind = search_kind("ambiegen", args.scenario)
    rng = random.Random(args.first_seed)
    drawn: list[Any] = []
    while len(drawn) < args.roads:
        scenario = kind.repair(kind.random(rng), EPUCK)
        if validate_scenario(scenario).valid:
            drawn.append(scenario)
    return _drive_counted(drawn, f"{args.scenario}, seed {args.first_seed}")


def scenario_ends(args: argparse.Namespace) -> dict[str, Any]:
    """M2 on ``--roads`` random valid roads (``random.Random(2024)``) with each realistic
    fault at each end of its range, all of them at their worst together, a bias past the
    range, and one 5-30 mm box whose near edge is at a given distance from the spine."""
    import random

    from pytest_enps.roads import EPUCK
    from pytest_enps.scenarios import Box, Perturbations, Scenario
    from pytest_enps.search import AMBIEGEN
    from pytest_enps.search.scenario_spaces import REALISTIC

    rng = random.Random(2024)
    roads: list[Any] = []
    while len(roads) < args.roads:
        road = AMBIEGEN.repair(AMBIEGEN.random(rng), EPUCK)
        if validate(road).valid:
            roads.append(road)
    results: dict[str, Any] = {}
    cases = {f"{name}={end:g}": Perturbations(**{name: end})
             for name in REALISTIC.faults for end in REALISTIC.fault_ranges[name]}  # fmt: skip
    worst = {"noise_scale": 3.0, "sensor_gain": 1.2, "sensor_bias": 30.0, "left_gain": 0.9,
             "right_gain": 1.1, "cruise_speed": 1.2, "border_reflection": 0.2,
             "road_width": 0.17, "start_offset": 0.02, "start_heading": 0.2}  # fmt: skip
    cases["all at once"] = Perturbations(**worst)
    cases["sensor_bias=60"] = Perturbations(sensor_bias=60.0)
    for label, faults in cases.items():
        results[label] = _drive_counted([Scenario(r, perturbations=faults) for r in roads], label)
    for edge in (0.04, 0.06, 0.07, 0.085, 0.1):
        boxes = []
        for road in roads:
            size, side = rng.uniform(0.005, 0.02), rng.choice((-1, 1))
            box = Box(rng.uniform(0.05, 0.95), side * (edge + size / 2), size, size)
            boxes.append(Scenario(road, (box,)))
        results[f"box edge {edge:g}"] = _drive_counted(boxes, f"a box's near edge {edge:g} m")
    return results


def _scenario_verdict(model: str, nsga2: list[dict[str, Any]], rand: list[dict[str, Any]]) -> str:
    n = len(nsga2)
    found = sum(r["found"] for r in nsga2)
    found_random = sum(r["found"] for r in rand)
    more = sum(a["distinct_failures"] > b["distinct_failures"]
               for a, b in zip(nsga2, rand, strict=True))  # fmt: skip
    ties = sum(a["distinct_failures"] == b["distinct_failures"]
               for a, b in zip(nsga2, rand, strict=True))  # fmt: skip
    median_nsga2 = statistics.median(r["first_failure_or_budget"] for r in nsga2)
    median_random = statistics.median(r["first_failure_or_budget"] for r in rand)
    ratio = median_random / median_nsga2
    rate = statistics.median(r["episodes_per_second"] for r in nsga2 + rand)

    def met(ok: bool) -> str:
        return "met" if ok else "MISSED"

    return "\n".join([
        f"{model}: NSGA-II found failures on {found}/{n} seeds (random: {found_random}/{n}) "
        f"[target {n}/{n}: {met(found == n)}]",
        f"{model}: more distinct failures than random on {more}/{n} seeds ({ties} ties) "
        f"[target >= {0.8 * n:g}/{n}: {met(more >= 0.8 * n)}]",
        f"{model}: median evaluations to the first failure {median_nsga2:g} (NSGA-II) vs "
        f"{median_random:g} (random), {ratio:.2f}x [target >= 2x: {met(ratio >= 2)}]",
        f"{model}: median {rate:.2f} episodes per second (wall, the whole campaign)",
    ])  # fmt: skip


def _normalised_hypervolumes(campaigns: list[dict[str, Any]]) -> list[float]:
    """Each campaign's final front's hypervolume with both objectives scaled to [0, 1] by the
    ideal and nadir points of the union of all the fronts compared, and the reference point
    10 % beyond the nadir: the usual way to compare algorithms' fronts.  The campaigns' own
    hypervolume (reference (0, 0), unscaled) is an area in badness × novelty units: on a
    controller that never fails badness only spans ~0.72-0.86, so that area is almost all
    the generation-0 rectangle both algorithms share, and what the search adds hardly shows."""
    points = [point for campaign in campaigns for point in campaign["front"]]
    low = [min(point[i] for point in points) for i in (0, 1)]
    span = [max(point[i] for point in points) - low[i] or 1.0 for i in (0, 1)]
    return [
        hypervolume_2d(
            [((b - low[0]) / span[0], (n - low[1]) / span[1]) for b, n in campaign["front"]],
            reference=(-0.1, -0.1),
        )
        for campaign in campaigns
    ]


def objective(args: argparse.Namespace) -> dict[str, Any]:
    """What varies across roads: per model, the candidate badness terms on ``--roads`` random
    valid roads, their range and their correlation between two sets of simulator seeds (a
    term the search can climb is spread out and a property of the road, not of the noise)."""
    import random
    from dataclasses import replace

    import numpy as np

    from pytest_enps.roads import preset_named
    from pytest_enps.search.genomes import AMBIEGEN

    rng, preset, roads = random.Random(7), preset_named("epuck"), []
    while len(roads) < args.roads:
        genes = AMBIEGEN.random(rng)
        road = AMBIEGEN.decode(genes, preset)
        road = road if validate(road).valid else AMBIEGEN.repair(genes, preset)
        if validate(road).valid:
            roads.append(road)
    result: dict[str, Any] = {}
    for model in args.models:
        evaluator = SimEvaluator.for_model(MODELS / model)
        terms: dict[str, list[list[float]]] = {}
        for base in (0, 1000):
            seeds = [base + i for i in range(len(roads))]
            for horizon in (0.0, 3.0, 5.0, 10.0):
                episodes = replace(evaluator, depth_horizon=horizon).run(roads, seeds)
                if horizon == 0.0:
                    columns = {
                        "lack of min clearance": [
                            1 - e.min_clearance / e.free_clearance if e.outcome == "PASS" else None
                            for e in episodes
                        ],
                        "mean lack of clearance": [
                            e.mean_lack if e.outcome == "PASS" else None for e in episodes
                        ],
                        "progress at the verdict": [e.progress for e in episodes],
                        "OOB fraction at the verdict": [
                            e.max_oob if e.outcome == "FAIL" else None for e in episodes
                        ],
                    }
                else:
                    columns = {
                        f"depth after {horizon:g} s": [
                            e.depth if e.outcome == "FAIL" else None for e in episodes
                        ]
                    }
                for name, values in columns.items():
                    terms.setdefault(name, []).append(values)
        print(f"{model} on {len(roads)} random roads (seed sets 0… and 1000…):")
        rows = {}
        for name, (first, second) in terms.items():
            pairs = [(a, b) for a, b in zip(first, second, strict=True) if None not in (a, b)]
            if len(pairs) < 3:
                print(f"  {name:28} (only {len(pairs)} runs)")
                continue
            a, b = (np.array(column, dtype=float) for column in zip(*pairs, strict=True))
            spread = a.std() > 0 and b.std() > 0
            corr = float(np.corrcoef(a, b)[0, 1]) if spread else float("nan")
            rows[name] = {"runs": len(a), "min": float(a.min()), "max": float(a.max()),
                          "sd": float(a.std()), "seed_correlation": corr}  # fmt: skip
            print(f"  {name:28} {len(a):3d} runs  {a.min():.3f}–{a.max():.3f}  sd {a.std():.3f}"
                  f"  seed correlation {corr:.2f}")  # fmt: skip
        result[model] = rows
    return result


def _mean(values: list[Any]) -> float | None:
    present = [v for v in values if v is not None]
    return statistics.mean(present) if present else None


def _line(per_seed: list[dict[str, Any]]) -> str:
    keys = ("failures", "distinct_failures", "best_badness", "final_hypervolume")
    if per_seed and "normalised_hypervolume" in per_seed[0]:
        keys += ("normalised_hypervolume",)
    if per_seed and per_seed[0].get("common_hypervolume") is not None:
        keys += ("common_hypervolume",)
    return ", ".join(f"{k} {_mean([r[k] for r in per_seed]):.4g}" for k in keys)


def _table(rows: dict[str, Any]) -> str:
    head = (
        "| model, algorithm | failures | distinct | best badness | final HV | normalised HV | "
        "evals to 1st failure | s to 1st failure |\n" + "| --- " * 8 + "|"
    )
    lines = [head]
    for name, per_seed in rows.items():
        cells = []
        for key in ("failures", "distinct_failures", "best_badness", "final_hypervolume",
                    "normalised_hypervolume", "evaluations_to_first_failure",
                    "time_to_first_failure"):  # fmt: skip
            mean = _mean([r[key] for r in per_seed])
            cells.append("–" if mean is None else f"{mean:.4g}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("what", nargs="?",
                        choices=("paper", "scaling", "compare", "objective", "scenarios",
                                 "scenario-cost", "scenario-rate", "scenario-ends", "all"),
                        default="all")  # fmt: skip
    parser.add_argument("--repeats", type=int, default=None)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--population", type=int, default=None)
    parser.add_argument("--generations", type=int, default=None)
    parser.add_argument("--first-seed", type=int, default=0,
                        help="compare: seeds first-seed .. first-seed + seeds - 1")  # fmt: skip
    parser.add_argument("--immigrants", type=float, default=0.5,
                        help="compare: NSGA-II's share of random immigrants")  # fmt: skip
    parser.add_argument("--novelty", choices=("archive", "population"), default="archive",
                        help="compare: what novelty is measured against")  # fmt: skip
    parser.add_argument("--synthetic", action="store_true", help="compare: synthetic controllers")
    parser.add_argument("--duplicate-threshold", type=float, default=0.2,
                        help="compare: duplicate elimination (0: equal genes only)")  # fmt: skip
    parser.add_argument("--models", nargs="+", default=["m1.pep", "m2.pep"],
                        help="compare: models/ files to compare on")  # fmt: skip
    parser.add_argument("--roads", type=int, default=40, help="objective: random roads")
    parser.add_argument("--scenario", default="obstacles,faults",
                        help="scenarios: the parts searched besides the road")  # fmt: skip
    parser.add_argument("--workers", type=int, default=None,
                        help="scenarios: process pool workers (default: one per core)")  # fmt: skip
    parser.add_argument("--json", metavar="OUT.json", help="also write the results here")
    args = parser.parse_args()
    results: dict[str, Any] = {}
    # scaling: the paper's population over 10 generations (1,000 episodes, ~15 s on one
    # worker), long enough that starting the workers is not what is measured
    sizes = {"paper": (100, 75, 3), "scaling": (100, 10, 3), "compare": (20, 10, 1)}
    quick = {"paper": (20, 5, 1), "scaling": (20, 3, 1), "compare": (12, 4, 1)}
    for what in ("paper", "scaling", "compare"):
        if args.what not in (what, "all"):
            continue
        population, generations, repeats = (quick if args.what == "all" else sizes)[what]
        ns = argparse.Namespace(**vars(args))
        ns.population = args.population or population
        ns.generations = args.generations or generations
        ns.repeats = args.repeats or repeats
        if args.what == "all":
            ns.seeds = min(args.seeds, 2)
        print(f"== {what}: population {ns.population} × {ns.generations} generations", flush=True)
        results[what] = globals()[what](ns)
    if args.what == "objective":
        results["objective"] = objective(args)
    if args.what == "scenarios":
        ns = argparse.Namespace(**vars(args))
        ns.population, ns.generations = args.population or 100, args.generations or 75
        ns.models = args.models if "--models" in sys.argv else ["m2.pep"]
        print(f"== scenarios ({args.scenario}): population {ns.population} × "
              f"{ns.generations} generations, {args.seeds} seeds", flush=True)  # fmt: skip
        results["scenarios"] = scenarios(ns)
    if args.what in ("scenario-rate", "scenario-ends"):
        key = args.what.replace("-", "_")
        results[key] = globals()[key](args)
    if args.what == "scenario-cost":
        ns = argparse.Namespace(**vars(args))
        ns.population, ns.generations = args.population or 20, args.generations or 5
        ns.repeats = args.repeats or 3
        results["scenario_cost"] = scenario_cost(ns)
    if args.json:
        write_results(args.json, results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
