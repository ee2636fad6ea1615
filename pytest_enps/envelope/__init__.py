"""Envelopes: where a controller breaks, mapped over two test parameters.

A map drives a model on every point of a grid over two parameters of the registry
(:data:`PARAMETERS`: a turn's radius and angle, the road's width, the cruise speed, the
borders' reflection factor, the IR noise, an obstacle's size and place, the robot's faults),
bisects the boundary between neighbouring cells
that disagree, and writes a heat map per model, the JSON of every cell and a report page.
``enps envelope`` is its command line.

Layers, bottom up: ``parameters`` → ``turn`` (the test road) → ``bisect`` (grid and
boundary, no episodes) → ``cells`` (episodes through ``drive_many``) → ``mapping`` (a model's
map, its JSON) → ``page`` (SVG and HTML) → ``outputs`` (the files of a run).
"""

from pytest_enps.envelope.bisect import Crossing, boundary_segments, refine
from pytest_enps.envelope.cells import Cell, Runner
from pytest_enps.envelope.mapping import Axis, EnvelopeSpec, ModelMap, map_envelope, read_envelope
from pytest_enps.envelope.parameters import PARAMETERS, Parameter, parameter_named
from pytest_enps.envelope.turn import ENVELOPE_PRESET, setup_of, turn_road

__all__ = [
    "ENVELOPE_PRESET",
    "PARAMETERS",
    "Axis",
    "Cell",
    "Crossing",
    "EnvelopeSpec",
    "ModelMap",
    "Parameter",
    "Runner",
    "boundary_segments",
    "map_envelope",
    "parameter_named",
    "read_envelope",
    "refine",
    "setup_of",
    "turn_road",
]
