"""mjtire.parallel: the calling thread and the workers share a batch of calls."""

import threading
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

from mjtire.parallel import KernelPool, run_calls


def test_every_call_runs_once_and_the_caller_takes_a_share():
    seen, lock = [], threading.Lock()

    def call(i):
        with lock:
            seen.append((i, threading.get_ident()))

    with KernelPool(3) as pool:
        for _ in range(20):
            pool.run(call, [(i,) for i in range(7)])
    assert sorted(i for i, _ in seen) == sorted(list(range(7)) * 20)
    assert threading.get_ident() in {tid for _, tid in seen}  # the stepping thread works too


def test_calls_run_concurrently_on_two_threads():
    """Two calls that each wait for the other can only finish if they run at the same time."""
    barrier = threading.Barrier(2, timeout=20.0)
    with KernelPool(2) as pool:
        pool.run(lambda: barrier.wait(), [(), ()])
    with pytest.raises(threading.BrokenBarrierError):
        KernelPool(1).run(lambda: threading.Barrier(2, timeout=0.2).wait(), [(), ()])


def test_an_error_in_one_call_is_raised_after_the_others_finish():
    done = []

    def call(i):
        if i == 1:
            raise ValueError("bad call 1")
        done.append(i)

    with KernelPool(2) as pool, pytest.raises(ValueError, match="bad call 1"):
        pool.run(call, [(i,) for i in range(5)])
    assert sorted(done) == [0, 2, 3, 4]


def test_a_plain_executor_works_and_none_runs_here():
    out = []
    with ThreadPoolExecutor(2) as ex:
        run_calls(out.append, [(i,) for i in range(6)], ex)
    run_calls(out.append, [(i,) for i in range(6)], None)
    assert sorted(out) == sorted(list(range(6)) * 2)
    with pytest.raises(ValueError, match="threads must be an integer >= 1"):
        KernelPool(0)


@pytest.mark.parametrize("spin", [True, False])
def test_batches_finish_whether_the_runners_spin_or_sleep(spin):
    """Calls longer than the spin (the caller then sleeps until the last is done), and a
    batch after the workers have gone to sleep between batches."""
    seen, lock = [], threading.Lock()

    def call(i, pause_s):
        time.sleep(pause_s)
        with lock:
            seen.append(i)

    with KernelPool(3, spin=spin) as pool:
        pool.run(call, [(i, 0.01) for i in range(5)])
        time.sleep(0.05)  # past the spin: every worker asleep
        for _ in range(50):
            pool.run(call, [(i, 0.0) for i in range(5)])
        workers = pool._workers
    assert sorted(seen) == sorted(list(range(5)) * 51)
    assert not any(w.is_alive() for w in workers)  # shutdown joined them
