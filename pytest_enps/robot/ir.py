"""The IR proximity sensor's response, and the paper authors' quantiser.

Webots turns a ray's hit distance into a reading in three steps: divide the distance by the hit
object's reflection factor, interpolate the lookup table linearly, add relative Gaussian noise
with the table's third column as sigma.  Past the range the sensor reads the table's last value.
The same functions serve one robot (floats, 8-element arrays) and a batch (any array shape),
with the same floating-point operations, so single and batched episodes agree bit for bit.
"""

from __future__ import annotations

from bisect import bisect_left, bisect_right
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from pytest_enps.robot.epuck import IR_LOOKUP_TABLE

__all__ = [
    "NO_DETECTION",
    "QUANTISER_BINS",
    "QUANTISER_EDGES",
    "WEBOTS",
    "IRResponse",
    "ir_value",
    "noisy_reading",
    "proximity",
    "proximity_one",
    "quantise_distance",
    "quantise_one",
    "reading_one",
    "reflection_factor",
    "response",
]

FloatArray = NDArray[np.float64]
Table = tuple[tuple[float, float, float], ...]


class IRResponse:
    """A lookup table (distance, value, relative sigma) as array and plain-Python forms.

    Interpolation slopes get a flat interval after the last row: readings saturate there.
    """

    def __init__(self, table: Table) -> None:
        array = np.array(table, dtype=np.float64)
        if array.ndim != 2 or array.shape[1] != 3 or len(array) < 2:
            raise ValueError("a lookup table needs at least two (distance, value, sigma) rows")
        if not np.all(np.diff(array[:, 0]) > 0):
            raise ValueError("lookup table distances must increase")
        self.d, self.v, self.s = array[:, 0], array[:, 1], array[:, 2]
        self.v_slope = np.append(np.diff(self.v) / np.diff(self.d), 0.0)
        self.s_slope = np.append(np.diff(self.s) / np.diff(self.d), 0.0)
        self.range = float(self.d[-1])
        self.no_detection = float(self.v[-1])
        # rows d, v, v_slope, s, s_slope: one gather per batch of readings instead of six
        self._table = np.stack([self.d, self.v, self.v_slope, self.s, self.s_slope])
        self._lists: tuple[list[float], ...] = tuple(
            a.tolist() for a in (self.d, self.v, self.s, self.v_slope, self.s_slope)
        )
        # one(inf, n)'s value and sigma, the same floats computed once: what a sensor reads
        # when its ray hits nothing
        dd, vv, ss, vs, sg = self._lists
        j = bisect_right(dd, self.range) - 1
        self.no_hit_value = vv[j] + (self.range - dd[j]) * vs[j]
        self.no_hit_sigma = ss[j] + (self.range - dd[j]) * sg[j]

    def _interval(self, distance: FloatArray) -> tuple[FloatArray, NDArray[np.intp]]:
        d = np.minimum(np.maximum(distance, 0.0), self.range)
        return d, self.d.searchsorted(d, side="right") - 1  # (np.searchsorted: +0.5 µs)

    def value(self, distance: FloatArray | float) -> FloatArray:
        """Noise-free readings for *effective* distances (hit distance / reflection factor)."""
        d, j = self._interval(np.asarray(distance, dtype=np.float64))
        value: FloatArray = self.v[j] + (d - self.d[j]) * self.v_slope[j]
        return value

    def noisy(self, distance: FloatArray, noise: FloatArray | None) -> FloatArray:
        """Readings with Webots' relative noise: value·(1 + sigma(d)·n), n standard normal."""
        d, j = self._interval(distance)
        d_j, v_j, v_slope, s_j, s_slope = self._table.take(j, axis=1)
        offset = d - d_j
        value: FloatArray = v_j + offset * v_slope
        if noise is None:
            return value
        noisy: FloatArray = value * (1.0 + (s_j + offset * s_slope) * noise)
        return noisy

    def one(self, distance: float, noise: float | None) -> float:
        """:meth:`noisy` for one distance in plain Python: the same operations, the same float."""
        dd, vv, ss, vs, sg = self._lists
        d = min(max(distance, 0.0), self.range)
        j = bisect_right(dd, d) - 1
        value = vv[j] + (d - dd[j]) * vs[j]
        if noise is None:
            return value
        return value * (1.0 + (ss[j] + (d - dd[j]) * sg[j]) * noise)

    def many(self, distances: list[float], noise: list[float] | None) -> list[float]:
        """:meth:`one` of each distance (with its noise draw), in one loop."""
        dd, vv, ss, vs, sg = self._lists
        top = self.range
        readings = []
        for i, distance in enumerate(distances):
            d = distance if distance < top else top  # min(max(distance, 0), range)
            if d < 0.0:
                d = 0.0
            j = bisect_right(dd, d) - 1
            value = vv[j] + (d - dd[j]) * vs[j]
            if noise is not None:
                value = value * (1.0 + (ss[j] + (d - dd[j]) * sg[j]) * noise[i])
            readings.append(value)
        return readings

    def far(self, noise: list[float] | None, sensors: int) -> list[float]:
        """:meth:`many` for rays that hit nothing: every reading is the saturated one."""
        if noise is None:
            return [self.no_hit_value] * sensors
        value, sigma = self.no_hit_value, self.no_hit_sigma
        return [value * (1.0 + sigma * n) for n in noise]


@lru_cache(maxsize=8)
def response(table: Table = IR_LOOKUP_TABLE) -> IRResponse:
    """The (cached) response of a lookup table; the default is the Webots E-puck's."""
    return IRResponse(table)


WEBOTS = response()
NO_DETECTION = WEBOTS.no_detection
"""What a sensor reads (before noise) when its ray hits nothing within range."""


def reflection_factor(red: float = 1.0, roughness: float = 0.0, occlusion: float = 0.0) -> float:
    """Webots' f = 0.2 + 0.8·red·(1 − 0.5·roughness)·(1 − 0.5·occlusion) (distancesensor.md)."""
    return 0.2 + 0.8 * red * (1.0 - 0.5 * roughness) * (1.0 - 0.5 * occlusion)


def ir_value(distance: FloatArray | float) -> FloatArray:
    """Noise-free Webots reading; ``inf`` (nothing hit) and past 0.07 m give 67.19."""
    return WEBOTS.value(distance)


def noisy_reading(distance: FloatArray, noise: FloatArray | None) -> FloatArray:
    """Webots reading with relative noise (see :meth:`IRResponse.noisy`)."""
    return WEBOTS.noisy(distance, noise)


# The authors' UtilWebots.get (radubobe/Research): the largest table distance whose value is at
# least the reading; 0 both for nothing seen (<= 104.09) and for contact (> 2133.33).
QUANTISER_EDGES = np.array([104.09, 120.0, 158.03, 234.93, 383.84, 601.46, 1465.73, 2133.33])
QUANTISER_BINS = np.array([0.0, 0.05, 0.04, 0.03, 0.02, 0.015, 0.01, 0.005, 0.0])


def quantise_distance(reading: FloatArray | float) -> FloatArray:
    """The authors' quantiser: a reading becomes a lookup-table distance bin 0.05…0.005 m, or 0."""
    index = QUANTISER_EDGES.searchsorted(np.asarray(reading, dtype=np.float64), side="left")
    result: FloatArray = QUANTISER_BINS[index]
    return result


def proximity(reading: FloatArray | float) -> FloatArray:
    """The authors' later conversion: 0.06 − distance bin, growing as obstacles near; 0 for none."""
    d = quantise_distance(reading)
    result: FloatArray = np.where(d > 0.0, 0.06 - d, 0.0)
    return result


# Plain-Python twins for one robot (numpy's per-call cost dominates for eight values): the same
# operations in the same order, so the same floats.
_EDGES_L: list[float] = QUANTISER_EDGES.tolist()
_BINS_L: list[float] = QUANTISER_BINS.tolist()


def reading_one(distance: float, noise: float | None) -> float:
    """:func:`noisy_reading` of one effective distance and one normal draw."""
    return WEBOTS.one(distance, noise)


def quantise_one(reading: float) -> float:
    """:func:`quantise_distance` of one reading."""
    return _BINS_L[bisect_left(_EDGES_L, reading)]


def proximity_one(reading: float) -> float:
    """:func:`proximity` of one reading."""
    d = quantise_one(reading)
    return 0.06 - d if d > 0.0 else 0.0
