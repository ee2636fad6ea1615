"""Where the compiled closed-loop step's time goes: each part of the kernel timed alone over
the poses of real episodes (M2, ``drive_many`` on 20 curved roads), next to the whole loop
and to ``drive_many`` around it (CPU times, medians of ``--repeat``).

    python bench/profile_kernel.py [--repeat 5]

Parts: sensing (the grid row, the segments within reach, 8 ray casts, the IR table),
the grid lookup and border distance alone, motion and spine tracking, and the P system
(:func:`pytest_enps.psystem._flat.enps_step` with the six inputs written).  What the whole
kernel costs beyond their sum is the loop's own bookkeeping (oracle, trace, the copy of the
state kept for error messages); what ``drive_many`` costs beyond the kernel is per-episode
Python (tables, noise draws, the finished ``Run``).
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from _util import ROOT, median_seconds
from numba import njit

from pytest_enps.psystem import load
from pytest_enps.psystem._flat import enps_step, flatten
from pytest_enps.robot.kinematics import COS_SERIES, SIN_SERIES, series_terms
from pytest_enps.sim import _compiled
from pytest_enps.sim import _kernel as k
from pytest_enps.sim.batch import drive_many
from pytest_enps.sim.bindings import Binding
from pytest_enps.sim.episode import make_world
from pytest_enps.sim.shapes import curved_roads


@njit
def _sensing(segs, grid_f, keys, table, count, frames, ir_table, params, poses, noise, out,
             seen, reach):  # type: ignore[no-untyped-def]  # fmt: skip
    total = 0.0
    for q in range(poses.shape[0]):
        x, y, c, s = poses[q, 0], poses[q, 1], poses[q, 2], poses[q, 3]
        row = k._row(grid_f, keys, x, y)
        n_seen = 0
        if count[row] > 0:
            _, n_seen, _ = k._surroundings(segs, table, count, row, x, y, reach, seen)
        k._sense(segs, seen, n_seen, frames, ir_table, params, x, y, c, s, noise,
                 q % noise.shape[0], True, False, out)  # fmt: skip
        total += out[0]
    return total


@njit
def _grid(segs, grid_f, keys, table, count, poses, seen, reach):  # type: ignore[no-untyped-def]
    total = 0.0
    for q in range(poses.shape[0]):
        row = k._row(grid_f, keys, poses[q, 0], poses[q, 1])
        if count[row] > 0:
            border, n_seen, _ = k._surroundings(segs, table, count, row, poses[q, 0], poses[q, 1],
                                             reach, seen)  # fmt: skip
            total += border + n_seen
    return total


@njit
def _motion(spine, poses, params, terms, sin_c, cos_c, window):  # type: ignore[no-untyped-def]
    total, seg = 0.0, 0
    for q in range(poses.shape[0]):
        x, y, _, _ = k._arc_step(poses[q, 0], poses[q, 1], poses[q, 2], poses[q, 3], 3.0, 3.1,
                                 params, terms, sin_c, cos_c)  # fmt: skip
        seg, prog, lat = k._track(spine, seg, x, y, window)
        total += prog + lat
    return total


@njit
def _psystem(v, ints, layout, consts, shares, produced, active, stack, n, in_slots):  # type: ignore[no-untyped-def]
    for q in range(n):
        for i in range(len(in_slots)):
            v[in_slots[i]] = 0.01 * (q % 7)
        enps_step(v, ints, layout, consts, shares, produced, active, stack)
    return v[0]


def median_cpu(fn: Callable[[], Any], repeat: int) -> float:
    return median_seconds(fn, repeat, clock=time.process_time)


def _world_parts(world: Any, run: Any, repeat: int) -> tuple[float, float, float]:
    """Sensing, grid-and-border and motion CPU seconds over ``run``'s poses in ``world``."""
    tables = _compiled._Tables(world)
    theta = run.poses[:, 2]
    poses = np.ascontiguousarray(np.column_stack([run.poses[:, :2], np.cos(theta),
                                                  np.sin(theta)]))  # fmt: skip
    frames = np.ascontiguousarray(np.stack([world.frames.x, world.frames.y, world.frames.c,
                                            world.frames.s]))  # fmt: skip
    ir = world.ir
    ir_table = np.ascontiguousarray(np.stack([ir.d, ir.v, ir.s, ir.v_slope, ir.s_slope]))
    robot = world.robot
    params = np.array([robot.body_radius, robot.max_wheel_speed, world.width / 2, 0.1, 1.0,
                       0.01, robot.time_step, world.sense_reach, world.ray_reach,
                       math.cos(robot.ir_pitch), robot.wheel_radius, robot.axle_length,
                       ir.range, ir.no_hit_value, ir.no_hit_sigma, 1.0])  # fmt: skip
    noise = np.random.default_rng(0).standard_normal((256, 8))
    out, seen = np.zeros(8), np.zeros(max(tables.table.shape[1], 1), dtype=np.int64)
    grid = (tables.segs, tables.grid_f, tables.keys, tables.table, tables.count)
    reach, terms = world.sense_reach, series_terms(robot, robot.time_step)
    series = (np.array(SIN_SERIES), np.array(COS_SERIES))
    return (
        median_cpu(
            lambda: _sensing(*grid, frames, ir_table, params, poses, noise, out, seen, reach),
            repeat,
        ),
        median_cpu(lambda: _grid(*grid, poses, seen, reach), repeat),
        median_cpu(
            lambda: _motion(tables.spine, poses, params, terms, *series, world.track_window), repeat
        ),
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    repeat = parser.parse_args().repeat
    model, binding = load(ROOT / "models" / "m2.pep"), Binding()
    flat = flatten(model)
    assert flat is not None
    worlds = [make_world(road) for road in curved_roads(20, seed=7)]
    seeds = list(range(20))
    runs = drive_many(worlds, model, seeds=seeds)
    steps = sum(run.steps for run in runs)
    parts = {"sensing (grid, reach, 8 rays, IR table)": 0.0, "  of which grid and border": 0.0,
             "motion and spine tracking": 0.0}  # fmt: skip
    for world, run in zip(worlds, runs, strict=True):
        assert not isinstance(world, str)
        for label, seconds in zip(parts, _world_parts(world, run, repeat), strict=True):
            parts[label] += seconds
    values = _compiled._start_values(model, binding)
    in_slots = np.array([model.names.index(n) for n in binding.input_names], dtype=np.int64)
    work = (np.zeros(flat.programs), np.zeros(flat.programs, dtype=np.bool_),
            np.zeros(flat.stack + 1))  # fmt: skip
    parts["P system (enps_step)"] = median_cpu(
        lambda: _psystem(values, flat.ints, flat.layout, flat.consts, flat.shares, *work, steps,
                         in_slots), repeat)  # fmt: skip
    whole = median_cpu(lambda: drive_many(worlds, model, seeds=seeds), repeat)
    in_kernel = [0.0]
    real = _compiled.episode

    def timed(*args: Any) -> int:
        start = time.process_time()
        status: int = real(*args)
        in_kernel[0] += time.process_time() - start
        return status

    _compiled.episode = timed  # type: ignore[assignment]
    try:
        for _ in range(repeat):
            drive_many(worlds, model, seeds=seeds)
    finally:
        _compiled.episode = real
    parts["the whole kernel (episode)"] = in_kernel[0] / repeat
    for label, seconds in parts.items():
        print(f"{label:42} {seconds / steps * 1e6:6.3f} µs a step")
    print(f"{'drive_many, all of it':42} {whole / steps * 1e6:6.3f} µs a step ({steps:,} steps)")


if __name__ == "__main__":
    main()
