"""Benchmark: the ABS scenario's real-time factor and the tire element's cost per MuJoCo step.

    python bench/bench_abs.py [--scenario scenarios/abs_known_slip.toml] [--out bench/results/abs.json]
                              [--steps 1000] [--repeats 3] [--rounds 8] [--set k=v ...]

Figures (one process, one core: NUMBA_NUM_THREADS=1 is set before numba loads):
- scenario: simulated s per wall s of the whole run (setup, settling,
  pre-roll, braking), at the scenario's own step and at MuJoCo's default
  2 ms, the best and the median of --repeats runs (a shared machine's load
  only ever slows a run), after a short first run that leaves the ABS
  "auto" target in mjtire's disk cache (its wall time, sweeps included on
  a cold cache, is reported apart as first_run_wall_s).
- per step: wall time of a bare mj_step on the quarter car, of mj_step with an
  empty Python passive callback, and of mj_step with the TireElement (27 m/s,
  brake 1000 N m), each the median of 5 repeats of --steps steps.  The
  element's overhead (its Python) is that step less the empty-callback step
  and the time its compiled step took inside it, timed in the same repeats (`element_step.element_call`:
  the tire's call with its kernel, and the wrench; the braked wheel's tire
  costs more than one at a fixed slip); tire.advance(dt) alone at s = 0.05
  is reported apart.
- against the tire alone: the scenario's whole run and 1 s of the
  benchmark tire alone (`bench_tire.py`'s), alternated --rounds times in
  one process: the median ratio of their real-time factors.  Separate runs
  of the two scripts on a machine whose pace moves by tens of percent from
  minute to minute compare badly; this ratio times the tire's factor on a
  quiet machine says what the scenario runs at there.
- two at once: the scenario run twice concurrently in two threads (two
  MjData, as a reinforcement-learning loop steps its environments), on
  every core the process may use, against one run at a time (best of
  --repeats each): the throughput gained, and whether each concurrent run's
  rows equal a lone run's bit for bit.  The compiled steps release the GIL;
  the element's and the loop's Python hold it.
- breakdown: one more run of the scenario with timers around the parts of
  its steps (`bench/_timers.py`: the compiled tire step, the element's
  Python glue and within it its kinematics, MuJoCo's step, the brake, the
  quarter car's Python and within it the building of `element.last` and the
  heat, the loop), in us per step as they cost inside a run (Python costs
  there about twice what it costs timed alone); the timers add a few tenths
  of a us per call.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parent.parent


def _per_step(fn, steps: int, repeats: int = 5) -> float:
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(steps)
        out.append((time.perf_counter() - t0) / steps)
    return statistics.median(out)


def _two_at_once(scenario, base_dir, cores, repeats) -> dict:
    """The scenario twice at once in two threads against once alone, on `cores` (best of `repeats`)."""
    import threading

    import numpy as np

    from mjtire.vehicle import run_vehicle

    if cores is not None:
        os.sched_setaffinity(0, cores)
    ref = run_vehicle(scenario, base_dir).rows
    one, both, same = [], [], True
    for _ in range(max(repeats, 1)):
        t0 = time.perf_counter()
        run_vehicle(scenario, base_dir)
        one.append(time.perf_counter() - t0)
        rows = [None, None]

        def run(i, rows=rows):
            rows[i] = run_vehicle(scenario, base_dir).rows

        threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
        t0 = time.perf_counter()
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        both.append(time.perf_counter() - t0)
        same = same and all(r is not None and np.array_equal(r, ref) for r in rows)
    return {"cores": len(cores) if cores is not None else os.cpu_count(), "wall_one_s": min(one),
            "wall_two_at_once_s": min(both), "throughput": 2.0 * min(one) / min(both), "bit_identical": bool(same)}


def _against_tire_alone(scenario, base_dir, rounds: int) -> dict:
    """The scenario's whole run and 1 s of the benchmark tire alone (`bench_tire.py`: 27 m/s,
    s = 0.05, 2000 N), alternated `rounds` times in this process: the ratio of their real-time
    factors, which the machine's pace, moving both alike, leaves alone."""
    from bench_tire import _drive

    from mjtire.tire import Tire
    from mjtire.vehicle import run_vehicle

    tire = Tire()
    _drive(tire, 0.2)
    ratios, tire_rtfs = [], []
    for _ in range(max(rounds, 1)):
        t0 = time.perf_counter()
        sim = run_vehicle(scenario, base_dir).summary["sim_time_s"]
        car_rtf = sim / (time.perf_counter() - t0)
        tire_rtfs.append(1.0 / _drive(tire, 1.0)[0])
        ratios.append(car_rtf / tire_rtfs[-1])
    return {"rounds": len(ratios), "ratios": ratios, "median_ratio": statistics.median(ratios),
            "tire_alone_real_time_factors": tire_rtfs}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "abs_known_slip.toml"))
    ap.add_argument("--out", default=str(ROOT / "bench" / "results" / "abs.json"))
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=3, help="runs of the scenario at each step (best and median)")
    ap.add_argument("--rounds", type=int, default=8, help="rounds of the scenario alternated with the tire alone")
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    args = ap.parse_args(argv)

    import mujoco

    from mjtire.io import write_json_atomic
    from mjtire.mujoco_element import TireElement
    from mjtire.scenario import apply_overrides, load_toml
    from mjtire.tire import Tire, WheelState
    from mjtire.vehicle import run_vehicle

    try:
        cores = os.sched_getaffinity(0)
        os.sched_setaffinity(0, {sorted(cores)[0]})
    except (AttributeError, OSError):
        cores = None

    # Warm the numba kernels.
    warm = Tire()
    warm.synchronize(0.0, WheelState(20.0, 0.0, 60.0, 3500.0))
    warm.advance(1e-3)

    path = Path(args.scenario)
    data = apply_overrides(load_toml(path), args.overrides)
    t0 = time.perf_counter()
    run_vehicle(apply_overrides(data, ["stop.time_s=0.01"]), path.parent)
    first_wall = time.perf_counter() - t0
    def walls(scenario) -> tuple[list[float], dict]:
        out = []
        for _ in range(max(args.repeats, 1)):
            t0 = time.perf_counter()
            summary = run_vehicle(scenario, path.parent).summary
            out.append(time.perf_counter() - t0)
        return out, summary

    walls1, s = walls(data)
    walls2, s2 = walls(apply_overrides(data, ["model.timestep_s=0.002"]))

    m = mujoco.MjModel.from_xml_path(str(ROOT / "models" / "quarter_car" / "scene.xml"))
    d = mujoco.MjData(m)
    tire = Tire()
    el = TireElement(m, d, tire)

    def reset():
        mujoco.mj_resetData(m, d)
        d.qpos[1] = -360 * 9.81 / tire.params.radial_stiffness_N_per_m
        d.qvel[0], d.qvel[2] = 27.0, 27.0 / tire.rolling_radius_m
        m.dof_frictionloss[2] = 1000.0

    def bare(n):
        reset()
        for _ in range(n):
            mujoco.mj_step(m, d)

    bare_s = _per_step(bare, args.steps)
    mujoco.set_mjcb_passive(lambda mm, dd: None)
    try:
        empty_s = _per_step(bare, args.steps)
    finally:
        mujoco.set_mjcb_passive(None)
    from mjtire import mujoco_element

    take = mujoco_element.entry_point
    in_step = [0.0]

    def timed_entry(dispatcher, a):  # the element's compiled step, timed
        compiled = take(dispatcher, a)

        def timed_step(*a):
            t0 = time.perf_counter()
            compiled(*a)
            in_step[0] += time.perf_counter() - t0
        return timed_step

    with el.installed():
        # The step and its compiled part timed in the same runs, so that the pace of a shared
        # machine, which moves from one run to the next, cancels from their difference.
        mujoco_element.entry_point = timed_entry
        el._entry_groups = None  # the element takes its entry anew, timed
        runs = []
        try:
            for _ in range(5):
                reset()
                el.reset()
                in_step[0] = 0.0
                t0 = time.perf_counter()
                for _ in range(args.steps):
                    mujoco.mj_step(m, d)
                runs.append(((time.perf_counter() - t0) / args.steps, in_step[0] / args.steps))
        finally:
            mujoco_element.entry_point = take
            el._entry_groups = None
    tire_s = statistics.median(r[0] for r in runs)
    step_s = statistics.median(r[1] for r in runs)
    overhead_s = statistics.median(r[0] - r[1] for r in runs) - empty_s
    t2 = Tire()
    t2.synchronize(0.0, WheelState(27.0, 0.0, 0.95 * 27.0 / t2.rolling_radius_m, 3531.6))

    def advance_only(n):
        t2.reset()
        t2.synchronize(0.0, WheelState(27.0, 0.0, 0.95 * 27.0 / t2.rolling_radius_m, 3531.6))
        for _ in range(n):
            t2.advance(m.opt.timestep)
    adv_s = _per_step(advance_only, args.steps)

    against = _against_tire_alone(data, path.parent, args.rounds)
    two = _two_at_once(data, path.parent, cores, args.repeats)

    from _timers import PARTS, WITHIN, step_breakdown

    from mjtire import vehicle

    parts = step_breakdown(lambda: run_vehicle(data, path.parent), vehicle.QuarterCar, vehicle)

    figures = {
        "scenario": str(path),
        "sim_time_s": s["sim_time_s"],
        "wall_time_s": min(walls1),
        "wall_times_s": walls1,
        "real_time_factor": s["sim_time_s"] / min(walls1),
        "real_time_factor_median": s["sim_time_s"] / statistics.median(walls1),
        "first_run_wall_s": first_wall,
        "stop_time_s": s["stop_time_s"],
        "mu_eff": s["mu_eff"],
        "real_time_factor_2ms": s2["sim_time_s"] / min(walls2),
        "real_time_factor_2ms_median": s2["sim_time_s"] / statistics.median(walls2),
        "stop_time_2ms_s": s2["stop_time_s"],
        "mu_eff_2ms": s2["mu_eff"],
        "timestep_s": float(m.opt.timestep),
        "mj_step_bare_us": bare_s * 1e6,
        "mj_step_empty_callback_us": empty_s * 1e6,
        "mj_step_with_tire_us": tire_s * 1e6,
        "tire_step_in_step_us": step_s * 1e6,
        "tire_advance_only_us": adv_s * 1e6,
        "element_overhead_us": overhead_s * 1e6,
        "steps": args.steps,
        "against_tire_alone": against,
        "two_at_once": two,
        "breakdown": parts,
        "machine": {"python": sys.version.split()[0], "mujoco": mujoco.__version__, "platform": platform.platform(),
                    "processor": platform.processor() or platform.machine(), "cores_used": 1},
    }
    for k, v in figures.items():
        if k not in ("machine", "two_at_once", "breakdown", "against_tire_alone"):
            shown = " ".join(f"{w:.4g}" for w in v) if isinstance(v, list) else (f"{v:.6g}" if isinstance(v, float) else v)
            print(f"{k:28s} {shown}")
    print(f"against the benchmark tire alone, alternated {against['rounds']} times: "
          f"{against['median_ratio']:.3f} of its real-time factor (median; rounds "
          f"{min(against['ratios']):.3f}-{max(against['ratios']):.3f}, the tire "
          f"{min(against['tire_alone_real_time_factors']):.2f}-{max(against['tire_alone_real_time_factors']):.2f} x)")
    print(f"two at once in two threads on {two['cores']} core(s): {two['throughput']:.2f} x the runs per wall "
          f"second of one at a time (rows bit-identical to a lone run: {two['bit_identical']})")
    print(f"per {1e3 * s['timestep_s']:g} ms step in a run, us: " + ", ".join(
        f"{k} {parts['us_per_step'][k]:.1f}" for k in PARTS) + "; within them: " + ", ".join(
        f"{k} {parts['within_us_per_step'][k]:.1f}" for k in WITHIN))
    write_json_atomic(args.out, figures)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
