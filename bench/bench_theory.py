"""Theory benchmark: a 60-velocity cold+hot branch pair on one core.

    python bench/bench_theory.py [--out bench/results/theory.json]

Prints the wall time (after numba has compiled or loaded its cache) and
writes it as JSON.  The tests never assert timings.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mjtire.io import write_json_atomic  # noqa: E402
from mjtire.theory.friction import FrictionTheory  # noqa: E402
from mjtire.theory.modulus import passenger_tread  # noqa: E402
from mjtire.theory.roughness import passenger_asphalt  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "bench" / "results" / "theory.json"))
    args = ap.parse_args()
    th = FrictionTheory(passenger_asphalt(), passenger_tread(), 0.3e6, n_q=120, n_phi=16)
    v = np.logspace(-8, np.log10(50), 60)
    th.branches(v[:3], 80.0)  # compile or load the numba cache
    t0 = time.perf_counter()
    b = th.branches(v, 80.0)
    wall = time.perf_counter() - t0
    print(f"60-velocity cold+hot branch pair at 80 C (n_q=120, n_phi=16): {wall:.3f} s, "
          f"Picard iterations total {int(b.iterations.sum())}, max {int(b.iterations.max())}")
    write_json_atomic(args.out, {"branch_pair_60_velocities_s": wall, "n_q": 120, "n_phi": 16,
                                 "picard_iterations": int(b.iterations.sum())})
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
