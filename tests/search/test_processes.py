"""No process outlives a campaign killed with ``kill -9``: its pool workers see it die and
exit, and the forkserver and resource tracker then follow."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[2]
MODELS = ROOT / "models"


def _living_in_session(session: int) -> list[str]:
    """``pid command`` of the processes of ``session`` that are not zombies, read from /proc
    (the session survives re-parenting: orphans of the killed campaign keep it)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            command = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:  # ended while being read
            continue
        # pid (comm) state ppid pgrp session ...: comm may hold spaces, so split after ")"
        fields = stat.rsplit(")", 1)[1].split()
        if int(fields[3]) == session and fields[0] != "Z":
            found.append(f"{entry.name} {command.strip()}")
    return found


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc (Linux)")
@pytest.mark.parametrize("backend", ["process", "dask"])
def test_kill_9_of_a_campaign_leaves_no_process_behind(tmp_path: Path, backend: str) -> None:
    if backend == "dask":
        pytest.importorskip("distributed")
    out = tmp_path / "out"
    command = [sys.executable, "-m", "pytest_enps", "search", str(MODELS / "m1.pep")]
    command += ["--out", str(out), "--population", "8", "--generations", "1000"]
    command += ["--backend", backend, "--workers", "2", "--minimise", "0"]
    environment = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    child = subprocess.Popen(
        command, cwd=ROOT, env=environment, start_new_session=True,
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 300  # a hang guard only: the event is the first test file
        while not (out / "test.0001.json").exists():
            assert child.poll() is None, child.communicate()[1]
            assert time.monotonic() < deadline, "the campaign never got going"
            time.sleep(0.05)
        helpers = [p for p in _living_in_session(child.pid) if not p.startswith(f"{child.pid} ")]
        # two workers and the forkserver and resource tracker, or two nannies and their workers
        assert len(helpers) >= 3, helpers
        child.send_signal(signal.SIGKILL)  # the campaign alone, not its process group
        child.wait()
        deadline = time.monotonic() + 5
        while (left := _living_in_session(child.pid)) and time.monotonic() < deadline:
            time.sleep(0.05)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
        for line in _living_in_session(child.pid):  # never leak them into the next test
            os.kill(int(line.split()[0]), signal.SIGKILL)
    assert left == [], "still running 5 s after the campaign was killed:\n" + "\n".join(left)


def test_exit_with_ends_the_process_when_the_watched_one_ends(tmp_path: Path) -> None:
    # the watchdog on its own: a process watching a sleeper exits once the sleeper is killed
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"])
    code = (
        "import sys, time\n"
        "from pytest_enps.search.executors import exit_with\n"
        f"exit_with({sleeper.pid})\n"
        "print('watching', flush=True)\n"
        "time.sleep(600)\n"
    )
    environment = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    watcher = subprocess.Popen(
        [sys.executable, "-c", code], env=environment, stdout=subprocess.PIPE, text=True
    )
    try:
        assert watcher.stdout is not None
        assert watcher.stdout.readline() == "watching\n"  # the event: it is watching
        assert watcher.poll() is None  # and stays while the sleeper lives
        sleeper.kill()
        sleeper.wait()
        assert watcher.wait(timeout=60) == 1
    finally:
        for process in (sleeper, watcher):
            if process.poll() is None:
                process.kill()
                process.wait()
