"""The ranges a scenario genome draws from: the wide space (every documented range) and the
realistic one (faults at the magnitudes a healthy E-puck shows, obstacles beside the lane).

``enps search --scenario obstacles,faults`` searches the wide space; adding ``realistic``
(``--scenario obstacles,faults,realistic``) searches the realistic one.  Each range of the
realistic space, and why (measurements: docs/results.md, "Session 15: a harder scenario
space"; the envelope maps of docs/envelope/):

- ``noise_scale`` 0–3 × Webots' IR noise ("a few times" the simulator's; M2 keeps the lane at
  8× on the envelope road);
- ``sensor_gain`` 0.8–1.2 (a ±20 % calibration spread) and ``sensor_bias`` −30…+30 raw units
  (an ambient-light offset M2 copes with alone: at +30 it uses 0.54–0.66 of its time limit
  against 0.48–0.57 healthy; from +33 it slows to 0.85–0.99 and from +36 it stops, so a
  failure needs the bias to meet another fault);
- ``left_gain`` / ``right_gain`` 0.9–1.1 (±10 % per wheel: M2 needs a 34 % mismatch to time
  out on the envelope road);
- ``cruise_speed`` 0.8–1.2 rad/s (±20 % of the models' 1 rad/s);
- ``start_offset`` ±0.02 m and ``start_heading`` ±0.2 rad (a robot put down by hand);
- ``border_reflection`` 0.2–0.3 (±20 % of the borders' 0.25) and ``road_width`` 0.17–0.21 m
  (±2 cm of the SBST 0.19 m);
- no stuck or dead sensor (a broken robot, not a plausible one: dead ps2/ps5 fail M2 on most
  curved roads);
- obstacles beside the lane: 5–20 mm across, their near edge :data:`EDGE` m (10 mm inside the
  0.095 m half width) to ``EDGE`` + 0.04 m (30 mm beyond the border, IR-visible only) from the
  spine, either side.  The ``offset`` gene then holds the gap beyond ``EDGE``, signed by the
  side (0…0.04: left; −0.001…−0.041: right, the gap plus one grid step), so every gene on
  its grid is an obstacle of the space and both sides have the same 41 places.
"""

from __future__ import annotations

from dataclasses import dataclass

from pytest_enps.scenarios import PERTURBATION_RANGES, Placed

__all__ = ["EDGE", "FAULT_NAMES", "REALISTIC", "SPACES", "WIDE", "ScenarioSpace"]

#: A realistic obstacle's nearest edge to the spine, at the least (m).
EDGE = 0.085


@dataclass(frozen=True)
class ScenarioSpace:
    """Per obstacle field ``(low, high, grid step)``; per numeric fault (and the stuck value)
    ``(low, high)``; the faults a genome may turn on; and whether ``offset`` genes hold the
    gap beyond :data:`EDGE` (``beside_lane``) rather than the obstacle's centre."""

    name: str
    obstacle_genes: dict[str, tuple[float, float, float]]
    fault_ranges: dict[str, tuple[float, float]]
    faults: tuple[str, ...]
    beside_lane: bool = False

    def centre_offset(self, gene: float, obstacle: Placed) -> float:
        """The obstacle's centre offset (m left of the spine) for its ``offset`` gene."""
        if not self.beside_lane:
            return gene
        side, gap = (1.0, gene) if gene >= 0 else (-1.0, -gene - self._step)
        return round(side * (EDGE + max(gap, 0.0) + obstacle.across), 9)

    def offset_gene(self, offset: float, obstacle: Placed) -> float:
        """:meth:`centre_offset` inverted (before the gene's grid rounding)."""
        if not self.beside_lane:
            return offset
        gap = max(abs(offset) - obstacle.across - EDGE, 0.0)
        return gap if offset > 0 else -gap - self._step

    @property
    def _step(self) -> float:
        """The right side's genes are one grid step further out than the left's: gene 0 is
        the left's nearest edge, gene −step the right's."""
        return self.obstacle_genes["offset"][2]


#: The perturbations a scenario genome holds a gene for: every field of ``Perturbations``, the
#: stuck sensor's value travelling in its sensor's gene.
FAULT_NAMES = (
    "noise_scale", "stuck_sensor", "sensor_gain", "sensor_bias", "left_gain", "right_gain",
    "cruise_speed", "start_offset", "start_heading", "border_reflection", "road_width",
)  # fmt: skip

WIDE = ScenarioSpace(
    "wide",
    {
        # ``at`` keeps clear of the start and the goal; ``offset`` spans the default road
        # (0.19 m wide) and a little beyond; sizes are 5–60 mm as the Hypothesis strategy
        # draws them; a box's angle covers every orientation (it is symmetric); reflection is
        # the documented range.
        "at": (0.05, 0.95, 0.001),
        "offset": (-0.1, 0.1, 0.001),
        "length": (0.005, 0.06, 0.001),
        "width": (0.005, 0.06, 0.001),
        "angle": (-1.57, 1.57, 0.01),
        "reflection": (0.01, 1.0, 0.01),
    },
    {name: PERTURBATION_RANGES[name] for name in FAULT_NAMES if name != "stuck_sensor"}
    | {"stuck_value": PERTURBATION_RANGES["stuck_value"]},
    FAULT_NAMES,
)

_REALISTIC_FAULTS = {
    "noise_scale": (0.0, 3.0), "sensor_gain": (0.8, 1.2), "sensor_bias": (-30.0, 30.0),
    "left_gain": (0.9, 1.1), "right_gain": (0.9, 1.1), "cruise_speed": (0.8, 1.2),
    "start_offset": (-0.02, 0.02), "start_heading": (-0.2, 0.2),
    "border_reflection": (0.2, 0.3), "road_width": (0.17, 0.21),
    "stuck_value": PERTURBATION_RANGES["stuck_value"],
}  # fmt: skip

REALISTIC = ScenarioSpace(
    "realistic",
    {
        "at": (0.05, 0.95, 0.001),
        "offset": (-0.041, 0.04, 0.001),  # the gap beyond EDGE, signed by the side
        "length": (0.005, 0.02, 0.001),
        "width": (0.005, 0.02, 0.001),
        "angle": (-1.57, 1.57, 0.01),
        "reflection": (0.01, 1.0, 0.01),
    },
    _REALISTIC_FAULTS,
    tuple(name for name in FAULT_NAMES if name != "stuck_sensor"),
    beside_lane=True,
)

#: The spaces by name (``--scenario ...,realistic``; the wide one is the default).
SPACES = {space.name: space for space in (WIDE, REALISTIC)}
