"""Tire benchmark: real-time factor, a 31-point mu-slip curve, and cost against mesh size.

    python bench/bench_tire.py [--out bench/results/tire.json] [--jobs 2] [--quick] [--no-curve]
    python bench/bench_tire.py --pressure-only       # item 4 alone

1. Real-time factor of the default tire at 27 m/s, s = 0.05, 2000 N on one
   core: simulated seconds per wall second, after a warm-up (compile or cache
   load and the transient), advancing in 1 ms steps as the rig does; the
   same for the fast tire (`mjtire.params.fast_tire`), and four default
   tires advanced in 2 ms steps by `mjtire.tire.advance_tires`, serially
   and on a pool of as many threads as there are cores (2 at most 4); each
   the best of three timed runs.  Then the fast tire against the default
   alternated in one process, best of five each: the ratio the machine's
   pace, which moves separate timings by a tenth, leaves alone.
2. Wall time of the 31-point mu-slip curve of scenarios/shape_rectangle.toml
   (default settling) with `--jobs` worker processes (default 2), from an
   empty output directory, worker start-up included.
3. Cost against the mesh: microseconds of wall time per simulated millisecond
   for nx (body blocks around), ny_tread (tread rows) and n_slices (tread
   slices), each varied alone from the default tire, same kinematics.
4. Cost of the pressure lookup: the default tire with the default compound
   (independent of pressure), with the same law written over two pressures
   (tables 1e-4 apart: the kernels' per-column pressure blend, the
   lookup's cost alone) and with `passenger_p` (branches over pressure: the
   lookup and a different friction), same kinematics, alternated five
   times, best of each.

Prints the figures and writes them as JSON (with the machine and versions).
Timings are for information: the tests never assert them.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mjtire import rig  # noqa: E402
from mjtire.io import write_json_atomic  # noqa: E402
from mjtire.params import FrictionParams, TireParams, fast_tire  # noqa: E402
from mjtire.tire import Tire, advance_tires  # noqa: E402

SPEED, SLIP, LOAD = 27.0, 0.05, 2000.0


def _drive(tire: Tire, sim_s: float, dt: float = 1e-3) -> tuple[float, float]:
    """Advance sim_s at the fixed kinematics; returns the wall time (s) and the mean mu_x
    (at s = 0.05 the belt's torsional oscillation swings mu by about 0.1: one step's says little)."""
    tire.synchronize(tire.t, rig.wheel_state(SPEED, SLIP, 0.0, LOAD, tire.rolling_radius_m))
    n = max(int(round(sim_s / dt)), 1)
    mu = 0.0
    t0 = time.perf_counter()
    for _ in range(n):
        mu += tire.advance(dt).mu_x
    return time.perf_counter() - t0, mu / n


def real_time_factor(sim_s: float, warmup_s: float, params: TireParams | None = None, repeats: int = 3) -> dict:
    """The best of `repeats` timed runs of sim_s each (a shared machine's slow moments stretch single runs
    by up to 1.5x); `wall_s_runs` lists them all."""
    tire = Tire(params or TireParams())
    first_call, _ = _drive(tire, 0.001)
    _drive(tire, warmup_s)
    runs = [_drive(tire, sim_s) for _ in range(repeats)]
    wall, mu = min(runs)
    return {"speed_mps": SPEED, "slip": SLIP, "load_N": LOAD, "simulated_s": sim_s, "wall_s": wall,
            "wall_s_runs": [w for w, _ in runs], "real_time_factor": sim_s / wall, "first_call_s": first_call,
            "mu_x": mu}


def _alternated_best(tires: dict[str, Tire], sim_s: float, warmup_s: float, repeats: int) -> dict[str, float]:
    """Best wall time per simulated second of each tire, their runs of sim_s alternated in one
    process `repeats` times (a ratio the machine's pace, which moves separate timings, leaves alone)."""
    best = dict.fromkeys(tires, float("inf"))
    for t in tires.values():
        _drive(t, 0.001)
        _drive(t, warmup_s)
    for _ in range(repeats):
        for name, t in tires.items():
            best[name] = min(best[name], _drive(t, sim_s)[0] / sim_s)
    return best


def fast_against_default(sim_s: float, warmup_s: float, repeats: int = 5) -> dict:
    """The fast tire's speed-up over the default, alternated (best of `repeats` each)."""
    best = _alternated_best({"default": Tire(TireParams()), "fast": Tire(fast_tire())}, sim_s, warmup_s, repeats)
    return {"wall_per_sim_s": best, "speedup": best["default"] / best["fast"], "repeats": repeats}


def four_tires(sim_s: float, threads: int, repeats: int = 3) -> dict:
    """Real-time factor of four tires advanced together in 2 ms steps (best of `repeats` runs)."""
    from mjtire.parallel import KernelPool

    tires = [Tire(TireParams()) for _ in range(4)]
    for t in tires:
        t.synchronize(0.0, rig.wheel_state(SPEED, SLIP, 0.0, LOAD, t.rolling_radius_m))
        t.advance(0.05)
    n = int(round(sim_s / 2e-3))
    walls = []
    with KernelPool(threads) if threads > 1 else _NoPool() as pool:  # the calling thread and threads - 1 workers
        for _ in range(repeats):
            t0 = time.perf_counter()
            for _ in range(n):
                advance_tires(tires, 2e-3, executor=pool)
            walls.append(time.perf_counter() - t0)
    wall = min(walls)
    return {"tires": 4, "threads": threads, "step_s": 2e-3, "simulated_s": n * 2e-3, "wall_s": wall,
            "wall_s_runs": walls, "real_time_factor": n * 2e-3 / wall}


class _NoPool:
    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return False


def mesh_cost(sim_s: float, warmup_s: float) -> list[dict]:
    base = TireParams()
    rows = []
    variants = [("nx", "lattice", v) for v in (50, 100, 200)] + [("ny_tread", "lattice", v) for v in (4, 6, 12)] \
        + [("n_slices", "tread", v) for v in (5, 10, 20)]
    for name, section, value in variants:
        sub = dataclasses.replace(getattr(base, section), **{name: value})
        params = base.replace(**{section: sub})
        tire = Tire(params)
        _drive(tire, warmup_s)
        wall, mu = _drive(tire, sim_s)
        rows.append({"parameter": f"{section}.{name}", "value": value, "us_per_sim_ms": wall / (sim_s * 1e3) * 1e6,
                     "real_time_factor": sim_s / wall, "mu_x": mu})
    return rows


def curve(jobs: int) -> dict:
    from mjtire.sweep import load_sweep, run_sweep

    spec = load_sweep(ROOT / "scenarios" / "shape_rectangle.toml")
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        res = run_sweep(spec, tmp, jobs=jobs, restart=True, progress=False)
        wall = time.perf_counter() - t0
    s = res.summary
    return {"scenario": "scenarios/shape_rectangle.toml", "jobs": jobs, "n_points": s["n_points"], "wall_s": wall,
            "simulated_s": s["simulated_time_s"], "n_unsettled": s["n_unsettled"], "mu_max": s["mu_max"],
            "slip_at_mu_max": s["slip_at_mu_max"], "Cx_per_FN": s["Cx_per_FN"]}


def _blended_default(path: Path) -> TireParams:
    """The default compound written over two pressures with tables 1e-4 apart (the file's
    6 decimals keep them apart; equal tables would mean "independent of pressure"): the same
    friction to 1e-4, through the kernels' pressure blend (the lookup's cost alone)."""
    import numpy as np

    from mjtire.friction import compound_path, load_branches

    b = load_branches(compound_path("passenger"))
    two = dataclasses.replace(b, mu_cold=np.stack([b.mu_cold, b.mu_cold * (1 + 1e-4)], axis=1),
                              mu_hot=np.stack([b.mu_hot, b.mu_hot * (1 + 1e-4)], axis=1),
                              pressures_Pa=np.array([0.05e6, 1.0e6]), D_at_p_m=np.array([b.D_m, b.D_m]))
    two.to_csv(path)
    return TireParams(friction=FrictionParams(branches_csv=str(path)))


def pressure_lookup(sim_s: float, warmup_s: float, repeats: int = 5) -> dict:
    """Best wall time per simulated second: the default compound, the same law through the
    pressure blend, and passenger_p (item 4)."""
    with tempfile.TemporaryDirectory() as tmp:
        tires = {"passenger": Tire(TireParams()), "passenger_blended": Tire(_blended_default(Path(tmp) / "b.csv")),
                 "passenger_p": Tire(TireParams(friction=FrictionParams(compound="passenger_p")))}
    if tires["passenger_blended"]._n_p < 2:
        raise RuntimeError("the blended law collapsed to one independent of pressure")
    best = _alternated_best(tires, sim_s, warmup_s, repeats)
    return {"wall_per_sim_s": best, "real_time_factor": {k: 1.0 / v for k, v in best.items()},
            "lookup_overhead": best["passenger_blended"] / best["passenger"] - 1.0,
            "passenger_p_overhead": best["passenger_p"] / best["passenger"] - 1.0,
            "mu_x": {k: t.force.mu_x for k, t in tires.items()}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "bench" / "results" / "tire.json"))
    ap.add_argument("--jobs", type=int, default=2, help="workers for the 31-point curve")
    ap.add_argument("--quick", action="store_true", help="shorter timing runs (noisier)")
    ap.add_argument("--no-curve", action="store_true", help="skip the 31-point curve")
    ap.add_argument("--pressure-only", action="store_true", help="only the pressure lookup's cost (item 4)")
    args = ap.parse_args(argv)
    sim, warm = (0.2, 0.05) if args.quick else (1.0, 0.2)
    import numba
    import numpy

    result = {"machine": {"platform": platform.platform(), "processor": platform.processor(),
                          "cpu_count": os.cpu_count(), "python": platform.python_version(),
                          "numpy": numpy.__version__, "numba": numba.__version__},
              "date": time.strftime("%Y-%m-%d %H:%M:%S")}
    pl = pressure_lookup(sim / 2, warm)
    result["pressure_lookup"] = pl
    rt = pl["real_time_factor"]
    print(f"pressure lookup: real-time factor {rt['passenger']:.2f} (passenger, independent of pressure), "
          f"{rt['passenger_blended']:.2f} (the same law through the per-column pressure blend: "
          f"{100 * pl['lookup_overhead']:+.1f} %), {rt['passenger_p']:.2f} (passenger_p: "
          f"{100 * pl['passenger_p_overhead']:+.1f} %)")
    if args.pressure_only:
        write_json_atomic(args.out, result)
        print(f"wrote {args.out}")
        return 0
    rtf = real_time_factor(sim, warm)
    result["real_time"] = rtf
    print(f"real-time factor (27 m/s, s = 0.05, 2000 N, one core): {rtf['real_time_factor']:.2f} "
          f"simulated s per wall s ({rtf['wall_s']:.2f} s wall for {sim:g} s; first call {rtf['first_call_s']:.1f} s)")
    fast = real_time_factor(sim, warm, fast_tire())
    result["real_time_fast"] = fast
    print(f"real-time factor of the fast tire: {fast['real_time_factor']:.2f} (mu_x {fast['mu_x']:.3f} against "
          f"{rtf['mu_x']:.3f})")
    ab = fast_against_default(sim / 2, warm)
    result["fast_against_default"] = ab
    print(f"the fast tire against the default, alternated in one process: {ab['speedup']:.2f} times as fast "
          f"(best of {ab['repeats']} each)")
    result["four_tires"] = []
    for threads in sorted({1, min(os.cpu_count() or 1, 4)}):
        f = four_tires(sim / 2, threads)
        result["four_tires"].append(f)
        print(f"four tires, 2 ms steps, {threads} thread(s): real-time factor {f['real_time_factor']:.2f}")
    if not args.no_curve:
        c = curve(args.jobs)
        result["curve"] = c
        print(f"31-point mu-slip curve, --jobs {c['jobs']}: {c['wall_s']:.1f} s wall "
              f"({c['simulated_s']:.1f} s simulated, {c['n_unsettled']} unsettled); mu_max {c['mu_max']:.3f} "
              f"at s = {c['slip_at_mu_max']:.3f}, Cx/F_N {c['Cx_per_FN']:.1f}")
    rows = mesh_cost(sim / 4, warm / 2)
    result["mesh_cost"] = rows
    print(f"{'parameter':<18}{'value':>6}{'us/sim ms':>12}{'RTF':>8}")
    for r in rows:
        print(f"{r['parameter']:<18}{r['value']:>6}{r['us_per_sim_ms']:>12.0f}{r['real_time_factor']:>8.2f}")
    write_json_atomic(args.out, result)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
