"""The parking (bore) moment: a wheel steered at standstill (`kind = "parking"`).

    mjtire run scenarios/parking.toml --out DIR [--set key=value ...]

The wheel stands (v_c = 0, Omega = 0) under `load_N` and is steered about
the road normal at `steer_rate_degps` from 0 to `steer_max_deg`: each
tread column slips by omega_n (-y, x) (MODEL.md section 9), the footprint
twists, and the moment on the rim builds with the steer angle until the
whole footprint slides; it then saturates at the bore torque of a rigid
footprint sliding on the branches at the speed omega_n r of each point
(`rigid_bore_torque_Nm`: uniform pressure over the footprint's rectangle or
ellipse, hot or cold as the slid distance says).  Besides the shared tables
(`mjtire.scenario`) a parking scenario has

    [parking]
    load_N = 4000.0          # > 0
    steer_rate_degps = 20.0  # > 0, at most 360
    steer_max_deg = 15.0     # > 0, at most 90
    output_dt_s = 0.001

Outputs (atomic): `parking.csv` (t_s, steer_deg, Mz_Nm, bore_Nm = -Mz_Nm,
sliding_fraction) and `summary.json` (the saturated bore torque: the mean
over the last 10 % of the ramp; the rigid footprint's closed form; the
torsional stiffness dM/dpsi over the first 0.2 deg; the resolved scenario).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .params import TireParams
from .scenario import check_keys, number, tire_params

COLUMNS = ["t_s", "steer_deg", "Mz_Nm", "bore_Nm", "sliding_fraction"]
_TOP = {"kind", "name", "description", "tire", "footprint", "friction", "parking"}


@dataclass(frozen=True)
class ParkingSpec:
    params: TireParams
    load_N: float
    steer_rate_radps: float
    steer_max_rad: float
    output_dt_s: float
    name: str = ""


def spec_from_dict(data: dict[str, Any], base_dir: Path) -> ParkingSpec:
    check_keys(data, _TOP, "scenario")
    pk = check_keys(data.get("parking"), {"load_N", "steer_rate_degps", "steer_max_deg", "output_dt_s"}, "parking")
    load = number(pk.get("load_N", 4000.0), "parking.load_N", 1.0, 2e5)
    rate = number(pk.get("steer_rate_degps", 20.0), "parking.steer_rate_degps", 1e-3, 360.0)
    smax = number(pk.get("steer_max_deg", 15.0), "parking.steer_max_deg", 1e-3, 90.0)
    odt = number(pk.get("output_dt_s", 1e-3), "parking.output_dt_s", 1e-4, 0.1)
    return ParkingSpec(tire_params(data, base_dir), load, math.radians(rate), math.radians(smax), odt,
                       str(data.get("name", "")))


def rigid_bore_torque_Nm(tire, load_N: float, spin_radps: float, slid_m: float = math.inf, n: int = 200) -> float:
    """Bore torque (N m, > 0) of a rigid footprint turning at spin_radps on the
    road: uniform pressure over the footprint's outline (the tire's rows'
    half lengths), each point sliding at |spin| r with mu(v, slid) of the law
    at the footprint's nominal pressure, the moment of mu p r over the area."""
    fp = tire.footprint
    law = tire.friction.at_pressure(fp.pressure_Pa)
    half = fp.half_lengths_m(load_N)
    ys = fp.row_y_m
    dy = fp.row_width_m
    area = 0.0
    moment = 0.0
    for j, a in enumerate(half):
        if a <= 0 or fp.cover[j] <= 0:
            continue
        x = (np.arange(n) + 0.5) / n * 2 * a - a
        # The row band's sub-strips, so that r varies across it too.
        for yk in ys[j] + dy * ((np.arange(8) + 0.5) / 8 - 0.5):
            r = np.hypot(x, yk)
            dA = (2 * a / n) * (dy * fp.cover[j] / 8)
            moment += float(np.sum(law.mu(abs(spin_radps) * r, slid_m) * r)) * dA
            area += n * dA
    return load_N / area * moment


def run_parking(spec: ParkingSpec) -> tuple[np.ndarray, dict]:
    from .tire import Tire, WheelState

    wall0 = time.perf_counter()
    tire = Tire(spec.params)
    t_end = spec.steer_max_rad / spec.steer_rate_radps
    n = max(int(round(t_end / spec.output_dt_s)), 1)
    rows = np.zeros((n, len(COLUMNS)))
    wheel = WheelState(0.0, 0.0, 0.0, spec.load_N, spin_radps=spec.steer_rate_radps)
    for k in range(n):
        tire.synchronize(tire.t, wheel)
        f = tire.advance(spec.output_dt_s)
        rows[k] = (tire.t, math.degrees(spec.steer_rate_radps * tire.t), f.mz_Nm, -f.mz_Nm, tire.sliding_fraction)
    last = rows[int(0.9 * n):]
    bore = float(np.mean(last[:, 3]))
    early = rows[rows[:, 1] <= 0.2]
    stiff = float(np.polyfit(np.radians(early[:, 1]), early[:, 3], 1)[0]) if len(early) >= 3 else None
    rigid = rigid_bore_torque_Nm(tire, spec.load_N, spec.steer_rate_radps)
    summary = {"name": spec.name, "load_N": spec.load_N, "steer_rate_degps": math.degrees(spec.steer_rate_radps),
               "steer_max_deg": math.degrees(spec.steer_max_rad), "bore_torque_Nm": bore,
               "rigid_bore_torque_Nm": rigid, "bore_over_rigid": bore / rigid,
               "torsional_stiffness_Nm_per_rad": stiff, "sliding_fraction_end": float(rows[-1, 4]),
               "wall_time_s": time.perf_counter() - wall0, "tire_params": spec.params.to_dict()}
    return rows, summary


RUN = run_parking
CSV_NAME = "parking.csv"


def report(out: Path, name: str, spec: ParkingSpec, rows: np.ndarray, summary: dict) -> str:
    """The run's one-line report (`vehicle.run_main` writes the files)."""
    return (f"{name}: bore torque {summary['bore_torque_Nm']:.1f} N m at {summary['steer_max_deg']:.1f} deg "
            f"(rigid sliding footprint {summary['rigid_bore_torque_Nm']:.1f} N m), torsional stiffness "
            f"{(summary['torsional_stiffness_Nm_per_rad'] or 0.0):.0f} N m/rad -> {out}")
