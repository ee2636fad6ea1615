"""Same seed, same campaign on every backend (the synthetic evaluator and the real batched
simulator); a LocalCluster that loses a worker mid-batch still evaluates every test exactly
once; bad backend options fail in one line before any work; Ctrl-C leaves no process behind."""

from __future__ import annotations

import contextlib
import csv
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from pytest_enps.errors import EnpsInputError
from pytest_enps.roads import Road
from pytest_enps.search import (
    DaskExecutor,
    Episode,
    Executor,
    ProcessExecutor,
    SearchConfig,
    SerialExecutor,
    SimEvaluator,
    SyntheticEvaluator,
    make_executor,
    search,
    sim_seed,
)

distributed = pytest.importorskip("distributed")

MODELS = Path(__file__).parents[2] / "models"
ROOT = Path(__file__).parents[2]


def _files(out: Path) -> dict[str, Any]:
    return {p.name: json.loads(p.read_text()) for p in sorted(out.glob("test.*.json"))}


def _summary(out: Path) -> dict[str, Any]:
    summary = json.loads((out / "summary.json").read_text())
    summary.pop("timing")
    return summary


def _stats(out: Path) -> list[dict[str, str]]:
    """generation_stats.csv without its wall-time columns."""
    with (out / "generation_stats.csv").open(newline="") as handle:
        return [
            {k: v for k, v in row.items() if not k.startswith("real_time")}
            for row in csv.DictReader(handle)
        ]


def _campaign(out: Path) -> tuple[Any, ...]:
    """Everything a campaign writes that must not depend on where it ran: the summary (Pareto
    front, hypervolumes, counterexamples), every test file, the per-generation statistics."""
    return _summary(out), _files(out), _stats(out)


@pytest.fixture(scope="module")
def executors() -> Iterator[dict[str, Executor]]:
    """A 2-process pool and a 2-worker LocalCluster, shared by the comparisons (startup costs)."""
    pool = ProcessExecutor(2)
    try:
        cluster = make_executor("dask", workers=2)
    except BaseException:
        pool.close()
        raise
    try:
        yield {"pool": pool, "dask": cluster}
    finally:
        pool.close()
        cluster.close()


@pytest.mark.parametrize("kind", ["synthetic", "m1", "scenario", "m1-scenario"])
def test_serial_pool_and_local_cluster_agree(
    tmp_path: Path, executors: dict[str, Executor], kind: str
) -> None:
    # M1 through the real lockstep simulator: each backend cuts a generation into other
    # batches (4 per worker), so this also checks a verdict does not depend on its batch.
    # The scenario genome (obstacles and faults) likewise, synthetic and on M1's episodes.
    if kind == "m1":
        evaluator: Any = SimEvaluator.for_model(MODELS / "m1.pep")
        config = SearchConfig(population=8, generations=2, seed=4, minimise=0)
    elif kind == "m1-scenario":
        evaluator = SimEvaluator.for_model(MODELS / "m1.pep")
        config = SearchConfig(population=4, generations=1, seed=6, scenario="obstacles,faults")
    elif kind == "scenario":
        evaluator = SyntheticEvaluator(threshold_deg=70.0)
        config = SearchConfig(population=8, generations=3, seed=21, scenario="obstacles,faults")
    else:
        evaluator = SyntheticEvaluator(threshold_deg=70.0)
        config = SearchConfig(population=8, generations=3, seed=21)
    search(config, evaluator, tmp_path / "serial", executor=SerialExecutor())
    for name, executor in executors.items():
        search(config, evaluator, tmp_path / name, executor=executor)
    reference = _campaign(tmp_path / "serial")
    assert reference[0]["evaluations"] == len(reference[1]) > 0
    assert reference[0]["failures"] > 0
    if config.scenario:  # the tests are scenarios, some with obstacles, some with faults
        extras = [test["enps_scenario"] for test in reference[1].values()]
        assert any(e["obstacles"] for e in extras)
        assert any(e["perturbations"] for e in extras)
    assert _campaign(tmp_path / "pool") == reference
    assert _campaign(tmp_path / "dask") == reference


@dataclass(frozen=True)
class KillsItsWorkerOnce:
    """The synthetic evaluator, except that the dask worker which first receives the road
    of simulator seed ``victim`` dies on the spot (SIGKILL, its batch in flight): ``marker``
    records that it happened, so the batch's re-run elsewhere goes through."""

    inner: SyntheticEvaluator
    victim: int
    marker: str

    @property
    def label(self) -> str:
        return self.inner.label

    def run(self, roads: Sequence[Road], seeds: Sequence[int]) -> list[Episode]:
        try:
            distributed.get_worker()
        except ValueError:  # not in a dask worker (the minimiser runs in the test's process)
            return self.inner.run(roads, seeds)
        if self.victim in seeds:
            try:
                os.close(os.open(self.marker, os.O_CREAT | os.O_EXCL))
            except FileExistsError:
                pass
            else:
                os.kill(os.getpid(), signal.SIGKILL)
        return self.inner.run(roads, seeds)


def test_killing_a_local_cluster_worker_mid_batch_loses_nothing(tmp_path: Path) -> None:
    inner = SyntheticEvaluator(threshold_deg=70.0)
    config = SearchConfig(population=12, generations=4, seed=5)
    search(config, inner, tmp_path / "serial")
    marker = tmp_path / "killed"
    victim = sim_seed(config.seed, 20)  # test 20: generation 1 of 0-3, mid-campaign
    evaluator = KillsItsWorkerOnce(inner, victim, str(marker))
    executor = make_executor("dask", workers=2)
    try:
        result = search(config, evaluator, tmp_path / "dask", executor=executor)
    finally:
        executor.close()
    assert marker.exists(), "no worker was killed"
    ids = [t["id"] for t in _files(tmp_path / "dask").values()]
    assert ids == list(range(1, result.summary["evaluations"] + 1))  # none lost, none twice
    assert _campaign(tmp_path / "dask") == _campaign(tmp_path / "serial")


def test_a_scheduler_without_workers_is_refused_instead_of_waiting_forever() -> None:
    cluster = distributed.LocalCluster(
        n_workers=0, processes=False, dashboard_address=None,
        scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
    )  # fmt: skip
    try:
        with pytest.raises(EnpsInputError, match="has no workers") as caught:
            DaskExecutor(cluster.scheduler_address, connect_timeout=0.5)
    finally:
        cluster.close()
    assert "\n" not in str(caught.value)
    assert cluster.scheduler_address in str(caught.value)


@pytest.fixture
def not_a_scheduler(request: pytest.FixtureRequest) -> Iterator[str]:
    """A loopback TCP service that is not dask: it stays silent after accepting (as an HTTP
    server waiting for a request does), or answers with bytes dask reads as a frame length
    of exabytes."""
    server = socket.create_server(("127.0.0.1", 0))
    accepted: list[socket.socket] = []

    def serve() -> None:
        with contextlib.suppress(OSError):
            connection, _ = server.accept()
            accepted.append(connection)
            if request.param == "answers":
                connection.sendall(b"HTTP/1.0 400 Bad request\r\n\r\n" * 4)

    threading.Thread(target=serve, daemon=True).start()
    try:
        yield f"tcp://127.0.0.1:{server.getsockname()[1]}"
    finally:
        server.close()
        for connection in accepted:
            connection.close()


@pytest.mark.parametrize(
    ("not_a_scheduler", "message"),
    [("silent", "no dask handshake within 0.5 s"), ("answers", "does not answer as a dask")],
    indirect=["not_a_scheduler"],
)
def test_a_service_that_is_not_a_scheduler_is_refused_in_one_line(
    not_a_scheduler: str, message: str
) -> None:
    started = time.monotonic()
    with pytest.raises(EnpsInputError, match=message) as caught:
        DaskExecutor(not_a_scheduler, connect_timeout=0.5)
    # dask alone waited forever on the silent one; the bound is a hang guard, not a speed test
    assert time.monotonic() - started < 60
    assert "\n" not in str(caught.value)
    assert not_a_scheduler in str(caught.value)


def _session_processes(session: int) -> list[str]:
    listing = subprocess.run(
        ["ps", "-o", "pid=,args=", "-s", str(session)], capture_output=True, text=True
    )
    return [line for line in listing.stdout.splitlines() if line.strip()]


POOL, CLUSTER = ["--backend", "process", "--workers", "2"], ["--workers", "2"]


@pytest.mark.parametrize("backend", [POOL, CLUSTER], ids=["pool", "dask"])
def test_ctrl_c_mid_campaign_is_one_line_and_leaves_no_process(
    tmp_path: Path, backend: list[str]
) -> None:
    out = tmp_path / "out"
    command = [sys.executable, "-m", "pytest_enps", "search", str(MODELS / "m1.pep")]
    command += ["--out", str(out), "--population", "40", "--generations", "50", *backend]
    environment = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    # its own session, as a terminal's foreground job: Ctrl-C reaches the whole group
    child = subprocess.Popen(
        command, cwd=ROOT, env=environment, start_new_session=True, stderr=subprocess.PIPE,
        stdout=subprocess.DEVNULL, text=True,
    )  # fmt: skip
    try:
        # the guards are for hangs only (a loaded machine starts a LocalCluster slowly): the
        # test waits on events, a test file written, the process ended, the processes gone
        deadline = time.monotonic() + 600
        while not (out / "test.0001.json").exists():  # a generation is done: work is running
            assert child.poll() is None, child.communicate()[1]
            assert time.monotonic() < deadline, "the campaign never got going"
            time.sleep(0.05)
        assert len(_session_processes(child.pid)) > 1, "no workers to leak"
        os.killpg(child.pid, signal.SIGINT)
        _, error = child.communicate(timeout=600)
    finally:
        if child.poll() is None:
            os.killpg(child.pid, signal.SIGKILL)
            child.wait()
    assert child.returncode == 130
    assert "Traceback" not in error
    (line,) = error.strip().splitlines()  # nothing from the workers either
    assert line.startswith(f"enps: interrupted; {out / 'checkpoint.json'} holds ")
    assert line.endswith("run the same command with --resume to continue")
    deadline = time.monotonic() + 300
    while (left := _session_processes(child.pid)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert left == []
