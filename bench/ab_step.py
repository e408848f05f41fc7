"""A/B benchmark: two versions of the package stepping one vehicle scenario, alternated in one process.

    git worktree add /tmp/old 1395247
    python bench/ab_step.py /tmp/old/mjtire [--new mjtire] [--scenario scenarios/abs_known_slip.toml]
                            [--rounds 6] [--block 25] [--until-s 1.0] [--set k=v ...] [--out bench/results/ab_step.json]

On a shared machine whose pace moves by 5-40 % within minutes, separate runs
cannot resolve a change of a few percent.  This script copies the two package
directories under two names into a temporary directory, builds the scenario's
vehicle (the quarter car of a `kind = "vehicle"` scenario, or a car) once from
each, and steps the two in alternate blocks of `--block` steps, so that both see
the same pace, until one stops or `--until-s` of simulated time after the
pre-roll.  Only the stepping is timed (control, mj_step, after_step, the stop
test and the rows), not the setup.  Each round builds both anew; odd rounds
install the new version's callbacks first (the later hooks chain to the
earlier, which costs the earlier a little), so the median over rounds cancels
that order.  Prints and writes the old/new time ratio of each round (> 1: the
new version is faster), their median, and whether the two vehicles ended in the
same state bit for bit.  Run the old version against itself to see the
harness's own spread (0.99-1.01 on the project's EPYC).  The copies keep
numba's cache of their sources; what they compile afresh they compile in the
first round, which the median leaves out.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def _vehicle(pkg: str, scenario: Path, overrides: list[str]):
    """(model, data, plant, output every n steps) of the scenario, built with package `pkg`."""
    sc = importlib.import_module(pkg + ".scenario")
    V = importlib.import_module(pkg + ".vehicle")
    data = sc.apply_overrides(sc.load_toml(scenario), overrides)
    if data.get("kind") == "car":
        MN = importlib.import_module(pkg + ".maneuvers")
        setup = MN.resolve_car(data, scenario.parent)
        model, d = V.load_model(setup.mjcf, setup.timestep_s)
        plant = MN.Car(model, d, setup, data, scenario.parent)
    else:
        TS = importlib.import_module(pkg + ".thermal_setup")
        T = importlib.import_module(pkg + ".tire")
        ME = importlib.import_module(pkg + ".mujoco_element")
        setup = V.resolve(data, scenario.parent)
        params = TS.thermal_tire_params(sc.tire_params(data, scenario.parent,
                                                       check_temperature=not setup.thermal.enabled), setup.thermal)
        model, d = V.load_model(setup.mjcf, setup.timestep_s)
        el = ME.TireElement(model, d, T.Tire(params), body=setup.body, hinge=setup.hinge)
        plant = V.QuarterCar(model, d, el, setup)
    plant.initial_state()
    return model, d, plant, max(int(round(setup.output_dt_s / model.opt.timestep)), 1)


def _round(pkgs: tuple[str, str], scenario: Path, overrides: list[str], block: int, until_s: float):
    """Step the two vehicles in alternate blocks; returns their stepping times (s) and end states."""
    vehicles = {p: _vehicle(p, scenario, overrides) for p in pkgs}
    wall = dict.fromkeys(pkgs, 0.0)
    with contextlib.ExitStack() as stack:
        t0 = {}
        for p, (m, d, plant, _) in vehicles.items():  # installed in the order given
            stack.enter_context(plant.installed())
            for _ in range(plant.n_pre):
                plant.pre_step()
                mujoco.mj_step(m, d)
            mujoco.mj_forward(m, d)
            t0[p] = d.time
            plant.start()
        steps, done = 0, False
        while not done:
            for p in (pkgs if (steps // block) % 2 == 0 else pkgs[::-1]):
                m, d, plant, out_every = vehicles[p]
                start = time.perf_counter()
                for i in range(steps + 1, steps + block + 1):
                    plant.control(d.time - t0[p])
                    mujoco.mj_step(m, d)
                    plant.after_step()
                    v = plant.speed_mps()
                    if i % out_every == 0:
                        plant.row(d.time - t0[p])
                wall[p] += time.perf_counter() - start
                done = done or v < 0.5 or d.time - t0[p] >= until_s
            steps += block
    return wall, bool(np.array_equal(vehicles[pkgs[0]][1].qvel, vehicles[pkgs[1]][1].qvel)), steps


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("old", type=Path, help="the old version's package directory (a worktree's mjtire/)")
    ap.add_argument("--new", type=Path, default=ROOT / "mjtire", help="the new version's (default: this checkout's)")
    ap.add_argument("--scenario", type=Path, default=ROOT / "scenarios" / "abs_known_slip.toml")
    ap.add_argument("--rounds", type=int, default=6)
    ap.add_argument("--block", type=int, default=25, help="steps per block")
    ap.add_argument("--until-s", type=float, default=1.0, help="simulated seconds after the pre-roll")
    ap.add_argument("--set", action="append", default=[], metavar="K=V", help="scenario override, as mjtire run's")
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "ab_step.json")
    args = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="mjtire_ab_"))
    for name, src in (("pkg_old", args.old), ("pkg_new", args.new)):
        shutil.copytree(src.resolve(), tmp / name)  # with numba's cache, whose stamps the copy keeps
    (tmp / "models").symlink_to(ROOT / "models")  # where the packages look for the scenarios' models
    sys.path.insert(0, str(tmp))
    rounds = []
    try:
        for r in range(args.rounds):
            order = ("pkg_old", "pkg_new") if r % 2 == 0 else ("pkg_new", "pkg_old")
            wall, same, steps = _round(order, args.scenario.resolve(), args.set, args.block, args.until_s)
            ratio = wall["pkg_old"] / wall["pkg_new"]
            rounds.append({"old_s": wall["pkg_old"], "new_s": wall["pkg_new"], "old_over_new": ratio,
                           "new_installed_first": r % 2 == 1, "same_end_state": same, "steps": steps})
            print(f"round {r}: old {wall['pkg_old']:.3f} s, new {wall['pkg_new']:.3f} s, old/new {ratio:.3f}"
                  f"{' (new installed first)' if r % 2 else ''}, same end state: {same}", flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    timed = rounds[1:] if len(rounds) > 2 else rounds  # the first round compiles each copy's kernels
    median = statistics.median(x["old_over_new"] for x in timed)
    print(f"median old/new over rounds 1..{len(rounds) - 1}: {median:.3f}")
    from mjtire.io import write_json_atomic

    write_json_atomic(args.out, {"scenario": str(args.scenario), "overrides": args.set, "old": str(args.old),
                                 "new": str(args.new), "block": args.block, "rounds": rounds,
                                 "median_old_over_new": median})
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
