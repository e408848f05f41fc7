"""What `--rrd` costs: the same runs with and without a Rerun recording.

    python bench/bench_recording.py [--out bench/results/recording.json] [--repeat 2]

Runs `abs_known_slip` (the quarter car) and `car_abs_100kmh` (cut to 1.5 s
after the brake start; `car_step_steer` with --car step) through
`mjtire.vehicle.run_vehicle` with `recorder=None` and with the recorder that
`--rrd` makes, one core (`[model] threads = 1`), alternating, and reports
the process CPU time of each run (less disturbed than wall time on a shared
machine), the wall time, the overhead in percent and the file size.  The
numba kernels are compiled before the first timing.  For information only:
the tests never assert timings.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mjtire.io import write_json_atomic  # noqa: E402
from mjtire.recording import make_recorder  # noqa: E402
from mjtire.scenario import SCENARIO_DIR, apply_overrides, load_toml  # noqa: E402
from mjtire.vehicle import run_vehicle  # noqa: E402

RUNS = {"abs_known_slip": [], "car_abs_100kmh": ["stop.time_s=1.5", "model.threads=1"]}


def one(name: str, sets: list[str], rrd: Path | None) -> dict:
    data = apply_overrides(load_toml(SCENARIO_DIR / f"{name}.toml"), sets)
    rec = make_recorder(rrd, kind="car" if data.get("kind") == "car" else "vehicle") if rrd else None
    c0, w0 = time.process_time(), time.perf_counter()
    res = run_vehicle(data, SCENARIO_DIR, recorder=rec)
    return {"cpu_s": time.process_time() - c0, "wall_s": time.perf_counter() - w0,
            "sim_s": res.summary["sim_time_s"], "rrd_MiB": rrd.stat().st_size / 2**20 if rrd else None}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "bench" / "results" / "recording.json"))
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--only", nargs="+", choices=sorted(RUNS), default=None)
    args = ap.parse_args(argv)
    os.environ.pop("RERUN", None)
    tmp = Path(tempfile.mkdtemp(prefix="bench_rrd_"))
    rows = []
    for name in args.only or list(RUNS):
        sets = RUNS[name]
        one(name, sets + ["stop.time_s=0.05"], None)  # compile / load the kernels
        plain, rec = [], []
        for i in range(args.repeat):
            plain.append(one(name, sets, None))
            rec.append(one(name, sets, tmp / f"{name}_{i}.rrd"))
        cpu0 = min(r["cpu_s"] for r in plain)
        cpu1 = min(r["cpu_s"] for r in rec)
        row = {"scenario": name, "overrides": sets, "sim_time_s": plain[0]["sim_s"],
               "cpu_s_without": cpu0, "cpu_s_with_rrd": cpu1, "overhead_percent": 100.0 * (cpu1 / cpu0 - 1.0),
               "wall_s_without": min(r["wall_s"] for r in plain), "wall_s_with_rrd": min(r["wall_s"] for r in rec),
               "rrd_MiB": rec[-1]["rrd_MiB"]}
        rows.append(row)
        print(f"{name}: {row['sim_time_s']:.2f} s simulated, CPU {cpu0:.1f} s -> {cpu1:.1f} s with --rrd "
              f"({row['overhead_percent']:+.1f} %), {row['rrd_MiB']:.2f} MiB")
    write_json_atomic(Path(args.out), {"machine": platform.processor() or platform.machine(), "cores": os.cpu_count(),
                                       "repeat": args.repeat, "runs": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
