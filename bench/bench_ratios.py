"""Speed as ratios (issue 18): each figure against a reference timed in the same run, so the
machine's speed of the day cancels out.

    python bench/bench_ratios.py                 # every ratio (a few minutes)
    python bench/bench_ratios.py --only kernel engine startup
    python bench/bench_ratios.py --rounds 5 --population 100 --generations 5

- ``kernel``: the compiled closed-loop robot step (sensing, P system, motion, oracle:
  ``drive_many`` on 20 curved roads, worlds built beforehand) against PeP's own step on the
  same model, PeP run in this process from ``../shared/reference/pep/simulator/`` (skipped
  without it).  PeP is timed on ``models/m2.pep`` in the state the closed loop steps it
  (the binding's weights, cruise speed and enzymes set: all 34 programs run) and, for
  comparison, in the file's initial state (enzymes 0: only the 8 programs without one run).
- ``engine``: the engine's closed-loop Python API on the bench model (``ref_m2.pep``, else
  ``models/m2.pep``): set 6 inputs, step, read 2 outputs, with ``CompiledLoop`` (machine code,
  float64: the target's row), ``Engine.closed_loop`` and ``set``/``step``/``get`` (PeP's
  number types and errors), against PeP's step on the same file.
- ``campaign``: a search campaign's core-seconds (this process's CPU time plus the workers'
  CPU time in their batches) per simulated robot step, against the kernel's per-step CPU time.
- ``dask``: the same campaign on a dask LocalCluster of 2 workers against 1 (wall time; on a
  machine shared with other work the CPU-bound figure of ``bench_search.py scaling`` says
  more), once with a cluster started for the campaign and once with a running one (warmed
  by a small campaign first: the ``--scheduler`` use).
- ``startup``: ``enps run MODEL -n 1``, ``enps road check FILE`` and ``enps drive --help``
  against ``python -c "import numpy"``.

Every ratio is the median over ``--rounds`` rounds of the ratio within a round (the two
sides timed back to back, CPU time where it is one process), so a change of load between
rounds moves both sides.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import logging
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from _util import ROOT, SHARED, bench_model, write_results

PEP_DIR = SHARED / "reference" / "pep" / "simulator"
M2 = ROOT / "models" / "m2.pep"


def cpu(fn: Callable[[], object]) -> float:
    start = time.process_time()
    fn()
    return time.process_time() - start


def load_pep() -> Any | None:
    """PeP's module, imported as its README says (it parses sys.argv and logs on import)."""
    if not (PEP_DIR / "pep.py").is_file():
        return None
    argv, sys.argv = sys.argv, ["pep"]
    sys.path.insert(0, str(PEP_DIR))
    try:
        logging.disable(logging.CRITICAL)
        import pep  # type: ignore[import-not-found]
    finally:
        sys.argv = argv
    return pep


def pep_system(pep: Any, path: Path, values: dict[str, float] | None = None) -> Any:
    with contextlib.redirect_stdout(io.StringIO()):
        system = pep.readInputFile(str(path))
    for obj in system.variables + system.enzymes:
        if values and obj.name in values:
            obj.value = values[obj.name]
    return system


def pep_step_seconds(system: Any, steps: int) -> float:
    def run() -> None:
        for _ in range(steps):
            system.runSimulationStep()

    return cpu(run) / steps


def closed_loop_values(path: Path) -> dict[str, float]:
    """The state the closed loop steps the model in: the binding's constants and enzymes."""
    from pytest_enps.psystem import load
    from pytest_enps.sim._compiled import _start_values as start_values
    from pytest_enps.sim.bindings import Binding

    model = load(path)
    return dict(zip(model.names, start_values(model, Binding()).tolist(), strict=True))


def report(label: str, ratios: list[float], target: str, detail: str = "") -> dict[str, Any]:
    median = statistics.median(ratios)
    shown = ", ".join(f"{r:.2f}" for r in ratios)
    print(f"{label}: {median:.2f}x  (target {target}; rounds {shown}){detail}", flush=True)
    return {"label": label, "median": median, "rounds": ratios, "target": target}


def kernel(args: argparse.Namespace, pep: Any | None) -> dict[str, Any]:
    from pytest_enps.psystem import load
    from pytest_enps.sim.batch import drive_many
    from pytest_enps.sim.episode import make_world
    from pytest_enps.sim.shapes import curved_roads

    model = load(M2)
    worlds = [make_world(road) for road in curved_roads(20, seed=7)]
    seeds = list(range(len(worlds)))
    steps = sum(run.steps for run in drive_many(worlds, model, seeds=seeds))  # warm, and count
    systems = None
    if pep is not None:
        systems = (pep_system(pep, M2, closed_loop_values(M2)), pep_system(pep, M2))
    ours, same, initial = [], [], []
    for _ in range(args.rounds):
        ours.append(cpu(lambda: drive_many(worlds, model, seeds=seeds)) / steps)
        if systems is not None:
            same.append(pep_step_seconds(systems[0], args.pep_steps) / ours[-1])
            initial.append(pep_step_seconds(systems[1], args.pep_steps) / ours[-1])
    step_us = statistics.median(ours) * 1e6
    print(f"compiled closed-loop robot step: {step_us:.2f} µs CPU ({steps:,} steps, 20 roads)")
    result: dict[str, Any] = {"kernel_step_seconds": statistics.median(ours)}
    if systems is None:
        print("PeP ratio skipped: ../shared/reference/pep/simulator is not here")
        return result
    result["same_state"] = report("kernel vs PeP, same model and state", same, ">= 150x")
    result["initial_state"] = report(
        "kernel vs PeP, m2.pep's initial state (enzymes 0: 8 of 34 programs)", initial, "-"
    )
    return result


def engine(args: argparse.Namespace, pep: Any | None) -> dict[str, Any]:
    from pytest_enps.psystem import load
    from pytest_enps.psystem.engine import Engine

    path = bench_model()
    model = load(path)
    names = model.names
    # the six sensor inputs and the two wheel outputs: ref_m2.pep's or m2.pep's names
    inputs = [n for n in names if n.startswith("x_p")] or [f"s{i}" for i in range(1, 7)]
    outputs = ["x_s_l", "x_s_r"] if "x_s_l" in names else ["lw", "rw"]
    readings = [[0.01 * ((k + i) % 9) for i in range(len(inputs))] for k in range(64)]
    n = args.engine_steps
    fast, plain = Engine(model), Engine(model)
    if not hasattr(fast, "closed_loop"):  # an older tree (a "before" figure): set/step/get
        return _set_step_get_only(args, pep, path, plain, inputs, outputs, readings)
    loop = fast.closed_loop(inputs, outputs)
    compiled = _compiled_loop(model, inputs, outputs)

    def with_loop() -> None:
        for k in range(n):
            loop(readings[k % 64])

    def with_compiled() -> None:
        assert compiled is not None
        for k in range(n):
            compiled(readings[k % 64])

    def with_set() -> None:
        for k in range(n):
            values = readings[k % 64]
            for name, value in zip(inputs, values, strict=True):
                plain.set(name, value)
            plain.step()
            plain.get(outputs[0])
            plain.get(outputs[1])

    with_loop(), with_set()
    assert fast.values() == plain.values(), "closed_loop must equal set/step/get"
    if compiled is not None:
        with_compiled()  # numba compiles (or loads its cache) here, not in a timed round
        want = [float(plain.get(name)) for name in model.names]
        assert compiled.state.tolist() == want, "the compiled loop must equal set/step/get"
    system = pep_system(pep, path) if pep is not None else None
    api, classic, native, base = [], [], [], []
    for _ in range(args.rounds):
        api.append(cpu(with_loop) / n)
        classic.append(cpu(with_set) / n)
        if compiled is not None:
            native.append(cpu(with_compiled) / n)
        if system is not None:
            base.append(pep_step_seconds(system, args.pep_steps))
    shown = f", CompiledLoop {statistics.median(native) * 1e6:.2f} µs" if native else ""
    print(f"engine closed loop on {path.name}: closed_loop {statistics.median(api) * 1e6:.2f} µs,"
          f" set/step/get {statistics.median(classic) * 1e6:.2f} µs{shown} a step")  # fmt: skip
    result: dict[str, Any] = {}
    if system is None:
        print("PeP ratio skipped: ../shared/reference/pep/simulator is not here")
        return result
    if native:
        result["compiled_loop"] = report(
            "engine CompiledLoop vs PeP", [b / a for a, b in zip(native, base, strict=True)],
            ">= 100x",
        )  # fmt: skip
    result["closed_loop"] = report(
        "engine closed_loop vs PeP", [b / a for a, b in zip(api, base, strict=True)], "-"
    )
    result["set_step_get"] = report(
        "engine set/step/get vs PeP", [b / a for a, b in zip(classic, base, strict=True)], "-"
    )
    return result


def _compiled_loop(model: Any, inputs: list[str], outputs: list[str]) -> Any | None:
    """The engine's compiled closed loop, or None in an older tree (a "before" figure)."""
    try:
        from pytest_enps.psystem.compiled import CompiledLoop
    except ImportError:
        return None
    return CompiledLoop(model, inputs, outputs)


def _set_step_get_only(
    args: argparse.Namespace, pep: Any | None, path: Path, plain: Any, inputs: list[str],
    outputs: list[str], readings: list[list[float]],
) -> dict[str, Any]:  # fmt: skip
    def with_set() -> None:
        for k in range(args.engine_steps):
            for name, value in zip(inputs, readings[k % 64], strict=True):
                plain.set(name, value)
            plain.step()
            plain.get(outputs[0])
            plain.get(outputs[1])

    if pep is None:
        return {}
    system = pep_system(pep, path)
    ratios = [
        pep_step_seconds(system, args.pep_steps) / (cpu(with_set) / args.engine_steps)
        for _ in range(args.rounds)
    ]
    return {"set_step_get": report("engine set/step/get vs PeP", ratios, "-")}


def _campaign(
    population: int, generations: int, backend: str, workers: int | None, *, warm: bool = False
) -> Any:
    from pytest_enps.search import SearchConfig, SimEvaluator, evaluate_batch, search
    from pytest_enps.search.executors import make_executor

    class Timed:
        """The executor, with each batch's worker CPU time recorded."""

        def __init__(self, inner: Any) -> None:
            self.inner, self.workers, self.label = inner, inner.workers, inner.label
            self.cpu = 0.0

        def map(self, fn: Any, batches: Any) -> list[Any]:
            out = self.inner.map(_timed_batch, batches)
            self.cpu += sum(seconds for _, seconds in out)
            return [results for results, _ in out]

        def close(self) -> None:
            self.inner.close()

    assert evaluate_batch is not None
    config = SearchConfig(population=population, generations=generations, seed=0)
    executor = Timed(make_executor(backend, workers))
    try:
        if warm:  # a cluster already running (the --scheduler use): its workers have imported
            # the package and loaded the compiled kernels in an earlier campaign
            with tempfile.TemporaryDirectory() as out:
                small = SearchConfig(population=8 * executor.workers, generations=1, seed=1)
                search(small, SimEvaluator.for_model(M2), out, executor=executor)
            executor.cpu = 0.0
        with tempfile.TemporaryDirectory() as out:
            wall, parent = time.perf_counter(), time.process_time()
            search(config, SimEvaluator.for_model(M2), out, executor=executor)
            wall, parent = time.perf_counter() - wall, time.process_time() - parent
            steps = sum(
                json.loads(p.read_text())["execution_summary"].get("steps", 0)
                for p in Path(out).glob("test.*.json")
            )
    finally:
        executor.close()
    return {"wall": wall, "parent_cpu": parent, "worker_cpu": executor.cpu, "steps": steps}


def _timed_batch(task: Any) -> tuple[Any, float]:
    from pytest_enps.search import evaluate_batch

    started = time.process_time()
    return evaluate_batch(task), time.process_time() - started


def campaign(args: argparse.Namespace, kernel_step: float | None) -> dict[str, Any]:
    from pytest_enps.psystem import load
    from pytest_enps.sim.batch import drive_many
    from pytest_enps.sim.episode import make_world
    from pytest_enps.sim.shapes import curved_roads

    if kernel_step is None:  # --only campaign: the kernel's step, timed here
        model = load(M2)
        worlds = [make_world(road) for road in curved_roads(20, seed=7)]
        steps = sum(r.steps for r in drive_many(worlds, model, seeds=list(range(20))))
        kernel_step = statistics.median(
            cpu(lambda: drive_many(worlds, model, seeds=list(range(20)))) / steps
            for _ in range(args.rounds)
        )
    ratios = []
    for _ in range(args.rounds):
        run = _campaign(args.population, args.generations, "process", None)
        per_step = (run["parent_cpu"] + run["worker_cpu"]) / max(run["steps"], 1)
        ratios.append(per_step / kernel_step)
        print(f"  campaign {args.population} x {args.generations}: {run['steps']:,} steps, "
              f"parent CPU {run['parent_cpu']:.1f} s, workers' CPU {run['worker_cpu']:.1f} s, "
              f"wall {run['wall']:.1f} s", flush=True)  # fmt: skip
    return {"campaign": report("campaign core-seconds per step vs kernel", ratios, "<= 1.3x")}


def dask(args: argparse.Namespace) -> dict[str, Any]:
    """Two figures: a LocalCluster started for the campaign (its workers import the package
    and load the kernels during the first generation), and a running one (warmed by a small
    campaign first, as a cluster given with ``--scheduler`` is after its first campaign)."""
    ratios: dict[bool, list[float]] = {False: [], True: []}
    for _ in range(args.rounds):
        for warm in (False, True):
            one = _campaign(args.population, args.generations, "dask", 1, warm=warm)
            two = _campaign(args.population, args.generations, "dask", 2, warm=warm)
            ratios[warm].append(one["wall"] / two["wall"])
            print(f"  dask ({'running' if warm else 'started'} cluster): 1 worker "
                  f"{one['wall']:.1f} s, 2 workers {two['wall']:.1f} s (campaign process CPU "
                  f"{one['parent_cpu']:.1f} / {two['parent_cpu']:.1f} s, workers' CPU "
                  f"{one['worker_cpu']:.1f} / {two['worker_cpu']:.1f} s)", flush=True)  # fmt: skip
    return {
        "dask": report("dask 2 workers vs 1 (wall, cluster started)", ratios[False], ">= 1.85x"),
        "dask_running": report(
            "dask 2 workers vs 1 (wall, cluster running)", ratios[True], ">= 1.85x"
        ),
    }


def startup(args: argparse.Namespace) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as folder:
        enps = [sys.executable, "-m", "pytest_enps"]
        made = [*enps, "road", "generate", "-n", "1", "--format", "sbst", "--out", folder]
        subprocess.run(made, cwd=ROOT, stdout=subprocess.DEVNULL, check=True)
        road = next(Path(folder).glob("*.json"))  # an SBST JSON road, as the SBST tools write
        commands = {
            "numpy": [sys.executable, "-c", "import numpy"],
            "enps run MODEL -n 1": [*enps, "run", str(M2), "-n", "1"],
            "enps road check FILE": [*enps, "road", "check", str(road)],
            "enps drive --help": [*enps, "drive", "--help"],
        }
        times: dict[str, list[float]] = {name: [] for name in commands}
        for _ in range(max(args.rounds, 5)):
            for name, command in commands.items():
                start = time.perf_counter()
                subprocess.run(command, cwd=ROOT, stdout=subprocess.DEVNULL, check=False)
                times[name].append(time.perf_counter() - start)
    result = {}
    for name in list(commands)[1:]:
        ratios = [a / b for a, b in zip(times[name], times["numpy"], strict=True)]
        result[name] = report(f"start-up {name} vs import numpy", ratios, "<= 2x")
    return result


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parts = ("kernel", "engine", "campaign", "dask", "startup")
    parser.add_argument("--only", nargs="+", choices=parts, default=list(parts))
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--pep-steps", type=int, default=300)
    parser.add_argument("--engine-steps", type=int, default=3000)
    parser.add_argument("--population", type=int, default=100)
    parser.add_argument("--generations", type=int, default=5)
    parser.add_argument("--json", metavar="OUT.json", help="also write the figures here")
    args = parser.parse_args()
    pep = load_pep() if {"kernel", "engine"} & set(args.only) else None
    results: dict[str, Any] = {}
    if "kernel" in args.only:
        results["kernel"] = kernel(args, pep)
    if "engine" in args.only:
        results["engine"] = engine(args, pep)
    if "campaign" in args.only:
        step = results.get("kernel", {}).get("kernel_step_seconds")
        results["campaign"] = campaign(args, step)
    if "dask" in args.only:
        results["dask"] = dask(args)
    if "startup" in args.only:
        results["startup"] = startup(args)
    if args.json:
        write_results(args.json, results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
