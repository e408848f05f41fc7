"""A transient rig run with the tire's heat: slip and slip angle follow a schedule (`kind = "transient"`).

    mjtire run scenarios/hysteresis.toml --out DIR [--set key=value ...]

The tire first rolls freely at `speed_mps` under `load_N` (`rig.free_rolling`,
the thermal ring not yet fed), then the rig (`rig.TireTestRig`) drives the
braking slip and the slip angle piecewise linearly through the schedule's
nodes while the heat (`[thermal]`, on by default here; mjtire.thermal_setup)
warms the tread and each column's friction follows its ring cell's surface
temperature.  Besides the shared tables (`mjtire.scenario`):

    [transient]
    speed_mps = 27.0
    load_N = 3500.0
    times_s = [0.0, 1.5, 3.0]     # schedule nodes (s, increasing, from 0)
    slip = [0.0, 1.0, 0.0]        # braking slip at each node (or one number)
    slip_angle_deg = 0.0          # at each node (or one number)
    output_dt_s = 0.001

Outputs (atomic): `timeseries.csv` (COLUMNS) and `summary.json` (the
resolved scenario, the temperatures at the start and end, the heat ledger,
and for a slip raised and lowered again the ascending and descending mu_x
at the same slips: `loop`); with matplotlib, `transient.png` (mu_x against
slip, up and down, or with the slip fixed mu_y against time; and the
temperatures against time).
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .params import TireParams
from .scenario import ScenarioError, check_keys, number, number_list, tire_params
from .thermal_setup import ThermalSetup, check_start, heat_summary, make_heat, thermal_setup, thermal_tire_params

COLUMNS = ["t_s", "slip", "slip_angle_deg", "mu_x", "mu_y", "Fz_N", "surface_C", "surface_max_C", "bulk_C",
           "carcass_C"]
_TOP = {"kind", "name", "description", "tire", "footprint", "friction", "transient", "thermal"}


@dataclass(frozen=True)
class TransientSpec:
    params: TireParams
    speed_mps: float
    load_N: float
    times_s: tuple[float, ...]
    slip: tuple[float, ...]
    slip_angle_rad: tuple[float, ...]
    output_dt_s: float
    thermal: ThermalSetup
    name: str = ""


def _nodes(value: Any, field: str, n: int, lo: float, hi: float) -> tuple[float, ...]:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return (number(value, field, lo, hi),) * n
    vals = number_list(value, field, lo, hi)
    if len(vals) != n:
        raise ScenarioError(field, f"needs one value per node of transient.times_s ({n}), got {len(vals)}")
    return tuple(vals)


def spec_from_dict(data: dict[str, Any], base_dir: Path) -> TransientSpec:
    check_keys(data, _TOP, "scenario")
    tr = check_keys(data.get("transient"), {"speed_mps", "load_N", "times_s", "slip", "slip_angle_deg",
                                            "output_dt_s"}, "transient")
    v = number(tr.get("speed_mps", 27.0), "transient.speed_mps", 0.1, 100.0)
    load = number(tr.get("load_N", 3500.0), "transient.load_N", 50.0, 3e4)
    times = tuple(number_list(tr.get("times_s", [0.0, 1.5, 3.0]), "transient.times_s", 0.0, 1e4))
    if len(times) < 2 or times[0] != 0.0 or any(b <= a for a, b in zip(times, times[1:])):
        raise ScenarioError("transient.times_s", f"must start at 0 and increase, with 2 nodes or more, got {list(times)}")
    slip = _nodes(tr.get("slip", 0.0), "transient.slip", len(times), -1.0, 1.0)
    ang = _nodes(tr.get("slip_angle_deg", 0.0), "transient.slip_angle_deg", len(times), -80.0, 80.0)
    odt = number(tr.get("output_dt_s", 1e-3), "transient.output_dt_s", 1e-4, 0.1)
    thermal = thermal_setup(data)
    params = tire_params(data, base_dir, check_temperature=not thermal.enabled)
    check_start(thermal, params.friction)
    params = thermal_tire_params(params, thermal)
    return TransientSpec(params, v, load, times, slip, tuple(math.radians(a) for a in ang), odt, thermal,
                         str(data.get("name", "")))


def run_transient(spec: TransientSpec) -> tuple[np.ndarray, dict]:
    from .rig import TireTestRig, free_rolling
    from .tire import Tire

    wall0 = time.perf_counter()
    tire = Tire(spec.params)
    free_rolling(tire, spec.speed_mps, spec.load_N)
    heat = make_heat(tire, spec.thermal)
    initial = heat.temperatures_C() if heat is not None else None
    if heat is not None:
        heat.start(tire)
    work0 = (tire.energy.friction_J, tire.energy.body_damping_J)
    t0 = tire.t
    ts = np.asarray(spec.times_s)
    rig = TireTestRig(tire, spec.speed_mps, spec.load_N, slip=lambda t: float(np.interp(t - t0, ts, spec.slip)),
                      slip_angle=lambda t: float(np.interp(t - t0, ts, spec.slip_angle_rad)))
    temps: list[tuple[float, float, float, float]] = []
    T_fixed = spec.params.friction.temperature_C

    def after(t):
        if heat is not None:
            heat.after_advance(t, spec.output_dt_s)
            r = heat.ring
            temps.append((float(r.surface_C.mean()), float(r.surface_C.max()), float(r.bulk_C.mean()), r.carcass_C))
        else:
            temps.append((T_fixed,) * 4)

    res = rig.run(t0 + ts[-1], spec.output_dt_s, callback=after)
    if heat is not None:
        heat.flush(tire)
    T = np.array(temps)
    rows = np.column_stack([res.t_s - t0, res.slip, np.degrees(res.slip_angle_rad), res.mu_x, res.mu_y,
                            res.fz_N, T])
    summary = {"name": spec.name, "speed_mps": spec.speed_mps, "load_N": spec.load_N,
               "thermal": heat_summary(heat, initial, tire, work0), "loop": loop_figures(rows),
               "wall_time_s": time.perf_counter() - wall0, "tire_params": spec.params.to_dict()}
    return rows, summary


def loop_figures(rows: np.ndarray) -> dict | None:
    """For a slip raised to its peak and lowered again: mu_x on the way up and on the way down at
    slips 0.05, 0.1, 0.2, 0.5 of the way (means over +-0.01 of slip), and the loop's mean gap."""
    s, mu = rows[:, 1], rows[:, 3]
    k = int(np.argmax(np.abs(s)))
    if k in (0, len(s) - 1) or abs(s[-1]) > 0.5 * abs(s[k]):
        return None
    out = {"peak_slip": float(s[k]), "up": {}, "down": {}}
    gaps = []
    for frac in (0.05, 0.1, 0.2, 0.5):
        level = frac * s[k]
        up = np.abs(s[:k] - level) <= 0.01 * abs(s[k])
        dn = np.abs(s[k:] - level) <= 0.01 * abs(s[k])
        if np.any(up) and np.any(dn):
            a, b = float(np.mean(mu[:k][up])), float(np.mean(mu[k:][dn]))
            out["up"][f"{level:.3g}"], out["down"][f"{level:.3g}"] = a, b
            gaps.append(b - a)
    out["mean_down_minus_up"] = float(np.mean(gaps)) if gaps else None
    return out


def write_figure(path: Path, rows: np.ndarray, title: str) -> bool:
    """mu against slip (up, down) and the temperatures against time; False without matplotlib."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    k = int(np.argmax(np.abs(rows[:, 1])))
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    if np.ptp(rows[:, 1]) > 1e-6:  # a slip schedule: the loop
        a.plot(rows[:k + 1, 1], rows[:k + 1, 3], label="slip rising")
        a.plot(rows[k:, 1], rows[k:, 3], label="slip falling")
        a.set_xlabel("slip s"), a.set_ylabel("mu_x")
    else:  # a slip-angle schedule: mu_y against time
        a.plot(rows[:, 0], rows[:, 4], label="mu_y")
        a.set_xlabel("t (s)"), a.set_ylabel("mu_y")
    a.legend(), a.grid(alpha=0.3)
    for j, name in ((6, "surface (mean)"), (7, "surface (max)"), (8, "bulk"), (9, "carcass")):
        b.plot(rows[:, 0], rows[:, j], label=name)
    b.set_xlabel("t (s)"), b.set_ylabel("T (C)"), b.legend(), b.grid(alpha=0.3)
    fig.suptitle(title)
    tmp = path.with_name(f".{path.name}.tmp")
    fig.savefig(tmp, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    os.replace(tmp, path)  # atomic: a reader never sees half a figure
    return True


RUN = run_transient
CSV_NAME = "timeseries.csv"


def report(out: Path, name: str, spec: TransientSpec, rows: np.ndarray, summary: dict) -> str:
    """Writes transient.png beside the files `vehicle.run_main` wrote; the run's one-line report."""
    write_figure(out / "transient.png", rows, f"{spec.name or Path(name).stem}: {spec.speed_mps:g} m/s, {spec.load_N:g} N")
    th, loop = summary["thermal"], summary["loop"]
    temp = (f"surface {th['initial']['surface_C']:.1f} -> {th['final']['surface_C']:.1f} C (max "
            f"{th['final']['surface_max_C']:.1f})" if th["enabled"] else "heat off")
    gap = f", mu down - up {loop['mean_down_minus_up']:+.3f}" if loop and loop["mean_down_minus_up"] is not None else ""
    return f"{name}: {temp}{gap} -> {out}"
