"""Fit Magic Formula 6.1 coefficients to steady force data (scipy least squares).

    data = MFData.from_arrays(Fz, kappa, alpha, fx, fy, mz, gamma)   # N, -, rad, N, N, N m, rad (MF signs)
    fit = fit_mf61(data, fnomin_N=4000.0, unloaded_radius_m=0.316)
    fit.coefficients        # {NAME: value} for the .tir sections
    fit.stages              # per stage: names, cost, success, message

The stages follow the structure of the formula, each a `least_squares` over
the residuals of one output, normalised by the load (F / F_z for forces,
M_z / (F_z R0) for the moment) so that every load weighs alike:

1. F_x0 (points with alpha = 0): PCX1, PDX1-2, PEX1-4, PKX1-3;
2. F_y0 (kappa = 0): PCY1, PDY1-2, PEY1-2, PKY1, PKY2, PKY4;
3. M_z0 (kappa = 0, with F_y0 from 2): QBZ1-3, QCZ1, QDZ1-2, QEZ1-3;
4. combined F_x (kappa and alpha both non-zero): RBX1-2, RCX1, REX1-2;
5. combined F_y: RBY1-3, RCY1, REY1-2;
6. combined M_z: SSZ1-2;
7. F_y camber (kappa = 0, gamma != 0; the terms vanish at gamma = 0):
   PKY6-7 (camber stiffness), PVY3-4 (camber vertical shift), PEY4 (camber asymmetry of the curvature), PKY3 and PDY3 (the
   cornering stiffness and the friction with |gamma| and gamma^2), and with
   two or more camber magnitudes PKY5 and PEY5 (with one magnitude the data
   cannot say how they grow with gamma: fitted to mjtire's +-4 deg they ran
   to their bounds, which extrapolates wildly, so they stay 0);
8. M_z camber: QHZ3-4 (trail shift), QBZ4-5, QDZ3 (trail), QEZ5, QDZ8-9
   (residual torque), and with two or more camber magnitudes QDZ4 and
   QDZ10-11 (with one magnitude they are the same columns as QDZ3 and
   QDZ8-9: gamma^2 ~ |gamma|, gamma |gamma| ~ gamma).

Without `free_shifts` the horizontal and vertical shifts (PHX, PVX, PHY, PVY,
QHZ, RHX, RHY), the asymmetry terms PEY3 and QEZ4, the residual torque
(QDZ6-7, QBZ9-10) and the kappa-induced side force (RVY) are 0: a tire
whose footprint is symmetric about its rolling axis has none of them, and
fitting them to data from one side of the curve would only fit noise.
With `free_shifts=True` they are fitted too (the data must then hold both
signs of each slip).  The camber stages run where the data hold cambered
pure-lateral points (they need both signs of alpha, since camber makes the
curve asymmetric); the terms of load dependence (PKY5, PKY7, PVY4, QHZ4,
QDZ9, QDZ11) need two loads or more.  Inflation pressure terms and camber in F_x
(PDX3) and the combined weights (RBX3, RBY4, RVY3, SSZ3-4) are not fitted:
they stay 0.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from .magic_formula import MagicFormula


@dataclass(frozen=True)
class MFData:
    """Steady points in MF signs: load Fz (N), kappa (-), alpha (rad), F_x, F_y (N), M_z (N m),
    camber gamma (rad, > 0 top of the wheel to the right seen from behind: ISO / TYDEX W)."""

    Fz: np.ndarray
    kappa: np.ndarray
    alpha: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    mz: np.ndarray
    gamma: np.ndarray

    @classmethod
    def from_arrays(cls, Fz, kappa, alpha, fx, fy, mz, gamma=0.0) -> MFData:
        arrs = np.broadcast_arrays(*(np.asarray(v, float).ravel() for v in (Fz, kappa, alpha, fx, fy, mz, gamma)))
        return cls(*(a.copy() for a in arrs))

    def subset(self, mask) -> MFData:
        return MFData(*(getattr(self, f)[mask] for f in ("Fz", "kappa", "alpha", "fx", "fy", "mz", "gamma")))

    def __len__(self) -> int:
        return len(self.Fz)

    @property
    def pure_x(self):
        return (self.alpha == 0.0) & (self.gamma == 0.0)

    @property
    def pure_y(self):
        return (self.kappa == 0.0) & (self.gamma == 0.0)

    @property
    def combined(self):
        return (self.alpha != 0.0) & (self.kappa != 0.0) & (self.gamma == 0.0)

    @property
    def cambered_y(self):
        """Pure lateral points with camber (kappa = 0, gamma != 0)."""
        return (self.kappa == 0.0) & (self.gamma != 0.0)


@dataclass(frozen=True)
class Stage:
    name: str
    names: tuple[str, ...]
    cost: float
    success: bool
    message: str
    n_points: int
    at_bounds: tuple[str, ...] = ()
    """Coefficients that ended on a bound: the formula's limit of what the data ask for."""


@dataclass
class MFFit:
    coefficients: dict[str, float]
    stages: list[Stage] = field(default_factory=list)

    @property
    def success(self) -> bool:
        return all(s.success for s in self.stages)

    def model(self) -> MagicFormula:
        return MagicFormula(self.coefficients)


# (name, start, lower, upper); starts of the slopes and peaks are replaced by data estimates
_FX0 = [("PCX1", 1.6, 1.0, 3.0), ("PDX1", 1.0, 0.1, 3.0), ("PDX2", 0.0, -1.0, 1.0), ("PEX1", 0.0, -10.0, 1.0),
        ("PEX2", 0.0, -5.0, 5.0), ("PEX3", 0.0, -5.0, 5.0), ("PEX4", 0.0, -1.0, 1.0), ("PKX1", 20.0, 1.0, 200.0),
        ("PKX2", 0.0, -50.0, 50.0), ("PKX3", 0.0, -3.0, 3.0)]
_FX0_SHIFTS = [("PHX1", 0.0, -0.05, 0.05), ("PHX2", 0.0, -0.05, 0.05), ("PVX1", 0.0, -0.5, 0.5),
               ("PVX2", 0.0, -0.5, 0.5)]
_FY0 = [("PCY1", 1.3, 1.0, 3.0), ("PDY1", 1.0, 0.1, 3.0), ("PDY2", 0.0, -1.0, 1.0), ("PEY1", 0.0, -10.0, 1.0),
        ("PEY2", 0.0, -5.0, 5.0), ("PKY1", -20.0, -200.0, -0.1), ("PKY2", 2.0, 0.1, 20.0), ("PKY4", 2.0, 1.01, 4.0)]
_FY0_SHIFTS = [("PEY3", 0.0, -2.0, 2.0), ("PHY1", 0.0, -0.05, 0.05), ("PHY2", 0.0, -0.05, 0.05),
               ("PVY1", 0.0, -0.5, 0.5), ("PVY2", 0.0, -0.5, 0.5)]
_MZ0 = [("QBZ1", 10.0, 0.1, 100.0), ("QBZ2", 0.0, -50.0, 50.0), ("QBZ3", 0.0, -50.0, 50.0), ("QCZ1", 1.2, 0.5, 3.0),
        ("QDZ1", 0.1, -1.0, 1.0), ("QDZ2", 0.0, -1.0, 1.0), ("QEZ1", 0.0, -20.0, 1.0), ("QEZ2", 0.0, -20.0, 20.0),
        ("QEZ3", 0.0, -20.0, 20.0)]
_MZ0_SHIFTS = [("QEZ4", 0.0, -5.0, 5.0), ("QHZ1", 0.0, -0.05, 0.05), ("QHZ2", 0.0, -0.05, 0.05),
               ("QDZ6", 0.0, -0.5, 0.5), ("QDZ7", 0.0, -0.5, 0.5), ("QBZ9", 0.0, -500.0, 500.0),
               ("QBZ10", 0.0, -100.0, 100.0)]
_FXC = [("RBX1", 10.0, 0.1, 200.0), ("RBX2", 5.0, -200.0, 200.0), ("RCX1", 1.0, 0.3, 3.0), ("REX1", 0.0, -20.0, 1.0),
        ("REX2", 0.0, -20.0, 20.0)]
_FXC_SHIFTS = [("RHX1", 0.0, -0.2, 0.2)]
_FYC = [("RBY1", 10.0, 0.1, 200.0), ("RBY2", 5.0, -200.0, 200.0), ("RBY3", 0.0, -0.5, 0.5), ("RCY1", 1.0, 0.3, 3.0),
        ("REY1", 0.0, -20.0, 1.0), ("REY2", 0.0, -20.0, 20.0)]
_FYC_SHIFTS = [("RHY1", 0.0, -0.2, 0.2), ("RHY2", 0.0, -0.2, 0.2), ("RVY1", 0.0, -1.0, 1.0),
               ("RVY2", 0.0, -1.0, 1.0), ("RVY4", 0.0, -200.0, 200.0), ("RVY5", 1.9, -10.0, 10.0),
               ("RVY6", 0.0, -50.0, 50.0)]
_MZC = [("SSZ1", 0.0, -1.0, 1.0), ("SSZ2", 0.0, -1.0, 1.0)]
# camber terms: (name, start, lower, upper, needs: "load" = two loads or more, "mag" = two |gamma| or more)
_FYG = [("PKY6", 0.0, -20.0, 20.0, ""), ("PKY7", 0.0, -20.0, 20.0, "load"), ("PVY3", 0.0, -5.0, 5.0, ""),
        ("PVY4", 0.0, -5.0, 5.0, "load"), ("PEY4", 0.0, -100.0, 100.0, ""), ("PKY3", 0.0, -5.0, 5.0, ""),
        ("PDY3", 0.0, -50.0, 50.0, ""), ("PKY5", 0.0, -200.0, 200.0, "mag"), ("PEY5", 0.0, -500.0, 500.0, "mag")]
_MZG = [("QHZ3", 0.0, -2.0, 2.0, ""), ("QHZ4", 0.0, -2.0, 2.0, "load"), ("QBZ4", 0.0, -50.0, 50.0, ""),
        ("QBZ5", 0.0, -50.0, 50.0, ""), ("QDZ3", 0.0, -50.0, 50.0, ""), ("QEZ5", 0.0, -50.0, 50.0, ""),
        ("QDZ8", 0.0, -10.0, 10.0, ""), ("QDZ9", 0.0, -10.0, 10.0, "load"), ("QDZ4", 0.0, -200.0, 200.0, "mag"),
        ("QDZ10", 0.0, -50.0, 50.0, "mag"), ("QDZ11", 0.0, -50.0, 50.0, "mag")]


def _camber_spec(spec, n_loads: int, n_magnitudes: int):
    """The camber terms the data can tell apart (module docstring, stages 7-8)."""
    ok = {"": True, "load": n_loads >= 2, "mag": n_magnitudes >= 2}
    return [s[:4] for s in spec if ok[s[4]]]


def _stage(name: str, spec, base: dict[str, float], residual: Callable[[MagicFormula], np.ndarray],
           n_points: int, starts: dict[str, float] | None = None,
           variants: tuple[dict[str, float], ...] = ({},)) -> tuple[dict[str, float], Stage]:
    """Least squares over the coefficients in `spec`, the others held at `base`.

    One run from each start (`starts` updated by each of `variants`, since the
    curvature factors have local minima); the lowest cost wins."""
    names = [s[0] for s in spec]
    lo = np.array([s[2] for s in spec])
    hi = np.array([s[3] for s in spec])
    coeffs = dict(base)

    def f(x):
        coeffs.update(zip(names, x))
        r = residual(MagicFormula(coeffs))
        return np.where(np.isfinite(r), r, 10.0)

    best = None
    for v in variants:
        s0 = {**(starts or {}), **v}
        x0 = np.array([s0.get(s[0], s[1]) for s in spec], float)
        x0 = np.clip(x0, lo + 1e-9 * (hi - lo), hi - 1e-9 * (hi - lo))
        res = least_squares(f, x0, bounds=(lo, hi), x_scale="jac", xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=500)
        if best is None or res.cost < best.cost:
            best = res
    coeffs.update(zip(names, best.x))
    tol = 1e-6 * (hi - lo)
    at = tuple(n for n, x, a, b, t in zip(names, best.x, lo, hi, tol) if x - a < t or b - x < t)
    return coeffs, Stage(name, tuple(names), float(best.cost), bool(best.success), str(best.message), n_points, at)


_E_STARTS = ({}, {"PEX4": 0.5, "PEX1": 0.3}, {"PEX4": -0.5, "PEX1": 0.3}, {"PCX1": 1.3, "PEX1": -0.5})


def _slope_estimate(x, y, xmax):
    """Slope of y(x) through the origin from the points with 0 < |x| <= xmax (None if none)."""
    m = (np.abs(x) > 0) & (np.abs(x) <= xmax)
    if not np.any(m):
        return None
    return float(np.sum(x[m] * y[m]) / np.sum(x[m] ** 2))


def fit_mf61(data: MFData, fnomin_N: float, unloaded_radius_m: float, free_shifts: bool = False,
             base: dict[str, float] | None = None) -> MFFit:
    """Fit the stages of the module docstring; stages without data keep their coefficients at 0
    (the combined weights then stay 1: RBX1 = RBY1 = 0 gives G = 1)."""
    coeffs: dict[str, float] = {"FNOMIN": float(fnomin_N), "UNLOADED_RADIUS": float(unloaded_radius_m)}
    coeffs.update(base or {})
    fit = MFFit(coeffs)
    R0 = unloaded_radius_m

    px = data.subset(data.pure_x)
    if len(px) >= 4 and np.ptp(px.kappa) > 0:
        spec = _FX0 + (_FX0_SHIFTS if free_shifts else [])
        near = np.abs(px.Fz - fnomin_N) == np.min(np.abs(px.Fz - fnomin_N))
        k_est = _slope_estimate(px.kappa[near], px.fx[near] / px.Fz[near], 0.02)
        starts = {"PDX1": float(np.max(np.abs(px.fx[near] / px.Fz[near])))}
        if k_est and k_est > 0:
            starts["PKX1"] = k_est
        coeffs, st = _stage("Fx0", spec, coeffs, lambda mf: (mf.evaluate(px.Fz, px.kappa, px.alpha, combined=False).fx_N
                                                           - px.fx) / px.Fz, len(px), starts, _E_STARTS)
        fit.stages.append(st)

    py = data.subset(data.pure_y)
    if len(py) >= 4 and np.ptp(py.alpha) > 0:
        spec = _FY0 + (_FY0_SHIFTS if free_shifts else [])
        near = np.abs(py.Fz - fnomin_N) == np.min(np.abs(py.Fz - fnomin_N))
        a_est = _slope_estimate(np.tan(py.alpha[near]), py.fy[near] / py.Fz[near], np.tan(np.radians(1.5)))
        starts = {"PDY1": float(np.max(np.abs(py.fy[near] / py.Fz[near])))}
        if a_est and a_est < 0:
            # K_y,alpha / F_z0 at the nominal load is PKY1 sin(PKY4 atan(1 / PKY2)) ~ 0.84 PKY1 at the starts
            starts["PKY1"] = a_est * float(np.mean(py.Fz[near])) / fnomin_N / np.sin(2.0 * np.arctan(0.5))
        coeffs, st = _stage("Fy0", spec, coeffs, lambda mf: (mf.evaluate(py.Fz, py.kappa, py.alpha, combined=False).fy_N
                                                           - py.fy) / py.Fz, len(py), starts)
        fit.stages.append(st)
        spec = _MZ0 + (_MZ0_SHIFTS if free_shifts else [])
        trail = -py.mz[near] / np.where(np.abs(py.fy[near]) > 1e-9, py.fy[near], np.nan)
        small = np.abs(py.alpha[near]) <= np.radians(2.0)
        starts = {}
        if np.any(small & np.isfinite(trail)):
            t0 = float(np.nanmedian(trail[small]))
            starts["QDZ1"] = t0 / R0
        coeffs, st = _stage("Mz0", spec, coeffs, lambda mf: (mf.evaluate(py.Fz, py.kappa, py.alpha, combined=False).mz_Nm
                                                           - py.mz) / (py.Fz * R0), len(py), starts)
        fit.stages.append(st)

    pc = data.subset(data.combined)
    if len(pc) >= 4:
        coeffs, st = _stage("Fx combined", _FXC + (_FXC_SHIFTS if free_shifts else []), coeffs,
                            lambda mf: (mf.evaluate(pc.Fz, pc.kappa, pc.alpha).fx_N - pc.fx) / pc.Fz, len(pc))
        fit.stages.append(st)
        coeffs, st = _stage("Fy combined", _FYC + (_FYC_SHIFTS if free_shifts else []), coeffs,
                            lambda mf: (mf.evaluate(pc.Fz, pc.kappa, pc.alpha).fy_N - pc.fy) / pc.Fz, len(pc))
        fit.stages.append(st)
        coeffs, st = _stage("Mz combined", _MZC, coeffs,
                            lambda mf: (mf.evaluate(pc.Fz, pc.kappa, pc.alpha).mz_Nm - pc.mz) / (pc.Fz * R0), len(pc))
        fit.stages.append(st)
    pg = data.subset(data.cambered_y)
    if len(pg) >= 4 and np.ptp(pg.alpha) > 0:
        n_loads = len(set(np.round(pg.Fz, 6).tolist()))
        n_mag = len(set(np.round(np.abs(pg.gamma), 9).tolist()))

        # the camber terms vanish at gamma = 0, so the cambered points alone decide them
        def fy_res(mf):
            return (mf.evaluate(pg.Fz, pg.kappa, pg.alpha, pg.gamma, combined=False).fy_N - pg.fy) / pg.Fz

        def mz_res(mf):
            return (mf.evaluate(pg.Fz, pg.kappa, pg.alpha, pg.gamma, combined=False).mz_Nm - pg.mz) / (pg.Fz * R0)

        near = np.abs(pg.Fz - fnomin_N) == np.min(np.abs(pg.Fz - fnomin_N))
        small = near & (pg.alpha == 0.0)
        starts = {}
        if np.any(small):
            # F_y(alpha = 0) ~ K_y,gamma0 sin(gamma) = F_z PKY6 sin(gamma) near the nominal load
            starts["PKY6"] = float(np.sum(pg.fy[small] / pg.Fz[small] * np.sin(pg.gamma[small]))
                                   / np.sum(np.sin(pg.gamma[small]) ** 2))
        coeffs, st = _stage("Fy camber", _camber_spec(_FYG, n_loads, n_mag), coeffs, fy_res, len(pg), starts,
                            ({}, {"PVY3": 0.5 * starts.get("PKY6", 0.0)}))
        fit.stages.append(st)
        coeffs, st = _stage("Mz camber", _camber_spec(_MZG, n_loads, n_mag), coeffs, mz_res, len(pg))
        fit.stages.append(st)
    fit.coefficients = coeffs
    return fit


def residuals_by_load(mf: MagicFormula, data: MFData) -> list[dict]:
    """Per load: RMS and max |error| of F_x, F_y (in units of F_N) and M_z (N m), over all points."""
    r = mf.evaluate(data.Fz, data.kappa, data.alpha, data.gamma)
    return [_errors(r, data, np.isclose(data.Fz, load), {"load_N": float(load)})
            for load in sorted(set(np.round(data.Fz, 6).tolist()))]


def residuals_by_camber(mf: MagicFormula, data: MFData) -> list[dict]:
    """Per camber gamma (rad, MF sign) and load: the errors of `residuals_by_load` over the
    pure-lateral points (kappa = 0) at that camber."""
    r = mf.evaluate(data.Fz, data.kappa, data.alpha, data.gamma)
    out = []
    for g in sorted(set(np.round(data.gamma, 12).tolist())):
        for load in sorted(set(np.round(data.Fz, 6).tolist())):
            m = np.isclose(data.gamma, g, rtol=0.0, atol=1e-12) & np.isclose(data.Fz, load) & (data.kappa == 0.0)
            if m.any():
                out.append(_errors(r, data, m, {"gamma_rad": float(g), "load_N": float(load)}))
    return out


def _errors(r, data: MFData, m, entry: dict) -> dict:
    entry = {**entry, "n_points": int(m.sum())}
    load = entry["load_N"]
    for key, model, meas, scale in (("Fx", r.fx_N, data.fx, load), ("Fy", r.fy_N, data.fy, load),
                                    ("Mz", r.mz_Nm, data.mz, 1.0)):
        e = (model[m] - meas[m]) / scale
        unit = "per_FN" if scale != 1.0 else "Nm"
        entry[f"{key}_rms_{unit}"] = float(np.sqrt(np.mean(e ** 2)))
        entry[f"{key}_max_{unit}"] = float(np.max(np.abs(e)))
    return entry
