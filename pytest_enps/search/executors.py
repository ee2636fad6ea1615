"""Where evaluations run: one ``map`` interface over serial, process-pool and dask backends.

The search hands an executor a list of batches and gets their results back in the same order;
how the batches are scheduled (and re-run, if a dask worker dies) cannot change a result,
because every evaluation's randomness is fixed by its test number (:func:`.sim_seed`) and the
search consumes results only in batch order.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Protocol, TypeVar

from pytest_enps.errors import EnpsInputError

__all__ = [
    "DaskExecutor",
    "Executor",
    "ProcessExecutor",
    "SerialExecutor",
    "default_workers",
    "make_executor",
]

T = TypeVar("T")
R = TypeVar("R")


class Executor(Protocol):
    """Maps a function over batches; ``workers`` says how many batches to cut a generation into."""

    @property
    def workers(self) -> int: ...
    @property
    def label(self) -> str: ...

    def map(self, fn: Callable[[T], R], batches: Sequence[T]) -> list[R]: ...
    def close(self) -> None: ...


def default_workers() -> int:
    """One worker per core this process may use."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # pragma: no cover - not Linux
        return max(os.cpu_count() or 1, 1)


class SerialExecutor:
    """Everything in this process, in order: the reference the other backends must match."""

    workers = 1
    label = "serial"

    def map(self, fn: Callable[[T], R], batches: Sequence[T]) -> list[R]:
        return [fn(batch) for batch in batches]

    def close(self) -> None:
        pass


class ProcessExecutor:
    """A local process pool (the default): one process per worker, started once per campaign.

    The start method is explicit (``forkserver`` where available, as Python 3.14 makes it the
    default anyway) so behaviour does not change with the interpreter version.
    """

    def __init__(self, workers: int | None = None) -> None:
        self.workers = workers or default_workers()
        self.label = f"process pool ({self.workers} workers)"
        methods = multiprocessing.get_all_start_methods()
        context = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
        self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=context)

    def map(self, fn: Callable[[T], R], batches: Sequence[T]) -> list[R]:
        return list(self._pool.map(fn, batches))

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor:
    """dask.distributed: a scheduler at ``address``, or a ``LocalCluster`` of ``workers``
    single-threaded worker processes on loopback.

    Tasks are submitted with ``pure=False`` (each batch is new work) and gathered in order; a
    batch whose worker dies is re-run by dask elsewhere, and since results are taken per batch
    and in order, nothing is lost or counted twice.
    """

    def __init__(
        self, address: str | None = None, workers: int | None = None, connect_timeout: float = 3
    ) -> None:
        try:
            from distributed import Client, LocalCluster
        except ImportError:  # pragma: no cover - depends on the install
            raise EnpsInputError(
                "dask.distributed is not installed (pip install 'pytest-enps[dask]')"
            ) from None
        self._cluster: Any = None
        if address is None:
            count = workers or default_workers()
            with _glibc_malloc_defaults():
                self._cluster = LocalCluster(  # type: ignore[no-untyped-call]
                    n_workers=count,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address=None,
                )
            self._client: Any = Client(self._cluster)  # type: ignore[no-untyped-call]
            self.label = f"dask LocalCluster ({count} workers)"
        else:
            try:
                self._client = Client(address, timeout=connect_timeout)  # type: ignore[no-untyped-call]
            except (OSError, TimeoutError, ValueError) as error:
                reason = str(error).splitlines()[0] if str(error) else type(error).__name__
                raise EnpsInputError(f"cannot reach dask scheduler {address}: {reason}") from None
            self.label = f"dask scheduler {address}"
        self._fixed_workers = workers

    @property
    def client(self) -> Any:
        return self._client

    @property
    def cluster(self) -> Any:
        return self._cluster

    @property
    def workers(self) -> int:
        if self._fixed_workers:
            return self._fixed_workers
        return max(len(self._client.scheduler_info().get("workers", {})), 1)

    def map(self, fn: Callable[[T], R], batches: Sequence[T]) -> list[R]:
        futures = self._client.map(fn, list(batches), pure=False)
        results: list[R] = self._client.gather(futures)
        return results

    def close(self) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def _glibc_malloc_defaults() -> Any:
    """dask config under which nannies start workers without ``MALLOC_TRIM_THRESHOLD_``.

    distributed sets it (to 64 KiB) so workers hand freed memory back to the OS; setting it
    also switches off glibc's adaptive mmap threshold, so every allocation above 128 KiB is a
    fresh mmap whose pages fault in one by one.  Building a world allocates many such
    temporaries: measured, an evaluation batch then costs 1.6x its CPU time (0.82 s against
    0.51 s).  Workers of a cluster started elsewhere keep their own environment.
    """
    import dask

    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}))
    environ.pop("MALLOC_TRIM_THRESHOLD_", None)
    return dask.config.set({"distributed.nanny.pre-spawn-environ": environ})


def make_executor(
    backend: str = "process", workers: int | None = None, scheduler: str | None = None
) -> Executor:
    """``serial``, ``process`` (default) or ``dask`` (a scheduler address or a LocalCluster)."""
    if workers is not None and workers < 1:
        raise EnpsInputError(f"--workers must be at least 1, got {workers}")
    if scheduler is not None or backend == "dask":
        return DaskExecutor(scheduler, workers)
    if backend == "serial":
        return SerialExecutor()
    if backend == "process":
        return ProcessExecutor(workers)
    raise EnpsInputError(f"unknown backend {backend!r} (known: serial, process, dask)")
