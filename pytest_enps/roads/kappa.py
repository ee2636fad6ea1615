"""Frenetic's curvature (κ) genome: curvatures at nodes a fixed step apart.

Decoding follows Frenetic's ``frenet_to_cartesian`` (SBST 2021): heading by the trapezoid rule
``θ_{i+1} = θ_i + (κ_i + κ_{i+1})·Δs/2``, position by forward Euler ``x_{i+1} = x_i + Δs·cos θ_i``,
starting at ``(map/2, margin)`` heading +y.  Frenetic translates a road that leaves the map and
drops it if it does not fit; here the road is instead truncated before its first point closer
than ``margin`` to the map edge, so every genome decodes.  Units are AmbieGen units (1/unit for κ).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, replace

import numpy as np

from pytest_enps.roads.genome_points import road_from_unit_points
from pytest_enps.roads.preset import EPUCK, Preset
from pytest_enps.roads.road import Road
from pytest_enps.roads.spline import FloatArray

__all__ = ["KappaGenome"]


@dataclass(frozen=True, slots=True)
class KappaGenome:
    """Curvatures (1/unit) at nodes ``step`` units apart (Frenetic: 10)."""

    kappas: tuple[float, ...]
    step: float = 10.0
    margin: float = 10.0

    @classmethod
    def of(cls, kappas: Iterable[float], step: float = 10.0) -> KappaGenome:
        """A genome from any iterable of curvatures."""
        return cls(tuple(float(kappa) for kappa in kappas), step)

    def __repr__(self) -> str:
        if self.margin == 10.0:
            return f"KappaGenome.of({list(self.kappas)!r}, step={self.step!r})"
        fields = f"{self.kappas!r}, {self.step!r}, {self.margin!r}"
        return f"KappaGenome({fields})"

    def unit_points(self, map_size: float = 200.0) -> tuple[FloatArray, KappaGenome]:
        """Road points in AmbieGen units on a ``map_size`` map, and the genome truncated to the
        points kept."""
        x, y, heading = map_size / 2, self.margin, math.pi / 2
        points = [(x, y)] if self.kappas else []
        low, high = self.margin, map_size - self.margin
        for previous, kappa in zip(self.kappas, self.kappas[1:], strict=False):
            x, y = x + self.step * math.cos(heading), y + self.step * math.sin(heading)
            heading += (previous + kappa) * self.step / 2
            if not (low <= x <= high and low <= y <= high):
                break
            points.append((x, y))
        truncated = self
        if len(points) < len(self.kappas):
            truncated = replace(self, kappas=self.kappas[: len(points)])
        return np.array(points, dtype=np.float64).reshape(-1, 2), truncated

    def decode(self, preset: Preset = EPUCK) -> Road:
        """The road of this genome in ``preset``; ``road.genome`` is the truncated genome."""
        map_size = preset.map_size / preset.scale
        points, truncated = self.unit_points(map_size)
        if len(points) == 0:
            points = np.array([[map_size / 2, self.margin]])
        return road_from_unit_points(points, preset, truncated)
