"""What a report says about how it was made: models with their content hash, package
versions, and the run's parameters."""

from __future__ import annotations

import hashlib
import platform
from collections.abc import Mapping
from importlib import metadata
from pathlib import Path
from typing import Any

from pytest_enps.report.page import esc, table

__all__ = ["content_hash", "meta_table", "models_table", "package_versions"]

_PACKAGES = ("pytest-enps", "numpy", "matplotlib", "hypothesis", "pytest", "deap", "shapely",
             "pymunk")  # fmt: skip


def content_hash(path: Path) -> str:
    """The first 12 hex digits of the file's SHA-256 (the plugin's header shows the same)."""
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()[:12]
    except OSError:
        return "(unreadable)"


def package_versions() -> dict[str, str]:
    versions = {"python": platform.python_version()}
    for name in _PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return versions


def models_table(models: Mapping[str, Path]) -> str:
    rows = [
        [f"<b>{esc(label)}</b>", f"<code>{esc(path)}</code>", f"<code>{content_hash(path)}</code>"]
        for label, path in models.items()
    ]
    return table(["model", "file", "sha256"], rows)


def meta_table(meta: Mapping[str, Any]) -> str:
    """Parameters as a two-column table; package versions appended.  Keys are shown as words
    (``evaluations_per_model`` → ``evaluations per model``): a table is for people."""
    rows = [[esc(str(key).replace("_", " ")), f"<code>{esc(value)}</code>"]
            for key, value in meta.items()]  # fmt: skip
    versions = ", ".join(f"{name} {version}" for name, version in package_versions().items())
    rows.append(["packages", esc(versions)])
    return table(["", ""], rows)
