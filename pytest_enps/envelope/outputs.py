"""The files of an envelope run, each written atomically: ``envelope.json`` (every cell of
every model), ``<label>.svg`` (each model's heat map) and ``index.html`` (the page)."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pytest_enps.envelope.mapping import EnvelopeSpec, ModelMap, envelope_document
from pytest_enps.envelope.page import envelope_page, heat_map_svg
from pytest_enps.files import atomic_write
from pytest_enps.report.metaline import generated_line

__all__ = ["INDEX", "JSON_FILE", "document_text", "output_paths", "write_envelope"]

JSON_FILE = "envelope.json"
_LISTS = ("cells", "crossings")  # written one row a line
INDEX = "index.html"


def output_paths(out: Path, labels: Sequence[str]) -> list[Path]:
    """Every file a run with these model labels writes into ``out``."""
    return [out / JSON_FILE, *(out / f"{label}.svg" for label in labels), out / INDEX]


def document_text(document: Mapping[str, Any]) -> str:
    """The JSON text of a run's document: one line per key, model, cell and crossing (a map
    of 12 x 12 cells is ~100 kB, not the ~200 kB of an indented dump, and diffs by cell)."""

    def one(value: Any) -> str:
        return json.dumps(value, allow_nan=False, ensure_ascii=False)

    lines = ["{"] + [f" {one(k)}: {one(v)}," for k, v in document.items() if k != "models"]
    lines.append(' "models": [')
    for n, model in enumerate(document["models"]):
        lines.append("  {")
        lines += [f"   {one(k)}: {one(v)}," for k, v in model.items() if k not in _LISTS]
        for k in _LISTS:
            rows = [f"    {one(row)}," for row in model[k]]
            if rows:
                rows[-1] = rows[-1].removesuffix(",")
            lines += [f"   {one(k)}: [", *rows, "   ]" + ("," if k != _LISTS[-1] else "")]
        lines.append("  }" + ("," if n + 1 < len(document["models"]) else ""))
    lines += [" ]", "}", ""]
    return "\n".join(lines)


def write_envelope(
    out: Path, spec: EnvelopeSpec, maps: Sequence[ModelMap], duration: float | None = None
) -> Path:
    """Write the run's files into ``out``; returns the page's path."""
    atomic_write(out / JSON_FILE, document_text(envelope_document(spec, maps)))
    files = {m.label: f"{m.label}.svg" for m in maps}
    svgs = {m.label: heat_map_svg(spec, m) for m in maps}
    for label, name in files.items():
        atomic_write(out / name, svgs[label] + "\n")
    html = envelope_page(spec, maps, svgs, files, generated=generated_line(duration=duration))
    return atomic_write(out / INDEX, html)
