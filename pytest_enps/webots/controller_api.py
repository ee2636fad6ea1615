"""The part of Webots' Python ``controller`` API that ``enps_controller.py`` uses, running on
pytest-enps's own 2D world instead of Webots.

Webots cannot run here, so the controller ``enps webots`` writes is checked by running it,
unchanged, with this module standing in for Webots' ``controller`` (see
:mod:`pytest_enps.webots.emulate`).  The calls behave as Webots documents them, on the world
of :mod:`pytest_enps.sim`: :meth:`Robot.step` advances the simulation one basic time step per
32 ms (the wheels turn at the velocities last set, 0 at first; the body moves along the same
arc as in ``enps drive``), then samples every enabled device; a sensor read before its first
sample is nan, as in Webots; IR noise is drawn from the world's random seed, 256 steps at a
time, as the 2D simulator draws it.  Only velocity control is implemented
(``setPosition(inf)``), the mode the ENPS controllers use; a finite target position is
refused rather than ignored.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field

import numpy as np

from pytest_enps.robot.kinematics import arc_step
from pytest_enps.sim.episode import noise_block
from pytest_enps.sim.world import World

__all__ = ["GPS", "DistanceSensor", "Motor", "Robot", "Simulation"]

_GPS_HEIGHT = 0.0486  # m: the turret slot's height, where E-puck worlds put the GPS


@dataclass
class Simulation:
    """The world one :class:`Robot` lives in: pose, wheel speeds, clock and noise.

    ``steps``: how many basic time steps the simulation runs before :meth:`Robot.step`
    returns -1 (Webots' simulation being stopped)."""

    world: World
    seed: int = 0
    steps: int = 0
    noise: bool = True
    done: int = 0  # basic time steps simulated
    pose: tuple[float, float, float, float] = (0.0, 0.0, 1.0, 0.0)  # x, y, cos, sin
    speeds: list[float] = field(default_factory=lambda: [0.0, 0.0])
    poses: list[tuple[float, float, float]] = field(default_factory=list)
    readings: list[float] = field(default_factory=list)
    _rng: np.random.Generator | None = None
    _block: list[list[float]] | None = None

    def __post_init__(self) -> None:
        self.pose = self.world.start_pose()
        self._rng = np.random.default_rng(self.seed) if self.noise else None

    def advance(self) -> None:
        """One basic time step: move with the current wheel speeds, then sense."""
        x, y, c, s = self.pose
        # (the controller's motors stand at 0 until it has read the first sample, so its first
        # step leaves the robot where it starts, as in Webots)
        left, right = self.speeds
        x, y, c, s = arc_step(x, y, c, s, left, right, self.world.robot.time_step,
                              self.world.robot)  # fmt: skip
        self.pose = (x, y, c, s)
        k = self.done
        if self._rng is not None and k % 256 == 0:
            block = noise_block(self._rng, len(self.world.robot.sensors))
            self._block = None if block is None else block.tolist()
        row = None if self._block is None else self._block[k % 256]
        near = self.world.nearby(x, y)
        seen = self.world.nearby_one(x, y, near)[1] if near else near
        self.readings = self.world.sense_one(x, y, c, s, row, seen)
        self.poses.append((x, y, math.atan2(s, c)))
        self.done += 1


_current: list[Simulation] = []


def install(simulation: Simulation) -> None:
    """Make ``simulation`` the world of the next :class:`Robot` (one robot per controller)."""
    _current[:] = [simulation]


class _Device:
    def __init__(self, robot: Robot, name: str) -> None:
        self._robot = robot
        self._name = name
        self._period = 0

    def getName(self) -> str:  # noqa: N802 - Webots' names
        return self._name

    def enable(self, samplingPeriod: int) -> None:  # noqa: N803
        self._period = int(samplingPeriod)

    def disable(self) -> None:
        self._period = 0

    def getSamplingPeriod(self) -> int:  # noqa: N802
        return self._period

    def _sampled(self) -> bool:
        return self._period > 0 and self._robot._sim.done > 0


class DistanceSensor(_Device):
    """An IR proximity sensor (``ps0``…``ps7``): the E-puck's lookup-table reading."""

    def __init__(self, robot: Robot, name: str, index: int) -> None:
        super().__init__(robot, name)
        self._index = index

    def getValue(self) -> float:  # noqa: N802
        if not self._sampled():
            return math.nan
        return float(self._robot._sim.readings[self._index])

    def getMaxValue(self) -> float:  # noqa: N802
        return float(self._robot._sim.world.robot.lookup_table[0][1])


class GPS(_Device):
    """The GPS in the turret slot (9.5 mm behind the axle centre)."""

    def getValues(self) -> list[float]:  # noqa: N802
        if not self._sampled():
            return [math.nan] * 3
        x, y, c, s = self._robot._sim.pose
        offset = self._robot._sim.world.robot.gps_offset
        return [x + offset * c, y + offset * s, _GPS_HEIGHT]


class Motor(_Device):
    """A wheel motor in velocity control; Webots clamps a velocity above its maximum."""

    def __init__(self, robot: Robot, name: str, wheel: int) -> None:
        super().__init__(robot, name)
        self._wheel = wheel

    def setPosition(self, position: float) -> None:  # noqa: N802
        if position != math.inf:
            raise NotImplementedError(
                f"{self._name}: only velocity control (setPosition(inf)) is implemented"
            )

    def setVelocity(self, velocity: float) -> None:  # noqa: N802
        limit = self.getMaxVelocity()
        if abs(velocity) > limit:  # Webots' own warning and clamp
            print(f"Warning: {self._name}: velocity {velocity} above maxVelocity {limit}",
                  file=sys.stderr)  # fmt: skip
            velocity = math.copysign(limit, velocity)
        self._robot._sim.speeds[self._wheel] = float(velocity)

    def getVelocity(self) -> float:  # noqa: N802
        return self._robot._sim.speeds[self._wheel]

    def getMaxVelocity(self) -> float:  # noqa: N802
        return float(self._robot._sim.world.robot.max_wheel_speed)


class Robot:
    """The E-puck: its devices by Webots name, the clock, :meth:`step`."""

    def __init__(self) -> None:
        if not _current:
            raise RuntimeError("no simulation: run the controller with pytest_enps.webots.emulate")
        self._sim = _current[0]
        sensors = [q.name for q in self._sim.world.robot.sensors]
        self._devices: dict[str, _Device] = {
            **{name: DistanceSensor(self, name, i) for i, name in enumerate(sensors)},
            "left wheel motor": Motor(self, "left wheel motor", 0),
            "right wheel motor": Motor(self, "right wheel motor", 1),
            "gps": GPS(self, "gps"),
        }

    def getBasicTimeStep(self) -> float:  # noqa: N802
        return 1000.0 * self._sim.world.robot.time_step

    def getTime(self) -> float:  # noqa: N802
        return self._sim.done * self._sim.world.robot.time_step

    def getDevice(self, name: str) -> _Device | None:  # noqa: N802
        device = self._devices.get(name)
        if device is None:  # Webots warns and returns None
            print(f'Warning: "{name}" device not found.', file=sys.stderr)
        return device

    def step(self, duration: int) -> int:
        """Run ``duration`` ms (a multiple of the basic time step); -1 once the simulation
        has stopped."""
        basic = self.getBasicTimeStep()
        count = round(duration / basic)
        if count < 1 or abs(count * basic - duration) > 1e-9:
            raise ValueError(f"step({duration}): not a multiple of the basic time step {basic:g}")
        for _ in range(count):
            if self._sim.done >= self._sim.steps:
                return -1
            self._sim.advance()
        return 0
