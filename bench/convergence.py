"""Convergence of the default and the fast tire under refinement of steps and mesh.

    python bench/convergence.py [--out bench/results/convergence.json] [--jobs 2]

For each variant (the tire itself, half the tread step, half the body step
too, twice the tread columns, twice the body mesh, twice the tread slices)
it measures at 27 m/s, 2000 N, 0.1 MPa (rectangle, 80 C) the steady mu-slip
peak mu_max (the largest of s = 0.030, 0.035, ... 0.070) and its slip s*,
the slip stiffness C_x / F_N and the cornering stiffness C_alpha, with
`mjtire.rig`'s default settling.  It prints a table and writes JSON; the
README's convergence table comes from it.  And the fast tire's deviation
from the full one: max |delta mu| over a mu-slip curve (s = 0..0.3) and a
cornering curve (0..10 deg).
"""

from __future__ import annotations

import argparse
import dataclasses as dc
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mjtire.io import write_json_atomic  # noqa: E402
from mjtire.params import TireParams, fast_tire  # noqa: E402

SPEED, LOAD = 27.0, 2000.0
PEAK_SLIPS = [0.030 + 0.005 * i for i in range(9)]
CURVE_SLIPS = [0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.08, 0.1, 0.15, 0.2, 0.3]
CURVE_ANGLES_DEG = [0.5, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 10.0]


def variants(base: TireParams) -> dict[str, TireParams]:
    t, lat = base.tread, base.lattice
    return {
        "as is": base,
        "half tread step": base.replace(dt_s=base.dt_s / 2, body_substeps=2 * base.body_substeps),
        "half tread and body step": base.replace(dt_s=base.dt_s / 2),
        "2x tread columns": base.replace(tread=dc.replace(t, columns_per_block=2 * t.columns_per_block)),
        "2x body mesh": base.replace(lattice=dc.replace(lat, nx=2 * lat.nx, ny_tread=2 * lat.ny_tread),
                                     tread=dc.replace(t, columns_per_block=max(t.columns_per_block // 2, 1))),
        "2x tread slices": base.replace(tread=dc.replace(t, n_slices=2 * t.n_slices)),
    }


def figures(params: TireParams) -> dict:
    from mjtire.rig import SettleCriterion, cornering_stiffness, slip_stiffness, steady_state
    from mjtire.tire import Tire

    tire, crit = Tire(params), SettleCriterion()
    t0 = time.perf_counter()
    peak = [steady_state(tire, SPEED, s, 0.0, LOAD, crit).mu_x for s in PEAK_SLIPS]
    k = max(range(len(peak)), key=peak.__getitem__)
    return {"mu_max": peak[k], "slip_at_mu_max": PEAK_SLIPS[k],
            "Cx_per_FN": slip_stiffness(tire, SPEED, LOAD, criterion=crit) / LOAD,
            "C_alpha_N_per_rad": cornering_stiffness(tire, SPEED, LOAD, criterion=crit),
            "wall_s": time.perf_counter() - t0}


def curves(params: TireParams) -> list[float]:
    from mjtire.rig import SettleCriterion, steady_state
    from mjtire.tire import Tire

    tire, crit = Tire(params), SettleCriterion()
    mu = [steady_state(tire, SPEED, s, 0.0, LOAD, crit).mu_x for s in CURVE_SLIPS]
    mu += [steady_state(tire, SPEED, 0.0, math.radians(a), LOAD, crit).mu_y for a in CURVE_ANGLES_DEG]
    return mu


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "bench" / "results" / "convergence.json"))
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args(argv)
    tires = {"full": TireParams(), "fast": fast_tire()}
    jobs = [(tire, name, p) for tire, base in tires.items() for name, p in variants(base).items()]
    with ProcessPoolExecutor(args.jobs) as pool:
        done = list(pool.map(figures, [p for _, _, p in jobs]))
        full_curve, fast_curve = pool.map(curves, [tires["full"], tires["fast"]])
    table = {}
    print(f"{'tire':<6}{'variant':<26}{'mu_max':>8}{'s*':>7}{'Cx/FN':>8}{'C_alpha':>10}{'d mu_max':>10}")
    for (tire, name, _), f in zip(jobs, done):
        table.setdefault(tire, {})[name] = f
        ref = table[tire]["as is"]["mu_max"]
        print(f"{tire:<6}{name:<26}{f['mu_max']:>8.4f}{f['slip_at_mu_max']:>7.3f}{f['Cx_per_FN']:>8.2f}"
              f"{f['C_alpha_N_per_rad'] / 1e3:>9.1f}k{100 * (f['mu_max'] / ref - 1):>9.2f}%")
    dev = max(abs(a - b) for a, b in zip(full_curve, fast_curve))
    print(f"fast against full: max |delta mu| {dev:.4f} over the mu-slip (s 0..0.3) and cornering (0.5..10 deg) curves")
    result = {"speed_mps": SPEED, "load_N": LOAD, "table": table, "fast_max_abs_delta_mu": dev,
              "curve_slips": CURVE_SLIPS, "curve_angles_deg": CURVE_ANGLES_DEG,
              "full_curve_mu": full_curve, "fast_curve_mu": fast_curve, "date": time.strftime("%Y-%m-%d")}
    write_json_atomic(args.out, result)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
