"""Tire kernels of one step run concurrently: the calling thread and a few workers.

The tires' kernels release the GIL (numba `nogil`), so threads run them in
parallel; everything else in a step (kinematics, wrench, MuJoCo) stays on
the calling thread.  `KernelPool(threads)` runs a batch of independent
calls on `threads` runners: the calling thread itself and `threads - 1`
pool workers, each taking the next call of the batch as soon as it is free
(a shared counter), so that four tires on two threads take two kernels
each, a slow tire does not hold back a fast one, and the caller, which
would otherwise only wait, does a share of the work (one fewer thread to
wake per step).

Which runner takes which call varies from step to step; the calls share
nothing (one tire's arrays each), so the results are bit-identical to
running them one by one, whatever the number of threads.
"""

from __future__ import annotations

import itertools
from concurrent.futures import Executor, ThreadPoolExecutor


class KernelPool:
    """`threads` runners for batches of independent GIL-releasing calls (see the module docstring).

    threads >= 1 counts the calling thread: threads = 1 runs every call on it.
    `shutdown()` stops the workers (the pool is unusable afterwards).
    """

    def __init__(self, threads: int, name: str = "mjtire"):
        if not (isinstance(threads, int) and threads >= 1):
            raise ValueError(f"threads must be an integer >= 1, got {threads!r}")
        self.threads = threads
        self._pool = ThreadPoolExecutor(threads - 1, thread_name_prefix=name) if threads > 1 else None

    def run(self, fn, calls) -> None:
        """fn(*args) for every args in calls, concurrently; returns when all are done
        (re-raises the first exception of a call, after the others have finished)."""
        run_calls(fn, calls, self._pool, self.threads - 1)

    def shutdown(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

    def __enter__(self) -> KernelPool:
        return self

    def __exit__(self, *exc) -> None:
        self.shutdown()

    def __repr__(self) -> str:
        return f"KernelPool(threads={self.threads})"


def run_calls(fn, calls, executor: Executor | KernelPool | None, helpers: int | None = None) -> None:
    """fn(*args) for every args in calls: on the calling thread and on up to `helpers`
    tasks of `executor` (None: as many as there are calls less one), each taking the
    next call as it frees.  executor None, or a single call: one after the other here."""
    if isinstance(executor, KernelPool):
        executor.run(fn, calls)
        return
    calls = list(calls)
    n = len(calls)
    helpers = n - 1 if helpers is None else min(helpers, n - 1)
    if executor is None or helpers <= 0:
        for args in calls:
            fn(*args)
        return
    counter = itertools.count()  # next() on it is atomic under the GIL: each call is taken once
    futures = [executor.submit(_drain_until, counter, n, fn, calls) for _ in range(helpers)]
    try:
        _drain_until(counter, n, fn, calls)
    finally:
        errors = []
        for f in futures:
            exc = f.exception()
            if exc is not None:
                errors.append(exc)
    if errors:
        raise errors[0]


def _drain_until(counter, n: int, fn, calls) -> None:
    """Take calls[i] for i = next(counter) until i >= n."""
    while True:
        i = next(counter)
        if i >= n:
            return
        fn(*calls[i])
