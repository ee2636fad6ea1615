"""The scenario genome: road genes, obstacle genes and perturbation genes, searched together.

Which parts are searched is a campaign setting (``SearchConfig.scenario``, ``enps search
--scenario obstacles,faults``); the road is always searched, through the road genome kind it
wraps (AmbieGen's or κ), so a scenario genome with no part added is never built: the plain
road campaign is unchanged.  Genes are plain JSON data, ``[road, obstacles, faults]``:

- ``road``: the road genome's own genes;
- ``obstacles``: up to :data:`MAX_OBSTACLES` genes ``[kind, at, offset, length, width, angle,
  reflection]`` (kind 0: a box; 1: a cylinder of diameter ``length``, whose width and angle
  are kept equal to its length and 0), each field on the grid and in the range of
  :data:`OBSTACLE_GENES` (within the documented ranges of :mod:`pytest_enps.scenarios`);
- ``faults``: one gene per perturbation of :data:`FAULT_NAMES`, ``[on, value]`` (the stuck
  sensor: ``[on, sensor index, stuck value]``); an *off* gene holds the value of
  :data:`OFF_VALUES`, so equal scenarios have equal genes.  A random genome turns each on with
  probability :data:`FAULT_RATE`, at a value drawn on its grid over its whole documented range.

Decoding gives a :class:`~pytest_enps.scenarios.Scenario`; :meth:`ScenarioKind.repair` makes an
invalid one valid deterministically: the road genome's repair, then the perturbations that put
the robot off the road or make the road invalid are switched off (road width, then start
offset, then start heading), then the obstacles are placed in gene order, each dropped when it
would block the road or cover the start (the strategy's rule).  Novelty and distinct failures
compare :meth:`ScenarioKind.descriptor` (the road's heading profile followed by each searched
part's features, each part weighted as much as the road); duplicate elimination calls a child a
duplicate when its road is a near-duplicate (the road kind's rule) of a member whose obstacles
and faults are the same up to a coarse grid.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass, replace
from random import Random
from typing import Any

import numpy as np

from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import EPUCK, Preset, Road
from pytest_enps.robot.epuck import IR_SENSORS
from pytest_enps.scenarios import (
    NO_PERTURBATIONS,
    PERTURBATION_RANGES,
    Box,
    Cylinder,
    Perturbations,
    Placed,
    Scenario,
    validate_scenario,
)
from pytest_enps.scenarios.perturbations import SIMPLEST
from pytest_enps.search.genomes import DuplicateIndex, Genes, GenomeKind, genome_kind
from pytest_enps.search.objectives import DESCRIPTOR_POINTS, descriptor
from pytest_enps.search.scenario_spaces import FAULT_NAMES, SPACES, WIDE, ScenarioSpace

__all__ = [
    "FAULT_GRID",
    "FAULT_NAMES",
    "FAULT_RATE",
    "MAX_OBSTACLES",
    "OBSTACLE_GENES",
    "OFF_VALUES",
    "PARTS",
    "ROAD_CACHE",
    "RoadCache",
    "ScenarioIndex",
    "ScenarioKind",
    "parse_parts",
    "search_kind",
]

#: The parts of a scenario a campaign may search besides its road, in canonical order.
PARTS = ("obstacles", "faults")
#: The most obstacles a scenario genome holds (the issue's benchmark scenario has three).
MAX_OBSTACLES = 3
#: The wide space's obstacle fields: (low, high, grid step) (``scenario_spaces.WIDE``).
OBSTACLE_GENES = WIDE.obstacle_genes
_OBSTACLE_FIELDS = tuple(OBSTACLE_GENES)
#: A random genome's chance of turning each fault on (about one fault a scenario).
FAULT_RATE = 1.0 / len(FAULT_NAMES)
#: Per numeric fault: the grid its values are drawn and nudged on, which the scenario minimiser
#: steps on too (``shrink_scenario.QUANTA``), so a found value is one it can step from.
FAULT_GRID = {
    "noise_scale": 0.01, "stuck_value": 10.0, "sensor_gain": 0.01, "sensor_bias": 1.0,
    "left_gain": 0.01, "right_gain": 0.01, "cruise_speed": 0.01, "start_offset": 0.001,
    "start_heading": 0.01, "border_reflection": 0.01, "road_width": 0.001,
}  # fmt: skip
#: What an off gene holds: the healthy value (the road width's: its range's lowest).
OFF_VALUES: dict[str, float] = {
    name: PERTURBATION_RANGES[name][0] if SIMPLEST[name] is None else float(SIMPLEST[name] or 0.0)
    for name in FAULT_GRID
}
#: Switched off, in this order, while the decoded scenario is invalid (repair).
_REPAIR_ORDER = ("road_width", "start_offset", "start_heading")
_SENSORS = tuple(sensor.name for sensor in IR_SENSORS)
#: Coarse grids of duplicate elimination: obstacles this close and faults this close are "the
#: same" (a twentieth of each range).
_COARSE = 20


class RoadCache:
    """Per worker, the decoded (and repaired) roads of the last ``maxsize`` road genes seen.

    Scenario genomes that share their road genes (a mutation of the obstacles or the faults, a
    uniform crossover's swap) share one :class:`Road`: decoding (the spline fit) and the
    greedy repair run once, and the road's cached geometry (polygon, spine, verdict) serves
    every scenario on it.  Decoding is deterministic and a road immutable, so a cached road is
    the one a fresh decoding would give (tested); keys are the exact genes (their ``repr``)."""

    def __init__(self, maxsize: int = 512) -> None:
        self.maxsize = maxsize
        self._roads: OrderedDict[tuple[str, Preset, str, bool], Road] = OrderedDict()

    def road(self, kind: GenomeKind, genes: Genes, preset: Preset, repaired: bool) -> Road:
        """``kind``'s decoding of ``genes`` (its repair if ``repaired``), cached."""
        key = (kind.name, preset, repr(genes), repaired)
        road = self._roads.get(key)
        if road is not None:
            self._roads.move_to_end(key)
            return road
        road = kind.repair(list(genes), preset) if repaired else kind.decode(list(genes), preset)
        if self.maxsize > 0:
            self._roads[key] = road
            while len(self._roads) > self.maxsize:
                self._roads.popitem(last=False)
        return road

    def __len__(self) -> int:
        return len(self._roads)

    def clear(self) -> None:
        self._roads.clear()


#: The worker's road cache (``ROAD_CACHE.maxsize = 0`` turns it off).
ROAD_CACHE = RoadCache()


def parse_parts(text: str) -> str:
    """``"faults,obstacles"`` → ``"obstacles,faults"`` (canonical order, a space's name last:
    ``"obstacles,faults,realistic"``); ``""``: roads only.  A one-line error names an unknown
    or repeated part, or a space with no part to search."""
    if text.strip() == "":
        return ""
    names = [name.strip() for name in text.split(",")]
    spaces = [name for name in names if name in SPACES]
    for name in names:
        if name not in PARTS and name not in SPACES:
            known = ", ".join((*PARTS, *SPACES))
            raise EnpsInputError(f"unknown scenario part {name!r} in {text!r} (known: {known})")
    if len(set(names)) != len(names) or len(spaces) > 1:
        raise EnpsInputError(f"scenario part repeated in {text!r}")
    if len(spaces) == len(names):
        raise EnpsInputError(f"no scenario part to search in {text!r} (obstacles, faults)")
    # the wide space is the default: naming it changes nothing, so it is not kept
    space = [name for name in spaces if name != WIDE.name]
    return ",".join([part for part in PARTS if part in names] + space)


def _on_grid(value: float, low: float, high: float, step: float) -> float:
    """``value`` clamped to [low, high] and rounded to the grid (never outside the range)."""
    snapped = round(round(min(max(value, low), high) / step) * step, 9)
    return min(max(snapped, low), high)


def _draw(rng: Random, low: float, high: float, step: float) -> float:
    return _on_grid(low + step * rng.randint(0, round((high - low) / step)), low, high, step)


@dataclass(frozen=True)
class ScenarioKind:
    """A scenario genome over ``road`` (a road genome kind) and the searched ``parts``."""

    road: GenomeKind
    parts: tuple[str, ...] = PARTS
    space: ScenarioSpace = WIDE

    @property
    def name(self) -> str:
        space = "" if self.space is WIDE else f"+{self.space.name}"
        return f"{self.road.name}+{'+'.join(self.parts)}{space}"

    def _fault_range(self, name: str) -> tuple[float, float, float]:
        low, high = self.space.fault_ranges[name]
        return low, high, FAULT_GRID[name]

    @property
    def obstacles_searched(self) -> bool:
        return "obstacles" in self.parts

    @property
    def faults_searched(self) -> bool:
        return "faults" in self.parts

    # -- random genomes ------------------------------------------------------------------
    def random_obstacle(self, rng: Random) -> list[float]:
        kind = rng.randint(0, 1)
        genes = self.space.obstacle_genes
        values = {name: _draw(rng, *genes[name]) for name in _OBSTACLE_FIELDS}
        return self._canonical_obstacle([float(kind), *values.values()])

    def _canonical_obstacle(self, gene: Sequence[float]) -> list[float]:
        kind = 1.0 if gene[0] >= 0.5 else 0.0
        genes = self.space.obstacle_genes
        values = [_on_grid(float(v), *genes[name])
                  for name, v in zip(_OBSTACLE_FIELDS, gene[1:], strict=True)]  # fmt: skip
        if kind == 1.0:  # a cylinder: one size, no angle
            values[3], values[4] = values[2], 0.0
        return [kind, *values]

    def _off(self, name: str) -> list[float]:
        return [0.0, 0.0, 0.0] if name == "stuck_sensor" else [0.0, OFF_VALUES[name]]

    def _random_fault(self, name: str, rng: Random) -> list[float]:
        if name == "stuck_sensor":
            low, high, step = self._fault_range("stuck_value")
            return [1.0, float(rng.randrange(len(_SENSORS))), _draw(rng, low, high, step)]
        return [1.0, _draw(rng, *self._fault_range(name))]

    def random(self, rng: Random) -> Genes:
        road = self.road.random(rng)
        obstacles: Genes = []
        if self.obstacles_searched:
            obstacles = [self.random_obstacle(rng) for _ in range(rng.randint(0, MAX_OBSTACLES))]
        faults: Genes = []
        if self.faults_searched:
            faults = [
                self._random_fault(name, rng)
                if rng.random() < FAULT_RATE and name in self.space.faults
                else self._off(name)
                for name in FAULT_NAMES
            ]
        return [road, obstacles, faults]

    # -- variation -----------------------------------------------------------------------
    def crossover(self, a: Genes, b: Genes, rng: Random) -> tuple[Genes, Genes]:
        """The road kind's crossover on the roads; obstacles swapped slot by slot and faults
        gene by gene, each with probability 1/2 (uniform crossover: counts stay in range)."""
        road_a, road_b = self.road.crossover(list(a[0]), list(b[0]), rng)
        obstacles_a, obstacles_b = _uniform(a[1], b[1], rng, MAX_OBSTACLES)
        faults_a, faults_b = _uniform(a[2], b[2], rng, len(FAULT_NAMES))
        return [road_a, obstacles_a, faults_a], [road_b, obstacles_b, faults_b]

    def mutate(self, genes: Genes, rng: Random) -> Genes:
        """One part, chosen uniformly among the road and the searched parts, mutates: the road
        by its kind's mutation; obstacles by adding, dropping, flipping the kind of, or nudging
        one field of one obstacle; faults by switching one on (at a random value) or off, or
        nudging an on one's value."""
        part = rng.choice(("road", *self.parts))
        road, obstacles, faults = genes[0], [list(o) for o in genes[1]], [list(f) for f in genes[2]]
        if part == "road":
            road = self.road.mutate(road, rng)
        elif part == "obstacles":
            obstacles = self._mutate_obstacles(obstacles, rng)
        else:
            faults = self._mutate_faults(faults, rng)
        return [road, obstacles, faults]

    def _mutate_obstacles(self, obstacles: Genes, rng: Random) -> Genes:
        moves = ["add"] * (len(obstacles) < MAX_OBSTACLES)
        moves += ["drop", "flip", "nudge", "nudge"] * bool(obstacles)
        move = rng.choice(moves)
        if move == "add":
            return [*obstacles, self.random_obstacle(rng)]
        index = rng.randrange(len(obstacles))
        gene = list(obstacles[index])
        if move == "drop":
            return obstacles[:index] + obstacles[index + 1 :]
        if move == "flip":
            gene[0] = 1.0 - gene[0]
        else:
            field = rng.randrange(len(_OBSTACLE_FIELDS))
            low, high, step = self.space.obstacle_genes[_OBSTACLE_FIELDS[field]]
            gene[1 + field] = _on_grid(gene[1 + field] + rng.uniform(-1, 1) * (high - low) / 4,
                                       low, high, step)  # fmt: skip
        obstacles[index] = self._canonical_obstacle(gene)
        return obstacles

    def _mutate_faults(self, faults: Genes, rng: Random) -> Genes:
        if self.space.faults == FAULT_NAMES:
            index = rng.randrange(len(FAULT_NAMES))
        else:
            index = FAULT_NAMES.index(rng.choice(self.space.faults))
        name, gene = FAULT_NAMES[index], faults[index]
        if gene[0] == 0.0:
            faults[index] = self._random_fault(name, rng)
        elif rng.random() < 0.5:
            faults[index] = self._off(name)
        elif name == "stuck_sensor":
            faults[index] = self._random_fault(name, rng)
        else:
            low, high, step = self._fault_range(name)
            nudged = gene[1] + rng.uniform(-1, 1) * (high - low) / 4
            faults[index] = [1.0, _on_grid(nudged, low, high, step)]
        return faults

    # -- decoding ------------------------------------------------------------------------
    def obstacle(self, gene: Sequence[float]) -> Placed:
        kind, at, offset, length, width, angle, reflection = self._canonical_obstacle(gene)
        placed: Placed
        if kind == 1.0:
            placed = Cylinder(at, 0.0, round(length / 2, 9), reflection)
        else:
            placed = Box(at, 0.0, length, width, angle, reflection)
        return replace(placed, offset=self.space.centre_offset(offset, placed))

    def perturbations(self, faults: Genes) -> Perturbations:
        values: dict[str, Any] = {}
        for name, gene in zip(FAULT_NAMES, faults, strict=False):
            if gene[0] < 0.5:
                continue
            if name == "stuck_sensor":
                values["stuck_sensor"] = _SENSORS[int(min(max(gene[1], 0), len(_SENSORS) - 1))]
                values["stuck_value"] = _on_grid(gene[2], *self._fault_range("stuck_value"))
            else:
                values[name] = _on_grid(gene[1], *self._fault_range(name))
        return Perturbations(**values)

    def decode(self, genes: Genes, preset: Preset = EPUCK) -> Scenario:
        road = ROAD_CACHE.road(self.road, genes[0], preset, repaired=False)
        obstacles = tuple(self.obstacle(g) for g in genes[1][:MAX_OBSTACLES])
        return Scenario(road, obstacles, self.perturbations(genes[2]))

    def repair(self, genes: Genes, preset: Preset = EPUCK) -> Scenario:
        """A valid scenario from ``genes`` (the module docstring's order); the road alone,
        when even that stays invalid (the road kind's repair could not help)."""
        from pytest_enps.roads import validate

        road = ROAD_CACHE.road(self.road, genes[0], preset, repaired=False)
        if not validate(road).valid:
            road = ROAD_CACHE.road(self.road, genes[0], preset, repaired=True)
        scenario = Scenario(road, (), self.perturbations(genes[2]))
        for name in _REPAIR_ORDER:
            if validate_scenario(scenario).valid:
                break
            scenario = scenario.with_perturbations(scenario.perturbations.without(name))
        if not validate_scenario(scenario).valid:
            return scenario
        placed: list[Placed] = []
        for gene in genes[1][:MAX_OBSTACLES]:
            attempt = scenario.with_obstacles([*placed, self.obstacle(gene)])
            if validate_scenario(attempt).valid:
                placed.append(attempt.obstacles[-1])
        return scenario.with_obstacles(placed)

    def genes_of(self, scenario: Scenario) -> Genes:
        """The genes of ``scenario`` (its road through the road kind)."""
        obstacles: Genes = []
        for ob in scenario.obstacles:
            offset = self.space.offset_gene(ob.offset, ob)
            if isinstance(ob, Cylinder):
                size = 2 * ob.radius
                gene = [1.0, ob.at, offset, size, size, 0.0, ob.reflection]
            else:
                gene = [0.0, ob.at, offset, ob.length, ob.width, ob.angle, ob.reflection]
            obstacles.append(self._canonical_obstacle(gene))
        faults: Genes = []
        if self.faults_searched:
            p = scenario.perturbations
            for name in FAULT_NAMES:
                value = getattr(p, name)
                if value == getattr(NO_PERTURBATIONS, name):
                    faults.append(self._off(name))
                elif name == "stuck_sensor":
                    faults.append([1.0, float(_SENSORS.index(value)), p.stuck_value])
                else:
                    faults.append([1.0, float(value)])
        return [self.road.genes_of(scenario.road), obstacles, faults]

    # -- duplicates and novelty ----------------------------------------------------------
    def duplicate_index(self, genes: Sequence[Genes], threshold: float) -> DuplicateIndex:
        return ScenarioIndex(self, genes, threshold)

    def extras_key(self, genes: Genes, coarse: bool) -> str:
        """The obstacles and faults, on a coarse grid (or exactly), as one comparable key."""
        if not coarse:
            return repr([genes[1], genes[2]])
        obstacles = sorted(
            tuple([g[0]] + [round((v - lo) / (hi - lo) * _COARSE)
                            for v, (lo, hi, _) in zip(g[1:], self.space.obstacle_genes.values(),
                                                      strict=True)])
            for g in genes[1]
        )  # fmt: skip
        faults: list[tuple[float, ...]] = []
        for name, gene in zip(FAULT_NAMES, genes[2], strict=False):
            if gene[0] < 0.5:
                faults.append(())
            elif name == "stuck_sensor":
                faults.append((gene[1], round(gene[2] / 4095 * _COARSE)))
            else:
                low, high, _ = self._fault_range(name)
                faults.append((round((gene[1] - low) / (high - low) * _COARSE),))
        return repr([obstacles, faults])

    def descriptor(self, scenario: Scenario) -> tuple[float, ...]:
        """The road's heading profile, then, per searched part, its features in [0, 1] tiled
        to as many points as the profile (each part weighs as much as the road's shape)."""
        profile = list(descriptor(scenario.road))
        if self.obstacles_searched:
            profile += _tiled(_obstacle_features(scenario))
        if self.faults_searched:
            profile += _tiled(_fault_features(scenario, self.space))
        return tuple(profile)


def _uniform(a: Genes, b: Genes, rng: Random, slots: int) -> tuple[Genes, Genes]:
    """Slot-wise uniform crossover of two lists (a missing slot is an empty one)."""
    left: Genes = []
    right: Genes = []
    for i in range(slots):
        x = list(a[i]) if i < len(a) else None
        y = list(b[i]) if i < len(b) else None
        if rng.random() < 0.5:
            x, y = y, x
        if x is not None:
            left.append(x)
        if y is not None:
            right.append(y)
    return left, right


def _tiled(features: list[float]) -> list[float]:
    return [float(v) for v in np.resize(np.asarray(features, dtype=np.float64), DESCRIPTOR_POINTS)]


def _obstacle_features(scenario: Scenario) -> list[float]:
    """Per obstacle slot (obstacles in road order): present, where along the road, where
    across it (0 the right border, 1 the left) and how much of the road it covers."""
    width = float(scenario.driven_road.width)
    features: list[float] = []
    for ob in sorted(scenario.obstacles, key=lambda o: (o.at, o.offset))[:MAX_OBSTACLES]:
        across = min(max(0.5 + ob.offset / width, 0.0), 1.0)
        features += [1.0, ob.at, across, min(2 * ob.across / width, 1.0)]
    return features + [0.0] * (4 * MAX_OBSTACLES - len(features))


def _fault_features(scenario: Scenario, space: ScenarioSpace) -> list[float]:
    """Per numeric perturbation, 0.5 when off and towards 0 or 1 as it nears either end of its
    range; the stuck sensor as which sensor and what it reads (0 for a healthy robot)."""
    p = scenario.perturbations
    features: list[float] = []
    for name in FAULT_NAMES:
        if name == "stuck_sensor":
            continue
        value = getattr(p, name)
        low, high = space.fault_ranges[name]
        default = SIMPLEST[name]
        centre = float(scenario.road.width if default is None else default)
        value = centre if value is None else float(value)
        span = (high - centre) if value >= centre else (centre - low)
        features.append(0.5 + 0.5 * (value - centre) / span if span > 0 else 0.5)
    if p.stuck_sensor is None:
        features += [0.0, 0.0]
    else:
        features += [(_SENSORS.index(p.stuck_sensor) + 1) / len(_SENSORS), p.stuck_value / 4095]
    return features


class ScenarioIndex:
    """Duplicate elimination for scenario genomes: per coarse key of obstacles and faults, the
    road kind's own index of the roads with that key."""

    def __init__(self, kind: ScenarioKind, genes: Sequence[Genes], threshold: float) -> None:
        self.kind = kind
        self.threshold = threshold
        self.groups: dict[str, DuplicateIndex] = {}
        for g in genes:
            self.add(g)

    def _key(self, genes: Genes) -> str:
        return self.kind.extras_key(genes, coarse=self.threshold > 0)

    def duplicates(self, genes: Genes) -> bool:
        group = self.groups.get(self._key(genes))
        return group is not None and group.duplicates(list(genes[0]))

    def add(self, genes: Genes) -> None:
        key = self._key(genes)
        if key not in self.groups:
            self.groups[key] = self.kind.road.duplicate_index([], self.threshold)
        self.groups[key].add(list(genes[0]))


def search_kind(genome: str, scenario: str = "") -> Any:
    """The genome kind a campaign searches: the road kind ``genome``, or with ``scenario``
    parts (``"obstacles,faults"``, ``"obstacles,faults,realistic"``) the scenario genome over
    it, in the space named (the wide one by default)."""
    road = genome_kind(genome)
    names = parse_parts(scenario).split(",") if scenario else []
    parts = tuple(name for name in names if name in PARTS)
    if not parts:
        return road
    space = next((SPACES[name] for name in names if name in SPACES), WIDE)
    return ScenarioKind(road, parts, space)
