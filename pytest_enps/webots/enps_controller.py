"""Webots controller written by ``enps webots``: the E-puck driven by an ENPS model.

Per Webots step, as the paper authors' ``enps_controller.py``: read the eight IR sensors, one
step of the P system (pytest-enps's engine, with the binding beside this file), the lw/rw
variables to the wheel motors; the GPS position is logged every step and written to
``gps.txt`` (``x y`` per line, as the authors' ``gps_v2.txt``) when the simulation ends.
Needs pytest-enps in the Python that Webots runs (``pip install pytest-enps``).
"""

import math
import sys
from pathlib import Path

from controller import Robot  # type: ignore[import-not-found]  # Webots' Python API

from pytest_enps.files import atomic_write
from pytest_enps.webots.runtime import SENSOR_NAMES, EnpsController, NonFiniteSpeedError

# Filled in by ``enps webots`` (file names are beside this controller):
MODEL_FILE = "model.pep"
BINDING_FILE = "binding.toml"
SEED = 0

HERE = Path(__file__).resolve().parent


def main() -> int:
    robot = Robot()
    timestep = int(robot.getBasicTimeStep())
    enps = EnpsController(HERE / MODEL_FILE, HERE / BINDING_FILE, seed=SEED)
    sensors = [robot.getDevice(name) for name in SENSOR_NAMES]
    for sensor in sensors:
        sensor.enable(timestep)
    motors = [robot.getDevice("left wheel motor"), robot.getDevice("right wheel motor")]
    for motor in motors:
        motor.setPosition(math.inf)  # velocity control
        motor.setVelocity(0.0)
    max_speed = min(motor.getMaxVelocity() for motor in motors)
    gps = robot.getDevice("gps")
    gps.enable(timestep)
    track: list[str] = []
    status = 0
    while robot.step(timestep) != -1:
        x, y, _ = gps.getValues()
        track.append(f"{x!r} {y!r}")
        try:
            speeds = enps.step([sensor.getValue() for sensor in sensors], max_speed)
        except NonFiniteSpeedError as error:
            print(f"enps_controller: ERROR: {error}", file=sys.stderr)
            for motor in motors:
                motor.setVelocity(0.0)
            status = 1
            break
        for motor, speed in zip(motors, speeds, strict=True):
            motor.setVelocity(speed)
    atomic_write(HERE / "gps.txt", "".join(f"{line}\n" for line in track))
    return status


if __name__ == "__main__":
    sys.exit(main())
