"""Making any genome's road valid by truncating it (never by rejecting it).

Generators (Hypothesis strategies, ``enps road generate``) need valid roads without filtering:
a decoded road that breaks a rule is cut back to its longest valid prefix, and a road too short
for the preset gets a final straight just long enough.  Both functions are deterministic in the
genome, so a simpler genome gives a simpler road (which is what shrinking relies on).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from pytest_enps.roads.ambiegen import AmbieGenGenome, Move, State
from pytest_enps.roads.genome_points import road_from_unit_points
from pytest_enps.roads.kappa import KappaGenome
from pytest_enps.roads.preset import EPUCK, Preset
from pytest_enps.roads.road import Road
from pytest_enps.roads.spline import FloatArray
from pytest_enps.roads.validity import (
    NOT_LONG_ENOUGH,
    breaks_a_rule_besides_length,
    carry_verdict,
    validate,
)

__all__ = ["valid_kappa_road", "valid_road"]


def _map_units(preset: Preset) -> float:
    return preset.map_size / preset.scale


def _executed(genome: AmbieGenGenome, preset: Preset) -> AmbieGenGenome:
    """``genome`` truncated to the moves AmbieGen executes on the preset's map (the move that
    leaves it included)."""
    return genome.unit_points(_map_units(preset))[1]


def _padded(genome: AmbieGenGenome, preset: Preset, road: Road) -> AmbieGenGenome:
    """``genome`` with its last *counted* straight (AmbieGen's last move never shapes the road)
    lengthened, or a straight inserted before that last move, for the minimum road length."""
    missing = math.floor((preset.min_length - road.length) / preset.unit) + 2
    *counted, last = genome.states
    if counted and counted[-1].move is Move.STRAIGHT:
        counted[-1] = replace(counted[-1], length=counted[-1].length + missing)
    else:
        counted.append(State(Move.STRAIGHT, float(missing)))
    return replace(genome, states=(*counted, last))


def _straight(preset: Preset) -> AmbieGenGenome:
    """A straight a little over the minimum length (and the move after it, which AmbieGen
    executes but does not draw)."""
    straight = State(Move.STRAIGHT, float(math.floor(preset.min_length / preset.unit) + 2))
    return AmbieGenGenome((straight, straight))


def valid_road(genome: AmbieGenGenome, preset: Preset = EPUCK) -> Road:
    """The road of the longest valid prefix of ``genome`` (padded if too short).

    Deterministic in the genome, so shrinking the genome shrinks the road.  ``road.genome`` is
    the genome actually used.  A prefix of ``n`` moves draws ``n`` points (the start and the first
    ``n − 1`` moves), so prefixes shorter than two moves are never tried.
    """
    executed = _executed(genome, preset)
    for count in range(len(executed.states), 1, -1):
        prefix = replace(executed, states=executed.states[:count])
        candidate = prefix.decode(preset)
        reason = validate(candidate).reason
        if reason is None:
            return candidate
        if reason == NOT_LONG_ENOUGH:  # shorter prefixes are shorter still: lengthen this one
            padded = _padded(prefix, preset, candidate).decode(preset)
            if validate(padded).valid:
                return padded
            break
    geometry = replace(_straight(preset), turn_radius=executed.turn_radius,
                       vector_width=executed.vector_width, margin=executed.margin)  # fmt: skip
    return geometry.decode(preset)


def valid_kappa_road(genome: KappaGenome, preset: Preset = EPUCK) -> Road:
    """The road of the longest valid prefix of ``genome`` (a straight of the minimum length when
    no prefix is valid); ``road.genome`` is the genome actually used."""
    _, executed = genome.unit_points(_map_units(preset))
    for count in range(len(executed.kappas), 1, -1):
        candidate = replace(executed, kappas=executed.kappas[:count]).decode(preset)
        if validate(candidate).valid:
            return candidate
    straight = math.floor(preset.min_length / preset.unit / executed.step) + 2
    return replace(executed, kappas=(0.0,) * straight).decode(preset)


def greedy_valid_road(genome: AmbieGenGenome, preset: Preset = EPUCK) -> Road:
    """Keep each gene of ``genome`` whose addition leaves the road valid, skip the others, and
    stop at the gene that leaves the map (kept, as AmbieGen keeps it: it is executed but not
    drawn): longer roads than :func:`valid_road`, at one decoding per gene.

    Closer to AmbieGen's sampler (which redraws invalid roads) than plain truncation; not used
    by the Hypothesis strategies, where one gene must not change how later genes are read.

    Each gene is tried as ``kept + [gene, gene]``: AmbieGen draws a move only once another move
    follows it, and if that follower does not run, ``gene`` left the map.  The vector's walk
    over the kept genes is kept rather than decoded again for every trial (the same arithmetic
    in the same order, so the same points), and the result is the last kept trial's road: its
    points are the final genome's, whose last move is not drawn.
    """
    map_units = _map_units(preset)
    kept: list[State] = []
    walk: list[FloatArray] = []  # the vector's midpoints: the start, then one per kept gene
    heading = 0.0
    accepted: Road | None = None  # the road of the last kept gene's trial
    for state in genome.states:
        if not kept:  # the first move sets the start heading
            centre, heading = replace(genome, states=(state,)).start_pose(map_units)
            walk = [centre]
        after = genome.advance(state, walk[-1], heading, map_units)
        follower = None if after is None else genome.advance(state, *after, map_units)
        if after is None or follower is None:
            return _greedy_result(replace(genome, states=(*kept, state)), accepted, preset)
        trial = replace(genome, states=(*kept, state, state))
        road = road_from_unit_points(np.array([*walk, after[0]]), preset, trial)
        if not breaks_a_rule_besides_length(road):
            kept.append(state)
            walk.append(after[0])
            heading = after[1]
            accepted = road
    tail = genome.states[-1:] if genome.states else ()
    return _greedy_result(replace(genome, states=(*kept, *tail)), accepted, preset)


def _greedy_result(final: AmbieGenGenome, accepted: Road | None, preset: Preset) -> Road:
    """:func:`valid_road` of the greedy's ``final`` genome, whose longest prefix draws the
    points of ``accepted``, the last kept trial (none when no gene was kept): a valid trial is
    the answer, with ``final`` as its genome; otherwise ``valid_road`` decides (padding a road
    too short), finding the trial's verdict cached while ``accepted`` lives."""
    if accepted is not None and validate(accepted).valid:
        road = accepted.with_genome(final)
        carry_verdict(accepted, road)  # asked again by every caller: keep it cached
        return road
    return valid_road(final, preset)
