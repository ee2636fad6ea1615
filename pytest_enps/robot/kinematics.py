"""Differential-drive motion, as Webots' kinematic mode moves the E-puck.

Each basic time step the wheels turn at constant speed, so the body follows a circular arc; this
integrates that arc exactly.  Heading is carried as a unit vector (cos, sin), and the arc's sine
and cosine come from short series in + − × only, so the same code gives bit-identical results on
Python floats (one robot) and numpy arrays (a batch): no libm/SIMD differences between the two.
"""

from __future__ import annotations

import math
from typing import TypeVar

import numpy as np

from pytest_enps.robot.epuck import EPUCK, EPuck

__all__ = [
    "COS_SERIES",
    "MAX_TURN_PER_STEP",
    "SIN_SERIES",
    "arc_step",
    "arc_step_many",
    "check_time_step",
    "series_terms",
    "twist",
]

T = TypeVar("T", float, np.ndarray)

MAX_TURN_PER_STEP = 1.0
"""rad: the series below are exact to rounding for turns up to this per step."""


def check_time_step(robot: EPuck, dt: float) -> None:
    """Refuse time steps so long that the arc series would lose accuracy."""
    omega_max = 2.0 * robot.wheel_radius * robot.max_wheel_speed / robot.axle_length
    if dt <= 0.0 or omega_max * dt > MAX_TURN_PER_STEP:
        raise ValueError(f"time step {dt} s out of range (0, {MAX_TURN_PER_STEP / omega_max:.3f}]")


def twist(left: T, right: T, robot: EPuck = EPUCK) -> tuple[T, T]:
    """Wheel speeds (rad/s) → forward speed v (m/s) and turn rate ω (rad/s, left positive)."""
    v = robot.wheel_radius * (left + right) * 0.5
    omega = robot.wheel_radius * (right - left) / robot.axle_length
    return v, omega


# Taylor coefficients in a²: sin(a)/a = Σ (−1)^k a^2k/(2k+1)!,
# (1 − cos a)/a = a·Σ (−1)^k a^2k/(2k+2)!
SIN_SERIES = tuple((-1) ** k / math.factorial(2 * k + 1) for k in range(8))
COS_SERIES = tuple((-1) ** k / math.factorial(2 * k + 2) for k in range(8))
_STACKED = np.array([SIN_SERIES, COS_SERIES])  # the same coefficients, one series per row
_COLUMNS = tuple(_STACKED[:, k : k + 1] for k in range(len(SIN_SERIES)))  # sliced once: (2, 1) each


def series_terms(robot: EPuck, dt: float) -> int:
    """Series terms needed for the largest turn per step: 6 suffice up to 0.25 rad (next term
    < 1e-19), 8 up to 1 rad (< 1e-17).  Not cached: hashing the robot (its eight sensors)
    costs more than these three multiplications."""
    omega_max = 2.0 * robot.wheel_radius * robot.max_wheel_speed / robot.axle_length
    return 6 if omega_max * dt <= 0.25 else 8


def _arc_factors(a: T, terms: int = 8) -> tuple[T, T, T, T]:
    """sin(a)/a, (1 − cos a)/a, cos a, sin a for |a| <= 1, to double precision (Horner in a²)."""
    a2 = a * a
    if isinstance(a2, np.ndarray):  # a batch: both series in one pass over a (2, N) array
        acc = _COLUMNS[terms - 1] + 0.0 * a2
        for k in range(terms - 2, -1, -1):  # in place: the same operations, no temporaries
            np.multiply(acc, a2, out=acc)
            np.add(acc, _COLUMNS[k], out=acc)
        s_over, c_acc = acc
        c_over = a * c_acc
        return s_over, c_over, 1.0 - a * c_over, a * s_over
    s_over = SIN_SERIES[terms - 1] + 0.0 * a2
    c_acc = COS_SERIES[terms - 1] + 0.0 * a2
    for k in range(terms - 2, -1, -1):
        s_over = s_over * a2 + SIN_SERIES[k]
        c_acc = c_acc * a2 + COS_SERIES[k]
    c_over = a * c_acc
    return s_over, c_over, 1.0 - a * c_over, a * s_over


def arc_step(
    x: T, y: T, c: T, s: T, left: T, right: T, dt: float, robot: EPuck = EPUCK
) -> tuple[T, T, T, T]:
    """Advance pose (x, y, heading cos c, heading sin s) by ``dt`` at wheel speeds left/right."""
    v, omega = twist(left, right, robot)
    s_over, c_over, cos_a, sin_a = _arc_factors(omega * dt, series_terms(robot, dt))
    forward = v * dt * s_over
    sideways = v * dt * c_over
    x = x + (c * forward - s * sideways)
    y = y + (s * forward + c * sideways)
    c2 = c * cos_a - s * sin_a
    s2 = s * cos_a + c * sin_a
    # One Newton step towards unit length (no sqrt: keeps floats and arrays bit-identical).
    k = 1.5 - 0.5 * (c2 * c2 + s2 * s2)
    return x, y, c2 * k, s2 * k


def arc_step_many(
    x: np.ndarray, y: np.ndarray, c: np.ndarray, s: np.ndarray, speeds: np.ndarray, dt: float,
    robot: EPuck = EPUCK,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """:func:`arc_step` for N robots at once, wheel speeds ``speeds`` (2, N) = (left, right).

    The same IEEE operations on every element (so the same floats), in fewer numpy calls:
    the arc factors, the displacement and the rotation each take one pass over a (2, N) block
    (a batch step costs numpy's per-call overhead more than arithmetic).
    """
    left, right = speeds
    v = robot.wheel_radius * (left + right) * 0.5
    omega = robot.wheel_radius * (right - left) / robot.axle_length
    a = omega * dt
    a2 = a * a
    terms = series_terms(robot, dt)
    acc = _COLUMNS[terms - 1] + 0.0 * a2
    for k in range(terms - 2, -1, -1):
        np.multiply(acc, a2, out=acc)
        np.add(acc, _COLUMNS[k], out=acc)
    np.multiply(acc[1], a, out=acc[1])  # acc = sin(a)/a, (1 − cos a)/a
    w = np.empty((2, 2, len(a)))  # w[0] = forward, cos a; w[1] = sideways, sin a
    np.multiply(acc, v * dt, out=w[:, 0])
    np.multiply(acc[0], a, out=w[1, 1])
    np.multiply(a, acc[1], out=w[0, 1])
    np.subtract(1.0, w[0, 1], out=w[0, 1])
    along = c * w[0] - s * w[1]  # c·forward − s·sideways, c·cos a − s·sin a
    across = s * w[0] + c * w[1]  # s·forward + c·sideways, s·cos a + c·sin a
    c2, s2 = along[1], across[1]
    # One Newton step towards unit length, as in arc_step.
    k = 1.5 - 0.5 * (c2 * c2 + s2 * s2)
    return x + along[0], y + across[0], c2 * k, s2 * k
