"""Helpers shared by the road tests."""

from __future__ import annotations

import math

import numpy as np


def arc(radius: float, degrees: float = 90.0, centre: tuple[float, float] = (100.0, 100.0)):
    """Points every 2° along a left-turning arc of ``radius`` starting due east of ``centre``."""
    angles = np.radians(np.linspace(0.0, degrees, max(int(degrees / 2), 2) + 1)) - math.pi / 2
    return np.column_stack(
        [centre[0] + radius * np.cos(angles), centre[1] + radius * np.sin(angles)]
    )
