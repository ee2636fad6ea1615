"""The Webots E-puck's numbers, each once, with its source.

Sources (see ``shared/docs/epuck.md``): ``cyberbotics/webots`` ``E-puck.proto@01310723a9e5``
(body, wheels, motors, turret slot), ``E-puckDistanceSensor.proto@0bd34bba0568`` (IR poses and
lookup table), ``docs/reference/worldinfo.md@0c30f196`` (basic time step),
``distancesensor.md@030177216093`` (reflection factor, interpolation, noise).
Angles: x forward, y left, counter-clockwise positive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "EPUCK",
    "IR_LOOKUP_TABLE",
    "IR_SENSORS",
    "EPuck",
    "IRSensor",
    "sensor_index",
]


@dataclass(frozen=True, slots=True)
class IRSensor:
    """One proximity sensor: ray origin (body frame, m) and horizontal ray heading (rad)."""

    name: str
    x: float
    y: float
    heading: float

    @property
    def direction(self) -> tuple[float, float]:
        return (math.cos(self.heading), math.sin(self.heading))


def _deg(value: float) -> float:
    return math.radians(value)


# E-puck.proto translations of ps0…ps7 and the ray headings composed from the Solid's rotation
# and the DistanceSensor's inner 0.16 rad turn (epuck.md §1.3).  Clockwise from front-right.
IR_SENSORS: tuple[IRSensor, ...] = (
    IRSensor("ps0", 0.030, -0.010, _deg(-17.23)),
    IRSensor("ps1", 0.022, -0.025, _deg(-45.88)),
    IRSensor("ps2", 0.000, -0.031, _deg(-90.00)),
    IRSensor("ps3", -0.030, -0.015, _deg(-151.49)),
    IRSensor("ps4", -0.030, 0.015, _deg(151.22)),
    IRSensor("ps5", 0.000, 0.031, _deg(90.00)),
    IRSensor("ps6", 0.022, 0.025, _deg(45.79)),
    IRSensor("ps7", 0.030, 0.010, _deg(17.14)),
)

# E-puckDistanceSensor.proto lookupTable: (distance m, value, relative Gaussian sigma).
IR_LOOKUP_TABLE: tuple[tuple[float, float, float], ...] = (
    (0.000, 4095.0, 0.002),
    (0.005, 2133.33, 0.003),
    (0.010, 1465.73, 0.007),
    (0.015, 601.46, 0.0406),
    (0.020, 383.84, 0.01472),
    (0.030, 234.93, 0.0241),
    (0.040, 158.03, 0.0287),
    (0.050, 120.0, 0.04225),
    (0.060, 104.09, 0.03065),
    (0.070, 67.19, 0.04897),
)


@dataclass(frozen=True, slots=True)
class EPuck:
    """Geometry and limits of the Webots E-puck (version 1), SI units."""

    body_radius: float = 0.037  # boundingObject Cylinder r, E-puck.proto
    wheel_radius: float = 0.020  # wheel bounding cylinder r, E-puck.proto
    axle_length: float = 0.052  # wheel centres at y = ±0.026; AXLE_LENGTH in e-puck.c
    max_wheel_speed: float = 6.28  # rad/s, motor maxVelocity (v1, "1000 step/s")
    time_step: float = 0.032  # s, WorldInfo basicTimeStep default; the paper's worlds keep it
    gps_offset: float = -0.0095  # m along x: turretSlot translation (-0.0095, 0, 0.0486)
    ir_pitch: float = 0.16  # rad, DistanceSensor's inner rotation: every ray climbs 9.17°
    sensors: tuple[IRSensor, ...] = IR_SENSORS
    lookup_table: tuple[tuple[float, float, float], ...] = IR_LOOKUP_TABLE

    @property
    def ir_range(self) -> float:
        """m: the lookup table's last distance; past it a sensor sees nothing."""
        return self.lookup_table[-1][0]

    @property
    def body_diameter(self) -> float:
        return 2.0 * self.body_radius


EPUCK = EPuck()


def sensor_index(name: str) -> int:
    """The position of sensor ``name`` (``"ps0"``…``"ps7"``) in :data:`IR_SENSORS`."""
    for index, sensor in enumerate(IR_SENSORS):
        if sensor.name == name:
            return index
    names = ", ".join(s.name for s in IR_SENSORS)
    raise KeyError(f"no IR sensor {name!r}; the E-puck has {names}")
