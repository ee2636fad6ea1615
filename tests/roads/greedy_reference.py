"""The greedy repair as it was first written, kept as the readable reference the fast
:func:`pytest_enps.roads.repair.greedy_valid_road` must agree with road for road.

It decodes the whole prefix and validates it in full once per gene (quadratic in the genome's
length); the fast version walks the vector once and checks the cheap rules first
(``tests/roads/test_repair_equivalence.py``, ``bench/bench_repair.py``).
"""

from __future__ import annotations

from dataclasses import replace

from pytest_enps.roads.ambiegen import AmbieGenGenome, State
from pytest_enps.roads.preset import EPUCK, Preset
from pytest_enps.roads.repair import valid_road
from pytest_enps.roads.road import Road
from pytest_enps.roads.validity import NOT_LONG_ENOUGH, validate

__all__ = ["reference_greedy_valid_road"]


def reference_greedy_valid_road(genome: AmbieGenGenome, preset: Preset = EPUCK) -> Road:
    """Keep each gene whose addition leaves the road valid (or only too short), skip the others,
    stop at the gene that leaves the map; then :func:`valid_road` of what was kept."""
    map_units = preset.map_size / preset.scale
    kept: list[State] = []
    for state in genome.states:
        # AmbieGen draws a move only once another move follows it: try ``state`` with itself as
        # that follower.  If the follower does not run, ``state`` left the map.
        trial = replace(genome, states=(*kept, state, state))
        if len(trial.unit_points(map_units)[1].states) < len(kept) + 2:
            return valid_road(replace(genome, states=(*kept, state)), preset)
        if validate(trial.decode(preset)).reason in (None, NOT_LONG_ENOUGH):
            kept.append(state)
    tail = genome.states[-1:] if genome.states else ()
    return valid_road(replace(genome, states=(*kept, *tail)), preset)
