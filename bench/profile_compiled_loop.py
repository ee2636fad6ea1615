"""Where a :class:`~pytest_enps.psystem.compiled.CompiledLoop` call's time goes, on the bench
model as ``bench_ratios.py --only engine`` drives it (6 inputs, 2 outputs; CPU time a call,
medians of ``--repeat`` rounds of ``--calls`` calls):

    python bench/profile_compiled_loop.py [--repeat 7] [--calls 20000]

Rows, each containing the one before: numba's dispatch of a function taking the same three
arrays and doing nothing; the step in machine code (``closed_loop_call`` called from a
compiled loop: no dispatch); the same called from Python with a float64 array; the whole
``loop(array)`` (its checks and the outputs' tuple); ``loop(list)`` (the list checked and
copied into the input buffer).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np
from _util import bench_model, median_seconds
from numba import njit

from pytest_enps.psystem import load
from pytest_enps.psystem._flat import closed_loop_call
from pytest_enps.psystem.compiled import CompiledLoop


@njit(cache=True)
def _nothing(fl, it, values):  # type: ignore[no-untyped-def]  # pragma: no cover - compiled
    return -1


@njit(cache=True)
def _in_machine_code(fl, it, values, calls):  # type: ignore[no-untyped-def]  # pragma: no cover
    for _ in range(calls):
        closed_loop_call(fl, it, values)


def per_call(fn: Callable[[], object], calls: int, repeat: int) -> float:
    return median_seconds(fn, repeat, clock=time.process_time) / calls


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--calls", type=int, default=20000)
    args = parser.parse_args()
    path = bench_model()
    model = load(path)
    names = model.names
    inputs = [n for n in names if n.startswith("x_p")] or [f"s{i}" for i in range(1, 7)]
    outputs = ["x_s_l", "x_s_r"] if "x_s_l" in names else ["lw", "rw"]
    loop = CompiledLoop(model, inputs, outputs)
    listed = [0.01 * i for i in range(len(inputs))]
    array = np.array(listed)
    fl, it, n = loop._fl, loop._it, args.calls
    loop(array), _nothing(fl, it, array), _in_machine_code(fl, it, array, 1)  # compile/load

    def many(call: Callable[[], object]) -> Callable[[], None]:
        def run() -> None:
            for _ in range(n):
                call()

        return run

    rows = {
        "numba dispatch, 3 arrays, no work": many(lambda: _nothing(fl, it, array)),
        "the step in machine code (no dispatch)": lambda: _in_machine_code(fl, it, array, n),
        "closed_loop_call from Python": many(lambda: closed_loop_call(fl, it, array)),
        "loop(float64 array)": many(lambda: loop(array)),
        "loop(list)": many(lambda: loop(listed)),
    }
    print(f"{path.name}, {len(names)} values, {len(model.programs)} programs")
    for label, fn in rows.items():
        print(f"{label:40} {per_call(fn, n, args.repeat) * 1e9:7.0f} ns a call")


if __name__ == "__main__":
    main()
