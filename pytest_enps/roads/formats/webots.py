"""Webots world (``.wbt``) for replaying a road in the real simulator.

The world holds a ``Road`` node and an ``E-puck`` carrying a ``GPS`` in its turret slot, with the
model's controller, placed one body radius along the spine and heading along it.  The road's
``wayPoints`` are its control points with Webots' own B-spline (``splineSubdivision`` 4), which is
exactly the ``epuck`` spine; other presets' spines are written point by point with the spline
off.  Borders are dark, IR-visible and without bounding objects, as calibrated in
``docs/epuck.md`` §4.4.

Obstacles (a scenario's, in world coordinates) become static ``Solid`` nodes with a ``Box`` or
``Cylinder`` shape and the same bounding object (solid to the robot), :data:`OBSTACLE_HEIGHT`
tall, coloured so Webots' reflection factor 0.2 + 0.8·red (roughness 0) is the obstacle's own
(factors under Webots' floor of 0.2 are written as 0.2).  The robot's faults have no Webots form.

Text that comes from the user (the controller name, the road's source file) is escaped: in a
VRML string ``\\`` and ``"`` are backslash-escaped and control characters refused (no Webots
controller folder can be called that); in the header comment every control character becomes
a space, so no text can end the comment or the string and start a node of its own.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from typing import Any

import numpy as np

from pytest_enps.errors import EnpsInputError
from pytest_enps.roads.preset import Interpolation
from pytest_enps.roads.road import Road
from pytest_enps.roads.validity import validate

__all__ = [
    "DEFAULT_CONTROLLER",
    "EPUCK_RADIUS",
    "OBSTACLE_HEIGHT",
    "obstacle_nodes",
    "vrml_comment",
    "vrml_string",
    "webots_world",
]

DEFAULT_CONTROLLER = "enps_controller"
#: E-puck collision radius (m): the robot starts this far along the spine.
EPUCK_RADIUS = 0.037
_PROTOS = "https://raw.githubusercontent.com/cyberbotics/webots/R2023b/projects"
_EXTERNPROTOS = (
    "objects/backgrounds/protos/TexturedBackground.proto",
    "objects/backgrounds/protos/TexturedBackgroundLight.proto",
    "objects/floors/protos/Floor.proto",
    "objects/road/protos/Road.proto",
    "robots/gctronic/e-puck/protos/E-puck.proto",
)
#: Border appearance giving Webots' IR reflection factor 0.2 + 0.8·0.125·(1 − 0.5·1) = 0.25.
_BORDER_GREY = 0.125
#: m: obstacles stand above the IR rays' reach (the sensors sit ~3 cm up, rays climb 9°).
OBSTACLE_HEIGHT = 0.05


# C0 controls, DEL and the Unicode line breaks (NEL, LS, PS) some readers end a line at
_CONTROL = re.compile("[\x00-\x1f\x7f\x85\u2028\u2029]")


def vrml_string(text: str, what: str = "text") -> str:
    """``text`` as a quoted VRML string; control characters (a newline…) are refused."""
    bad = _CONTROL.search(text)
    if bad is not None:
        raise EnpsInputError(
            f"{what} {text[:60]!r}: control character {bad.group()!r} cannot go into a Webots world"
        )
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def vrml_comment(text: str) -> str:
    """``text`` made safe inside a ``#`` comment: one line, whatever it held."""
    return _CONTROL.sub(" ", text)


def _number(value: float) -> str:
    return f"{value:.9g}"


def _start_pose(road: Road, offset: float) -> tuple[float, float, float]:
    """Position ``offset`` along the spine and the spine's heading there."""
    spine = road.spine_points
    lengths = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(spine, axis=0).T))])
    at = min(offset, float(lengths[-1]))
    index = int(np.clip(np.searchsorted(lengths, at, side="right") - 1, 0, len(spine) - 2))
    a, b = spine[index], spine[index + 1]
    span = lengths[index + 1] - lengths[index]
    t = (at - lengths[index]) / span if span > 0 else 0.0
    x, y = a + t * (b - a)
    return float(x), float(y), math.atan2(b[1] - a[1], b[0] - a[0])


def obstacle_nodes(obstacles: Sequence[Any]) -> str:
    """``Solid`` nodes for obstacles with ``kind``, ``x``, ``y``, ``length``, ``width``,
    ``angle`` and ``reflection`` (:class:`pytest_enps.scenarios.Obstacle`)."""
    nodes = []
    for i, ob in enumerate(obstacles):
        red = _number(min(max((ob.reflection - 0.2) / 0.8, 0.0), 1.0))
        h = _number(OBSTACLE_HEIGHT)
        if ob.kind == "cylinder":
            shape = f"Cylinder {{ height {h} radius {_number(ob.length / 2)} }}"
        else:
            shape = f"Box {{ size {_number(ob.length)} {_number(ob.width)} {h} }}"
        nodes.append(f"""Solid {{
  translation {_number(ob.x)} {_number(ob.y)} {_number(OBSTACLE_HEIGHT / 2)}
  rotation 0 0 1 {_number(ob.angle)}
  children [
    Shape {{
      appearance PBRAppearance {{ baseColor {red} {red} {red} roughness 0 metalness 0 }}
      geometry DEF OBSTACLE_{i} {shape}
    }}
  ]
  name "obstacle {i}"
  boundingObject USE OBSTACLE_{i}
}}
""")
    return "".join(nodes)


def webots_world(
    road: Road,
    controller: str = DEFAULT_CONTROLLER,
    border_height: float = 0.05,
    border_width: float = 0.02,
    random_seed: int = 0,
    obstacles: Sequence[Any] = (),
) -> str:
    """The ``.wbt`` text of a world with ``road``, its ``obstacles`` (see
    :func:`obstacle_nodes`) and an E-puck running ``controller``; ``random_seed`` is Webots'
    own (``WorldInfo.randomSeed``: its sensor noise)."""
    name = vrml_string(controller, "controller name")
    source = vrml_comment(f"{road.source or 'a generated road'} ({validate(road)})")
    size = road.preset.map_size
    centre = size / 2
    x, y, heading = _start_pose(road, EPUCK_RADIUS)
    # Webots' own B-spline of the control points is the epuck spine; any other interpolation is
    # drawn as it is, from its spine points with Webots' spline turned off.
    webots = road.preset.interpolation is Interpolation.WEBOTS_BSPLINE
    way = road.control_points if webots else road.spine_points
    subdivision = road.preset.subdivision if webots else 0
    way_points = ",\n".join(f"    {_number(px)} {_number(py)} 0" for px, py in way)
    grey = _number(_BORDER_GREY)
    header = "\n".join(f'EXTERNPROTO "{_PROTOS}/{proto}"' for proto in _EXTERNPROTOS)
    return f"""#VRML_SIM R2023b utf8
# Written by pytest-enps from {source}.

{header}

WorldInfo {{
  basicTimeStep 32
  randomSeed {int(random_seed)}
}}
Viewpoint {{
  orientation 0 1 0 1.5708
  position {_number(centre)} {_number(centre)} {_number(1.2 * size)}
}}
TexturedBackground {{
}}
TexturedBackgroundLight {{
}}
Floor {{
  translation {_number(centre)} {_number(centre)} 0
  size {_number(size)} {_number(size)}
}}
Road {{
  translation 0 0 0.0005
  width {_number(road.width)}
  numberOfLanes 1
  lines []
  roadBorderHeight {_number(border_height)}
  roadBorderWidth [ {_number(border_width)} ]
  rightBorderBoundingObject FALSE
  leftBorderBoundingObject FALSE
  splineSubdivision {subdivision}
  pavementAppearance PBRAppearance {{
    baseColor {grey} {grey} {grey}
    roughness 1
    metalness 0
  }}
  wayPoints [
{way_points}
  ]
}}
E-puck {{
  translation {_number(x)} {_number(y)} 0
  rotation 0 0 1 {_number(heading)}
  controller {name}
  turretSlot [
    GPS {{
    }}
  ]
}}
{obstacle_nodes(obstacles)}"""
