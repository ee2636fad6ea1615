"""Algorithm 1 of the paper, one episode: sense, write the inputs, one ENPS step, read lw/rw,
drive the motors; and the oracle that ends the run.

This is the single-robot path, written in scalar Python around the engine's compiled step for
speed; :mod:`pytest_enps.sim.batch` is its vectorised twin and must compute the same floats.
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from pytest_enps.errors import EnpsInputError
from pytest_enps.robot.kinematics import arc_step, check_time_step
from pytest_enps.scenarios import Scenario
from pytest_enps.sim._geometry import Spine, track
from pytest_enps.sim.bindings import Binding
from pytest_enps.sim.run import Run
from pytest_enps.sim.world import World, world_of

__all__ = [
    "OOB_FLOOR",
    "Controller",
    "Limits",
    "Log",
    "Resume",
    "drive",
    "finish_run",
    "invalid_run",
    "make_world",
    "model_fault",
    "noise_block",
    "off_road_fraction",
    "resume",
    "start_segment",
    "with_cruise_speed",
]

NOISE_BLOCK = 256
"""Noise is drawn in blocks of this many steps × 8 sensors, identically in single and batch."""

OOB_FLOOR = 1e-9
"""The oracle's numerical floor: a share of the footprint off the road of at most this (the
body crossing a straight border by under 1.4e-6 body radii, about 50 nm for the e-puck) is
floating-point noise, never a lane departure, whatever the OOB tolerance.  Every path (single,
compiled, lockstep) judges a pose with :func:`off_road_fraction`."""


def off_road_fraction(world: World, x: float, y: float, clearance: float, near: bool) -> float:
    """The share of the robot's footprint at (x, y) off the road, for a pose whose clearance
    is negative: the polygon overlap, and near a border (where ``clearance`` is the exact
    distance) at least the circular segment beyond it, which the 128-gon footprint misses
    for crossings under ~10 µm; 0 at or below :data:`OOB_FLOOR`."""
    frac = world.oob_fraction(x, y)
    if near:
        frac = max(frac, _segment_fraction(-clearance / world.robot.body_radius))
    return frac if frac > OOB_FLOOR else 0.0


def _segment_fraction(depth: float) -> float:
    """The share of a unit disc beyond a straight line ``depth`` (in radii) inside its rim."""
    if depth <= 0.0:
        return 0.0
    if depth >= 2.0:
        return 1.0
    h = 1.0 - depth
    return (math.acos(h) - h * math.sqrt(max(0.0, 1.0 - h * h))) / math.pi


class Controller(Protocol):
    """What an episode needs from a P-system instance (``pytest_enps.psystem.Engine`` fits)."""

    def get(self, name: str) -> float: ...
    def set(self, name: str, value: float) -> None: ...
    def step(self) -> None: ...


@dataclass(frozen=True, slots=True)
class Limits:
    """The oracle's parameters.  The defaults are the calibrated ones (epuck.md §4.4)."""

    oob_tolerance: float = 0.0  # fraction of the footprint allowed outside; 0: touching fails
    stuck_time: float = 60.0  # s of simulated time without progress → FAIL "stuck"
    stuck_distance: float = 0.01  # m of progress that counts as progress
    seconds_per_metre: float = 150.0  # time limit: 3× the authors' cruise (0.02 m/s, 50 s/m)
    min_time_limit: float = 60.0
    noise: bool = True
    record_variables: bool = False
    window: int | None = None  # spine segments searched either side; None: the world's

    def __post_init__(self) -> None:
        if not 0.0 <= self.oob_tolerance < 1.0:
            raise EnpsInputError(f"OOB tolerance must be in [0, 1), got {self.oob_tolerance}")

    def time_limit(self, length: float) -> float:
        return max(self.min_time_limit, self.seconds_per_metre * length)


def noise_block(rng: np.random.Generator | None, sensors: int = 8) -> np.ndarray | None:
    return None if rng is None else rng.standard_normal((NOISE_BLOCK, sensors))


def start_segment(spine: Spine, x: float, y: float) -> int:
    """The spine segment nearest to (x, y), searching the whole spine."""
    wx = x - spine.ax
    wy = y - spine.ay
    u = np.clip((wx * spine.ex + wy * spine.ey) / spine.ee, 0.0, 1.0)
    return int(np.argmin((wx - u * spine.ex) ** 2 + (wy - u * spine.ey) ** 2))


def make_world(road: Any, **world_options: Any) -> World | str:
    """A :class:`World` for a road, scenario or world; for a road or scenario that fails
    validation, the reason."""
    if isinstance(road, World):
        return road
    if isinstance(road, Scenario):
        return world_of(road, **world_options)
    try:
        validate = importlib.import_module("pytest_enps.roads").validate
    except (ImportError, AttributeError):  # pragma: no cover - roads not merged yet
        validate = None
    if validate is not None and not hasattr(road, "exterior"):
        verdict = validate(road)
        if not verdict.valid:
            return str(verdict.reason)
    return World.from_road(road, **world_options)


def _engine(controller: Any, seed: int) -> Any:
    if isinstance(controller, str | Path):
        from pytest_enps.psystem import load

        controller = load(controller)
    if hasattr(controller, "step"):
        return controller
    from pytest_enps.psystem.engine import Engine

    return Engine(controller, seed=seed, on_error="nan")


def _prepare(engine: Any, binding: Binding) -> None:
    variables = getattr(engine, "model", engine)
    names = tuple(getattr(variables, "variable_names", ()))
    enzymes = tuple(getattr(variables, "enzyme_names", ()))
    if names or enzymes:
        binding.check(names, enzymes, str(getattr(variables, "path", "the model")))
    for name, value in binding.constants.items():
        engine.set(name, value)
    for name in binding.enzymes_to_set(enzymes):
        engine.set(name, binding.enzyme_value)


def invalid_run(reason: str, seed: int) -> Run:
    empty = np.zeros((0, 8))
    return Run(
        "INVALID", reason, 0.0, 0.0, 0.0, 0.0, 0, 0.0, 0.0, 0.0, 0.0, seed,
        np.zeros((0, 3)), np.zeros((0, 2)), np.zeros(0), np.zeros(0), empty, np.zeros((0, 2)),
    )  # fmt: skip


def drive(
    road: Any,
    controller: Any,
    *,
    binding: Binding | None = None,
    seed: int = 0,
    limits: Limits | None = None,
    **world_options: Any,
) -> Run:
    """Run one episode of ``controller`` (a Model, a ``.pep`` path or an engine) on ``road``
    (a Road, a :class:`~pytest_enps.scenarios.Scenario` or a :class:`World`) and judge it, in
    plain Python: the reference the compiled loop is tested against
    (:func:`pytest_enps.sim.drive` runs that loop where it can).

    A scenario's cruise speed replaces the binding's ``cruiseSpeed`` constant; its faults
    make the robot misread (:meth:`World.sense_one`) and its wheels turn at their gains.
    Touching an obstacle ends the run: FAIL "collision with an obstacle"."""
    limits = limits or Limits()
    binding = binding or Binding()
    world = make_world(road, **world_options)
    if isinstance(world, str):
        return invalid_run(world, seed)
    binding = with_cruise_speed(binding, world)
    robot = world.robot
    dt = robot.time_step
    check_time_step(robot, dt)
    engine = _engine(controller, seed)
    _prepare(engine, binding)
    rng = np.random.default_rng(seed) if limits.noise else None

    x, y, c, s = world.start_pose()
    seg = start_segment(world.spine, x, y)
    seg, prog, lat = track(world.spine, seg, x, y, limits.window or world.track_window)
    min_clear = world.width / 2 - abs(lat) - robot.body_radius
    noise = _rows(noise_block(rng, len(robot.sensors)))
    at = Resume(x, y, c, s, seg, prog, lat, min_clear, prog, 0, 0, noise, rng)
    log = Log(trace=[(x, y, c, s, lat, 0.0)])
    outcome, description = resume(world, engine, binding, limits, at, log)
    names = tuple(getattr(engine, "names", ()))
    return finish_run(
        world, np.array(log.trace, dtype=np.float64), log.readings, log.wheels, outcome,
        description, at.prog, at.min_clear, seed, names,
        log.variables if limits.record_variables else None,
    )  # fmt: skip


def with_cruise_speed(binding: Binding, world: World) -> Binding:
    """``binding`` with the world's perturbed cruise speed as its ``cruiseSpeed`` constant."""
    if world.cruise_speed is None:
        return binding
    return replace(binding, constants={**binding.constants, "cruiseSpeed": world.cruise_speed})


@dataclass(slots=True)
class Resume:
    """An episode between two steps: everything the loop carries from one step to the next.

    The batched lockstep hands its last few episodes to the single path in this form
    (:func:`resume`), so they finish at plain-Python speed with the same floats.
    """

    x: float
    y: float
    c: float
    s: float
    seg: int  # spine segment the robot was last located on
    prog: float
    lat: float
    min_clear: float
    best: float  # best progress so far, and the step it was reached (the "stuck" clock)
    best_step: int
    k: int  # steps done
    noise: list[list[float]] | None  # the current noise block (rows k % NOISE_BLOCK on)
    rng: np.random.Generator | None  # draws the next blocks


@dataclass(slots=True)
class Log:
    """Per-step records of an episode: pose rows (x, y, cos, sin, lateral, oob), readings,
    wheel speeds and (on request) the P-system variables."""

    trace: list[tuple[float, ...]] = field(default_factory=list)
    readings: list[list[float]] = field(default_factory=list)
    wheels: list[tuple[float, float]] = field(default_factory=list)
    variables: list[list[float]] = field(default_factory=list)


def resume(
    world: World, engine: Any, binding: Binding, limits: Limits, at: Resume, log: Log
) -> tuple[str, str]:
    """Run the episode on from ``at`` until the oracle ends it; append each step to ``log``.

    Returns the outcome and its description; ``at`` is left at the last step (its ``prog``
    and ``min_clear`` are the run's).
    """
    robot = world.robot
    dt = robot.time_step
    spine = world.spine
    length = spine.length
    r = robot.body_radius
    vmax = robot.max_wheel_speed
    half_width = world.width / 2
    tolerance = limits.oob_tolerance
    goal = length - 2.0 * r
    max_steps = math.ceil(limits.time_limit(length) / dt - 1e-9)
    stuck_steps = math.ceil(limits.stuck_time / dt - 1e-9)
    has_obstacles = bool(world.obstacles)
    window = limits.window or world.track_window
    faults = world.faults if world.faults.drives_faultily else None

    raw: Any = getattr(engine, "raw", None)
    fast = isinstance(raw, list) and hasattr(engine, "slot")
    # A model's engine: every value is checked after each step, not only the motors', so a
    # runtime error anywhere is an ERROR as under `enps run` (and in the compiled loop).
    model = getattr(engine, "model", None) if fast else None
    inputs = binding.input_names
    if fast:
        in_slots = [engine.slot(n) for n in inputs]
        left_slot, right_slot = engine.slot(binding.left), engine.slot(binding.right)
    names = tuple(getattr(engine, "names", ()))

    x, y, c, s, seg, prog, lat = at.x, at.y, at.c, at.s, at.seg, at.prog, at.lat
    min_clear, best, best_step, k, noise, rng = (
        at.min_clear, at.best, at.best_step, at.k, at.noise, at.rng
    )  # fmt: skip
    near = world.nearby(x, y)
    seen = world.nearby_one(x, y, near)[1] if near else near
    trace, readings_log, wheels_log = log.trace, log.readings, log.wheels
    variables_log = log.variables
    outcome, description = "FAIL", ""
    while True:
        row = None if noise is None else noise[k % NOISE_BLOCK]
        readings = world.sense_one(x, y, c, s, row, seen)
        values = binding.convert_one(readings)
        if fast:
            for slot, value in zip(in_slots, values, strict=True):
                raw[slot] = value
            before = list(raw) if model is not None else raw
            engine.step()
            left, right = raw[left_slot], raw[right_slot]
        else:
            for name, value in zip(inputs, values, strict=True):
                engine.set(name, value)
            engine.step()
            left, right = engine.get(binding.left), engine.get(binding.right)
        k += 1
        if limits.record_variables:
            variables_log.append(list(raw) if fast else [engine.get(n) for n in names])
        readings_log.append(readings)
        bad = [(n, v) for n, v in ((binding.left, left), (binding.right, right)) if not _finite(v)]
        fault = model is not None and not _all_finite(raw)
        if bad or fault:
            wheels_log.append((math.nan, math.nan))
            trace.append((x, y, c, s, lat, 0.0))
            outcome = "ERROR"
            if fault:
                description = model_fault(model, before, raw, k)
            else:
                description = f"non-finite speed {bad[0][0]} = {bad[0][1]} at step {k}"
            break
        left = min(max(float(left), -vmax), vmax)
        right = min(max(float(right), -vmax), vmax)
        if faults is not None:  # the wheels turn at their gains, the motors' limit still holds
            left, right = faults.wheels(left, right, vmax)
        wheels_log.append((left, right))
        x, y, c, s = arc_step(x, y, c, s, left, right, dt, robot)
        seg, prog, lat = track(spine, seg, x, y, window)
        near = world.nearby(x, y)
        # Exact distance to the borders near the robot; far from them, the spine offset suffices.
        if near:
            border, seen = world.nearby_one(x, y, near)
            clearance = border - r
        else:
            clearance, seen = half_width - abs(lat) - r, near
        frac = 0.0
        if clearance < 0.0:
            # Near a border the clearance is exact; far from every border the spine offset
            # only says where to look.
            frac = off_road_fraction(world, x, y, clearance, bool(near))
        trace.append((x, y, c, s, lat, frac))
        min_clear = min(min_clear, clearance)
        if frac > tolerance:
            description = f"drove off the road at {percent_along(prog, length)}"
            break
        if has_obstacles and not all(row[6] for row in near) and world.collides(x, y):
            description = f"collision with an obstacle at {percent_along(prog, length)}"
            break
        if prog >= goal:
            outcome, description = "PASS", "reached the end of the road"
            break
        if prog > best + limits.stuck_distance:
            best, best_step = prog, k
        elif k - best_step >= stuck_steps:
            description = (
                f"stuck at {percent_along(prog, length)}: no progress for {limits.stuck_time:g} s"
            )
            break
        if k >= max_steps:
            description = f"timeout at {percent_along(prog, length)} after {k * dt:g} s"
            break
        if noise is not None and k % NOISE_BLOCK == 0:
            noise = _rows(noise_block(rng, len(robot.sensors)))
    at.x, at.y, at.c, at.s, at.seg, at.prog, at.lat = x, y, c, s, seg, prog, lat
    at.min_clear, at.best, at.best_step, at.k, at.noise = min_clear, best, best_step, k, noise
    return outcome, description


def model_fault(model: Any, before: Any, after: Any, step: int) -> str:
    """The ERROR description of a step after which a value of ``model`` is not finite: the
    message ``enps run`` gives for it, with the failing program's ``file:line:column`` at the
    end (failure kinds compare what comes before `` at ``).  Every path (this one, the
    compiled loop, the lockstep) reports a runtime error with it."""
    from pytest_enps.psystem.engine import step_fault

    bad = next(n for n, v in zip(model.names, after, strict=True) if not math.isfinite(v))
    error = step_fault(model, [float(v) for v in before], step, bad)
    return f"{error.message} ({error.location})" if error.location else error.message


def _all_finite(values: list[float]) -> bool:
    try:  # one C-level pass; inf or nan anywhere makes the sum so
        if math.isfinite(sum(values)):
            return True
    except OverflowError:  # an int too large for a float sum
        pass
    return all(math.isfinite(v) for v in values)


def _rows(block: np.ndarray | None) -> list[list[float]] | None:
    return None if block is None else block.tolist()


def _finite(value: float) -> bool:
    return math.isfinite(value)


def finish_run(
    world: World,
    table: np.ndarray,
    readings: list[list[float]] | np.ndarray,
    wheels: list[tuple[float, float]] | np.ndarray,
    outcome: str,
    description: str,
    prog: float,
    min_clear: float,
    seed: int,
    names: tuple[str, ...],
    variables: list[list[float]] | np.ndarray | None,
) -> Run:
    """Assemble a :class:`Run` from the per-pose trace (rows x, y, cos, sin, lateral, oob)."""
    robot = world.robot
    dt = robot.time_step
    length = world.spine.length
    x, y, c, s, lat, oob = table.T
    steps = len(table) - 1
    return Run(
        outcome=outcome,
        description=description,
        progress=min(max(prog / length, 0.0), 1.0),
        max_oob=float(np.max(oob)),
        min_clearance=float(min_clear),
        max_lateral=float(np.max(np.abs(lat))),
        steps=steps,
        sim_time=steps * dt,
        road_length=length,
        road_width=world.width,
        time_step=dt,
        seed=seed,
        poses=np.column_stack([x, y, np.arctan2(s, c)]),
        gps=np.column_stack([x + robot.gps_offset * c, y + robot.gps_offset * s]),
        lateral=lat.copy(),
        oob=oob.copy(),
        sensors=np.array(readings, dtype=np.float64).reshape(-1, len(robot.sensors)),
        wheels=np.array(wheels, dtype=np.float64).reshape(-1, 2),
        variables=None if variables is None else _variables(names, variables),
    )


def percent_along(progress: float, length: float) -> str:
    return f"{100.0 * min(max(progress / length, 0.0), 1.0):.0f} %"


def _variables(
    names: tuple[str, ...], log: list[list[float]] | np.ndarray
) -> dict[str, np.ndarray]:
    table = np.array(log, dtype=np.float64).reshape(-1, len(names))
    return {name: table[:, i] for i, name in enumerate(names)}
