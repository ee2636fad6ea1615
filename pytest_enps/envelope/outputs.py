"""The files of an envelope run, each written atomically: ``envelope.json`` (every cell of
every model), ``<label>.svg`` (each model's heat map) and ``index.html`` (the page)."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

from pytest_enps.envelope.mapping import EnvelopeSpec, ModelMap, envelope_document
from pytest_enps.envelope.page import envelope_page, heat_map_svg
from pytest_enps.files import atomic_write
from pytest_enps.report.metaline import generated_line

__all__ = ["INDEX", "JSON_FILE", "output_paths", "write_envelope"]

JSON_FILE = "envelope.json"
INDEX = "index.html"


def output_paths(out: Path, labels: Sequence[str]) -> list[Path]:
    """Every file a run with these model labels writes into ``out``."""
    return [out / JSON_FILE, *(out / f"{label}.svg" for label in labels), out / INDEX]


def write_envelope(
    out: Path, spec: EnvelopeSpec, maps: Sequence[ModelMap], duration: float | None = None
) -> Path:
    """Write the run's files into ``out``; returns the page's path."""
    document = envelope_document(spec, maps)
    atomic_write(out / JSON_FILE, json.dumps(document, indent=1, allow_nan=False) + "\n")
    files = {m.label: f"{m.label}.svg" for m in maps}
    svgs = {m.label: heat_map_svg(spec, m) for m in maps}
    for label, name in files.items():
        atomic_write(out / name, svgs[label] + "\n")
    html = envelope_page(spec, maps, svgs, files, generated=generated_line(duration=duration))
    return atomic_write(out / INDEX, html)
