"""Car benchmark: real-time factor of the sedan on four tires, one thread and more.

    python bench/bench_car.py [--out bench/results/car.json] [--seconds 1.5] [--set k=v ...]
                              [--no-breakdown] [--cold-cache]

Runs `scenarios/car_abs_100kmh.toml` and `scenarios/car_sine_dwell.toml`
through `mjtire.vehicle.run_vehicle` (2 ms steps), each cut to --seconds of
simulated time after its pre-roll, with the tires' kernels on 1 thread and
on as many as there are cores (at most 4; `[model] threads`).  For each it
reports simulated seconds per wall second three ways: the whole run, the
stepping alone (pre-roll and run: what a longer run approaches) and the
one-off start apart (model, tires, the kernels compiled or loaded from
numba's cache, the static loads' equilibrium solve, the ABS target sweeps of
`target_slip = "auto"`, `mjtire.slip_target`, from its disk cache unless
--cold-cache gives it an empty one).  The two thread counts give the same
bits; only the time differs.

Then (unless --no-breakdown) one more run per scenario and thread count
with timers around the parts of a step (a few tenths of a us per call):
the tires' compiled steps (each tire's call with its kernel, and the
wrench: the wall time of the section that runs them), the element's Python
glue (kinematics, road, the steps' arguments and checks), the rest of the
passive callback, the brakes' actuator
callback, MuJoCo's own step, and the car's Python (`plant_python`: drivers,
ABS, stop test, logging), in microseconds per 2 ms step and as shares of
the step (`bench/_timers.py`).

Then `mujoco.rollout` of four initial states of the sedan braking, on one
MjData and on one per core in threads (each with its own tires), best of
three alternated: what a reinforcement-learning or MPC loop gets.

First it measures how much faster a GIL-free compute loop runs on the
threads than on one (best of alternated repeats, 3 s): the most that the
tires' threads can gain on the machine as it is loaded now.  The machine's
1-minute load average is recorded with each figure: on a shared machine
compare figures of one run with each other.  Timings are
for information: the tests never assert them.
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

from _timers import PARTS, step_breakdown  # noqa: E402

from mjtire import maneuvers  # noqa: E402
from mjtire.io import write_json_atomic  # noqa: E402
from mjtire.scenario import apply_overrides, load_toml  # noqa: E402
from mjtire.vehicle import run_vehicle  # noqa: E402

SCENARIOS = ("car_abs_100kmh", "car_sine_dwell")


def scenario(name: str, seconds: float, threads: int, overrides) -> tuple[dict, Path]:
    path = ROOT / "scenarios" / f"{name}.toml"
    return apply_overrides(load_toml(path), [f"stop.time_s={seconds}", f"model.threads={threads}", *overrides]), path


def timed_run(name: str, seconds: float, threads: int, overrides) -> dict:
    data, path = scenario(name, seconds, threads, overrides)
    t0 = time.perf_counter()
    s = run_vehicle(data, path.parent).summary
    wall = time.perf_counter() - t0
    sim = s["sim_time_s"]
    return {"scenario": name, "threads": threads, "sim_time_s": sim, "wall_s": wall, "real_time_factor": sim / wall,
            "setup_s": s["wall_setup_s"], "abs_target_s": s["wall_abs_target_s"], "stepping_s": s["wall_stepping_s"],
            "stepping_real_time_factor": s["stepping_real_time_factor"], "steps": s["physics_steps"],
            "load_1min": os.getloadavg()[0]}


def breakdown(name: str, seconds: float, threads: int, overrides) -> dict:
    data, path = scenario(name, seconds, threads, overrides)
    b = step_breakdown(lambda: run_vehicle(data, path.parent), maneuvers.Car, maneuvers)
    return {"scenario": name, "threads": threads, **b}


def free_cores(threads: int, seconds: float = 3.0) -> float:
    """How many cores this process gets now: a compute loop that releases the GIL (numba
    `nogil`), `threads` copies at once against one, alternated for `seconds`, best of each
    (on a shared machine the threads can go no faster than this; 1.0 = none free)."""
    import numba

    from mjtire.parallel import KernelPool

    @numba.njit(nogil=True)
    def spin(n):
        x = 0.0
        for i in range(n):
            x += (i % 7) * 1e-9
        return x

    spin(10)
    n = 1_000_000
    best1 = bestn = float("inf")
    with KernelPool(threads) as pool:
        end = time.perf_counter() + seconds
        while time.perf_counter() < end:
            t0 = time.perf_counter()
            for _ in range(threads):
                spin(n)
            t1 = time.perf_counter()
            pool.run(spin, [(n,)] * threads)
            t2 = time.perf_counter()
            best1, bestn = min(best1, t1 - t0), min(bestn, t2 - t1)
    return best1 / bestn


def rollouts(threads: int, n_states: int = 4, seconds: float = 0.4, repeats: int = 3) -> dict:
    """`mujoco.rollout` of n_states initial states of the sedan (`mjtire.attach`'s tires, 2 ms
    steps, 20-30 m/s, braking at 1000 N m) on 1 and on `threads` MjData, each with its own tires,
    alternated `repeats` times: the simulated seconds of all trajectories per wall second (best)."""
    import contextlib

    import mujoco
    import numpy as np
    from mujoco import rollout

    from mjtire import attach

    m = mujoco.MjModel.from_xml_path(str(ROOT / "models" / "sedan" / "scene.xml"))
    m.opt.timestep = 0.002
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    steps = int(round(seconds / m.opt.timestep))

    def car(speed):
        d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, 0)
        d.qvel[0] = speed
        tires = attach(m, d)
        tires.match_spin()
        return d, tires

    states, controls = [], []
    for speed in np.linspace(20.0, 30.0, n_states):
        d, tires = car(speed)
        x = np.empty(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, x, spec)
        tires.set_brake(1000.0)  # into d.ctrl, the controls' row
        states.append(x)
        controls.append(np.tile(d.ctrl, (steps, 1)))
    states, controls = np.array(states), np.array(controls)
    best = {}
    with contextlib.ExitStack() as stack:
        cars = {n: [car(20.0) for _ in range(n)] for n in sorted({1, threads})}
        for group in cars.values():
            for _, tires in group:
                stack.enter_context(tires.installed())
        for _ in range(repeats):
            for n, group in cars.items():
                t0 = time.perf_counter()
                rollout.rollout(m, [d for d, _ in group], states, controls, nstep=steps)
                best[n] = min(best.get(n, float("inf")), time.perf_counter() - t0)
    sim = n_states * steps * m.opt.timestep
    return {"states": n_states, "steps": steps, "timestep_s": m.opt.timestep,
            "real_time_factor": {n: sim / w for n, w in best.items()}, "threads": threads,
            "speedup": best[1] / best[threads]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "bench" / "results" / "car.json"))
    ap.add_argument("--seconds", type=float, default=1.5, help="simulated time after the pre-roll")
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    ap.add_argument("--no-breakdown", action="store_true", help="skip the instrumented runs")
    ap.add_argument("--cold-cache", action="store_true", help="ABS targets swept afresh (an empty disk cache)")
    args = ap.parse_args(argv)
    if args.cold_cache:
        os.environ["MJTIRE_CACHE_DIR"] = tempfile.mkdtemp(prefix="mjtire_bench_cache_")
    cores = min(os.cpu_count() or 1, 4)
    rows, parts = [], []
    spare = free_cores(cores) if cores > 1 else 1.0
    print(f"cores {os.cpu_count()}; a GIL-free compute loop on {cores} threads runs {spare:.2f} times as fast as on one "
          f"now (load {os.getloadavg()[0]:.2f})", flush=True)
    for name in SCENARIOS:
        for threads in sorted({1, cores}):
            r = timed_run(name, args.seconds, threads, args.overrides)
            rows.append(r)
            print(f"{name:<15} threads {threads}: {r['sim_time_s']:.2f} s simulated in {r['wall_s']:.1f} s wall, "
                  f"real-time factor {r['real_time_factor']:.2f}; start {r['setup_s']:.1f} s (ABS targets "
                  f"{r['abs_target_s']:.1f} s), stepping {r['stepping_s']:.1f} s: {r['stepping_real_time_factor']:.2f}x"
                  f"  (load {r['load_1min']:.2f})", flush=True)
    roll = rollouts(cores)
    print(f"mujoco.rollout, {roll['states']} states of the sedan braking, {roll['steps']} steps of 2 ms: real-time "
          f"factor {roll['real_time_factor'][1]:.2f} on one MjData, {roll['real_time_factor'][cores]:.2f} on {cores} "
          f"in threads ({roll['speedup']:.2f} times as fast)", flush=True)
    if not args.no_breakdown:
        print(f"per 2 ms step, us ({', '.join(PARTS)}):")
        for name in SCENARIOS:
            for threads in sorted({1, cores}):
                b = breakdown(name, args.seconds, threads, args.overrides)
                parts.append(b)
                print(f"{name:<15} threads {threads}: " + ", ".join(
                    f"{k} {b['us_per_step'][k]:.0f} ({100 * b['share'][k]:.0f} %)" for k in PARTS)
                    + f"  (load {b['load_1min']:.2f})", flush=True)
    write_json_atomic(args.out, {"rows": rows, "breakdown": parts, "rollout": roll, "seconds": args.seconds,
                                 "compute_loop_speedup_on_threads": spare,
                                 "overrides": args.overrides, "cold_cache": args.cold_cache,
                                 "date": time.strftime("%Y-%m-%d %H:%M:%S"),
                                 "machine": {"platform": platform.platform(), "cpu_count": os.cpu_count(),
                                             "python": platform.python_version()}})
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
