"""The IR proximity sensor's response, and the paper authors' quantiser.

Webots turns a ray's hit distance into a reading in three steps: divide the distance by the hit
object's reflection factor, interpolate the lookup table linearly, add relative Gaussian noise
with the table's third column as sigma.  Past the range the sensor reads the table's last value.
The same functions serve one robot (floats, 8-element arrays) and a batch (any array shape),
with the same floating-point operations, so single and batched episodes agree bit for bit.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from pytest_enps.robot.epuck import IR_LOOKUP_TABLE

__all__ = [
    "NO_DETECTION",
    "QUANTISER_BINS",
    "QUANTISER_EDGES",
    "ir_value",
    "noisy_reading",
    "proximity",
    "quantise_distance",
    "reflection_factor",
]

FloatArray = NDArray[np.float64]

_TABLE = np.array(IR_LOOKUP_TABLE, dtype=np.float64)
_D = _TABLE[:, 0]
_V = _TABLE[:, 1]
_S = _TABLE[:, 2]
# Slopes per interval, with a flat interval after the last row (readings saturate there).
_V_SLOPE = np.append(np.diff(_V) / np.diff(_D), 0.0)
_S_SLOPE = np.append(np.diff(_S) / np.diff(_D), 0.0)
_RANGE = float(_D[-1])

NO_DETECTION = float(_V[-1])
"""What a sensor reads (before noise) when its ray hits nothing within range."""


def reflection_factor(red: float = 1.0, roughness: float = 0.0, occlusion: float = 0.0) -> float:
    """Webots' f = 0.2 + 0.8·red·(1 − 0.5·roughness)·(1 − 0.5·occlusion) (distancesensor.md)."""
    return 0.2 + 0.8 * red * (1.0 - 0.5 * roughness) * (1.0 - 0.5 * occlusion)


def _interval(distance: FloatArray) -> tuple[FloatArray, NDArray[np.intp]]:
    d = np.minimum(np.maximum(distance, 0.0), _RANGE)
    j = np.searchsorted(_D, d, side="right") - 1
    return d, j


def ir_value(distance: FloatArray | float) -> FloatArray:
    """Noise-free reading for an *effective* distance (hit distance / reflection factor).

    ``inf`` (nothing hit) and anything past 0.07 m give the table's last value, 67.19.
    """
    d, j = _interval(np.asarray(distance, dtype=np.float64))
    value: FloatArray = _V[j] + (d - _D[j]) * _V_SLOPE[j]
    return value


def noisy_reading(distance: FloatArray, noise: FloatArray | None) -> FloatArray:
    """Reading with Webots' relative noise: value·(1 + sigma(d)·n), n standard normal draws."""
    d, j = _interval(distance)
    value: FloatArray = _V[j] + (d - _D[j]) * _V_SLOPE[j]
    if noise is None:
        return value
    sigma: FloatArray = _S[j] + (d - _D[j]) * _S_SLOPE[j]
    noisy: FloatArray = value * (1.0 + sigma * noise)
    return noisy


# The authors' UtilWebots.get (radubobe/Research): the largest table distance whose value is at
# least the reading; 0 both for nothing seen (<= 104.09) and for contact (> 2133.33).
QUANTISER_EDGES = np.array([104.09, 120.0, 158.03, 234.93, 383.84, 601.46, 1465.73, 2133.33])
QUANTISER_BINS = np.array([0.0, 0.05, 0.04, 0.03, 0.02, 0.015, 0.01, 0.005, 0.0])


def quantise_distance(reading: FloatArray | float) -> FloatArray:
    """The authors' quantiser: a reading becomes a lookup-table distance bin 0.05…0.005 m, or 0."""
    index = np.searchsorted(QUANTISER_EDGES, np.asarray(reading, dtype=np.float64), side="left")
    result: FloatArray = QUANTISER_BINS[index]
    return result


def proximity(reading: FloatArray | float) -> FloatArray:
    """The authors' later conversion: 0.06 − distance bin, growing as obstacles near; 0 for none."""
    d = quantise_distance(reading)
    result: FloatArray = np.where(d > 0.0, 0.06 - d, 0.0)
    return result
