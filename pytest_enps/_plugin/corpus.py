"""The corpus: minimal failing roads as road JSON files, meant to be committed.

A failing test's last road is written here (by the xdist controller only), and on later runs
every corpus road is replayed first: as an explicit Hypothesis example (``@example``: run
before generation, never shrunk again) for ``@given`` tests taking a ``road``, and as its own
test in the built-in suite of ``pytest MODEL.pep``.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

__all__ = ["add_corpus_examples", "corpus_roads", "write_corpus_file"]


def corpus_roads(corpus: Path) -> list[Path]:
    """The corpus files, in name order (deterministic for xdist's identical collection)."""
    if not corpus.is_dir():
        return []
    return sorted(corpus.glob("*.json"))


def write_corpus_file(path: Path, road_json: str) -> bool:
    """Write ``road_json`` atomically; False when an identical file is already there."""
    if path.is_file() and path.read_text(encoding="utf-8") == road_json:
        return False
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".", suffix=".tmp")
    with os.fdopen(fd, "w", encoding="utf-8") as handle:
        handle.write(road_json)
    os.replace(tmp, path)
    return True


def add_corpus_examples(function: Any, corpus: Path, test_name: str) -> int:
    """Add this test's corpus roads as explicit examples of a ``@given(road=...)`` test."""
    handle = getattr(function, "hypothesis", None)
    given_kwargs = getattr(handle, "_given_kwargs", None)
    if not given_kwargs or "road" not in given_kwargs:
        return 0
    if getattr(function, "_enps_corpus_added", False):
        return 0  # parametrised items share one function object
    from hypothesis import example

    from pytest_enps.roads import read_road

    added = 0
    for path in corpus_roads(corpus):
        if path.name.startswith(f"{test_name}--"):
            example(road=read_road(path))(function)
            added += 1
    function._enps_corpus_added = True
    return added
