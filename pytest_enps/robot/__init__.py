"""The E-puck: constants with their sources, the IR sensor model, quantisers, kinematics."""

from pytest_enps.robot.epuck import (
    EPUCK,
    IR_LOOKUP_TABLE,
    IR_SENSORS,
    EPuck,
    IRSensor,
    sensor_index,
)
from pytest_enps.robot.ir import (
    NO_DETECTION,
    ir_value,
    noisy_reading,
    proximity,
    quantise_distance,
    reflection_factor,
)
from pytest_enps.robot.kinematics import arc_step, twist

__all__ = [
    "EPUCK",
    "IR_LOOKUP_TABLE",
    "IR_SENSORS",
    "NO_DETECTION",
    "EPuck",
    "IRSensor",
    "arc_step",
    "ir_value",
    "noisy_reading",
    "proximity",
    "quantise_distance",
    "reflection_factor",
    "sensor_index",
    "twist",
]
