"""The envelope's test road: a straight, one arc of radius R through angle A, a straight.

Built from control points 5 mm apart for the Webots B-spline of the ``epuck`` preset.  A
uniform cubic B-spline through points on a circle of radius ρ, φ apart, passes at radius
ρ·(4 + 2 cos φ)/6 at each of them, so the arc's points sit on ρ = R / that factor: the driven
spine turns at R (the validity rules' windowed radius measures R to ~1e-4).  The preset is the
``epuck`` one with the SBST minimum turn radius switched off (:data:`ENVELOPE_PRESET`): the
envelope goes past the competition's rules on purpose.  A turn tighter than half the road's
width still folds the inner border, and such a road stays INVALID ("self-intersecting").

:func:`setup_of` gives, for a full set of parameter values, the scenario (the road, its one
obstacle if ``obstacle_size`` > 0, the perturbations) and the binding constants of one episode;
a value the scenario's own ranges refuse (wheel gains multiplied past 2, say) is one line.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from pytest_enps.envelope.parameters import NO_SENSOR, PARAMETERS, Target
from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import EPUCK, Road
from pytest_enps.scenarios import Box, Cylinder, Perturbations, Placed, Scenario

__all__ = ["ENVELOPE_PRESET", "LEAD_IN", "LEAD_OUT", "Setup", "setup_of", "turn_road"]

#: The ``epuck`` arena without the SBST minimum turn radius (every other rule kept).
ENVELOPE_PRESET = replace(EPUCK, name="epuck-no-min-radius", min_radius=0.0)
#: m of straight before the turn: the robot starts one body radius along it, settled.
LEAD_IN = 0.25
#: m of straight after it: the goal line is two body radii before the end, so the robot must
#: hold the lane for ~0.33 m after the turn to pass.
LEAD_OUT = 0.4
_STEP = 0.005  # m between control points


def turn_road(
    radius: float, angle: float, width: float, *, lead_in: float = LEAD_IN,
    lead_out: float = LEAD_OUT,
) -> Road:  # fmt: skip
    """The test road: ``lead_in`` m straight, a turn of ``radius`` m through ``angle`` degrees
    (left positive), ``lead_out`` m straight, ``width`` m wide, centred in the arena."""
    turn = math.radians(angle)
    side = 1.0 if turn >= 0 else -1.0
    n_in = max(2, math.ceil(lead_in / _STEP))
    points = [(-lead_in + i * lead_in / n_in, 0.0) for i in range(n_in)]
    n_arc = max(2, math.ceil(abs(turn) * radius / _STEP))
    phi = abs(turn) / n_arc
    rho = radius * 6.0 / (4.0 + 2.0 * math.cos(phi))
    # the arc about (0, side·radius): its points at rho from the centre (see the docstring)
    for i in range(n_arc + 1):
        t = i * phi
        points.append((rho * math.sin(t), side * (radius - rho * math.cos(t))))
    ex, ey = points[-1]
    hx, hy = math.cos(turn), math.sin(turn)
    n_out = max(2, math.ceil(lead_out / _STEP))
    points += [(ex + hx * lead_out * i / n_out, ey + hy * lead_out * i / n_out)
               for i in range(1, n_out + 1)]  # fmt: skip
    array = np.array(points)
    array += ENVELOPE_PRESET.map_size / 2 - (array.min(axis=0) + array.max(axis=0)) / 2
    return Road.from_points(array, ENVELOPE_PRESET, width)


@dataclass(frozen=True)
class Setup:
    """What one episode of the envelope needs besides the model: the scenario and the binding
    constants the parameters set."""

    scenario: Scenario
    constants: Mapping[str, float]

    @property
    def road(self) -> Road:
        return self.scenario.road


def setup_of(values: Mapping[str, float]) -> Setup:
    """The episode of these parameter values (a parameter not given is at its default)."""
    full = {name: float(values.get(name, p.default)) for name, p in PARAMETERS.items()}
    road_kw = {p.key: full[n] for n, p in PARAMETERS.items() if p.target is Target.ROAD}
    constants = {p.key: full[n] for n, p in PARAMETERS.items() if p.target is Target.BINDING}
    road = turn_road(**road_kw)
    try:
        scenario = Scenario(road, _obstacles(full), _perturbations(full))
    except EnpsInputError as error:  # a combination out of the scenario's ranges
        given = ", ".join(f"{n}={p.text(full[n])}" for n, p in PARAMETERS.items()
                          if full[n] != p.default)  # fmt: skip
        raise EnpsInputError(f"{given}: {error.one_line}") from None
    return Setup(scenario, constants)


def _obstacles(values: Mapping[str, float]) -> tuple[Placed, ...]:
    size = values["obstacle_size"]
    if size == 0.0:
        return ()
    at, offset = values["obstacle_at"], values["obstacle_offset"]
    if PARAMETERS["obstacle"].short(values["obstacle"]) == "cylinder":
        return (Cylinder(at, offset, radius=size / 2),)
    return (Box(at, offset, length=size, width=size),)


def _perturbations(values: Mapping[str, float]) -> Perturbations:
    """The scenario's perturbations; a parameter at its default changes nothing (its
    perturbation stays unset, so a map of roads alone runs the healthy robot's episode)."""
    changed: dict[str, Any] = {}
    for name in ("reflection", "noise", "sensor_gain", "sensor_bias", "start_offset"):
        if values[name] != PARAMETERS[name].default:
            changed[PARAMETERS[name].key] = values[name]
    if values["start_heading"] != 0.0:
        changed["start_heading"] = math.radians(values["start_heading"])
    sensor = PARAMETERS["dead_sensor"].short(values["dead_sensor"])
    if sensor != NO_SENSOR:
        changed["stuck_sensor"] = sensor  # stuck at 0: dead
    half = values["wheel_asymmetry"] / 2
    for side, share in (("left_gain", 1.0 - half), ("right_gain", 1.0 + half)):
        gain = values[side] * share
        if gain != 1.0:
            changed[side] = gain
    return Perturbations(**changed)
