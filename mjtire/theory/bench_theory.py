"""Benchmark: a 60-velocity cold+hot branch pair on one core.

``NUMBA_NUM_THREADS=1 python -m mjtire.theory.bench_theory``
"""
from __future__ import annotations

import time

import numpy as np

from .friction import FrictionTheory
from .modulus import passenger_tread
from .roughness import passenger_asphalt


def main() -> None:
    th = FrictionTheory(passenger_asphalt(), passenger_tread(), 0.3e6, n_q=120, n_phi=16)
    v = np.logspace(-8, np.log10(50), 60)
    th.branches(v[:3], 60.0)  # compile / load the numba cache
    t0 = time.perf_counter()
    b = th.branches(v, 60.0)
    el = time.perf_counter() - t0
    print(f"60-velocity cold+hot branch pair at 60 C (n_q=120, n_phi=16): {el:.2f} s, "
          f"Picard iterations total {int(b.iterations.sum())}, max {int(b.iterations.max())}")


if __name__ == "__main__":
    main()
