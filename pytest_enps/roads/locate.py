"""Where points are relative to a spine: progress along it and signed lateral offset.

The oracle asks this for every robot position, so it is vectorised: each query point is projected
onto every spine segment at once (in chunks, to bound memory) and the nearest projection wins.
"""

from __future__ import annotations

import numpy as np

from pytest_enps.roads.spline import FloatArray

__all__ = ["locate_on_polyline"]

_CHUNK = 512


def locate_on_polyline(spine: FloatArray, xy: FloatArray) -> tuple[FloatArray, FloatArray]:
    """For each row of ``xy`` (K, 2): distance along ``spine`` of its nearest point, and its
    signed distance from the spine (positive on the left of the direction of travel)."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    starts = spine[:-1]
    deltas = np.diff(spine, axis=0)
    seg_lengths = np.hypot(deltas[:, 0], deltas[:, 1])
    cumulative = np.concatenate([[0.0], np.cumsum(seg_lengths)])
    squared = np.where(seg_lengths > 0, seg_lengths**2, 1.0)
    progress = np.empty(len(xy))
    offset = np.empty(len(xy))
    for first in range(0, len(xy), _CHUNK):
        chunk = xy[first : first + _CHUNK]
        rel = chunk[:, None, :] - starts[None, :, :]  # (K, S, 2)
        t = np.clip(np.einsum("ksd,sd->ks", rel, deltas) / squared, 0.0, 1.0)
        gap = rel - t[:, :, None] * deltas[None, :, :]
        nearest = np.argmin(np.einsum("ksd,ksd->ks", gap, gap), axis=1)
        rows = np.arange(len(chunk))
        best_t = t[rows, nearest]
        best_gap = gap[rows, nearest]
        progress[first : first + len(chunk)] = cumulative[nearest] + best_t * seg_lengths[nearest]
        cross = (
            deltas[nearest, 0] * rel[rows, nearest, 1] - deltas[nearest, 1] * rel[rows, nearest, 0]
        )
        offset[first : first + len(chunk)] = np.where(cross < 0, -1.0, 1.0) * np.hypot(*best_gap.T)
    return progress, offset
