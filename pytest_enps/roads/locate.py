"""Where points are relative to a spine: progress along it and signed lateral offset.

The oracle asks this for every robot position, so :class:`SpineLocator` precomputes the spine's
segments and a k-d tree of its vertices once per road.  A query only examines the segments next
to vertices within ``d + L/2`` of the point, where ``d`` is the distance to the nearest vertex and
``L`` the longest segment: every point of a segment lies within ``L/2`` of one of its end points,
so no closer segment can be missed and the answer is exact.  :func:`locate_on_polyline` is the
brute-force reference (every point against every segment).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from pytest_enps.roads.spline import FloatArray

__all__ = ["SpineLocator", "locate_on_polyline"]

_CHUNK = 512


class SpineLocator:
    """Exact nearest-segment queries against one spine (built once, queried often)."""

    def __init__(self, spine: FloatArray) -> None:
        from scipy.spatial import cKDTree  # scipy is slow to import; only queries need it

        self._starts = spine[:-1]
        self._deltas = np.diff(spine, axis=0)
        self._lengths = np.hypot(self._deltas[:, 0], self._deltas[:, 1])
        squared = self._lengths**2  # may underflow to 0 for tiny segments
        self._squared = np.where(squared > 0, squared, 1.0)
        self._cumulative = np.concatenate([[0.0], np.cumsum(self._lengths)])
        self._reach = float(self._lengths.max() / 2) if len(self._lengths) else 0.0
        self._tree = cKDTree(spine)
        self._segments = len(self._lengths)

    def _candidates(self, xy: FloatArray) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
        """(point index, segment index) pairs worth examining."""
        nearest, _ = self._tree.query(xy)
        balls = self._tree.query_ball_point(xy, nearest * (1 + 1e-9) + self._reach + 1e-12)
        counts = np.fromiter((len(ball) for ball in balls), dtype=np.intp, count=len(xy))
        vertices = np.concatenate([np.asarray(ball, dtype=np.intp) for ball in balls])
        owners = np.repeat(np.arange(len(xy)), counts)
        # each vertex touches the segment before it and the one after it
        segments = np.concatenate([vertices - 1, vertices])
        owners = np.concatenate([owners, owners])
        keep = (segments >= 0) & (segments < self._segments)
        return owners[keep], segments[keep]

    def locate(self, xy: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Progress (along the spine) and signed offset (left positive) of each row of ``xy``."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        owners, segments = self._candidates(xy)
        rel = xy[owners] - self._starts[segments]
        deltas = self._deltas[segments]
        t = np.clip(np.einsum("nd,nd->n", rel, deltas) / self._squared[segments], 0.0, 1.0)
        gap = rel - t[:, None] * deltas
        squared = np.einsum("nd,nd->n", gap, gap)
        # per point, the candidate with the smallest distance (ties: the earliest segment)
        order = np.lexsort((segments, squared, owners))
        first = np.ones(len(order), dtype=bool)
        first[1:] = owners[order][1:] != owners[order][:-1]
        best = order[first]
        seg = segments[best]
        progress = self._cumulative[seg] + t[best] * self._lengths[seg]
        cross = deltas[best, 0] * rel[best, 1] - deltas[best, 1] * rel[best, 0]
        offset = np.where(cross < 0, -1.0, 1.0) * np.sqrt(squared[best])
        return progress, offset


def locate_on_polyline(spine: FloatArray, xy: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Brute force: each row of ``xy`` (K, 2) against every segment of ``spine``; returns the
    progress of its nearest spine point and its signed distance (positive on the left)."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    starts = spine[:-1]
    deltas = np.diff(spine, axis=0)
    seg_lengths = np.hypot(deltas[:, 0], deltas[:, 1])
    cumulative = np.concatenate([[0.0], np.cumsum(seg_lengths)])
    squared = seg_lengths**2
    squared = np.where(squared > 0, squared, 1.0)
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
        delta, along = deltas[nearest], rel[rows, nearest]
        cross = delta[:, 0] * along[:, 1] - delta[:, 1] * along[:, 0]
        offset[first : first + len(chunk)] = np.where(cross < 0, -1.0, 1.0) * np.hypot(*best_gap.T)
    return progress, offset
