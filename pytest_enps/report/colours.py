"""The report's colours: the paper's Figure 1 (Π_M1 red, Π_M2 green) and a fixed palette.

Fixed, not matplotlib's property cycle, so a model keeps its colour from page to page and from
run to run, and the browser test can look for these exact pixels.
"""

from __future__ import annotations

from collections.abc import Iterable

__all__ = ["PAPER_COLOURS", "ROAD_BORDER", "ROAD_GREY", "model_colours"]

ROAD_GREY = "#a0a0a0"
ROAD_BORDER = "#505050"
PAPER_COLOURS = {"m1": "#e41a1c", "m2": "#1a9641"}
# Colour-blind-friendly and far from both paper colours and from the road grey.
_PALETTE = ("#1f5fd1", "#ff8c00", "#8e44ad", "#00a6a6", "#b8860b", "#e377c2", "#5c3a21")


def model_colours(labels: Iterable[str]) -> dict[str, str]:
    """A colour per model label: M1/M2 (``m1``, ``M1.pep``, ``Model 2``…) as in the paper,
    others from the palette in order.  A label given again keeps its first colour (a caller
    listing the configured models and then the runs' labels names each model twice)."""
    colours: dict[str, str] = {}
    spare = iter(_PALETTE * 4)
    for label in labels:
        if label in colours:
            continue
        key = _paper_key(label)
        if key is not None and PAPER_COLOURS[key] not in colours.values():
            colours[label] = PAPER_COLOURS[key]
        else:
            colours[label] = next(spare)
    return colours


def _paper_key(label: str) -> str | None:
    name = label.rsplit("/", 1)[-1].lower().removesuffix(".pep").replace(" ", "")
    for key, aliases in (("m1", ("m1", "model1", "pi_m1")), ("m2", ("m2", "model2", "pi_m2"))):
        if name in aliases:
            return key
    return None
