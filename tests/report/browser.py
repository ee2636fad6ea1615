"""Headless Chromium as a person would use it: open a page, screenshot it, log what it fetched.

Flags as in the environment notes for this closed network; a fresh, empty profile per run.
Chromium's own background services still try to reach their (Google) hosts despite
``--disable-background-networking``; those requests are not the page's and are left out.
Chromium logs no error for a ``file://`` request it cannot serve, so a request for a file
that does not exist counts as a failed request here, as do logged network errors.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import unquote, urlparse

import numpy as np

__all__ = ["CHROMIUM", "Visit", "visit"]

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
)  # fmt: skip
_OWN_HOSTS = ("google.com", "googleapis.com", "gstatic.com", "googleusercontent.com")
_REQUEST = re.compile(r"(?:NotifyBeforeURLRequest|FileURLLoader::Start): (\S+)")


@dataclass(frozen=True)
class Visit:
    pixels: np.ndarray  # (H, W, 3) floats in [0, 1]
    requests: list[str]  # every URL the page asked for (itself included)
    errors: list[str]  # failed requests: missing files, logged net errors (not Chromium's own)


def _own(url: str) -> bool:
    host = urlparse(url).hostname or ""
    return any(host == h or host.endswith(f".{h}") for h in _OWN_HOSTS)


def _missing_file(url: str) -> bool:
    parsed = urlparse(url)
    return parsed.scheme == "file" and not Path(unquote(parsed.path)).exists()


def visit(page: Path, work: Path, size: tuple[int, int] = (1280, 1600)) -> Visit:
    from matplotlib.image import imread

    assert CHROMIUM is not None
    shot = work / "screenshot.png"
    command = [
        CHROMIUM, *FLAGS, f"--user-data-dir={work / 'profile'}", f"--screenshot={shot}",
        f"--window-size={size[0]},{size[1]}", "--enable-logging=stderr", "--v=1",
        page.resolve().as_uri(),
    ]  # fmt: skip
    done = subprocess.run(command, capture_output=True, text=True, timeout=600, check=False)
    log = done.stderr
    requests = [u for u in _REQUEST.findall(log) if not _own(u)]
    missing = [u for u in requests if _missing_file(u)]
    errors = missing + [
        line for line in log.splitlines()
        if "net::ERR_" in line and "gaia" not in line and not any(h in line for h in _OWN_HOSTS)
    ]  # fmt: skip
    pixels = imread(shot)[:, :, :3]
    return Visit(pixels, requests, errors)


def count_colour(pixels: np.ndarray, hex_colour: str, tolerance: float = 10 / 255) -> int:
    rgb = np.array([int(hex_colour[i : i + 2], 16) / 255 for i in (1, 3, 5)])
    return int((np.abs(pixels - rgb) <= tolerance).all(axis=-1).sum())
