"""Whole episodes in one compiled loop: the single path's operations, in its order, in machine
code (numba), so a batch costs what its robot-steps cost.

Why: the numpy lockstep pays ~120 µs of per-call overhead per step however few episodes are
still running, so a batch costs its *longest* episode times that, and halving a batch (two
workers) barely halves its time.  Here each episode runs to its verdict inside one compiled
function (~1 µs a step), sensing, the P system (:func:`..psystem._flat.enps_step`), motion,
tracking, the robot's faults and the oracle included.  The loop returns to Python only for
what numba cannot do: the footprint's area outside the road polygon (shapely), asked only on
steps where the body touches a border; pymunk's contact test, asked only on steps where the
body comes within :data:`CONTACT_MARGIN` of an obstacle (so at most once an episode, but for
one grazing it by under a micrometre); and the next block of sensor noise (numpy's generator,
so the draws are the single path's).

Every operation is the single path's (:func:`.episode.resume`, :mod:`._scalar`,
:func:`._geometry.track`, :func:`..robot.kinematics.arc_step`, :class:`..robot.ir.IRResponse`,
:class:`..robot.faults.Faults`) in its order, with no fast-math, so a compiled episode gives
the same floats, steps and verdict as :func:`.episode.drive` (tested).  :func:`covers` says
which episodes it can run: every world (obstacles, faults and every other perturbation of a
scenario) with the binding's conversions; :func:`plan` which models: those
:func:`..psystem._flat.flatten` covers.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pytest_enps.psystem._flat import Flat, flatten
from pytest_enps.psystem.model import Model
from pytest_enps.robot import ir as ir_module
from pytest_enps.robot.epuck import sensor_index
from pytest_enps.robot.faults import MAX_READING
from pytest_enps.robot.kinematics import COS_SERIES, SIN_SERIES, check_time_step, series_terms
from pytest_enps.sim._kernel import (
    BEST,
    BOX,
    COLLIDED,
    CONTACT_IN,
    CYLINDER,
    ERROR,
    FRAC_IN,
    LAT,
    MIN_CLEAR,
    NEED_CONTACT,
    NEED_NOISE,
    NEED_OOB,
    NOISE_BASE,
    OFF,
    PASS,
    PENDING_CLEAR,
    PENDING_NEAR,
    PROG,
    SEG,
    STUCK,
    TIMEOUT,
    C,
    K,
    S,
    X,
    Y,
    _track,
    episode,
)  # fmt: skip
from pytest_enps.sim.bindings import Binding
from pytest_enps.sim.episode import (
    NOISE_BLOCK,
    Limits,
    finish_run,
    model_fault,
    off_road_fraction,
    percent_along,
    start_segment,
    with_cruise_speed,
)
from pytest_enps.sim.run import Run
from pytest_enps.sim.world import World

__all__ = ["available", "covers", "drive_compiled", "drive_one", "plan"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_CONVERSIONS = {"raw": 0, "distance": 1, "proximity": 2}
NOISE_CHUNK = 8 * NOISE_BLOCK  # rows drawn at a time: the same stream as block by block


def available() -> bool:
    """Is the compiled loop switched on (not ``ENPS_COMPILED=0``)?"""
    return os.environ.get("ENPS_COMPILED", "1") != "0"


CONTACT_MARGIN = 1e-6
"""m within which the loop asks pymunk whether the body touches an obstacle: far above
rounding, so everywhere else the loop's own distance test gives pymunk's answer."""


def covers(world: World, binding: Binding) -> bool:
    """Can the compiled loop run an episode in ``world`` with ``binding``?  Every world
    (obstacles and every perturbation included); the binding's conversion must be one of
    the loop's (all of :class:`.Binding`'s)."""
    del world  # every world: kept in the signature for the routing that asks
    return binding.conversion in _CONVERSIONS


class _Tables:
    """One world's arrays in the layout the kernel reads."""

    def __init__(self, world: World) -> None:
        segs = world.segments
        bx, by = segs.ax + segs.ex, segs.ay + segs.ey
        self.segs = np.ascontiguousarray(np.stack([
            segs.ax, segs.ay, segs.ex, segs.ey, segs.ee, segs.reflection,
            segs.is_border.astype(np.float64),
            np.minimum(segs.ax, bx), np.maximum(segs.ax, bx),
            np.minimum(segs.ay, by), np.maximum(segs.ay, by),
        ]))  # fmt: skip
        grid = world.grid
        self.grid_f = np.array([grid.x0, grid.y0, grid.h, grid.nx, grid.ny], dtype=np.float64)
        self.keys = np.ascontiguousarray(grid.keys, dtype=np.int64)
        self.table = np.ascontiguousarray(grid.table, dtype=np.int64)
        self.count = np.ascontiguousarray(grid.count, dtype=np.int64)
        sp = world.spine
        self.spine = np.ascontiguousarray(
            np.stack([sp.ax, sp.ay, sp.ex, sp.ey, sp.ee, sp.cum, sp.seglen])
        )


def drive_one(
    world: World, controller: Any, binding: Binding, seed: int, limits: Limits
) -> Run | None:
    """:func:`.episode.drive` of a model or ``.pep`` path in the compiled loop, or None when it
    does not cover them."""
    if not covers(world, binding):
        return None
    model = controller
    if not isinstance(model, Model):
        from pytest_enps.psystem import load

        model = load(controller)
    flat = plan(model)
    if flat is None:
        return None
    return drive_compiled([world], model, flat, binding, [seed], limits)[0]


def drive_compiled(
    worlds: Sequence[World], model: Model, flat: Flat, binding: Binding, seeds: Sequence[int],
    limits: Limits,
) -> list[Run]:  # fmt: skip
    """One compiled episode per world (all :func:`covers`-ed), equal to :func:`.episode.drive`."""
    binding.check(model.variable_names, model.enzyme_names, str(model.path))
    names = model.names
    start_values = _start_values(model, binding)
    in_slots = np.array([names.index(n) for n in binding.input_names], dtype=np.int64)
    columns = np.array([int(i) for i in binding.sensor_columns], dtype=np.int64)
    runs = []
    for world, seed in zip(worlds, seeds, strict=True):
        values = start_values
        if world.cruise_speed is not None:  # the scenario's cruise speed, as the reference's
            cruising = with_cruise_speed(binding, world)
            cruising.check(model.variable_names, model.enzyme_names, str(model.path))
            values = _start_values(model, cruising)
        runs.append(_one(world, model, flat, binding, limits, seed, values, in_slots,
                         columns))  # fmt: skip
    return runs


def _solids(world: World) -> FloatArray:
    """The world's obstacles in the kernel's ``solids`` layout (one column each)."""
    table = np.zeros((7, len(world.obstacles)))
    for o, ob in enumerate(world.obstacles):
        if ob.kind == "cylinder":
            table[:, o] = CYLINDER, ob.x, ob.y, 1.0, 0.0, ob.radius, ob.radius
        else:
            table[:, o] = (BOX, ob.x, ob.y, math.cos(ob.angle), math.sin(ob.angle),
                           ob.length / 2, ob.width / 2)  # fmt: skip
    return table


def _fault_params(world: World) -> tuple[list[float], list[int]]:
    """The robot's faults as the kernel's ``params`` and ``iparams`` tails."""
    f = world.faults
    stuck = -1 if f.stuck_sensor is None else sensor_index(f.stuck_sensor)
    floats = [f.noise_scale, f.sensor_gain, f.sensor_bias, f.stuck_value, f.left_gain,
              f.right_gain, MAX_READING, CONTACT_MARGIN]  # fmt: skip
    flags = [int(f.noise_scale != 1.0), int(f.sensor_gain != 1.0 or f.sensor_bias != 0.0),
             stuck, int(f.drives_faultily)]  # fmt: skip
    return floats, flags


def _start_values(model: Model, binding: Binding) -> FloatArray:
    """The state before step 0: the model's initial values, then the binding's constants and
    enzyme values, checked as :func:`.episode._prepare` sets them on an engine (which costs
    ~17 ms to build, per batch)."""
    from pytest_enps.psystem.engine import check_value

    values = dict(model.initial_values)
    for name, value in binding.constants.items():
        values[name] = check_value(model, name, value)
    for name in binding.enzymes_to_set(model.enzyme_names):
        values[name] = check_value(model, name, binding.enzyme_value)
    return np.array([values[name] for name in model.names], dtype=np.float64)


def _one(
    world: World, model: Model, flat: Flat, binding: Binding, limits: Limits, seed: int,
    start_values: FloatArray, in_slots: IntArray, columns: IntArray,
) -> Run:  # fmt: skip
    names = model.names
    robot = world.robot
    dt = robot.time_step
    check_time_step(robot, dt)
    response = world.ir
    length = world.spine.length
    r = robot.body_radius
    max_steps = math.ceil(limits.time_limit(length) / dt - 1e-9)
    stuck_steps = math.ceil(limits.stuck_time / dt - 1e-9)
    window = limits.window or world.track_window
    n_sensors = len(robot.sensors)
    tables = _Tables(world)
    frames = np.ascontiguousarray(
        np.stack([world.frames.x, world.frames.y, world.frames.c, world.frames.s])
    )
    ir_table = np.ascontiguousarray(
        np.stack([response.d, response.v, response.s, response.v_slope, response.s_slope])
    )
    fault_floats, fault_flags = _fault_params(world)
    params = np.array([
        r, robot.max_wheel_speed, world.width / 2, limits.oob_tolerance, length - 2.0 * r,
        limits.stuck_distance, dt, world.sense_reach, world.ray_reach, math.cos(robot.ir_pitch),
        robot.wheel_radius, robot.axle_length, response.range, response.no_hit_value,
        response.no_hit_sigma, *fault_floats,
    ], dtype=np.float64)  # fmt: skip
    iparams = np.array([
        max_steps, stuck_steps, window, series_terms(robot, dt), int(limits.noise),
        int(limits.record_variables), _CONVERSIONS[binding.conversion],
        names.index(binding.left), names.index(binding.right), *fault_flags,
    ], dtype=np.int64)  # fmt: skip
    solids = _solids(world)
    series = (np.array(SIN_SERIES), np.array(COS_SERIES), ir_module.QUANTISER_EDGES,
              ir_module.QUANTISER_BINS)  # fmt: skip

    x, y, c, s = world.start_pose()
    # the kernel's twin of _geometry.track (the same floats): the Python one first builds
    # the spine's rows as Python floats, ~4 ms for a fresh world of a search
    seg, prog, lat = _track(tables.spine, start_segment(world.spine, x, y), x, y, window)
    fst = np.zeros(12)
    fst[[X, Y, C, S, PROG, LAT, BEST]] = x, y, c, s, prog, lat, prog
    fst[MIN_CLEAR] = world.width / 2 - abs(lat) - r
    ist = np.zeros(10, dtype=np.int64)
    ist[SEG] = seg
    v = start_values.copy()
    work = (np.zeros(max(flat.programs, 1)), np.zeros(max(flat.programs, 1), dtype=np.bool_),
            np.zeros(flat.stack + 1))  # fmt: skip
    seen = np.zeros(max(tables.table.shape[1], 1), dtype=np.int64)
    trace = np.empty((max_steps + 1, 6))
    trace[0] = (x, y, c, s, lat, 0.0)
    reads = np.empty((max_steps, n_sensors))
    wheels = np.empty((max_steps, 2))
    variables = np.empty((max_steps if limits.record_variables else 0, len(names)))
    rng = np.random.default_rng(seed) if limits.noise else None
    noise = _draw(rng, max_steps, 0, n_sensors)
    before = np.empty_like(v)
    while True:
        status = episode(
            v, flat.ints, flat.layout, flat.consts, flat.shares, *work, tables.segs,
            tables.grid_f, tables.keys, tables.table, tables.count, tables.spine, frames,
            ir_table, *series, columns, in_slots, params, iparams, solids, fst, ist, seen, noise,
            trace, reads, wheels, variables, before,
        )  # fmt: skip
        if status == NEED_NOISE:
            ist[NOISE_BASE] = ist[K]
            noise = _draw(rng, max_steps, int(ist[K]), n_sensors)
        elif status == NEED_OOB:
            # the single path's fraction, floor included; the kernel's own marker for a touch
            # near a border (PENDING_NEAR) is then already in it, and must not undo the floor
            near = bool(ist[PENDING_NEAR])
            fst[FRAC_IN] = off_road_fraction(
                world, float(fst[X]), float(fst[Y]), float(fst[PENDING_CLEAR]), near
            )
            ist[PENDING_NEAR] = 0
        elif status == NEED_CONTACT:  # the body is within a micrometre of an obstacle
            ist[CONTACT_IN] = int(world.collides(float(fst[X]), float(fst[Y])))
        else:
            break
    k = int(ist[K])
    prog = float(fst[PROG])
    if status == ERROR:  # a value of the state is not finite: the program that made it
        outcome, description = "ERROR", model_fault(model, before, v, k)
    else:
        outcome, description = _verdict(status, k, prog, length, limits, dt)
    return finish_run(
        world, trace[: k + 1], reads[:k], wheels[:k], outcome, description, prog,
        float(fst[MIN_CLEAR]), seed, names, variables[:k] if limits.record_variables else None,
    )  # fmt: skip


def _draw(rng: np.random.Generator | None, max_steps: int, k: int, sensors: int) -> FloatArray:
    """Noise rows for steps k, k + 1, …: the generator's next values, as the single path
    draws them block by block (a longer draw is the same stream)."""
    if rng is None:
        return np.zeros((0, sensors))
    rows = min(NOISE_CHUNK, max(max_steps - k, 1))
    rows = -(-rows // NOISE_BLOCK) * NOISE_BLOCK  # whole blocks, as the single path draws
    return rng.standard_normal((rows, sensors))


def _verdict(
    status: int, k: int, prog: float, length: float, limits: Limits, dt: float
) -> tuple[str, str]:
    """The single path's outcome and description for the kernel's verdict (not ERROR)."""
    where = percent_along(prog, length)
    if status == PASS:
        return "PASS", "reached the end of the road"
    if status == OFF:
        return "FAIL", f"drove off the road at {where}"
    if status == COLLIDED:
        return "FAIL", f"collision with an obstacle at {where}"
    if status == STUCK:
        return "FAIL", f"stuck at {where}: no progress for {limits.stuck_time:g} s"
    if status == TIMEOUT:
        return "FAIL", f"timeout at {where} after {k * dt:g} s"
    raise AssertionError(f"the episode kernel stopped with status {status}")  # a bug of ours


def plan(model: Model) -> Flat | None:
    """The model's tables if the compiled loop can run it (and is switched on), else None."""
    return flatten(model) if available() else None
