"""`mjtire tir SCENARIO.toml --out tire.tir`: a Magic Formula 6.1 file fitted to mjtire's curves.

    mjtire tir SCENARIO.toml --out tire.tir [--set k=v ...] [--jobs N] [--dask ADDRESS] [--restart]

The scenario (top-level `kind = "tir"`, optional `name`, `description`) has
the shared tables `[tire]`, `[footprint]`, `[friction]` (`mjtire.scenario`)
and

    [tir]
    loads_N = [2000, 4000, 6000, 8000]
    nominal_load_N = 4000            # FNOMIN (default: the load nearest the loads' mean)
    speed_mps = 27.0                 # LONGVL
    slip = [...]                     # pure longitudinal sweep (mjtire's s, > 0 braking)
    slip_angle_deg = [...]           # pure lateral sweep (and M_z), at s = 0
    combined_slip = [...]            # combined sweep: combined_slip x combined_slip_angle_deg
    combined_slip_angle_deg = [...]
    camber_deg = [-4.0, 0.0, 4.0]    # camber sweep (mjtire sign, > 0 leaning left; 0 entries skipped)
    camber_slip_angle_deg = [...]    # its slip angles, both signs (camber makes F_y(alpha) asymmetric)
    settle = {...}                   # rig.SettleCriterion fields, as in a sweep
    free_shifts = false              # fit the shifts and asymmetry terms too (mjtire.fit_mf)
    scheduler = "processes"          # or "dask"; dask_address = "tcp://..."

Each sweep runs through `mjtire.sweep.run_sweep` (so it is journaled,
resumes, and runs with --jobs or on Dask) into
`<out stem>_sweeps/{pure_x,pure_y,combined,camber}` (camber only where
`camber_deg` has a non-zero entry: s = 0, every load, the non-zero cambers
at `camber_slip_angle_deg`).  The coefficients are fitted
by `mjtire.fit_mf.fit_mf61` and written to the .tir (`build_tir`).  Beside
it: `<stem>_fit.json` (residuals per load, RMS and max, F_x and F_y in units
of F_N and M_z in N m, and per camber and load over the pure-lateral
points; the stages; headline figures; wall time) and
`<stem>_fit.png` (mjtire's points over the fitted curves).

Conventions in the file: MF 6.1 (FITTYP = 61), ISO/TYDEX W axes (kappa = -s,
gamma = -camber: MF's gamma > 0 tilts the top of the wheel to the right seen
from behind, towards -y, and its camber thrust F_y < 0 (PKY6 < 0 in the
published file); mjtire's camber > 0 leans left, thrust F_y > 0);
CAMMIN/CAMMAX span the swept cambers (0 without a camber sweep, the camber
terms then 0); inflation pressure terms 0
(NOMPRES = INFLPRES = the tire's inflation, 220 kPa unless `[tire]
inflation_Pa`), rolling resistance and overturning moment 0, scaling factors 1.
A fit stage that does not converge is reported on stderr and the command
exits 2, with the .tir, the residuals and the sweeps kept.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .fit_mf import MFData, MFFit, fit_mf61, residuals_by_camber, residuals_by_load
from .io import write_json_atomic
from .magic_formula import MagicFormula
from .params import TireParams
from .scenario import ScenarioError, apply_overrides, check_keys, load_toml, number, number_list
from .tir import TirFile, write_tir

_TOP_KEYS = {"kind", "name", "description", "tire", "footprint", "friction", "tir"}
_TIR_KEYS = {"loads_N", "nominal_load_N", "speed_mps", "slip", "slip_angle_deg", "combined_slip",
             "combined_slip_angle_deg", "camber_deg", "camber_slip_angle_deg", "settle", "free_shifts", "scheduler",
             "dask_address"}
DEFAULTS = {
    "loads_N": [2000.0, 4000.0, 6000.0, 8000.0],
    "speed_mps": 27.0,
    "slip": [-0.15, -0.08, -0.04, -0.02, -0.01, 0.0, 0.01, 0.02, 0.03, 0.045, 0.06, 0.08, 0.12, 0.18, 0.3],
    "slip_angle_deg": [0.0, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0],
    "combined_slip": [0.02, 0.05, 0.1, 0.2],
    "combined_slip_angle_deg": [2.0, 4.0, 8.0],
    "camber_deg": [0.0],
    "camber_slip_angle_deg": [-8.0, -4.0, -2.0, -1.0, 0.0, 1.0, 2.0, 4.0, 8.0],
}
SWEEPS = ("pure_x", "pure_y", "combined", "camber")
"""The sweeps in their order; "camber" only with a non-zero camber."""


@dataclass(frozen=True)
class TirSpec:
    """A validated `kind = "tir"` scenario."""

    name: str
    description: str
    loads_N: tuple[float, ...]
    nominal_load_N: float
    speed_mps: float
    inflation_Pa: float
    free_shifts: bool
    sweeps: dict[str, Any]
    """name -> mjtire.sweep.SweepSpec"""
    params: TireParams = field(default_factory=TireParams)


def spec_from_dict(data: dict, base_dir: Path) -> TirSpec:
    from . import sweep

    if not isinstance(data, dict) or data.get("kind") != "tir":
        raise ScenarioError("kind", f"must be 'tir' for `mjtire tir`, got {data.get('kind')!r}")
    for key in data:
        if key not in _TOP_KEYS:
            raise ScenarioError(key, f"unknown key (known: {', '.join(sorted(_TOP_KEYS))})")
    t = {**DEFAULTS, **check_keys(data.get("tir"), _TIR_KEYS, "tir")}
    loads = number_list(t["loads_N"], "tir.loads_N", 1.0, 1e6)
    speed = number(t["speed_mps"], "tir.speed_mps", 0.1, 200.0)
    nominal = t.get("nominal_load_N")
    nominal = number(nominal, "tir.nominal_load_N", 1.0, 1e6) if nominal is not None else \
        min(loads, key=lambda L: abs(L - float(np.mean(loads))))
    free = t.get("free_shifts", False)
    if not isinstance(free, bool):
        raise ScenarioError("tir.free_shifts", f"must be true or false, got {free!r}")
    for key in ("slip", "slip_angle_deg", "combined_slip", "combined_slip_angle_deg", "camber_slip_angle_deg"):
        number_list(t[key], f"tir.{key}")
    cambers = [c for c in number_list(t["camber_deg"], "tir.camber_deg", -sweep.MAX_CAMBER_DEG, sweep.MAX_CAMBER_DEG)
               if c != 0.0]
    tire = data.get("tire") or {}
    lt = str(tire.get("size", "")).strip().upper().startswith("LT")
    inflation = tire.get("inflation_Pa") or (350.0e3 if lt else 220.0e3)  # as mjtire.params.tire_from_size
    common = {k: data[k] for k in ("tire", "footprint", "friction") if k in data}
    base_name = data.get("name", "tir")
    sw = {"speed_mps": speed, "load_N": loads, "stiffness": False}
    for key in ("settle", "scheduler", "dask_address"):
        if key in t:
            sw[key] = t[key]
    plans = {"pure_x": {"slip": t["slip"], "slip_angle_deg": 0.0},
             "pure_y": {"slip": 0.0, "slip_angle_deg": t["slip_angle_deg"]},
             "combined": {"slip": t["combined_slip"], "slip_angle_deg": t["combined_slip_angle_deg"]}}
    if cambers:
        plans["camber"] = {"slip": 0.0, "slip_angle_deg": t["camber_slip_angle_deg"], "camber_deg": cambers}
    sweeps = {}
    for name, plan in plans.items():
        d = {"kind": "sweep", "name": f"{base_name}_{name}", **common, "sweep": {**sw, **plan}}
        try:
            sweeps[name] = sweep.spec_from_dict(d, base_dir)
        except ScenarioError as exc:
            f = exc.field
            f = ("tir." + f.split(".", 1)[1]) if f.startswith("sweep.") else f
            raise ScenarioError(f, exc.problem) from None
    params = sweeps["pure_x"].params
    return TirSpec(base_name, data.get("description", ""), tuple(loads), nominal, speed, float(inflation), free,
                   sweeps, params)


def load_tir_scenario(path: str | Path, overrides: list[str] = ()) -> TirSpec:
    path = Path(path)
    return spec_from_dict(apply_overrides(load_toml(path), list(overrides)), path.resolve().parent)


def sweep_data(rows_by_sweep: dict[str, list[dict]]) -> MFData:
    """mjtire sweep rows -> MFData in MF signs (kappa = -s, alpha = theta, gamma = -camber; F and M_z
    as they are: the module docstring has the camber sign)."""
    rows = [r for name in SWEEPS for r in rows_by_sweep.get(name, [])]
    col = lambda k: np.array([float(r.get(k, 0.0)) for r in rows])  # noqa: E731
    return MFData.from_arrays(col("load_N"), -col("slip"), np.radians(col("slip_angle_deg")), col("Fx_N"),
                              col("Fy_N"), col("Mz_Nm"), -np.radians(col("camber_deg")))


# -- the .tir ----------------------------------------------------------------
_LONG = ["PCX1", "PDX1", "PDX2", "PDX3", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2", "PKX3", "PHX1", "PHX2",
         "PVX1", "PVX2", "PPX1", "PPX2", "PPX3", "PPX4", "RBX1", "RBX2", "RBX3", "RCX1", "REX1", "REX2", "RHX1"]
_OVER = [f"QSX{i}" for i in range(1, 15)] + ["PPMX1"]
_LAT = ["PCY1", "PDY1", "PDY2", "PDY3", "PEY1", "PEY2", "PEY3", "PEY4", "PEY5", "PKY1", "PKY2", "PKY3", "PKY4",
        "PKY5", "PKY6", "PKY7", "PHY1", "PHY2", "PVY1", "PVY2", "PVY3", "PVY4", "PPY1", "PPY2", "PPY3", "PPY4",
        "PPY5", "RBY1", "RBY2", "RBY3", "RBY4", "RCY1", "REY1", "REY2", "RHY1", "RHY2"] + [f"RVY{i}" for i in range(1, 7)]
_ROLL = [f"QSY{i}" for i in range(1, 9)]
_ALIGN = ["QBZ1", "QBZ2", "QBZ3", "QBZ4", "QBZ5", "QBZ9", "QBZ10", "QCZ1", "QDZ1", "QDZ2", "QDZ3", "QDZ4", "QDZ6",
          "QDZ7", "QDZ8", "QDZ9", "QDZ10", "QDZ11", "QEZ1", "QEZ2", "QEZ3", "QEZ4", "QEZ5", "QHZ1", "QHZ2", "QHZ3",
          "QHZ4", "PPZ1", "PPZ2", "SSZ1", "SSZ2", "SSZ3", "SSZ4"]
_SCALING = ["LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "LCY", "LMUY", "LEY", "LKY", "LHY", "LVY", "LTR",
            "LRES", "LXAL", "LYKA", "LVYKA", "LS", "LKYC", "LKZC", "LVMX", "LMX", "LMY", "LMP"]
COEFFICIENT_SECTIONS = {"LONGITUDINAL_COEFFICIENTS": _LONG, "OVERTURNING_COEFFICIENTS": _OVER,
                        "LATERAL_COEFFICIENTS": _LAT, "ROLLING_COEFFICIENTS": _ROLL, "ALIGNING_COEFFICIENTS": _ALIGN}


def build_tir(coeffs: dict[str, float], params: TireParams, *, speed_mps: float, inflation_Pa: float,
              loads_N: tuple[float, ...], slips: list[float], angles_deg: list[float],
              gammas_rad: list[float] = (0.0,)) -> TirFile:
    """A TNO/MF-Tyre 6.1 property file of the fitted coefficients and the tire's dimensions.

    Dimensions, inertia and vertical stiffness come from the mjtire tire
    (lattice masses as a belt ring and sidewalls; the radial spring);
    [STRUCTURAL] gives the lattice's lowest rotational and lateral modes
    (`mjtire.lattice.modes`), with the carcass stiffness m_belt (2 pi f)^2.
    The effective rolling radius coefficients are typical MF-Tyre values
    (BREFF 8.4, DREFF 0.27, FREFF 0.07), not fitted: mjtire does not model it.
    The valid ranges are those of the sweeps (`gammas_rad`: the cambers, MF sign).
    """
    from .lattice.layout import body_layout
    from .lattice.modes import lowest_mode

    lat = params.lattice
    R0 = lat.radius_m
    width = lat.tread_width_m
    t = TirFile()
    sec = t.set
    for k, v in (("FILE_TYPE", "tir"), ("FILE_VERSION", 3.0), ("FILE_FORMAT", "ASCII")):
        sec("MDI_HEADER", k, v)
    for k, v in (("LENGTH", "meter"), ("FORCE", "newton"), ("ANGLE", "radians"), ("MASS", "kg"), ("TIME", "second")):
        sec("UNITS", k, v)
    for k, v, c in (("FITTYP", 61, "Magic Formula version number"), ("TYRESIDE", "LEFT", ""),
                    ("LONGVL", speed_mps, "Nominal speed (of the mjtire sweeps)"),
                    ("VXLOW", 1.0, "Lower boundary of slip calculation"), ("ROAD_INCREMENT", 0.01, ""),
                    ("ROAD_DIRECTION", 1, ""), ("PROPERTY_FILE_FORMAT", "USER", ""), ("USER_SUB_ID", 815, ""),
                    ("N_TIRE_STATES", 4, ""), ("USE_MODE", 124, "Tyre use mode switch (ADAMS)"),
                    ("HMAX_LOCAL", 2.5e-4, ""), ("TIME_SWITCH_INTEG", 0.1, "")):
        sec("MODEL", k, v, c)
    side = lat.sidewall_height_m
    for k, v, c in (("UNLOADED_RADIUS", R0, "Free tyre radius"), ("WIDTH", width, "Nominal section width"),
                    ("ASPECT_RATIO", side / width, "Nominal aspect ratio"),
                    ("RIM_RADIUS", R0 - side, "Nominal rim radius"), ("RIM_WIDTH", 0.8 * width, "Rim width (0.8 W)")):
        sec("DIMENSION", k, v, c)
    sec("OPERATING_CONDITIONS", "INFLPRES", inflation_Pa, "Tyre inflation pressure")
    sec("OPERATING_CONDITIONS", "NOMPRES", inflation_Pa, "Nominal tyre inflation pressure")
    belt, sidewalls = lat.mass_tread_kg, lat.mass_sidewall_kg
    r_side = R0 - 0.5 * side
    for k, v, c in (("MASS", belt + sidewalls, "Tyre mass (mjtire lattice)"),
                    ("IXX", 0.5 * (belt * R0 ** 2 + sidewalls * r_side ** 2), "Diametral moment of inertia"),
                    ("IYY", belt * R0 ** 2 + sidewalls * r_side ** 2, "Polar moment of inertia"),
                    ("BELT_MASS", belt, ""), ("BELT_IXX", 0.5 * belt * R0 ** 2, ""), ("BELT_IYY", belt * R0 ** 2, ""),
                    ("GRAVITY", -9.81, "")):
        sec("INERTIA", k, v, c)
    for k, v, c in (("FNOMIN", coeffs["FNOMIN"], "Nominal wheel load"),
                    ("VERTICAL_STIFFNESS", params.radial_stiffness_N_per_m, "Tyre vertical stiffness"),
                    ("VERTICAL_DAMPING", params.radial_damping_Ns_per_m, "Tyre vertical damping"),
                    ("BREFF", 8.4, "typical value, not fitted"), ("DREFF", 0.27, "typical value, not fitted"),
                    ("FREFF", 0.07, "typical value, not fitted"), ("Q_RE0", 1.0, ""), ("Q_V1", 0.0, ""),
                    ("Q_V2", 0.0, ""), ("Q_FZ2", 0.0, ""), ("Q_FCX", 0.0, ""), ("Q_FCY", 0.0, ""), ("Q_CAM", 0.0, ""),
                    ("PFZ1", 0.0, ""), ("BOTTOM_OFFST", 0.01, ""), ("BOTTOM_STIFF", 2.0e6, "")):
        sec("VERTICAL", k, v, c)
    body = body_layout(lat)
    rot, latm = lowest_mode(body, 0), lowest_mode(body, 1)
    for k, v, c in (("LONGITUDINAL_STIFFNESS", belt * (2 * math.pi * rot.frequency_Hz) ** 2, "m_belt (2 pi f_windup)^2"),
                    ("LATERAL_STIFFNESS", belt * (2 * math.pi * latm.frequency_Hz) ** 2, "m_belt (2 pi f_lat)^2"),
                    ("FREQ_LAT", latm.frequency_Hz, "lattice lateral mode"),
                    ("FREQ_WINDUP", rot.frequency_Hz, "lattice rotational mode"),
                    ("DAMP_LAT", latm.damping_ratio, ""), ("DAMP_WINDUP", rot.damping_ratio, "")):
        sec("STRUCTURAL", k, v, c)
    for s_, k, v in (("VERTICAL_FORCE_RANGE", "FZMIN", 0.0), ("VERTICAL_FORCE_RANGE", "FZMAX", 1.25 * max(loads_N)),
                     ("LONG_SLIP_RANGE", "KPUMIN", -max(slips)), ("LONG_SLIP_RANGE", "KPUMAX", -min(slips)),
                     ("SLIP_ANGLE_RANGE", "ALPMIN", -math.radians(max(angles_deg))),
                     ("SLIP_ANGLE_RANGE", "ALPMAX", math.radians(max(angles_deg))),
                     ("INCLINATION_ANGLE_RANGE", "CAMMIN", min(0.0, *gammas_rad)),
                     ("INCLINATION_ANGLE_RANGE", "CAMMAX", max(0.0, *gammas_rad)),
                     ("INFLATION_PRESSURE_RANGE", "PRESMIN", inflation_Pa),
                     ("INFLATION_PRESSURE_RANGE", "PRESMAX", inflation_Pa)):
        sec(s_, k, v)
    for k in _SCALING:
        sec("SCALING_COEFFICIENTS", k, 1.0)
    for name, keys in COEFFICIENT_SECTIONS.items():
        for k in keys:
            sec(name, k, float(coeffs.get(k, 0.0)))
    return t


# -- headline figures ------------------------------------------------------------
def headline(mf: MagicFormula, loads_N) -> list[dict]:
    """Per load: peak mu_x, mu_y (D / F_z), slip stiffness BCD_x (N and per F_N), cornering stiffness (N/rad),
    and the camber stiffnesses dF_y/dgamma (N/rad) and dM_z/dgamma (N m/rad) at zero slip, MF sign
    (gamma > 0 top to the right: a real tire's F_y and M_z then fall, both negative)."""
    loads = np.asarray(loads_N, float)
    mux, muy = mf.peak_mu(loads)
    kx, ky = mf.slip_stiffness(loads), mf.cornering_stiffness(loads)
    kg, mg = mf.camber_stiffness(loads)
    return [{"load_N": float(L), "mu_x_peak": float(a), "mu_y_peak": float(b), "BCD_x_N": float(c),
             "BCD_x_per_FN": float(c / L), "C_alpha_N_per_rad": float(d), "K_gamma_N_per_rad": float(e),
             "Mz_gamma_Nm_per_rad": float(f)}
            for L, a, b, c, d, e, f in zip(loads, np.broadcast_to(mux, loads.shape), np.broadcast_to(muy, loads.shape),
                                           kx, ky, kg, mg)]


@dataclass
class TirResult:
    fit: MFFit
    residuals: list[dict]
    summary: dict


def run_tir(spec: TirSpec, out_path: str | Path, jobs: int | None = None, restart: bool = False,
            dask_address: str | None = None, progress: bool = True, figure: bool = True) -> TirResult:
    """The sweeps (resumable), the fit, and the files of the module docstring."""
    from .sweep import run_sweep

    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    work = out.with_name(out.stem + "_sweeps")
    t0 = time.perf_counter()
    rows = {}
    sweep_wall = {}
    names = [n for n in SWEEPS if n in spec.sweeps]
    for name in names:
        res = run_sweep(spec.sweeps[name], work / name, jobs=jobs, restart=restart, progress=progress,
                        dask_address=dask_address)
        rows[name] = res.rows
        sweep_wall[name] = res.summary["wall_time_s"]
    t_sweeps = time.perf_counter() - t0
    data = sweep_data(rows)
    R0 = spec.params.lattice.radius_m
    fit = fit_mf61(data, spec.nominal_load_N, R0, free_shifts=spec.free_shifts)
    px, py, cam = spec.sweeps["pure_x"], spec.sweeps["pure_y"], spec.sweeps.get("camber")
    tir = build_tir(fit.coefficients, spec.params, speed_mps=spec.speed_mps, inflation_Pa=spec.inflation_Pa,
                    loads_N=spec.loads_N, slips=list(px.slips) + list(spec.sweeps["combined"].slips),
                    angles_deg=list(py.slip_angles_deg) + list(cam.slip_angles_deg if cam else []),
                    gammas_rad=[-math.radians(c) for c in (cam.cambers_deg if cam else [0.0])])
    header = [f"Magic Formula 6.1 fitted by mjtire to its lattice tire ({spec.name})",
              f"loads {', '.join(f'{L:g}' for L in spec.loads_N)} N at {spec.speed_mps:g} m/s; "
              + (f"camber {', '.join(f'{c:g}' for c in cam.cambers_deg)} deg (mjtire sign; MF gamma = -camber), "
                 if cam else "camber terms 0 (not swept), ")
              + f"pressure terms 0, shifts {'fitted' if spec.free_shifts else '0 (symmetric tire)'}"]
    write_tir(out, tir, header)
    mf = MagicFormula.from_tir(out)
    residuals = residuals_by_load(mf, data)
    unsettled = sum(1 for name in names for r in rows[name] if not r["settled"])
    summary = {"name": spec.name, "description": spec.description, "tir": str(out),
               "nominal_load_N": spec.nominal_load_N, "speed_mps": spec.speed_mps, "fidelity_params": {
                   "lattice_nx": spec.params.lattice.nx, "lattice_ny_tread": spec.params.lattice.ny_tread,
                   "tread_n_slices": spec.params.tread.n_slices,
                   "tread_columns_per_block": spec.params.tread.columns_per_block,
                   "dt_s": spec.params.dt_s, "body_substeps": spec.params.body_substeps},
               "n_points": len(data), "n_unsettled": unsettled, "residuals": residuals,
               "residuals_by_camber": [{"camber_deg": round(-math.degrees(e["gamma_rad"]), 9) + 0.0, **e}
                                       for e in residuals_by_camber(mf, data)],
               "headline": headline(mf, spec.loads_N),
               "stages": [{"name": s.name, "coefficients": list(s.names), "cost": s.cost, "success": s.success,
                           "message": s.message, "n_points": s.n_points, "at_bounds": list(s.at_bounds)}
                          for s in fit.stages],
               "converged": fit.success, "sweep_wall_time_s": sweep_wall, "wall_time_s": time.perf_counter() - t0,
               "sweeps_wall_time_s": t_sweeps, "sweep_dirs": {n: str(work / n) for n in names}}
    if figure:
        try:
            from .tir_plot import overlay_figure

            summary["figure"] = str(overlay_figure([work / n for n in names], mf, out.with_name(out.stem + "_fit.png"),
                                                   title=f"{spec.name}: mjtire (points) and fitted MF 6.1 (lines)"))
        except ImportError:
            summary["figure"] = None  # matplotlib missing: the fit stands without its figure
    summary["wall_time_s"] = time.perf_counter() - t0
    write_json_atomic(out.with_name(out.stem + "_fit.json"), summary)
    return TirResult(fit, residuals, summary)


def tir_main(args) -> int:
    """The `mjtire tir` verb."""
    spec = load_tir_scenario(args.scenario, args.overrides or [])
    res = run_tir(spec, args.out, jobs=args.jobs, restart=bool(args.restart), dask_address=args.dask)
    s = res.summary
    worst = max(res.residuals, key=lambda e: max(e["Fx_rms_per_FN"], e["Fy_rms_per_FN"]))
    print(f"{args.out}: {s['n_points']} points ({s['n_unsettled']} not settled), fit RMS up to "
          f"Fx {max(e['Fx_rms_per_FN'] for e in res.residuals):.4f} F_N, Fy "
          f"{max(e['Fy_rms_per_FN'] for e in res.residuals):.4f} F_N, Mz "
          f"{max(e['Mz_rms_Nm'] for e in res.residuals):.2f} N m (worst load {worst['load_N']:g} N); "
          f"{s['wall_time_s']:.1f} s")
    bounded = [n for st in res.fit.stages for n in st.at_bounds]
    if bounded:
        print(f"note: {', '.join(bounded)} ended on their bounds (the Magic Formula's limit of these curves; "
              f"see {Path(args.out).stem}_fit.json)", file=sys.stderr)
    if not res.fit.success:
        failed = [st.name for st in res.fit.stages if not st.success]
        print(f"error: fit did not converge in stage(s) {', '.join(failed)}; {args.out} and "
              f"{Path(args.out).stem}_fit.json are written with the partial result", file=sys.stderr)
        return 2
    return 0
