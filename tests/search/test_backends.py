"""Same seed, same campaign on every backend; a LocalCluster that loses a worker mid-campaign
still evaluates every test exactly once."""

from __future__ import annotations

import json
import os
import signal
import threading
from pathlib import Path
from typing import Any

import pytest

from pytest_enps.search import (
    ProcessExecutor,
    SearchConfig,
    SerialExecutor,
    SyntheticEvaluator,
    make_executor,
    search,
)

distributed = pytest.importorskip("distributed")


def _files(out: Path) -> dict[str, Any]:
    return {p.name: json.loads(p.read_text()) for p in sorted(out.glob("test.*.json"))}


def _summary(out: Path) -> dict[str, Any]:
    summary = json.loads((out / "summary.json").read_text())
    summary.pop("timing")
    return summary


CONFIG = SearchConfig(population=8, generations=3, seed=21)


def test_serial_pool_and_local_cluster_agree(tmp_path: Path) -> None:
    evaluator = SyntheticEvaluator(threshold_deg=70.0)
    search(CONFIG, evaluator, tmp_path / "serial", executor=SerialExecutor())
    pool = ProcessExecutor(2)
    try:
        search(CONFIG, evaluator, tmp_path / "pool", executor=pool)
    finally:
        pool.close()
    cluster = make_executor("dask", workers=2)
    try:
        search(CONFIG, evaluator, tmp_path / "dask", executor=cluster)
    finally:
        cluster.close()
    reference = (_summary(tmp_path / "serial"), _files(tmp_path / "serial"))
    assert (_summary(tmp_path / "pool"), _files(tmp_path / "pool")) == reference
    assert (_summary(tmp_path / "dask"), _files(tmp_path / "dask")) == reference


def test_killing_a_local_cluster_worker_loses_nothing(tmp_path: Path) -> None:
    slow = SyntheticEvaluator(threshold_deg=70.0, delay=0.05)  # ~0.3 s per batch of 6
    config = SearchConfig(population=12, generations=4, seed=5)
    search(config, slow, tmp_path / "serial")
    executor = make_executor("dask", workers=2)
    client = executor.client  # type: ignore[attr-defined]
    killed: list[int] = []

    def kill_one_worker_soon(state: dict[str, Any]) -> None:
        if state["generation"] != 1:
            return
        pids = sorted(client.run(os.getpid).values())

        def kill() -> None:  # during the next generation's evaluation
            os.kill(pids[0], signal.SIGKILL)
            killed.append(pids[0])

        threading.Timer(0.15, kill).start()

    try:
        result = search(
            config, slow, tmp_path / "dask", executor=executor, on_generation=kill_one_worker_soon
        )
    finally:
        executor.close()
    assert killed, "the worker was never killed"
    assert result.summary["evaluations"] == len(_files(tmp_path / "dask"))
    ids = [t["id"] for t in _files(tmp_path / "dask").values()]
    assert ids == list(range(1, len(ids) + 1))
    assert _summary(tmp_path / "dask") == _summary(tmp_path / "serial")
    assert _files(tmp_path / "dask") == _files(tmp_path / "serial")
