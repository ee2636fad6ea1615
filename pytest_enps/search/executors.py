"""Where evaluations run: one ``map`` interface over serial, process-pool and dask backends.

The search hands an executor a list of batches and gets their results back in the same order;
how the batches are scheduled (and re-run, if a dask worker dies) cannot change a result,
because every evaluation's randomness is fixed by its test number (:func:`.sim_seed`) and the
search consumes results only in batch order.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import select
import signal
import threading
import time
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
        self.label = f"process pool ({self.workers} worker{'' if self.workers == 1 else 's'})"
        methods = multiprocessing.get_all_start_methods()
        context = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
        self._pool = ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=context,
            initializer=_worker_setup,
            initargs=(os.getpid(),),
        )

    def map(self, fn: Callable[[T], R], batches: Sequence[T]) -> list[R]:
        return list(self._pool.map(fn, batches))

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


def _worker_setup(campaign_pid: int) -> None:
    _ignore_interrupts()
    exit_with(campaign_pid)


def exit_with(pid: int) -> threading.Thread:
    """End this process as soon as process ``pid`` ends, from a daemon thread.

    A pool worker's parent is the forkserver, not the campaign, and killed with ``kill -9`` the
    campaign cannot shut its pool down: the workers then wait on their task queue for ever, and
    they hold the forkserver's and the resource tracker's pipes open, so those two stay as well.
    ``prctl(PR_SET_PDEATHSIG)`` would watch the forkserver, not the campaign; a pidfd watches
    the campaign itself (readable once it has exited, a zombie included, and immune to the pid
    being reused).  Without pidfds (not Linux ≥ 5.3) the thread polls the pid twice a second.
    Once the workers are gone, the forkserver and the tracker see their pipes close and exit.
    """
    try:
        handle: int | None = os.pidfd_open(pid)
    except ProcessLookupError:  # already gone
        os._exit(1)
    except (AttributeError, OSError):  # pragma: no cover - not Linux, or an old kernel
        handle = None
    thread = threading.Thread(
        target=_wait_then_exit, args=(pid, handle), name="enps-exit-with-campaign", daemon=True
    )
    thread.start()
    return thread


def _wait_then_exit(pid: int, handle: int | None) -> None:
    if handle is not None:
        select.select([handle], [], [])
    else:  # pragma: no cover - not Linux, or an old kernel
        while _alive(pid):
            time.sleep(0.5)
    os._exit(1)  # no clean-up to do: the campaign that wanted the results is gone


def _alive(pid: int) -> bool:  # pragma: no cover - the fallback of old kernels
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _ignore_interrupts() -> None:
    """Ctrl-C on a terminal reaches the whole process group: the campaign's process handles
    it (and shuts the pool down); a worker that raised KeyboardInterrupt too would only add
    its own traceback per worker."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def dask_setup(worker: Any) -> None:
    """Run by dask in each worker process of our LocalCluster (its ``preload``): the worker
    leaves Ctrl-C to the campaign's process, which cancels its batches and closes the
    cluster, and goes quiet: each cancelled batch would otherwise log a WARNING after the
    campaign's one line."""
    signal.signal(signal.SIGINT, _quiet_worker)


def _quiet_worker(signum: int, frame: Any) -> None:
    logging.getLogger("distributed").setLevel(logging.ERROR)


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
                    # its HTTP server (health, metrics) on a free loopback port: the default
                    # 8787 is often taken by another cluster, and dask then warns on stderr
                    scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                    preload=[__name__],  # dask_setup below, in every worker process
                )
            try:
                self._client: Any = Client(self._cluster)  # type: ignore[no-untyped-call]
            except BaseException:  # the cluster's worker processes must not outlive us
                self._cluster.close()
                raise
            self.label = f"dask LocalCluster ({count} worker{'' if count == 1 else 's'})"
        else:
            self._client = _connect(Client, address, connect_timeout)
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
        try:
            # one future at a time rather than client.gather, whose helper tasks, abandoned by
            # a Ctrl-C, print "Task exception was never retrieved" tracebacks at exit
            results: list[R] = [future.result() for future in futures]
        except BaseException:  # Ctrl-C or a failed batch: nothing of this map may run on
            self._client.cancel(futures)
            raise
        return results

    def close(self) -> None:
        # Closing logs WARNINGs that depend on machine speed ("Worker process still alive
        # after 3.9 seconds, killing" when a loaded machine is slow to stop a worker): noise
        # after a campaign that has ended or been interrupted, printed after its one line.
        quiet = logging.getLogger("distributed")
        level = quiet.level
        quiet.setLevel(max(level, logging.ERROR))
        try:
            self._client.close()
        finally:  # a client that fails to close must not keep the cluster's workers alive
            try:
                if self._cluster is not None:
                    self._cluster.close()
            finally:
                quiet.setLevel(level)


def _connect(client_class: Any, address: str, timeout: float) -> Any:
    """A client of the scheduler at ``address`` that has at least one worker, or a one-line
    error: a scheduler without workers accepts tasks and never runs them, so the campaign
    would wait forever without a word."""
    client = _client_within(client_class, address, timeout)
    try:
        client.wait_for_workers(1, timeout=timeout)
    except TimeoutError:
        client.close()
        raise EnpsInputError(
            f"dask scheduler {address} has no workers (waited {timeout:g} s); "
            f"start some with `dask worker {address}`"
        ) from None
    except BaseException:
        client.close()
        raise
    return client


def _client_within(client_class: Any, address: str, timeout: float) -> Any:
    """``client_class(address)``, or a one-line error if it fails or takes longer than
    ``timeout`` (plus a grace second).  dask's own timeout covers the TCP connection, not
    the handshake after it: a service that accepts and stays silent (an HTTP server) hangs
    it, and one that answers something else makes it read a "frame length" of exabytes."""
    outcome: dict[str, Any] = {}

    def connect() -> None:
        try:
            outcome["client"] = client_class(address, timeout=timeout)
        except BaseException as error:  # reported by the caller's thread
            outcome["error"] = error

    thread = threading.Thread(target=connect, name="enps-dask-connect", daemon=True)
    thread.start()
    thread.join(timeout + 1)
    if thread.is_alive():  # the daemon thread is abandoned; it dies with the process
        raise EnpsInputError(
            f"cannot reach dask scheduler {address}: no dask handshake within {timeout:g} s "
            "(is it a dask scheduler?)"
        )
    error = outcome.get("error")
    if isinstance(error, OSError | TimeoutError | ValueError):
        reason = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise EnpsInputError(f"cannot reach dask scheduler {address}: {reason}") from None
    if isinstance(error, Exception):  # it answered, but not in dask's protocol
        raise EnpsInputError(
            f"cannot reach dask scheduler {address}: it does not answer as a dask scheduler "
            f"({type(error).__name__})"
        ) from None
    if error is not None:
        raise error
    return outcome["client"]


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
