"""Batched lockstep: N episodes (different roads, one model) advanced together.

One :class:`~pytest_enps.psystem.batch.BatchEngine` steps every P system at once; sensing,
motion, spine tracking and the oracle run as array operations over the episodes still running.
Each episode finishes on its own.  The kernels are the single path's (:mod:`.episode`), so a
batched episode gives the same floats, steps and verdict as :func:`~.episode.drive`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pytest_enps.robot.ir import noisy_reading
from pytest_enps.robot.kinematics import arc_step, check_time_step
from pytest_enps.sim._geometry import Segments, Spine, cast, nearest_distance, track, track_many
from pytest_enps.sim.bindings import Binding
from pytest_enps.sim.episode import (
    NOISE_BLOCK,
    Limits,
    finish_run,
    invalid_run,
    make_world,
    start_segment,
)
from pytest_enps.sim.run import Run
from pytest_enps.sim.world import World, effective_distance, ray_frames

__all__ = ["drive_many"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


@dataclass(eq=False)
class _Pack:
    """Every world's segments, grid and spine concatenated, with per-episode offsets."""

    segs: Segments
    table: IntArray
    count: IntArray
    cell_off: IntArray
    x0: FloatArray
    y0: FloatArray
    h: FloatArray
    nx: IntArray
    ny: IntArray
    spine: Spine
    lo: IntArray
    hi: IntArray

    @classmethod
    def build(cls, worlds: Sequence[World]) -> _Pack:
        seg_off = np.cumsum([0] + [len(w.segments.ax) for w in worlds])
        segs = Segments(
            *(np.concatenate([getattr(w.segments, f) for w in worlds])
              for f in ("ax", "ay", "ex", "ey", "ee", "reflection", "is_border"))
        )  # fmt: skip
        dummy = int(seg_off[-1]) - 1
        k_max = max(w.grid.table.shape[1] for w in worlds)
        tables = []
        for w, off in zip(worlds, seg_off, strict=False):
            t = w.grid.table
            is_dummy = t == w.segments.dummy
            g = np.where(is_dummy, dummy, t + off)
            tables.append(np.pad(g, ((0, 0), (0, k_max - t.shape[1])), constant_values=dummy))
        cell_off = np.cumsum([0] + [len(w.grid.table) for w in worlds])[:-1]
        sp_off = np.cumsum([0] + [len(w.spine.ax) for w in worlds])
        fields = ("ax", "ay", "ex", "ey", "ee", "cum", "seglen")
        arrays = {f: np.concatenate([getattr(w.spine, f) for w in worlds]) for f in fields}
        spine = Spine(**arrays, length=0.0)
        return cls(
            segs, np.vstack(tables), np.concatenate([w.grid.count for w in worlds]),
            cell_off.astype(np.intp), np.array([w.grid.x0 for w in worlds]),
            np.array([w.grid.y0 for w in worlds]), np.array([w.grid.h for w in worlds]),
            np.array([w.grid.nx for w in worlds]), np.array([w.grid.ny for w in worlds]),
            spine, sp_off[:-1].astype(np.intp), (sp_off[1:] - 1).astype(np.intp),
        )  # fmt: skip

    def cells(self, e: IntArray, x: FloatArray, y: FloatArray) -> IntArray:
        """Global grid rows of robots of episodes ``e`` at (x, y) (same arithmetic as Grid)."""
        ix = np.floor((x - self.x0[e]) / self.h[e]).astype(np.intp)
        iy = np.floor((y - self.y0[e]) / self.h[e]).astype(np.intp)
        nx, ny = self.nx[e], self.ny[e]
        inside = (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
        result: IntArray = self.cell_off[e] + np.where(inside, ix * ny + iy, nx * ny)
        return result


def drive_many(
    roads: Sequence[Any],
    model: Any,
    *,
    binding: Binding | None = None,
    seeds: int | Sequence[int] = 0,
    limits: Limits | None = None,
    **world_options: Any,
) -> list[Run]:
    """Episodes of ``model`` on every road, in lockstep; ``runs[i]`` equals
    ``drive(roads[i], model, seed=seeds[i], ...)``."""
    from pytest_enps.psystem import load
    from pytest_enps.psystem.batch import BatchEngine
    from pytest_enps.psystem.model import Model

    limits = limits or Limits()
    binding = binding or Binding()
    seed_list = [seeds] * len(roads) if isinstance(seeds, int) else list(seeds)
    if len(seed_list) != len(roads):
        raise ValueError(f"{len(roads)} roads but {len(seed_list)} seeds")
    runs: list[Run | None] = [None] * len(roads)
    worlds: list[World] = []
    order: list[int] = []
    for i, road in enumerate(roads):
        world = make_world(road, **world_options)
        if isinstance(world, str):
            runs[i] = invalid_run(world, seed_list[i])
        else:
            worlds.append(world)
            order.append(i)
    if not worlds:
        return [r for r in runs if r is not None]
    if not isinstance(model, Model):
        model = load(model)
    binding.check(model.variable_names, model.enzyme_names, str(model.path))
    engine = BatchEngine(model, len(worlds), seed=seed_list[order[0]], on_error="nan")
    for name, value in binding.constants.items():
        engine.set(name, value)
    for name in binding.enzymes_to_set(model.enzyme_names):
        engine.set(name, binding.enzyme_value)
    done = _lockstep(worlds, [seed_list[i] for i in order], engine, binding, limits)
    for i, run in zip(order, done, strict=True):
        runs[i] = run
    return [r for r in runs if r is not None]


def _lockstep(
    worlds: list[World], seeds: list[int], engine: Any, binding: Binding, limits: Limits
) -> list[Run]:
    n = len(worlds)
    robot = worlds[0].robot
    if any(w.robot != robot for w in worlds):
        raise ValueError("all worlds of a batch must use the same robot")
    dt = robot.time_step
    check_time_step(robot, dt)
    pack = _Pack.build(worlds)
    r = robot.body_radius
    vmax = robot.max_wheel_speed
    length = np.array([w.spine.length for w in worlds])
    half_width = np.array([w.width / 2 for w in worlds])
    goal = length - 2.0 * r
    max_steps = np.array([math.ceil(limits.time_limit(float(L)) / dt - 1e-9) for L in length])
    stuck_steps = math.ceil(limits.stuck_time / dt - 1e-9)
    tolerance = limits.oob_tolerance
    has_obstacles = np.array([bool(w.obstacles) for w in worlds])
    state = engine.state
    in_rows = np.array([engine.slot(name) for name in binding.input_names], dtype=np.intp)
    left_row, right_row = engine.slot(binding.left), engine.slot(binding.right)
    names = tuple(engine.names)
    name_rows = np.array([engine.slot(nm) for nm in names], dtype=np.intp)

    rngs = [np.random.default_rng(s) for s in seeds] if limits.noise else None
    noise = np.stack([g.standard_normal((NOISE_BLOCK, 8)) for g in rngs]) if rngs else None

    start = [w.start_pose() for w in worlds]
    x, y, c, s = (np.array([p[i] for p in start]) for i in range(4))
    seg = np.empty(n, dtype=np.intp)
    prog = np.empty(n)
    lat = np.empty(n)
    for e, w in enumerate(worlds):
        j0 = start_segment(w.spine, float(x[e]), float(y[e]))
        j, p, la = track(w.spine, j0, float(x[e]), float(y[e]), limits.window)
        seg[e], prog[e], lat[e] = j + pack.lo[e], p, la
    ep = np.arange(n)
    min_clear = half_width - np.abs(lat) - r
    best = prog.copy()
    best_step = np.zeros(n, dtype=np.intp)
    final: dict[int, tuple[str, str, float, float]] = {}
    first_rows = np.column_stack([x, y, c, s, lat, np.zeros(n)])
    logs_ep: list[IntArray] = []
    logs_pose: list[FloatArray] = []
    logs_read: list[FloatArray] = []
    logs_wheel: list[FloatArray] = []
    logs_vars: list[FloatArray] = []
    gcell = pack.cells(ep, x, y)
    k = 0
    while len(ep):
        # -- sense ---------------------------------------------------------------------------
        d_eff = np.full((len(ep), 8), np.inf)
        near = np.nonzero(pack.count[gcell] > 0)[0]
        if len(near):
            idx = pack.table[gcell[near]]
            ox, oy, dx, dy = ray_frames(x[near, None], y[near, None], c[near, None], s[near, None])
            t, factor = cast(ox, oy, dx, dy, idx, pack.segs)
            d_eff[near] = effective_distance(t, factor, robot)
        rows = None if noise is None else noise[ep, k % NOISE_BLOCK]
        readings = noisy_reading(d_eff, rows)
        values = binding.convert(readings)
        state[in_rows[:, None], ep[None, :]] = values.T
        engine.step()
        left = state[left_row, ep].copy()
        right = state[right_row, ep].copy()
        k += 1
        if limits.record_variables:
            logs_vars.append(state[name_rows[:, None], ep[None, :]].T.copy())
        bad = ~(np.isfinite(left) & np.isfinite(right))
        left = np.minimum(np.maximum(left, -vmax), vmax)
        right = np.minimum(np.maximum(right, -vmax), vmax)
        # -- move, locate, judge ---------------------------------------------------------------
        nx_, ny_, nc_, ns_ = arc_step(x, y, c, s, left, right, dt, robot)
        x = np.where(bad, x, nx_)
        y = np.where(bad, y, ny_)
        c = np.where(bad, c, nc_)
        s = np.where(bad, s, ns_)
        lo, hi = pack.lo[ep], pack.hi[ep]
        nseg, nprog, nlat = track_many(pack.spine, seg, x, y, lo, hi, limits.window)
        seg = np.where(bad, seg, nseg)
        prog = np.where(bad, prog, nprog - 0.0)
        lat = np.where(bad, lat, nlat)
        gcell = pack.cells(ep, x, y)
        clearance = half_width[ep] - np.abs(lat) - r
        near = np.nonzero((pack.count[gcell] > 0) & ~bad)[0]
        if len(near):
            idx = pack.table[gcell[near]]
            clearance[near] = nearest_distance(x[near], y[near], idx, pack.segs, True) - r
        frac = np.zeros(len(ep))
        for i in np.nonzero((clearance < 0.0) & ~bad)[0]:
            world = worlds[ep[i]]
            frac[i] = max(world.oob_fraction(float(x[i]), float(y[i])), 1e-12)
        min_clear[ep] = np.where(bad, min_clear[ep], np.minimum(min_clear[ep], clearance))
        wheels = np.column_stack([np.where(bad, np.nan, left), np.where(bad, np.nan, right)])
        logs_ep.append(ep)
        logs_pose.append(np.column_stack([x, y, c, s, lat, frac]))
        logs_read.append(readings)
        logs_wheel.append(wheels)
        # -- the oracle, in the single path's order ---------------------------------------------
        finished = bad.copy()
        for i in np.nonzero(bad)[0]:
            e = int(ep[i])
            name, value = (
                (binding.left, state[left_row, e]) if not math.isfinite(state[left_row, e])
                else (binding.right, state[right_row, e])
            )  # fmt: skip
            final[e] = ("ERROR", f"non-finite speed {name} = {float(value)} at step {k}",
                        float(prog[i]), float(min_clear[e]))  # fmt: skip
        active = ~finished
        off = active & (frac > tolerance)
        _finish(final, off, ep, prog, length, "FAIL", "drove off the road at {p}")
        active &= ~off
        hit = np.zeros(len(ep), dtype=bool)
        for i in np.nonzero(active & has_obstacles[ep] & (pack.count[gcell] > 0))[0]:
            hit[i] = worlds[ep[i]].collides(float(x[i]), float(y[i]))
        _finish(final, hit, ep, prog, length, "FAIL", "collision with an obstacle at {p}")
        active &= ~hit
        passed = active & (prog >= goal[ep])
        _finish(final, passed, ep, prog, length, "PASS", "reached the end of the road")
        active &= ~passed
        improved = prog > best[ep] + limits.stuck_distance
        best[ep] = np.where(active & improved, prog, best[ep])
        best_step[ep] = np.where(active & improved, k, best_step[ep])
        stuck = active & ~improved & (k - best_step[ep] >= stuck_steps)
        msg = "stuck at {p}: no progress for " + f"{limits.stuck_time:g} s"
        _finish(final, stuck, ep, prog, length, "FAIL", msg)
        active &= ~stuck
        late = active & (k >= max_steps[ep])
        _finish(final, late, ep, prog, length, "FAIL", "timeout at {p} after " + f"{k * dt:g} s")
        active &= ~late
        for i in np.nonzero(~active)[0]:
            e = int(ep[i])
            o, d, p, _ = final[e]
            final[e] = (o, d, p, float(min_clear[e]))
        keep = active
        ep, x, y, c, s, seg, prog, lat, gcell = (
            a[keep] for a in (ep, x, y, c, s, seg, prog, lat, gcell)
        )
        if noise is not None and rngs is not None and k % NOISE_BLOCK == 0:
            for e in ep:
                noise[e] = rngs[e].standard_normal((NOISE_BLOCK, 8))
    return _assemble(worlds, seeds, final, first_rows, logs_ep, logs_pose, logs_read,
                     logs_wheel, logs_vars if limits.record_variables else None, names)  # fmt: skip


def _finish(
    final: dict[int, tuple[str, str, float, float]], mask: NDArray[np.bool_], ep: IntArray,
    prog: FloatArray, length: FloatArray, outcome: str, template: str,
) -> None:  # fmt: skip
    for i in np.nonzero(mask)[0]:
        e = int(ep[i])
        percent = f"{100.0 * min(max(prog[i] / length[e], 0.0), 1.0):.0f} %"
        final[e] = (outcome, template.format(p=percent), float(prog[i]), 0.0)


def _assemble(
    worlds: list[World], seeds: list[int], final: dict[int, tuple[str, str, float, float]],
    first_rows: FloatArray, logs_ep: list[IntArray], logs_pose: list[FloatArray],
    logs_read: list[FloatArray], logs_wheel: list[FloatArray], logs_vars: list[FloatArray] | None,
    names: tuple[str, ...],
) -> list[Run]:  # fmt: skip
    eps = np.concatenate(logs_ep)
    order = np.argsort(eps, kind="stable")
    bounds = np.searchsorted(eps[order], np.arange(len(worlds) + 1))
    poses = np.concatenate(logs_pose)[order]
    reads = np.concatenate(logs_read)[order]
    wheels = np.concatenate(logs_wheel)[order]
    variables = None if logs_vars is None else np.concatenate(logs_vars)[order]
    runs = []
    for e, world in enumerate(worlds):
        a, b = bounds[e], bounds[e + 1]
        outcome, description, prog, min_clear = final[e]
        table = np.vstack([first_rows[e : e + 1], poses[a:b]])
        runs.append(finish_run(
            world, table, reads[a:b], wheels[a:b], outcome, description, prog, min_clear,
            seeds[e], names, None if variables is None else variables[a:b],
        ))  # fmt: skip
    return runs
