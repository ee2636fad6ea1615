"""Shared helpers for the benchmark scripts: medians of repeated timings."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared"


def median_seconds(
    fn: Callable[[], object], repeats: int = 7, clock: Callable[[], float] = time.perf_counter
) -> float:
    """Median time of ``fn()`` over ``repeats`` runs (one warm-up run first): wall time, or
    with ``clock=time.process_time`` this process's CPU time (steadier on a shared machine)."""
    fn()
    samples = []
    for _ in range(repeats):
        start = clock()
        fn()
        samples.append(clock() - start)
    return statistics.median(samples)


def bench_model() -> Path:
    """The benchmark model: ``../shared/bench/ref_m2.pep``, or ``models/m2.pep`` without it."""
    shared = SHARED / "bench" / "ref_m2.pep"
    return shared if shared.is_file() else ROOT / "models" / "m2.pep"


def write_results(path: str | Path, results: object) -> None:
    """``results`` as indented JSON at ``path`` (``--json``), through the project's one atomic
    writer: an interrupted benchmark leaves the last complete file, never half of one."""
    import json

    from pytest_enps.files import atomic_write

    atomic_write(path, json.dumps(results, indent=2) + "\n")
