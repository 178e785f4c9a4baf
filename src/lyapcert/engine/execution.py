"""Where independent units of work run: in this process, or on Dask distributed workers.

A unit is a plain function of plain arguments returning plain data (dicts of JSON values), so the same
call gives the same value wherever it runs; the scheduler decides only *where* and *when*. Results are
returned in submission order, whatever order they finish in, and every submitted unit either returns a
value or raises :class:`ExecutionError` naming it: nothing goes missing silently.

Progress events (small dicts) travel from the workers to the caller through Dask's event log
(``Worker.log_event`` / ``Client.subscribe_topic``); in process they are a plain callback.
"""

from __future__ import annotations

import os
import time
import uuid
from contextlib import ExitStack, contextmanager
from contextvars import ContextVar
from dataclasses import dataclass
from typing import Any, Callable, Iterable

from lyapcert.core.errors import InputError, LyapcertError

__all__ = ["ExecutionError", "Executor", "executor", "default_workers", "emit", "in_worker_process", "SCHEDULER_ENV",
           "ambient", "batch_map", "pool_key", "adaptive_map", "split_overhead", "record_split_overhead", "SPLIT_SLOWDOWN",
           "PRIOR_SPLIT_OVERHEAD"]

SCHEDULER_ENV = "LYAPCERT_SCHEDULER"
#: a worker whose process dies while running a unit: Dask re-runs the unit this many times on another worker,
#: then the run fails with ExecutionError naming the unit
ALLOWED_FAILURES = 1


#: how much slower a unit runs on one of two workers side by side than alone in one process: 1.2–1.4× measured
#: for the obligations of pfp-theorem.ga (each worker warms its own sympy, solver and memo caches)
SPLIT_SLOWDOWN = 1.3
#: the seconds sending work to a local cluster adds (starting it, imports on the workers, shutting down),
#: assumed until this machine has measured it
PRIOR_SPLIT_OVERHEAD = 4.0
#: the measured overhead per pool, in the cache directory
SPLIT_OVERHEAD_HINTS = "split-overhead.json"


class ExecutionError(LyapcertError, RuntimeError):
    """A unit of work could not be completed (its worker died, or the cluster is unreachable)."""


def default_workers() -> int:
    """One worker per core the process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not every platform has affinity
        return max(1, os.cpu_count() or 1)


_EMITTER: Callable[[dict], None] | None = None
_IN_WORKER = False


def in_worker_process() -> bool:
    """Is this a worker of a multi-process run? (A unit then leaves the other cores to the other workers.)"""
    return _IN_WORKER


def emit(event: dict) -> None:
    """Report a progress event from inside a unit (a no-op when nobody listens)."""
    if _EMITTER is not None:
        _EMITTER(event)


def _run_unit(topic: str | None, function: Callable, args: tuple) -> Any:
    """Runs on a worker: route emit() to the client's subscription, then call the unit."""
    global _EMITTER, _IN_WORKER
    previous, _IN_WORKER = _EMITTER, True
    if topic is not None:
        from distributed import get_worker

        worker = get_worker()
        _EMITTER = lambda event: worker.log_event(topic, event)  # noqa: E731
    try:
        return function(*args)
    finally:
        _EMITTER = previous


@dataclass
class Executor:
    """Runs units in order of submission; ``where`` says where (for reports).

    A local cluster may be *pending*: sized, but started only when a unit is first sent to it, so a caller
    that finds a split would not pay never starts one. ``auto``: the size is the default (the machine's
    cores), not one the user asked for, so the caller may keep work in this process when splitting would
    not pay; with ``--workers N`` or a scheduler, work is split as asked."""

    where: str
    client: Any = None  # distributed.Client, or None in process
    auto: bool = False
    start: Callable[[], Any] | None = None  # starts the pending local cluster; returns its client
    pending_size: int = 1
    start_seconds: float = 0.0  # how long the pending cluster took to start (0 until it did)

    @property
    def parallel(self) -> bool:
        """Can units run on workers (a cluster, running or pending)?"""
        return self.client is not None or self.start is not None

    @property
    def size(self) -> int:
        """How many units can run at once: the cluster's worker threads, 1 in process."""
        if self.client is None:
            return self.pending_size if self.start is not None else 1
        return max(1, sum(w.get("nthreads", 1) for w in self.client.scheduler_info()["workers"].values()))

    def _started(self):
        if self.client is None and self.start is not None:
            began = time.perf_counter()
            self.client, self.start = self.start(), None
            self.start_seconds = time.perf_counter() - began
        return self.client

    def map(self, function: Callable, argument_lists: Iterable[tuple], *, names: list[str],
            on_event: Callable[[dict], None] | None = None, on_result: Callable[[int, Any], None] | None = None,
            priorities: list[float] | None = None) -> list:
        """[function(*args) for args in argument_lists], possibly in parallel.

        ``names`` label the units in errors; ``on_event`` receives the units' progress events and
        ``on_result(index, value)`` each result as it arrives; ``priorities`` (higher first) order the queue
        only, never the results."""
        argument_lists = list(argument_lists)
        if self._started() is None:
            return self._map_here(function, argument_lists, on_event, on_result)
        return self._map_dask(function, argument_lists, names, on_event, on_result, priorities)

    def _map_here(self, function, argument_lists, on_event, on_result):
        global _EMITTER
        previous, _EMITTER = _EMITTER, on_event
        try:
            out = []
            for index, args in enumerate(argument_lists):
                out.append(function(*args))
                if on_result:
                    on_result(index, out[-1])
            return out
        finally:
            _EMITTER = previous

    def _map_dask(self, function, argument_lists, names, on_event, on_result, priorities):
        from distributed import as_completed
        from distributed.scheduler import KilledWorker

        topic = f"lyapcert-{uuid.uuid4().hex}"
        if on_event is not None:
            self.client.subscribe_topic(topic, lambda record: on_event(record[1]))
        priorities = priorities or [0.0] * len(argument_lists)
        # submitted highest priority first: the scheduler hands a task to an idle worker as soon as it arrives,
        # before it has seen the priorities of the tasks submitted after it
        order = sorted(range(len(argument_lists)), key=lambda i: -priorities[i])
        submitted = {i: self.client.submit(_run_unit, topic if on_event else None, function, argument_lists[i],
                                           key=f"{topic}-{i}", pure=False, priority=priorities[i]) for i in order}
        futures = [submitted[i] for i in range(len(argument_lists))]
        index_of = {future.key: i for i, future in enumerate(futures)}
        results: dict[int, Any] = {}
        try:
            for future in as_completed(futures):
                i = index_of[future.key]
                try:
                    results[i] = future.result()
                except KilledWorker as exc:
                    raise ExecutionError(f"{names[i]}: its worker process died while running it "
                                         f"({ALLOWED_FAILURES + 1} attempts); no result for it ({exc})") from None
                if on_result:
                    on_result(i, results[i])
        finally:
            for future in futures:
                future.cancel()
            if on_event is not None:
                self.client.unsubscribe_topic(topic)
        missing = [names[i] for i in range(len(futures)) if i not in results]
        if missing:  # as_completed returned early: never pass a short list on as if complete
            raise ExecutionError(f"no result for {', '.join(missing)}")
        return [results[i] for i in range(len(futures))]


def pool_key(pool) -> str:
    """A pool's kind and size, naming its measured figures: local-2, cluster-8."""
    return f"cluster-{pool.size}" if pool.start is None and not pool.start_seconds else f"local-{pool.size}"


def split_overhead(pool) -> float:
    """The seconds sending work to ``pool`` adds, as last measured on this machine."""
    from lyapcert.core.hints import hints_path, read_hints

    return read_hints(hints_path(SPLIT_OVERHEAD_HINTS)).get(pool_key(pool), PRIOR_SPLIT_OVERHEAD)


def record_split_overhead(pool, seconds: float) -> None:
    from lyapcert.core.hints import record_hints

    record_hints(SPLIT_OVERHEAD_HINTS, {pool_key(pool): max(0.0, seconds)})


def adaptive_map(pool, function: Callable, argument_lists: list, *, names: list[str],
                 on_result: Callable[[int, Any], None] | None = None) -> list:
    """[function(*args) for args in argument_lists]: on ``pool``'s workers, or here when it has none.

    The default pool (``auto``, not started yet) starts only if it pays: the first item runs here, timed, and
    the rest go to the workers when their estimated time there (SPLIT_SLOWDOWN, this machine's overhead)
    beats running them here. The values are the same either way, in order."""
    argument_lists = list(argument_lists)
    if pool is None or not pool.parallel or pool.size < 2 or len(argument_lists) < 2:
        return Executor("in process").map(function, argument_lists, names=names, on_result=on_result)
    out: list = []
    if pool.auto and pool.client is None:
        began = time.perf_counter()
        out.append(function(*argument_lists[0]))
        if on_result:
            on_result(0, out[0])
        rest = (len(argument_lists) - 1) * (time.perf_counter() - began)
        if SPLIT_SLOWDOWN * rest / pool.size + split_overhead(pool) >= rest:
            return out + Executor("in process").map(
                function, argument_lists[1:], names=names[1:],
                on_result=(lambda i, v: on_result(i + 1, v)) if on_result else None)
    first = len(out)
    return out + pool.map(function, argument_lists[first:], names=names[first:],
                          on_result=(lambda i, v: on_result(i + first, v)) if on_result else None)


_AMBIENT: ContextVar = ContextVar("lyapcert_ambient_pool", default=None)


@contextmanager
def ambient(pool):
    """Make ``pool`` the one :func:`batch_map` uses inside the block (a command's pool, for its batches)."""
    token = _AMBIENT.set(pool)
    try:
        yield pool
    finally:
        _AMBIENT.reset(token)


def batch_map(function: Callable, argument_lists: list, *, names: list[str]) -> list:
    """A batch of independent runs: :func:`adaptive_map` on the command's pool (none inside a worker's unit, so
    work already spread over the workers is not spread again)."""
    return adaptive_map(None if _IN_WORKER else _AMBIENT.get(), function, argument_lists, names=names)


def _scheduler_address(scheduler: str | None) -> str | None:
    address = scheduler or os.environ.get(SCHEDULER_ENV) or None
    if address is not None and "://" not in address:
        raise InputError(f"--scheduler: expected an address such as tcp://HOST:PORT, found {address!r}")
    return address


@contextmanager
def executor(workers: int | None = None, scheduler: str | None = None, *, worker_env: dict | None = None,
             lazy: bool = False):
    """An Executor for the duration of the block, shut down on exit (also on Ctrl-C).

    ``scheduler`` (or $LYAPCERT_SCHEDULER): use that running cluster. Otherwise ``workers`` local worker
    processes (default: the machine's cores, and the executor is ``auto``); with one worker, everything runs
    in this process. ``lazy``: the local cluster starts only when a unit is first sent to it.
    ``worker_env``: environment variables for local worker processes (e.g. the cache settings)."""
    address = _scheduler_address(scheduler)
    if workers is not None and workers < 1:
        raise InputError(f"--workers: expected a positive integer, found {workers}")
    if address is None and (workers or default_workers()) == 1:
        yield Executor("in process")
        return
    if address is not None:
        with _dask_settings():
            from distributed import Client

            try:
                client = Client(address, timeout="10s")
            except (OSError, TimeoutError) as exc:
                raise ExecutionError(f"--scheduler: cannot reach {address} ({exc})") from None
            try:
                yield Executor(f"cluster at {address} ({len(client.scheduler_info()['workers'])} workers)", client)
            finally:
                client.close()
        return
    n = workers or default_workers()
    with ExitStack() as started:
        def start():
            # Dask is imported only here: a run that never starts its cluster never pays for the import
            started.enter_context(_dask_settings())
            from distributed import Client, LocalCluster

            # no dashboard, and the scheduler's HTTP routes on a free port: a second cluster on this machine
            # (another lyapcert, a notebook's) must not collide on Dask's default port 8787
            cluster = started.enter_context(LocalCluster(
                n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                scheduler_kwargs={"dashboard": False}, env=worker_env or {}, silence_logs=50))
            return started.enter_context(Client(cluster))

        pool = Executor(f"{n} local worker processes", auto=workers is None, start=start, pending_size=n)
        if not lazy:
            pool._started()
        yield pool


def _dask_settings():
    import importlib

    import dask

    importlib.import_module("distributed")  # its defaults join dask.config on import: before the block, or its exit drops them

    return dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES,
                            "distributed.worker.daemon": False,
                            "distributed.admin.system-monitor.gil.enabled": False, "logging.distributed": "error"})
