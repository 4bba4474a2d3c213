"""Where batches run: a local process pool (default) or an existing Dask distributed cluster.

Both take the same batches and the same function (:mod:`.engine`), and every point is
computed on its own from its own values, so the results do not depend on the backend or on
the number of workers (bit for bit; tests/test_sweep.py checks 1 and 2 local workers and a
2-worker Dask ``LocalCluster``).

numba on workers: the parent runs one point first (:func:`.engine.warm_up`), which compiles
the kernel into numba's on-disk cache (or loads it); workers then only load the cache, so no
two processes compile into one cache directory at once. Every worker runs with one numba
and one BLAS thread (:data:`.engine.WORKER_ENV`). On a Dask cluster the warm-up is also run
on one worker first and only then fanned out, and ``client.run`` sets numba's thread count.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import threading
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any, Callable, Iterator, Mapping, Sequence

from ..params import ParamError
from .engine import WORKER_ENV, warm_up, worker_setup

#: a scheduler that does not answer within this many seconds is reported as unreachable
CONNECT_TIMEOUT_S = 8


@contextlib.contextmanager
def worker_environment():
    """Set :data:`WORKER_ENV` in os.environ while worker processes start (they inherit it)."""
    saved = {k: os.environ.get(k) for k in WORKER_ENV}
    os.environ.update(WORKER_ENV)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _context(start_method: str | None = None):
    """fork where the platform has it (Linux) and this process runs a single thread (the CLI):
    a worker starts as a copy of the parent, which has imported the models and loaded the
    compiled kernel in its warm-up, so it starts in milliseconds instead of importing
    numpy/scipy/numba again (~2–8 s a process on this machine). spawn otherwise (a
    multi-threaded parent such as the dashboard must not fork)."""
    if start_method is None:
        start_method = "fork" if forks() else "spawn"
    return multiprocessing.get_context(start_method)


def forks() -> bool:
    """True when local workers started now would be forked (see :func:`_context`)."""
    return "fork" in multiprocessing.get_all_start_methods() and threading.active_count() == 1


class LocalBackend:
    """``workers`` processes on this machine, forked from the warmed-up parent (spawned where
    fork is not available; they then load the kernel from the cache the parent's warm-up wrote)."""

    def __init__(self, workers: int, start_method: str | None = None):
        if workers < 1:
            raise ParamError(f"--workers must be ≥ 1, got {workers}")
        self.workers = workers
        self.start_method = start_method
        self.description = f"{workers} local worker process{'es' if workers > 1 else ''}"
        self._pool: ProcessPoolExecutor | None = None

    def prepare(self, system: str, values: Mapping[str, Any], duration_s) -> None:
        """Start the workers after one warm-up point in this process (compiles or loads the
        kernel, imports the models); each worker then runs one point of its own."""
        if self._pool is not None:
            return
        ctx = _context(self.start_method)
        if ctx.get_start_method() == "fork":
            warm_up(system, dict(values), duration_s)
        with worker_environment():
            self._pool = ProcessPoolExecutor(self.workers, mp_context=ctx,
                                             initializer=worker_setup, initargs=(system, dict(values), duration_s))
            # start every worker now, while the environment is set
            list(self._pool.map(_noop, range(self.workers)))

    def submit(self, fn: Callable, *args):
        """One call of ``fn(*args)`` on a worker (a future)."""
        assert self._pool is not None
        return self._pool.submit(fn, *args)

    def run(self, fn: Callable, system: str, base: Mapping[str, Any],
            settings: Sequence[Sequence[Mapping[str, Any]]], duration_s) -> Iterator[tuple[int, list]]:
        assert self._pool is not None
        # keep at most a few batches per worker queued: a Ctrl-C then leaves little to cancel
        pending: dict[Any, int] = {}
        todo = list(range(len(settings)))
        todo.reverse()
        depth = 3 * self.workers
        while todo or pending:
            while todo and len(pending) < depth:
                j = todo.pop()
                pending[self._pool.submit(fn, system, base, settings[j], duration_s)] = j
            done, _ = wait(list(pending), return_when=FIRST_COMPLETED)
            for fut in done:
                j = pending.pop(fut)
                yield j, fut.result()

    def processes(self) -> list:
        """The pool's worker processes (``multiprocessing.Process``), for a supervisor."""
        return list((getattr(self._pool, "_processes", None) or {}).values()) if self._pool is not None else []

    def pids(self) -> list[int]:
        return [p.pid for p in self.processes()]

    def broken(self) -> bool:
        """True once the pool has lost a worker (every later submit would fail)."""
        return self._pool is not None and bool(getattr(self._pool, "_broken", False))

    def close(self, cancel: bool = False) -> None:
        if self._pool is not None:
            procs = self.processes()
            self._pool.shutdown(wait=not cancel, cancel_futures=True)
            if cancel:  # a running batch is not worth waiting for (Ctrl-C, a supervisor's replacement)
                for p in procs:
                    p.kill()      # SIGKILL: a stopped (SIGSTOP) worker would not act on SIGTERM
            self._pool = None


def _noop(x):
    return x


class DaskBackend:
    """Batches on an existing Dask distributed cluster (``--scheduler tcp://HOST:PORT``)."""

    def __init__(self, address: str):
        try:
            from distributed import Client
        except ImportError:
            raise ParamError("--scheduler needs Dask distributed: pip install -e \".[cluster]\"") from None
        if not address.startswith(("tcp://", "tls://", "inproc://")):
            raise ParamError(f"--scheduler expects tcp://HOST:PORT, got {address!r}")
        try:
            self.client = Client(address, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError, ValueError) as exc:
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise ParamError(f"cannot reach the Dask scheduler at {address}: {reason}") from None
        self.workers = max(1, len(self.client.scheduler_info().get("workers", {})))
        self.description = f"Dask cluster at {address} ({self.workers} worker{'s' if self.workers > 1 else ''})"

    def prepare(self, system: str, values: Mapping[str, Any], duration_s) -> None:
        if getattr(self, "_prepared", False):
            return
        self._prepared = True
        self.client.run(worker_setup)
        workers = list(self.client.scheduler_info().get("workers", {}))
        # compile once on one worker (into its cache dir), then the others load or compile
        # their own: never a fan-out of first compiles
        first = self.client.submit(warm_up, system, dict(values), duration_s, workers=workers[:1] or None,
                                   pure=False)
        first.result()
        for w in workers[1:]:
            self.client.submit(warm_up, system, dict(values), duration_s, workers=[w], pure=False).result()

    def run(self, fn: Callable, system: str, base: Mapping[str, Any],
            settings: Sequence[Sequence[Mapping[str, Any]]], duration_s) -> Iterator[tuple[int, list]]:
        from distributed import as_completed

        base = dict(base)  # small: sent with each batch (scatter would split a dict into futures)
        futures = [self.client.submit(fn, system, base, list(s), duration_s, pure=False) for s in settings]
        index = {f.key: j for j, f in enumerate(futures)}
        self._futures = futures
        for fut, result in as_completed(futures, with_results=True):
            yield index[fut.key], result

    def close(self, cancel: bool = False) -> None:
        if cancel:
            with contextlib.suppress(Exception):
                self.client.cancel(getattr(self, "_futures", []))
        with contextlib.suppress(Exception):
            self.client.close()


#: ``--workers`` may ask for at most this many processes per usable core (CPU-bound points:
#: more processes than cores only add memory and switching)
MAX_WORKERS_PER_CORE = 2


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity; all of them where that is unknown)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def local_workers(requested: int | None, n_points: int) -> int:
    """How many local worker processes a study of ``n_points`` starts: ``--workers`` (refused
    above :data:`MAX_WORKERS_PER_CORE` per usable core) or the number of cores, and never more
    than there are points."""
    cores = usable_cores()
    limit = MAX_WORKERS_PER_CORE * cores
    if requested is not None and requested > limit:
        raise ParamError(f"--workers {requested} is more than {limit} ({MAX_WORKERS_PER_CORE} per core; this machine "
                         f"lets this process use {cores} core{'s' if cores > 1 else ''})")
    n = requested if requested is not None else cores
    return max(1, min(n, n_points))


def make_backend(workers: int | None, scheduler: str | None):
    """``workers``: the count :func:`local_workers` (and the memory budget) decided; ``scheduler``
    (``--scheduler``): a Dask cluster instead, which has its own workers."""
    if scheduler:
        if workers is not None:
            raise ParamError("--workers is for the local pool; a Dask cluster has its own workers")
        return DaskBackend(scheduler)
    return LocalBackend(workers if workers is not None else usable_cores())


def start_local_cluster(n_workers: int = 2):
    """A Dask ``LocalCluster`` on 127.0.0.1 (tests, benchmark), workers started with WORKER_ENV."""
    import dask
    from distributed import LocalCluster

    with dask.config.set({"distributed.nanny.pre-spawn-environ": dict(WORKER_ENV)}):
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                            dashboard_address=None, protocol="tcp")
