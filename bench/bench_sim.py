"""Closed-loop simulation speed: one M2 episode, batches at N = 100, and a search worker's
batch (the search's SimEvaluator on random AmbieGen roads), each on the compiled loop (the
default) and on the Python/numpy paths it replaced, in the same run.

Targets (issue 4): one M2 episode on a 3 m road (~4,700 steps) in <= 0.15 s on one core;
>= 300,000 robot-steps/s batched at N = 100.  Also times one pymunk segment query per ray
against the numpy and plain-Python casts.  All times are medians of this process's CPU
seconds (the machine is shared, so wall time is noisier), over --repeat runs each (the 100
single runs of the batch comparison: once).

    python bench/bench_sim.py [--repeat 5] [--batch 100] [--search-batch 50] [--only PART ...]

``--only obstacles`` (issue 16): an M2 episode with 3 obstacles on the compiled loop against
the same road without them, per step (the obstacles stand by the borders, out of the robot's
way, but M2 sees them, so the two episodes differ in length), each round timing both back to
back; the ratio is the median over the rounds.  ``--only uncovered``: why the numpy lockstep
stays (a model the compiled tables do not cover, batched, against the reference one by one).

The figures, with the command, are in docs/results.md.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
import pymunk

from pytest_enps.psystem import load
from pytest_enps.sim import Limits, World, drive
from pytest_enps.sim.batch import drive_many
from pytest_enps.sim.episode import make_world
from pytest_enps.sim.shapes import curved_roads, straight_spine, world_from_spine

MODELS = Path(__file__).parents[1] / "models"


def cpu_seconds(func) -> float:  # type: ignore[no-untyped-def]
    start = time.process_time()
    func()
    return time.process_time() - start


def median_time(func, repeat: int) -> float:  # type: ignore[no-untyped-def]
    """Median CPU time of this process (the bench machine is shared; wall time is noisier)."""
    return statistics.median(cpu_seconds(func) for _ in range(repeat))


def single(repeat: int) -> None:
    model = load(MODELS / "m2.pep")
    candidates = curved_roads(40, seed=1)
    curved = min(candidates, key=lambda road: abs(road.length - 3.0))
    cases = [("straight 3.00 m", world_from_spine(straight_spine(3.0)))]
    cases.append((f"curved AmbieGen {curved.length:.2f} m", make_world(curved)))
    for name, world in cases:
        assert isinstance(world, World)
        run = drive(world, model, seed=0)
        times = {}
        for path, compiled in (("compiled", None), ("python", False)):
            times[path] = median_time(
                lambda w=world, c=compiled: drive(w, model, seed=0, compiled=c), repeat
            )
        print(f"single M2 episode, {name}: {run} in {run.steps} steps, median "
              f"{times['compiled']:.4f} s compiled ({run.steps / times['compiled']:,.0f} "
              f"steps/s), {times['python']:.3f} s plain Python "
              f"({times['python'] / times['compiled']:.0f}x)")  # fmt: skip


def batch(size: int, repeat: int) -> None:
    model = load(MODELS / "m2.pep")
    roads = curved_roads(size, seed=7)
    start = time.process_time()
    worlds = [make_world(road) for road in roads]
    build = time.process_time() - start
    print(f"world building: {build / size * 1e3:.1f} ms per road")
    seeds = list(range(size))
    runs = drive_many(worlds, model, seeds=seeds)
    steps = sum(run.steps for run in runs)
    passed = sum(r.passed for r in runs)
    # Full occupancy: every episode cut at 2,000 steps (time limit 64 s), so all N stay active;
    # a 1-step batch gives the fixed cost of packing the worlds and compiling the engine.
    cut, one_step = (Limits(seconds_per_metre=0.0, min_time_limit=t) for t in (64.0, 0.032))
    cut_steps = sum(run.steps for run in drive_many(worlds, model, seeds=seeds, limits=cut))
    for label, compiled in (("compiled loop", True), ("numpy lockstep", False)):

        def timed(limits: Limits | None, c: bool = compiled) -> float:
            return median_time(
                lambda: drive_many(worlds, model, seeds=seeds, limits=limits, compiled=c), repeat
            )

        full, setup, real = timed(cut), timed(one_step), timed(None)
        print(f"batch N = {size}, {label}, all active (2,000 steps): {cut_steps / full:,.0f} "
              f"robot-steps/s; {(cut_steps - size) / (full - setup):,.0f} without the "
              f"{setup * 1e3:.0f} ms set-up")  # fmt: skip
        print(f"batch N = {size}, {label}, realistic (each to its verdict): {steps:,} "
              f"robot-steps in median {real:.3f} s = {steps / real:,.0f} robot-steps/s "
              f"({passed}/{size} PASS)")  # fmt: skip
    pairs = list(zip(worlds, seeds, strict=True))
    one = median_time(lambda: [drive(w, model, seed=s, compiled=False) for w, s in pairs], 1)
    print(f"{size} plain-Python single runs: {one:.2f} s = {steps / one:,.0f} robot-steps/s")


def search_batch(size: int, repeat: int) -> None:
    """What one search worker does per generation: decode, repair, build and drive ``size``
    random AmbieGen roads (varied lengths) and score them; compiled, then with the compiled
    loop switched off (``ENPS_COMPILED=0``: the numpy lockstep)."""
    import os
    import random

    from pytest_enps.search.evaluation import BatchTask, SimEvaluator, evaluate_batch, sim_seed
    from pytest_enps.search.genomes import genome_kind

    kind = genome_kind("ambiegen")
    rng = random.Random(0)
    items = tuple((i, kind.random(rng), sim_seed(0, i)) for i in range(size))
    evaluator = SimEvaluator.for_model(MODELS / "m2.pep")
    task = BatchTask("ambiegen", "epuck", True, evaluator, items)
    evaluate_batch(BatchTask("ambiegen", "epuck", True, evaluator, items[:2]))  # loads the model
    results = evaluate_batch(task)
    steps = sum(r.episode.steps for r in results if r.episode is not None)
    for label, switch in (("compiled loop", "1"), ("numpy lockstep", "0")):
        os.environ["ENPS_COMPILED"] = switch
        try:
            seconds = median_time(lambda: evaluate_batch(task), repeat)
        finally:
            os.environ.pop("ENPS_COMPILED")
        print(f"search worker batch, {size} random AmbieGen roads on M2 (evaluate_batch), "
              f"{label}: median {seconds:.2f} s = {size / seconds:.1f} episodes/s "
              f"({steps:,} robot-steps, {steps / seconds:,.0f} robot-steps/s with decoding "
              f"and world building)")  # fmt: skip


def obstacles(repeat: int) -> None:
    """The cost of 3 obstacles (two boxes, one of them turned, and a cylinder, by the
    borders) per step of a compiled M2 episode, against the plain road, in one run."""
    from pytest_enps.scenarios import Box, Cylinder, Scenario
    from pytest_enps.sim.world import world_of

    model = load(MODELS / "m2.pep")
    road = min(curved_roads(40, seed=1), key=lambda r: abs(r.length - 3.0))
    placed = (Box(0.25, 0.075, 0.03, 0.02), Cylinder(0.5, -0.08, 0.012),
              Box(0.75, 0.075, 0.03, 0.02, angle=0.5))  # fmt: skip
    plain, blocked = (world_of(Scenario(road, items)) for items in ((), placed))
    assert isinstance(plain, World)
    assert isinstance(blocked, World)
    runs = [drive(w, model, seed=0) for w in (plain, blocked)]
    assert not runs[1].description.startswith("collision"), runs[1]
    ratios, per_step = [], []
    for _ in range(max(repeat, 3)):
        times = [median_time(lambda w=w: drive(w, model, seed=0), 3) for w in (plain, blocked)]
        ratios.append(times[1] / times[0])
        per_step.append((times[1] / runs[1].steps) / (times[0] / runs[0].steps))
    print(f"M2 on a {road.length:.2f} m AmbieGen road, compiled loop: plain {runs[0]} in "
          f"{runs[0].steps} steps; with 3 obstacles by the borders {runs[1]} in "
          f"{runs[1].steps} steps; cost per step with obstacles / without: median "
          f"{statistics.median(per_step):.2f}x of {len(per_step)} rounds (per episode "
          f"{statistics.median(ratios):.2f}x)")  # fmt: skip


def uncovered(size: int, repeat: int) -> None:
    """Why the numpy lockstep stays: a model the compiled loop's tables do not cover (M2 with
    a ``cos`` in it, which changes no float) batched in the lockstep, against the same
    episodes one by one on the plain-Python reference, where they would go without it."""
    from pytest_enps.psystem import loads

    text = (MODELS / "m2.pep").read_text()
    clearing = "pr = {0 * lw * rw -> 1|lw + 1|rw};"
    assert clearing in text
    model = loads(text.replace(clearing, "pr = {0 * lw * rw * cos(0) -> 1|lw + 1|rw};"))
    worlds = [make_world(road) for road in curved_roads(size, seed=7)]
    seeds = list(range(size))
    runs = drive_many(worlds, model, seeds=seeds)
    steps = sum(run.steps for run in runs)
    pairs = list(zip(worlds, seeds, strict=True))

    def reference() -> None:
        for w, s in pairs:
            drive(w, model, seed=s, compiled=False)

    ratios = []
    for _ in range(max(repeat, 3)):
        lockstep = cpu_seconds(lambda: drive_many(worlds, model, seeds=seeds))
        one_by_one = cpu_seconds(reference)
        ratios.append(one_by_one / lockstep)
    print(f"{size} M2 episodes with a cos (not in the compiled tables), {steps:,} robot-steps: "
          f"the plain-Python reference one by one costs median {statistics.median(ratios):.2f}x "
          f"the numpy lockstep's batch ({len(ratios)} rounds)")  # fmt: skip


def ray_casting(repeat: int) -> None:
    world = world_from_spine(straight_spine(1.0))
    x, y, c, s = 0.5, 0.054, 1.0, 0.0
    idx = world.candidates(x, y)
    space = world.space
    ox, oy, dx, dy = world.frames.rays(x, y, c, s)
    reach = 0.07 * np.cos(0.16)
    query = pymunk.ShapeFilter()

    def numpy_cast() -> None:
        for _ in range(1000):
            world.sense(x, y, c, s, None, idx)

    seen = world.nearby_one(x, y, world.nearby(x, y))[1]

    def python_cast() -> None:  # what a single episode runs
        for _ in range(1000):
            world.sense_one(x, y, c, s, None, seen)

    def pymunk_cast() -> None:
        for _ in range(1000):
            for k in range(8):
                end = (ox[k] + reach * dx[k], oy[k] + reach * dy[k])
                space.segment_query_first((ox[k], oy[k]), end, 0.0, query)

    a = median_time(numpy_cast, repeat) / 1000
    p = median_time(python_cast, repeat) / 1000
    b = median_time(pymunk_cast, repeat) / 1000
    print(
        f"8 rays beside a border: plain-Python cast + lookup {p * 1e6:.1f} µs, numpy "
        f"{a * 1e6:.1f} µs, pymunk segment_query_first per ray {b * 1e6:.1f} µs (no lookup)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--batch", type=int, default=100)
    parser.add_argument("--search-batch", type=int, default=50)
    parts = ("single", "batch", "search", "obstacles", "uncovered", "rays")
    parser.add_argument("--only", nargs="+", choices=parts, default=list(parts))
    args = parser.parse_args()
    if "single" in args.only:
        single(args.repeat)
    if "batch" in args.only:
        batch(args.batch, args.repeat)  # a median of 2 was too noisy on a shared machine
    if "search" in args.only:
        search_batch(args.search_batch, max(1, args.repeat // 2 + 1))
    if "obstacles" in args.only:
        obstacles(args.repeat)
    if "uncovered" in args.only:
        uncovered(min(args.batch, 20), args.repeat)
    if "rays" in args.only:
        ray_casting(args.repeat)


if __name__ == "__main__":
    main()
