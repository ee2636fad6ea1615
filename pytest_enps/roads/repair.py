"""Making any genome's road valid by truncating it (never by rejecting it).

Generators (Hypothesis strategies, ``enps road generate``) need valid roads without filtering:
a decoded road that breaks a rule is cut back to its longest valid prefix, and a road too short
for the preset gets a final straight just long enough.  Both functions are deterministic in the
genome, so a simpler genome gives a simpler road (which is what shrinking relies on).
"""

from __future__ import annotations

import math
from dataclasses import replace

from pytest_enps.roads.ambiegen import AmbieGenGenome, Move, State
from pytest_enps.roads.kappa import KappaGenome
from pytest_enps.roads.preset import EPUCK, Preset
from pytest_enps.roads.road import Road
from pytest_enps.roads.validity import NOT_LONG_ENOUGH

__all__ = ["valid_kappa_road", "valid_road"]


def _map_units(preset: Preset) -> float:
    return preset.map_size / preset.scale


def _executed(genome: AmbieGenGenome, preset: Preset) -> AmbieGenGenome:
    """``genome`` truncated where its road would leave the preset's map."""
    return genome.unit_points(_map_units(preset))[1]


def _padded(genome: AmbieGenGenome, preset: Preset, road: Road) -> AmbieGenGenome:
    """``genome`` with a final straight long enough for the minimum road length."""
    missing = math.floor((preset.min_length - road.length) / preset.unit) + 2
    states = list(genome.states)
    if states and states[-1].move is Move.STRAIGHT:
        states[-1] = replace(states[-1], length=states[-1].length + missing)
    else:
        states.append(State(Move.STRAIGHT, float(missing)))
    return replace(genome, states=tuple(states))


def valid_road(genome: AmbieGenGenome, preset: Preset = EPUCK) -> Road:
    """The road of the longest valid prefix of ``genome`` (padded if too short).

    Deterministic in the genome, so shrinking the genome shrinks the road.  ``road.genome`` is
    the genome actually used.
    """
    executed = _executed(genome, preset)
    for count in range(len(executed.states), 0, -1):
        prefix = replace(executed, states=executed.states[:count])
        candidate = prefix.decode(preset)
        reason = candidate.validity.reason
        if reason is None:
            return candidate
        if reason == NOT_LONG_ENOUGH:  # shorter prefixes are shorter still: lengthen this one
            padded = _padded(prefix, preset, candidate).decode(preset)
            if padded.validity.valid:
                return padded
            break
    fallback = State(Move.STRAIGHT, float(math.floor(preset.min_length / preset.unit) + 2))
    return replace(executed, states=(fallback,)).decode(preset)


def valid_kappa_road(genome: KappaGenome, preset: Preset = EPUCK) -> Road:
    """The road of the longest valid prefix of ``genome`` (a straight of the minimum length when
    no prefix is valid); ``road.genome`` is the genome actually used."""
    _, executed = genome.unit_points(_map_units(preset))
    for count in range(len(executed.kappas), 1, -1):
        candidate = replace(executed, kappas=executed.kappas[:count]).decode(preset)
        if candidate.validity.valid:
            return candidate
    straight = math.floor(preset.min_length / preset.unit / executed.step) + 2
    return replace(executed, kappas=(0.0,) * straight).decode(preset)


def greedy_valid_road(genome: AmbieGenGenome, preset: Preset = EPUCK) -> Road:
    """Keep each gene of ``genome`` whose addition leaves the road valid, skip the others, and
    stop at the map edge: longer roads than :func:`valid_road`, at one decoding per gene.

    Closer to AmbieGen's sampler (which redraws invalid roads) than plain truncation; not used
    by the Hypothesis strategies, where one gene must not change how later genes are read.
    """
    kept: list[State] = []
    for state in genome.states:
        longer = replace(genome, states=(*kept, state))
        if len(_executed(longer, preset).states) <= len(kept):  # the gene would leave the map
            break
        if longer.decode(preset).validity.reason in (None, NOT_LONG_ENOUGH):
            kept.append(state)
    return valid_road(replace(genome, states=tuple(kept)), preset)
