"""The one line of a report that may differ between two reports of the same inputs."""

from __future__ import annotations

import datetime as dt
from collections.abc import Mapping
from typing import Any

__all__ = ["VOLATILE_KEYS", "generated_line", "split_meta"]

#: Metadata keys whose values change from run to run: shown on the generated line only.
VOLATILE_KEYS = ("duration", "duration_s", "elapsed", "date", "started", "finished")


def split_meta(meta: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """(stable, volatile) parts of ``meta``."""
    stable = {k: v for k, v in meta.items() if k not in VOLATILE_KEYS}
    volatile = {k: v for k, v in meta.items() if k in VOLATILE_KEYS}
    return stable, volatile


def generated_line(volatile: Mapping[str, Any] | None = None, duration: float | None = None) -> str:
    now = dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M:%S UTC")
    parts = [f"generated {now}"]
    if duration is not None:
        parts.append(f"duration {duration:.1f} s")
    for key, value in (volatile or {}).items():
        parts.append(f"{key} {value:.1f} s" if isinstance(value, float) else f"{key} {value}")
    return " · ".join(parts)
