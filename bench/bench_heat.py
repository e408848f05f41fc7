"""The heat model's cost: the default tire at 27 m/s, s = 0.05, 3500 N with and without its heat.

    PYTHONPATH=. python bench/bench_heat.py [--sim-s 2.0] [--repeats 3]

Each repeat runs the tire alone (`advance` in 1 ms steps) and the same tire with a coupled
`TireHeat` (`after_advance` after each step, the ring on its 10 ms step), alternately, and
reports the process CPU time per simulated second of each (min over repeats) and, of the heated
run, the time inside `after_advance` (the ring step, the friction re-binning after it, the
bookkeeping): the heat's own cost.  The totals also differ because the heated tread's friction
(hence the friction solve's work) differs.
"""

from __future__ import annotations

import argparse
import json
import time

from mjtire.params import FrictionParams, TireParams
from mjtire.thermal import TireHeat
from mjtire.tire import Tire, WheelState

V, LOAD, SLIP, DT = 27.0, 3500.0, 0.05, 1e-3


def run(sim_s: float, heat_on: bool) -> tuple[float, float]:
    """(CPU s per simulated s in all, of which in the heat's after_advance)."""
    tire = Tire(TireParams(friction=FrictionParams(compound="passenger_wide", temperature_C=20.0)))
    heat = None
    if heat_on:
        heat = TireHeat.for_tire(tire, initial_C=20.0, air_C=20.0, road_C=20.0)
        heat.couple(tire)
    w = WheelState(V, 0.0, V * (1.0 - SLIP) / tire.rolling_radius_m, LOAD)
    for _ in range(100):  # compile and settle outside the timing
        tire.synchronize(tire.t, w)
        tire.advance(DT)
        if heat is not None:
            heat.after_advance(tire, DT)
    t0 = time.process_time()
    in_heat = 0.0
    for _ in range(int(round(sim_s / DT))):
        tire.synchronize(tire.t, w)
        tire.advance(DT)
        if heat is not None:
            h0 = time.process_time()
            heat.after_advance(tire, DT)
            in_heat += time.process_time() - h0
    return (time.process_time() - t0) / sim_s, in_heat / sim_s


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sim-s", type=float, default=2.0)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    off, on = [], []
    for _ in range(a.repeats):
        off.append(run(a.sim_s, False))
        on.append(run(a.sim_s, True))
    best_off, best_on = min(off), min(on)
    out = {"cpu_s_per_sim_s_heat_off": best_off[0], "cpu_s_per_sim_s_heat_on": best_on[0],
           "of_which_in_the_heat": best_on[1], "heat_share_of_heat_off_run": best_on[1] / best_off[0],
           "sim_s": a.sim_s, "repeats": a.repeats,
           "note": "the heated tire's friction differs, so the two totals differ by more than the heat's own cost"}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
