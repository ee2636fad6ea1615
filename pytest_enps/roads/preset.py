"""Presets: the world a road lives in (scale, width, map, validity thresholds, interpolation).

A road's numbers only mean something in a world.  The competition's rules are written in
AmbieGen/BeamNG metres (200 m map, 8 m road, 20 m minimum length, 14.33 m minimum turn radius);
the paper's E-puck arena is the same world shrunk by ``scale`` metres per AmbieGen unit.  A
:class:`Preset` holds every such number once, already converted to the preset's metres, so the
geometry and validity code never multiply by a scale factor themselves.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from pytest_enps.errors import EnpsInputError

__all__ = [
    "EPUCK",
    "FEET_PER_METRE",
    "PRESETS",
    "SBST",
    "Interpolation",
    "Preset",
    "Validator",
    "preset_named",
]

#: The competition's ``min_radius`` multiplies metres by this (its threshold 47 is in feet).
FEET_PER_METRE = 3.280839895
#: The competition's thresholds, in its own (AmbieGen/BeamNG) metres.
_UNIT_MAP_SIZE = 200.0
_UNIT_MIN_LENGTH = 20.0
_UNIT_MIN_RADIUS = 47.0 / FEET_PER_METRE


class Interpolation(Enum):
    """How the driven spine is computed from the control points."""

    #: Webots Road PROTO: uniform cubic B-spline, linear phantom end points (approximating).
    WEBOTS_BSPLINE = "webots-bspline"
    #: SBST pipeline: scipy ``splprep(s=0)`` evaluated at about one point per unit (interpolating).
    SPLPREP = "splprep"


class Validator(Enum):
    """How the validity rules judge a road (:mod:`pytest_enps.roads.validity`)."""

    #: The competition's own checks on its own interpolated points: its quads, its length, its
    #: circumradius (only its ``is_inside_map`` bug is fixed).
    OFFICIAL = "official"
    #: The same rules judged on the surface the robot drives (buffered polygon, spine length),
    #: with ``radius_rtol`` on the turn radius.
    SURFACE = "surface"


@dataclass(frozen=True, slots=True)
class Preset:
    """A world for roads; every length is in this preset's metres.

    ``scale`` converts AmbieGen/competition units to the preset's metres; the genome decoders and
    ``--units ambiegen`` use it, and the defaults of every other field are derived from it.
    """

    name: str
    scale: float
    width: float
    interpolation: Interpolation
    map_size: float = field(default=-1.0)
    min_points: int = 2
    max_points: int = 500
    min_length: float = field(default=-1.0)
    min_radius: float = field(default=-1.0)
    #: Relative tolerance on ``min_radius``: AmbieGen's own roads sit right at the limit, and the
    #: Webots B-spline cuts their corners by about 0.1 % (0 in the ``sbst`` preset, as upstream).
    radius_rtol: float = 1e-3
    #: Webots ``splineSubdivision``.
    subdivision: int = 4
    #: Competition rounding of interpolated points (``None``: no rounding).
    round_decimals: int | None = None
    #: Whether genome decoders hand the preset densified points (splprep at 1 unit, like the
    #: road files AmbieGen exported for the paper) or the sparse genome points (competition).
    densify_genomes: bool = True
    #: How the validity rules are judged.
    validator: Validator = Validator.SURFACE

    def __post_init__(self) -> None:
        if self.map_size < 0:
            object.__setattr__(self, "map_size", _UNIT_MAP_SIZE * self.scale)
        if self.min_length < 0:
            object.__setattr__(self, "min_length", _UNIT_MIN_LENGTH * self.scale)
        if self.min_radius < 0:
            object.__setattr__(self, "min_radius", _UNIT_MIN_RADIUS * self.scale)
        for name in ("scale", "width", "map_size"):
            value = getattr(self, name)
            if not value > 0:
                raise EnpsInputError(f"preset {self.name!r}: {name} must be positive, got {value}")

    def __repr__(self) -> str:
        # Short for the named presets, so Hypothesis failure reports stay readable.
        if PRESETS.get(self.name) == self:
            return f"preset_named({self.name!r})"
        fields = ", ".join(f"{name}={getattr(self, name)!r}" for name in self.__dataclass_fields__)
        return f"Preset({fields})"

    @property
    def unit(self) -> float:
        """One AmbieGen unit in this preset's metres (the resampling step for validity)."""
        return self.scale

    @property
    def centre(self) -> tuple[float, float]:
        """The map centre, where AmbieGen roads start."""
        half = self.map_size / 2
        return (half, half)


#: The paper's E-puck arena: AmbieGen units × 0.0157783 m, road 0.19 m between its borders.
EPUCK = Preset(
    name="epuck",
    scale=0.0157783,
    width=0.19,
    interpolation=Interpolation.WEBOTS_BSPLINE,
)

#: The competition's own world, in its own metres, with its own spine interpolation.
SBST = Preset(
    name="sbst",
    scale=1.0,
    width=8.0,
    interpolation=Interpolation.SPLPREP,
    round_decimals=3,
    densify_genomes=False,
    radius_rtol=0.0,
    validator=Validator.OFFICIAL,
)

PRESETS: dict[str, Preset] = {preset.name: preset for preset in (EPUCK, SBST)}


def preset_named(name: str) -> Preset:
    """The preset called ``name`` (``epuck`` or ``sbst``)."""
    try:
        return PRESETS[name]
    except KeyError:
        known = ", ".join(sorted(PRESETS))
        raise EnpsInputError(f"unknown road preset {name!r} (known: {known})") from None
