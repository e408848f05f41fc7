"""Tire kernels of one step run concurrently: the calling thread and a few workers.

The tires' compiled steps release the GIL (numba `nogil`: the kernel, the
tire's call around it and the element's wrench, `mjtire.element_step`), so
threads run them in parallel; everything else in a step (the kinematics and
road query, MuJoCo) stays on the calling thread.  `KernelPool(threads)` runs a batch of independent
calls on `threads` runners: the calling thread itself and `threads - 1`
workers, each taking the next call of the batch as soon as it is free
(a shared counter), so that four tires on two threads take two kernels
each, a slow tire does not hold back a fast one, and the caller, which
would otherwise only wait, does a share of the work.

Between batches the workers spin for about 2 ms on the batch counter in
compiled code, without the GIL (`wait_count`), before they sleep: a woken
thread took 110-140 us to start its first kernel on this project's shared
2-core machine, and the caller 65-90 us to learn that the batch had ended;
a spinning one starts at once (the sedan on two threads, alternated with
the sleeping pool: 9 % faster braking, 14 % in the sine with dwell, on
average, most while the machine is loaded).  The caller likewise spins for
the batch's last call.  With more runners than the process has cores the
workers would spin on the cores the others need, so they only sleep.

Which runner takes which call varies from step to step; the calls share
nothing (one tire's arrays each), so the results are bit-identical to
running them one by one, whatever the number of threads.
"""

from __future__ import annotations

import itertools
import os
import platform
import threading
from concurrent.futures import Executor

import numpy as np
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic

from ._jit import njit

_X86 = platform.machine().lower() in ("x86_64", "amd64", "i386", "i686")


@intrinsic
def _load_acquire(typingctx, arr, idx):
    """arr[idx] of an int64 array as an atomic acquire load: read afresh each time,
    where the compiler may hoist a plain load out of a loop that does not store."""
    def codegen(context, builder, signature, args):
        ary = context.make_array(signature.args[0])(context, builder, args[0])
        return builder.load_atomic(builder.gep(ary.data, [args[1]]), ordering="acquire", align=8)

    return types.int64(arr, types.intp), codegen


@intrinsic
def _pause(typingctx):
    """The CPU's spin-wait hint (x86 `pause`; nothing elsewhere)."""
    def codegen(context, builder, signature, args):
        if _X86:
            fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.VoidType(), []),
                                                "llvm.x86.sse2.pause")
            builder.call(fn, [])
        return context.get_dummy_value()

    return types.void(), codegen


SPINS = 120_000
"""Pauses a runner spins for before it sleeps: about 2 ms on this project's machine (16 ns each)."""


@njit
def wait_count(flags, i, target, spins):
    """Spin, without the GIL, until flags[i] >= target or for `spins` pauses; whether it got there."""
    for _ in range(spins):
        if _load_acquire(flags, i) >= target:
            return True
        _pause()
    return _load_acquire(flags, i) >= target


class KernelPool:
    """`threads` runners for batches of independent GIL-releasing calls (see the module docstring).

    threads >= 1 counts the calling thread: threads = 1 runs every call on it.
    spin: whether the runners spin between batches and for a batch's end (None:
    when the process has a core for each runner).  One batch at a time (`run`
    from several threads takes turns).  `shutdown()` stops the workers (the
    pool is unusable afterwards).
    """

    def __init__(self, threads: int, name: str = "mjtire", spin: bool | None = None):
        if not (isinstance(threads, int) and threads >= 1):
            raise ValueError(f"threads must be an integer >= 1, got {threads!r}")
        self.threads = threads
        if spin is None:
            try:
                cores = len(os.sched_getaffinity(0))
            except (AttributeError, OSError):
                cores = os.cpu_count() or 1
            spin = threads <= cores
        self._spins = SPINS if spin else 0
        self._flags = np.zeros(2, np.int64)  # batches published, calls of the current one done
        self._batch = None
        self._errors: list[BaseException] = []
        self._run_lock = threading.Lock()
        self._wake = threading.Condition()
        self._sleepers = 0  # workers asleep, waiting for a batch
        self._caller_asleep = False  # the caller asleep, waiting for a batch's last call
        self._stopped = False
        self._workers = [threading.Thread(target=self._serve, name=f"{name}-{i}", daemon=True)
                         for i in range(threads - 1)]
        for w in self._workers:
            w.start()

    def run(self, fn, calls) -> None:
        """fn(*args) for every args in calls, concurrently; returns when all are done
        (re-raises the first exception of a call, after the others have finished)."""
        calls = list(calls)
        n = len(calls)
        if not self._workers or n <= 1:
            for args in calls:
                fn(*args)
            return
        if self._stopped:
            raise RuntimeError("KernelPool.run after shutdown")
        with self._run_lock:
            flags = self._flags
            flags[1] = 0
            self._batch = (fn, calls, itertools.count(), n)
            flags[0] += 1
            if self._sleepers:
                with self._wake:
                    self._wake.notify_all()
            self._drain(self._batch)
            if not wait_count(flags, 1, n, self._spins):
                with self._wake:  # a long call: sleep until the last one is done
                    self._caller_asleep = True
                    while flags[1] < n:
                        self._wake.wait()
                    self._caller_asleep = False
            self._batch = None
            if self._errors:
                first, self._errors = self._errors[0], []
                raise first

    def _drain(self, batch) -> None:
        """Take the batch's calls until none is left; count each one done, failed or not."""
        fn, calls, counter, n = batch
        flags = self._flags
        while True:
            i = next(counter)  # atomic under the GIL: each call is taken once
            if i >= n:
                return
            try:
                fn(*calls[i])
            except BaseException as exc:
                self._errors.append(exc)
            flags[1] += 1  # under the GIL
            if flags[1] >= n and self._caller_asleep:
                with self._wake:
                    self._wake.notify_all()

    def _serve(self) -> None:
        flags, seen = self._flags, 0
        while True:
            if not wait_count(flags, 0, seen + 1, self._spins):
                with self._wake:
                    self._sleepers += 1
                    while flags[0] <= seen and not self._stopped:
                        self._wake.wait()
                    self._sleepers -= 1
            if self._stopped:
                return
            seen = int(flags[0])
            batch = self._batch
            if batch is not None:
                self._drain(batch)

    def shutdown(self) -> None:
        if self._stopped:
            return
        with self._wake:
            self._stopped = True
            self._flags[0] += 1
            self._wake.notify_all()
        for w in self._workers:
            w.join()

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
