"""Webots world (``.wbt``) for replaying a road in the real simulator.

The world holds a ``Road`` node and an ``E-puck`` carrying a ``GPS`` in its turret slot, with the
model's controller, placed one body radius along the spine and heading along it.  The road's
``wayPoints`` are its control points with Webots' own B-spline (``splineSubdivision`` 4), which is
exactly the ``epuck`` spine; other presets' spines are written point by point with the spline
off.  Borders are dark, IR-visible and without bounding objects, as calibrated in
``docs/epuck.md`` §4.4.
"""

from __future__ import annotations

import math

import numpy as np

from pytest_enps.roads.preset import Interpolation
from pytest_enps.roads.road import Road
from pytest_enps.roads.validity import validate

__all__ = ["DEFAULT_CONTROLLER", "EPUCK_RADIUS", "webots_world"]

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


def webots_world(
    road: Road,
    controller: str = DEFAULT_CONTROLLER,
    border_height: float = 0.05,
    border_width: float = 0.02,
) -> str:
    """The ``.wbt`` text of a world with ``road`` and an E-puck running ``controller``."""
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
# Written by pytest-enps from {road.source or "a generated road"} ({validate(road)}).

{header}

WorldInfo {{
  basicTimeStep 32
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
  controller "{controller}"
  turretSlot [
    GPS {{
    }}
  ]
}}
"""
