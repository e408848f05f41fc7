"""Car benchmark: real-time factor of the sedan on four tires, one thread and more.

    python bench/bench_car.py [--out bench/results/car.json] [--seconds 1.5] [--set k=v ...]

Runs `scenarios/car_abs_100kmh.toml` and `scenarios/car_sine_dwell.toml`
through `mjtire.vehicle.run_vehicle` (2 ms steps), each cut to --seconds of
simulated time after its pre-roll, with the tires' kernels on 1 thread and
on as many as there are cores (at most 4; `[model] threads`), and reports
simulated seconds per wall second from the run's summary (settling and
pre-roll included).  The two thread counts give the same bits; only the
time differs.  Timings are for information: the tests never assert them.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mjtire.io import write_json_atomic  # noqa: E402
from mjtire.scenario import apply_overrides, load_toml  # noqa: E402
from mjtire.vehicle import run_vehicle  # noqa: E402

SCENARIOS = ("car_abs_100kmh", "car_sine_dwell")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "bench" / "results" / "car.json"))
    ap.add_argument("--seconds", type=float, default=1.5, help="simulated time after the pre-roll")
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    args = ap.parse_args(argv)
    cores = min(os.cpu_count() or 1, 4)
    rows = []
    for name in SCENARIOS:
        path = ROOT / "scenarios" / f"{name}.toml"
        for threads in sorted({1, cores}):
            data = apply_overrides(load_toml(path), [f"stop.time_s={args.seconds}", f"model.threads={threads}",
                                                     *args.overrides])
            t0 = time.perf_counter()
            s = run_vehicle(data, path.parent).summary
            wall = time.perf_counter() - t0
            rows.append({"scenario": name, "threads": threads, "sim_time_s": s["sim_time_s"], "wall_s": wall,
                         "real_time_factor": s["sim_time_s"] / wall})
            print(f"{name:<20} threads {threads}: {s['sim_time_s']:.2f} s simulated in {wall:.1f} s wall, "
                  f"real-time factor {s['sim_time_s'] / wall:.2f}")
    write_json_atomic(args.out, {"rows": rows, "date": time.strftime("%Y-%m-%d %H:%M:%S"),
                                 "machine": {"platform": platform.platform(), "cpu_count": os.cpu_count(),
                                             "python": platform.python_version()}})
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
