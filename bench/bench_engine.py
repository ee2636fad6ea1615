"""ENPS engine speed: single instance, batched, and parsing, against PeP's published figure.

PeP needs about 350 µs per step on ``ref_m2.pep`` on this machine kind
(``../shared/docs/pep.md`` §1.7; PeP itself is not installed here).  Targets (issue 2):
single ≤ 6 µs/step (≥ 60x), batch of 1000 ≤ 0.23 µs per instance-step (≥ 1500x), a
1,000-membrane model parses in under 1 s, and parsing is linear in file size.

Run: ``python bench/bench_engine.py``
"""

from __future__ import annotations

import sys

from _util import bench_model, median_seconds

from pytest_enps.psystem import load, loads
from pytest_enps.psystem.batch import BatchEngine
from pytest_enps.psystem.engine import Engine

PEP_US_PER_STEP = 350.0


def synthetic(membranes: int) -> str:
    """An ENPS with ``membranes`` children of a skin, three programs each."""
    names = [f"m{i}" for i in range(membranes)]
    parts = [
        "big = {",
        f"  H = {{skin, {', '.join(names)}}};",
        f"  structure = [skin {' '.join(f'[{n} ]{n}' for n in names)} ]skin;",
        "  skin = { var = {total}; pr = {0 * total -> 1|total}; var0 = (0); };",
    ]
    for n in names:
        parts.append(
            f"  {n} = {{ var = {{a_{n}, b_{n}}}; E = {{e_{n}}};"
            f" pr = {{2 * a_{n} [e_{n} -> ] 1|a_{n} + 1|total}};"
            f" pr = {{b_{n} + 1 [e_{n} -> ] 1|b_{n}}};"
            f" pr = {{a_{n} * b_{n} [e_{n} -> ] 1|total}};"
            f" var0 = (1, 2); E0 = (100); }};"
        )
    parts.append("}")
    return "\n".join(parts)


def main() -> int:
    path = bench_model()
    model = load(path)
    print(f"model: {path} ({len(model.membranes)} membranes, {len(model.programs)} programs)")

    engine = Engine(model)
    steps = 20_000
    run_us = median_seconds(lambda: engine.run(steps)) / steps * 1e6

    def single_steps() -> None:
        for _ in range(5_000):
            engine.step()

    step_us = median_seconds(single_steps) / 5_000 * 1e6
    print(f"single, run(n):      {run_us:7.3f} µs/step   ({PEP_US_PER_STEP / run_us:6.0f}x PeP)")
    print(f"single, step():      {step_us:7.3f} µs/step   ({PEP_US_PER_STEP / step_us:6.0f}x PeP)")

    for size in (100, 1000, 10_000):
        batch = BatchEngine(model, size)
        n = max(20, 200_000 // size)
        us = median_seconds(lambda b=batch, k=n: b.run(k)) / (n * size) * 1e6
        print(
            f"batch B={size:<6}      {us:7.3f} µs/instance-step ({PEP_US_PER_STEP / us:6.0f}x PeP)"
        )

    for membranes in (250, 500, 1000, 2000):
        text = synthetic(membranes)
        seconds = median_seconds(lambda t=text: loads(t), repeats=3)
        print(
            f"parse {membranes:>5} membranes ({len(text) / 1e3:6.0f} kB): {seconds:6.3f} s "
            f"({seconds / len(text) * 1e9:5.0f} ns/byte)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
