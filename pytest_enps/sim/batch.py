"""Batched runs: N episodes (different roads, one model), each equal to its single run.

Episodes the compiled loop covers (:mod:`._compiled`: any road or scenario, a model of
arithmetic without random program choices, which includes the paper's) run there, one after
another, at ~1 µs a step.  The others advance together in the numpy lockstep described
here, which applies obstacles but not the robot's faults nor a scenario's cruise speed
(:attr:`.World.needs_reference`): those episodes run on the reference, :func:`.episode.drive`.

One :class:`~pytest_enps.psystem.batch.BatchEngine` steps every P system at once; sensing,
motion, spine tracking and the oracle run as array operations over the episodes still running
(:mod:`._lockstep`, :func:`~pytest_enps.robot.kinematics.arc_step_many`).  Each episode
finishes on its own and is dropped from every array and from the engine (:meth:`keep`); the
last :data:`TAIL` are resumed on the single path (:func:`.episode.resume`), where a step
costs ~18 µs per robot instead of a lockstep step's ~120 µs of numpy calls.  Every kernel
performs the single path's operations in its order, so a batched episode gives the same
floats, steps and verdict as :func:`~.episode.drive`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pytest_enps.robot.kinematics import arc_step_many, check_time_step
from pytest_enps.sim import episode
from pytest_enps.sim._geometry import track
from pytest_enps.sim._lockstep import Pack, clearance, sense
from pytest_enps.sim._lockstep import track as track_all
from pytest_enps.sim.bindings import Binding
from pytest_enps.sim.episode import (
    NOISE_BLOCK,
    Limits,
    Log,
    Resume,
    finish_run,
    invalid_run,
    make_world,
    model_fault,
    off_road_fraction,
    resume,
    start_segment,
)
from pytest_enps.sim.run import Run
from pytest_enps.sim.world import World

__all__ = ["TAIL", "drive", "drive_many"]

TAIL = 8
"""Episodes still running when the lockstep hands them to the single path: a lockstep step
costs ~120 µs of numpy calls however few episodes remain (+ ~1.3 µs per episode), a
plain-Python step ~16-18 µs each; 8-12 measured best on bench_sim's batches."""

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.integer[Any]]


def drive(
    road: Any,
    controller: Any,
    *,
    binding: Binding | None = None,
    seed: int = 0,
    limits: Limits | None = None,
    compiled: bool | None = None,
    **world_options: Any,
) -> Run:
    """Run one episode of ``controller`` (a Model, a ``.pep`` path or an engine) on ``road``
    (a Road, a :class:`~pytest_enps.scenarios.Scenario` or a :class:`World`) and judge it.

    A model (not an engine object) in a world the compiled loop covers runs there
    (:mod:`._compiled`, the same floats ~15x faster) unless ``compiled=False``; anything
    else on the plain-Python reference, :func:`.episode.drive`.  Dispatching here, above
    both, lets data flow one way: the compiled loop uses the reference's oracle pieces and
    the reference knows nothing of it."""
    world = make_world(road, **world_options)
    if isinstance(world, str):
        return invalid_run(world, seed)
    if compiled is not False and not hasattr(controller, "step"):
        from pytest_enps.sim import _compiled

        run = _compiled.drive_one(world, controller, binding or Binding(), seed,
                                  limits or Limits())  # fmt: skip
        if run is not None:
            return run
    return episode.drive(world, controller, binding=binding, seed=seed, limits=limits)


def drive_many(
    roads: Sequence[Any],
    model: Any,
    *,
    binding: Binding | None = None,
    seeds: int | Sequence[int] = 0,
    limits: Limits | None = None,
    tail: int = TAIL,
    compiled: bool | None = None,
    **world_options: Any,
) -> list[Run]:
    """Episodes of ``model`` on every road, in lockstep; ``runs[i]`` equals
    ``drive(roads[i], model, seed=seeds[i], ...)`` float for float (for models that make no
    random program choices: the batched engine draws those from its own generator).

    Episodes the compiled loop covers (:func:`._compiled.covers`: any world, a model of
    arithmetic without random choices, numba installed) run there, one after another, unless
    ``compiled=False``; the others in the numpy lockstep, but for worlds with faults or a
    cruise speed (the reference episode's, then).  Once at most ``tail`` lockstep
    episodes are still running, each finishes on the single path, resumed from the lockstep's
    state (0: the lockstep runs to the end)."""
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
    if compiled is not False:
        worlds, order = _compiled_first(worlds, order, model, binding, seed_list, limits, runs)
    # Faults and the cruise speed are the compiled loop's and the reference's, not the
    # lockstep's: what the compiled loop did not run goes to the reference then.
    for world, i in zip(worlds, order, strict=True):
        if world.needs_reference:
            runs[i] = episode.drive(world, model, binding=binding, seed=seed_list[i], limits=limits)
    order = [i for i in order if runs[i] is None]
    worlds = [w for w in worlds if not w.needs_reference]
    if not worlds:
        return [r for r in runs if r is not None]
    engine = BatchEngine(model, len(worlds), seed=seed_list[order[0]], on_error="nan")
    for name, value in binding.constants.items():
        engine.set(name, value)
    for name in binding.enzymes_to_set(model.enzyme_names):
        engine.set(name, binding.enzyme_value)
    # Parallel rays divide by zero (their inf/nan fail the hit tests); one errstate for the
    # whole run costs less than one per ray cast.
    with np.errstate(divide="ignore", invalid="ignore"):
        done = _lockstep(worlds, [seed_list[i] for i in order], engine, binding, limits, tail)
    for i, run in zip(order, done, strict=True):
        runs[i] = run
    return [r for r in runs if r is not None]


def _compiled_first(
    worlds: list[World], order: list[int], model: Any, binding: Binding, seeds: list[int],
    limits: Limits, runs: list[Run | None],
) -> tuple[list[World], list[int]]:  # fmt: skip
    """Run the episodes the compiled loop covers into ``runs``; return the others."""
    from pytest_enps.sim import _compiled

    flat = _compiled.plan(model)
    if flat is None:
        return worlds, order
    chosen = [j for j, w in enumerate(worlds) if _compiled.covers(w, binding)]
    if not chosen:
        return worlds, order
    done = _compiled.drive_compiled(
        [worlds[j] for j in chosen], model, flat, binding, [seeds[order[j]] for j in chosen],
        limits,
    )  # fmt: skip
    for j, run in zip(chosen, done, strict=True):
        runs[order[j]] = run
    rest = sorted(set(range(len(worlds))) - set(chosen))
    return [worlds[j] for j in rest], [order[j] for j in rest]


def _lockstep(
    worlds: list[World], seeds: list[int], engine: Any, binding: Binding, limits: Limits,
    tail: int,
) -> list[Run]:  # fmt: skip
    n = len(worlds)
    robot = worlds[0].robot
    if any(w.robot != robot for w in worlds):
        raise ValueError("all worlds of a batch must use the same robot")
    dt = robot.time_step
    check_time_step(robot, dt)
    pack = Pack.build(worlds)
    ir, frames = worlds[0].ir, worlds[0].frames
    n_sensors = len(robot.sensors)
    r = robot.body_radius
    vmax = robot.max_wheel_speed
    length = np.array([w.spine.length for w in worlds])
    half_width = np.array([w.width / 2 for w in worlds])
    goal = length - 2.0 * r
    max_steps = np.array([math.ceil(limits.time_limit(float(L)) / dt - 1e-9) for L in length])
    stuck_steps = math.ceil(limits.stuck_time / dt - 1e-9)
    tolerance = limits.oob_tolerance
    has_obstacles = np.array([bool(w.obstacles) for w in worlds])
    any_obstacles = bool(has_obstacles.any())
    state = engine.state
    in_rows = np.array([engine.slot(name) for name in binding.input_names], dtype=np.intp)
    left_row, right_row = engine.slot(binding.left), engine.slot(binding.right)
    names = tuple(engine.names)
    name_rows = np.array([engine.slot(nm) for nm in names], dtype=np.intp)

    rngs = [np.random.default_rng(s) for s in seeds] if limits.noise else None
    # (step in block, episode, sensor): a step reads one contiguous slab, not N scattered rows
    noise = (
        np.stack([g.standard_normal((NOISE_BLOCK, n_sensors)) for g in rngs], axis=1)
        if rngs
        else None
    )

    start = [w.start_pose() for w in worlds]
    x, y, c, s = (np.array([p[i] for p in start]) for i in range(4))
    seg: IntArray = np.empty(n, dtype=np.intp)
    windows = np.array([limits.window or w.track_window for w in worlds], dtype=np.intp)
    prog = np.empty(n)
    lat = np.empty(n)
    for e, w in enumerate(worlds):
        j0 = start_segment(w.spine, float(x[e]), float(y[e]))
        j, p, la = track(w.spine, j0, float(x[e]), float(y[e]), int(windows[e]))
        seg[e], prog[e], lat[e] = j + pack.lo[e], p, la
    ep = np.arange(n)
    min_clear = half_width - np.abs(lat) - r
    best = prog.copy()
    best_step = np.zeros(n, dtype=np.intp)
    final: dict[int, tuple[str, str, float, float]] = {}
    tails: dict[int, Log] = {}  # the single path's part of the episodes handed over
    first_rows = np.column_stack([x, y, c, s, lat, np.zeros(n)])
    logs_ep: list[IntArray] = []
    logs_pose: list[tuple[FloatArray, ...]] = []
    logs_read: list[FloatArray] = []
    logs_wheel: list[tuple[FloatArray, FloatArray]] = []
    logs_vars: list[FloatArray] = []
    # Per-episode constants, gathered for the active episodes only when some finish.  The
    # rays' ones are repeated per sensor: numpy is ~3x slower broadcasting (M, 1) against
    # (M, 8) than on two contiguous (M, 8) arrays.
    per_ray = np.array([[0.5 * w.ray_reach] for w in worlds])
    consts: tuple[Any, ...] = (
        pack.lo, pack.hi, windows, half_width, goal, max_steps, has_obstacles,
        np.repeat(per_ray, n_sensors, axis=1), pack.grid.params.T.copy(),
        np.repeat(pack.rays.params.T[:, :, None], n_sensors, axis=2),
    )  # fmt: skip
    lo, hi, win, hw, goal_e, max_steps_e, obstacles_e, half_ray, grid_p, ray_p = consts
    grid_rows = tuple(grid_p)  # unpacked once per compaction, not per step
    gcell: IntArray = pack.grid.rows(grid_rows, x, y)
    widest = int(windows.max())
    offsets = np.arange(-widest, widest + 1)[None, :]  # clipped to each robot's own window
    # With one window for all, clipping seg + offsets to the robot's spine is enough.
    same_window = bool(np.all(windows == widest))
    spine_lo, spine_hi = lo[:, None], hi[:, None]
    speed_rows = np.array([left_row, right_row], dtype=np.intp)  # checked, clamped as a block
    stuck_needs_no_progress = stuck_steps < 1  # else best_step == k rules stuck out anyway
    cos_pitch = math.cos(robot.ir_pitch)
    k = 0
    while len(ep):
        # -- sense ---------------------------------------------------------------------------
        near = pack.grid.occupied[gcell].nonzero()[0]  # no segment within sight elsewhere
        if len(near) == len(ep):
            d_eff = sense(pack, frames, cos_pitch, ray_p, x, y, c, s, half_ray)
        else:
            d_eff = np.empty((len(ep), n_sensors))
            d_eff.fill(np.inf)
            if len(near):
                # take(axis=1), not ray_p[:, near]: that result is strided, slowing every use
                near_p = ray_p.take(near, axis=1)
                d_eff[near] = sense(pack, frames, cos_pitch, near_p, x[near], y[near], c[near],
                                    s[near], half_ray[near])  # fmt: skip
        rows = None if noise is None else noise[k % NOISE_BLOCK]  # compacted with ep
        readings = ir.noisy(d_eff, rows)
        values = binding.convert(readings)
        state[in_rows] = values.T  # column j is episode ep[j]: the engine keeps running ones
        before = state.copy()  # to name the failing program of an episode that ERRORs
        engine.step()
        k += 1
        if limits.record_variables:
            logs_vars.append(state[name_rows].T.copy())
        raw = state.take(speed_rows, axis=0)
        # Every value, not only the motors': a runtime error anywhere is an ERROR, as on the
        # single path and the compiled loop.  (The state's rows are the model's names.)
        bad = ~np.isfinite(state).all(axis=0)
        speeds = np.minimum(np.maximum(raw, -vmax), vmax)
        left, right = speeds
        any_bad = np.count_nonzero(bad) > 0
        # -- move, locate, judge ---------------------------------------------------------------
        moved = arc_step_many(x, y, c, s, speeds, dt, robot)
        if same_window:
            first, last = spine_lo, spine_hi
        else:
            first, last = np.maximum(lo, seg - win)[:, None], np.minimum(hi, seg + win)[:, None]
        located = track_all(pack, seg, moved[0], moved[1], first, last, offsets)
        if any_bad:  # an ERROR robot stays where it was
            moved = _keep_where(bad, (x, y, c, s), moved)
            located = _keep_where(bad, (seg, prog, lat), located)
        x, y, c, s = moved
        seg, prog, lat = located
        gcell = pack.grid.rows(grid_rows, x, y)
        clear = clearance(pack, gcell, x, y, hw - np.abs(lat) - r, r)
        frac = np.zeros(len(ep))
        for i in (clear < 0.0).nonzero()[0]:
            if not bad[i]:
                by_border = bool(pack.grid.occupied[gcell[i]])
                frac[i] = off_road_fraction(
                    worlds[ep[i]], float(x[i]), float(y[i]), float(clear[i]), by_border
                )
        if any_bad:
            clear = np.where(bad, min_clear, clear)
            wheels = (np.where(bad, np.nan, left), np.where(bad, np.nan, right))
        else:
            wheels = (left, right)
        min_clear = np.minimum(min_clear, clear)
        logs_ep.append(ep)  # columns, stacked once at the end (these arrays are never mutated)
        logs_pose.append((x, y, c, s, lat, frac))
        logs_read.append(readings)
        logs_wheel.append(wheels)
        # -- the oracle, in the single path's order ---------------------------------------------
        off = frac > tolerance
        ended = bad | off
        hit = off  # all False where it matters: off is checked first
        if any_obstacles:
            hit = np.zeros(len(ep), dtype=bool)
            for i in (obstacles_e & pack.grid.occupied[gcell]).nonzero()[0]:
                hit[i] = worlds[ep[i]].collides(float(x[i]), float(y[i]))
            ended |= hit
        passed = prog >= goal_e
        improved = prog > best + limits.stuck_distance
        best = np.where(improved, prog, best)
        best_step = np.where(improved, k, best_step)
        stuck = best_step <= k - stuck_steps
        if stuck_needs_no_progress:
            stuck &= ~improved
        late = k >= max_steps_e
        ended |= passed
        ended |= stuck
        ended |= late
        if np.count_nonzero(ended):
            for j in ended.nonzero()[0].tolist():
                e = int(ep[j])
                if bad[j]:
                    verdict = (
                        "ERROR",
                        model_fault(engine.model, before[name_rows, j], state[name_rows, j], k),
                    )
                else:
                    verdict = _verdict(j, k, off, hit, passed, stuck, late,
                                       float(prog[j]) / float(length[e]), limits, dt)  # fmt: skip
                final[e] = (*verdict, float(prog[j]), float(min_clear[j]))
            keep = ~ended
            running = keep.nonzero()[0]
            if len(running):
                engine.keep(running)
                state = engine.state
            ep, x, y, c, s, seg, prog, lat, gcell, best, best_step, min_clear = (
                a[keep] for a in (ep, x, y, c, s, seg, prog, lat, gcell, best, best_step, min_clear)
            )
            consts = tuple(a[keep] for a in consts[:-2]) + tuple(
                a.take(running, axis=1) for a in consts[-2:]
            )
            lo, hi, win, hw, goal_e, max_steps_e, obstacles_e, half_ray, grid_p, ray_p = consts
            spine_lo, spine_hi, grid_rows = lo[:, None], hi[:, None], tuple(grid_p)
            if noise is not None:
                noise = noise.take(running, axis=1)
        if noise is not None and rngs is not None and k % NOISE_BLOCK == 0:
            for j, e in enumerate(ep.tolist()):
                noise[:, j] = rngs[e].standard_normal((NOISE_BLOCK, n_sensors))
        if 0 < len(ep) <= tail:
            single = _single_engine(engine)
            for j, e in enumerate(ep.tolist()):
                at = Resume(
                    float(x[j]), float(y[j]), float(c[j]), float(s[j]), int(seg[j] - lo[j]),
                    float(prog[j]), float(lat[j]), float(min_clear[j]), float(best[j]),
                    int(best_step[j]), k, None if noise is None else noise[:, j].tolist(),
                    None if rngs is None else rngs[e],
                )  # fmt: skip
                # One engine for all (they run one after another): compiling costs ~15 ms.
                single.seed = seeds[e]
                single.reset()
                single.raw[:] = state[name_rows, j].tolist()
                single.steps = k
                log = tails[e] = Log()
                outcome, description = resume(worlds[e], single, binding, limits, at, log)
                final[e] = (outcome, description, at.prog, at.min_clear)
            break
    return _assemble(worlds, seeds, final, first_rows, logs_ep, logs_pose, logs_read,
                     logs_wheel, logs_vars if limits.record_variables else None, names,
                     tails)  # fmt: skip


def _single_engine(batch: Any) -> Any:
    """A single engine for the batch's model, to be loaded with one instance's state (its
    :attr:`raw` values in the model's names order).  Both engines compute in IEEE doubles with
    the same operations, so it goes on exactly as the batch column would (values the single
    engine would hold as Python ints are equal floats here)."""
    from pytest_enps.psystem.engine import Engine

    return Engine(batch.model, on_error="nan")


def _keep_where(bad: NDArray[np.bool_], old: tuple[Any, ...], new: tuple[Any, ...]) -> Any:
    return tuple(np.where(bad, a, b) for a, b in zip(old, new, strict=True))


def _verdict(
    i: int, k: int, off: NDArray[np.bool_], hit: NDArray[np.bool_], passed: NDArray[np.bool_],
    stuck: NDArray[np.bool_], late: NDArray[np.bool_], fraction: float, limits: Limits,
    dt: float,
) -> tuple[str, str]:  # fmt: skip
    """Outcome and description of robot ``i`` (not an ERROR), in the single path's order."""
    p = f"{100.0 * min(max(fraction, 0.0), 1.0):.0f} %"
    if off[i]:
        return "FAIL", f"drove off the road at {p}"
    if hit[i]:
        return "FAIL", f"collision with an obstacle at {p}"
    if passed[i]:
        return "PASS", "reached the end of the road"
    if stuck[i]:
        return "FAIL", f"stuck at {p}: no progress for {limits.stuck_time:g} s"
    return "FAIL", f"timeout at {p} after {k * dt:g} s"


def _columns(log: Sequence[tuple[FloatArray, ...]]) -> FloatArray:
    """Per-step tuples of column arrays → one (total rows, n columns) table."""
    return np.column_stack([np.concatenate(column) for column in zip(*log, strict=True)])


def _assemble(
    worlds: list[World], seeds: list[int], final: dict[int, tuple[str, str, float, float]],
    first_rows: FloatArray, logs_ep: list[IntArray], logs_pose: list[tuple[FloatArray, ...]],
    logs_read: list[FloatArray], logs_wheel: list[tuple[FloatArray, FloatArray]],
    logs_vars: list[FloatArray] | None,
    names: tuple[str, ...],
    tails: dict[int, Log],
) -> list[Run]:  # fmt: skip
    eps = np.concatenate(logs_ep)
    # Episode numbers as 16-bit integers: numpy's stable sort is then a radix sort, O(rows).
    small = eps.astype(np.uint16) if len(worlds) <= 1 << 16 else eps
    order = np.argsort(small, kind="stable")
    bounds = np.searchsorted(eps[order], np.arange(len(worlds) + 1))
    poses = _columns(logs_pose)[order]
    reads = np.concatenate(logs_read)[order]
    wheels = _columns(logs_wheel)[order]
    variables = None if logs_vars is None else np.concatenate(logs_vars)[order]
    runs = []
    for e, world in enumerate(worlds):
        a, b = bounds[e], bounds[e + 1]
        outcome, description, prog, min_clear = final[e]
        table, read, wheel = first_rows[e : e + 1], reads[a:b], wheels[a:b]
        var = None if variables is None else variables[a:b]
        if e in tails:
            log = tails[e]
            table = np.vstack([table, poses[a:b], np.array(log.trace).reshape(-1, 6)])
            read = np.vstack([read, np.array(log.readings).reshape(-1, read.shape[1])])
            wheel = np.vstack([wheel, np.array(log.wheels).reshape(-1, 2)])
            if var is not None:
                var = np.vstack([var, np.array(log.variables).reshape(-1, len(names))])
        else:
            table = np.vstack([table, poses[a:b]])
        runs.append(finish_run(
            world, table, read, wheel, outcome, description, prog, min_clear, seeds[e], names,
            var,
        ))  # fmt: skip
    return runs
