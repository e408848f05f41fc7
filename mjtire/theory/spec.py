"""The branches SPEC (TOML) -> roughness, modulus, theory and conditions.

Sections (SI units; temperatures in C)::

    [road]        kind = "self_affine" (H, h_rms_m, q0_per_m, q1_per_m, qr_per_m)
                  | "table" (path [, q1_per_m]) | "profile_1d" / "profile_2d" (path, dx_m [, q1_per_m])
    [compound]    kind = "prony_spectrum" (E_rubbery_Pa, E_glassy_Pa, E_knee_Pa, log10_tau_knee,
                  alpha_glass, alpha_tail, log10_tau_max) | "prony" (E_inf_Pa, E_i_Pa, tau_i_s)
                  | "dma" (path: omega [rad/s], E' [Pa], E'' [Pa] at T_ref)
    [compound.shift]    kind = "wlf" (T_ref_C, C1, C2_K) | "arrhenius" (T_ref_C, Ea_J_per_mol)
                        | "wlf_arrhenius" (T_ref_C, T_cross_C, C1, C2_K)
    [compound.thermal]  rho_kg_m3, cv_J_kgK, Dth_m2_s (optional)
    [conditions]  temperatures_C (list), pressure_Pa, [pressures_Pa (list: branches over
                  the nominal pressure, written with a p_Pa column)], v_min_mps, v_max_mps, n_v, [nu]
    [numerics]    n_q, n_phi (optional)

Relative paths are taken from the spec file's folder. Every problem is raised
as :class:`SpecError` with the dotted field name.
"""
from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass

import numpy as np

from . import modulus as _mod
from . import roughness as _rough
from .friction import FrictionTheory, Thermal

__all__ = ["SpecError", "BranchSpec", "load_spec", "parse_spec"]


class SpecError(ValueError):
    """A bad spec; ``str()`` is ``'<field>: <problem>'``."""

    def __init__(self, field: str, problem: str):
        super().__init__(f"{field}: {problem}")
        self.field = field
        self.problem = problem


@dataclass(frozen=True)
class BranchSpec:
    roughness: object
    modulus: object
    thermal: Thermal
    temperatures_C: tuple
    pressure_Pa: float
    v_mps: np.ndarray
    nu: float = 0.5
    n_q: int = 120
    n_phi: int = 16
    pressures_Pa: tuple | None = None
    """Nominal pressures (Pa, increasing) of branches over pressure; None: `pressure_Pa` only."""

    def theory(self, pressure_Pa: float | None = None) -> FrictionTheory:
        p = self.pressure_Pa if pressure_Pa is None else float(pressure_Pa)
        return FrictionTheory(self.roughness, self.modulus, p, self.nu, self.thermal,
                              n_q=self.n_q, n_phi=self.n_phi)


def _num(d: dict, key: str, where: str, default=None, positive=False, integer=False):
    if key not in d:
        if default is None:
            raise SpecError(f"{where}.{key}", "missing")
        return default
    x = d[key]
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise SpecError(f"{where}.{key}", f"must be a number, got {x!r}")
    if not math.isfinite(float(x)):
        raise SpecError(f"{where}.{key}", "must be finite")
    if positive and not x > 0:
        raise SpecError(f"{where}.{key}", f"must be positive, got {x!r}")
    if integer:
        if int(x) != x:
            raise SpecError(f"{where}.{key}", "must be an integer")
        return int(x)
    return float(x)


def _section(d: dict, key: str, where: str = "") -> dict:
    name = f"{where}.{key}" if where else key
    if key not in d:
        raise SpecError(name, "missing section")
    if not isinstance(d[key], dict):
        raise SpecError(name, "must be a table")
    return d[key]


def _path(d, where, base):
    p = d.get("path")
    if not isinstance(p, str):
        raise SpecError(f"{where}.path", "missing or not a string")
    p = p if os.path.isabs(p) else os.path.join(base, p)
    if not os.path.isfile(p):
        raise SpecError(f"{where}.path", f"no such file {p!r}")
    return p


def _wrap(where, fn):
    try:
        obj = fn()
        if hasattr(obj, "validate"):
            obj.validate()
        return obj
    except SpecError:
        raise
    except ValueError as e:
        msg = str(e)
        field, _, problem = msg.partition(": ")
        if problem:
            raise SpecError(f"{where}.{field}", problem) from None
        raise SpecError(where, msg) from None


def parse_spec(data: dict, base_dir: str = ".") -> BranchSpec:
    road = _section(data, "road")
    kind = road.get("kind", "self_affine")
    if kind == "self_affine":
        qr = road.get("qr_per_m")
        rough = _wrap("road", lambda: _rough.SelfAffineRoughness(
            _num(road, "H", "road"), _num(road, "h_rms_m", "road", positive=True),
            _num(road, "q0_per_m", "road", positive=True), _num(road, "q1_per_m", "road", positive=True),
            None if qr is None else _num(road, "qr_per_m", "road", positive=True)))
    elif kind in ("table", "profile_1d", "profile_2d"):
        p = _path(road, "road", base_dir)
        q1 = road.get("q1_per_m")
        q1 = None if q1 is None else _num(road, "q1_per_m", "road", positive=True)
        if kind == "table":
            rough = _wrap("road", lambda: _rough.load_table(p, q1))
        else:
            dx = _num(road, "dx_m", "road", positive=True)
            h = np.loadtxt(p, delimiter="," if p.endswith(".csv") else None, comments="#")
            if kind == "profile_1d":
                rough = _wrap("road", lambda: _rough.from_profile_1d(np.ravel(h), dx, q1_per_m=q1))
            else:
                rough = _wrap("road", lambda: _rough.from_profile_2d(np.atleast_2d(h), dx, q1_per_m=q1))
    else:
        raise SpecError("road.kind", f"unknown kind {kind!r} (self_affine, table, profile_1d, profile_2d)")

    comp = _section(data, "compound")
    sh = _section(comp, "shift", "compound")
    skind = sh.get("kind", "wlf")
    if skind == "wlf":
        shift = _wrap("compound.shift", lambda: _mod.WLFShift(_num(sh, "T_ref_C", "compound.shift"),
                                                              _num(sh, "C1", "compound.shift", 17.44),
                                                              _num(sh, "C2_K", "compound.shift", 51.6)))
    elif skind == "arrhenius":
        shift = _wrap("compound.shift", lambda: _mod.ArrheniusShift(_num(sh, "T_ref_C", "compound.shift"),
                                                                    _num(sh, "Ea_J_per_mol", "compound.shift")))
    elif skind == "wlf_arrhenius":
        shift = _wrap("compound.shift", lambda: _mod.WLFArrheniusShift(_num(sh, "T_ref_C", "compound.shift"),
                                                                       _num(sh, "T_cross_C", "compound.shift"),
                                                                       _num(sh, "C1", "compound.shift", 17.44),
                                                                       _num(sh, "C2_K", "compound.shift", 51.6)))
    else:
        raise SpecError("compound.shift.kind", f"unknown kind {skind!r} (wlf, arrhenius, wlf_arrhenius)")
    ckind = comp.get("kind", "prony_spectrum")
    w = "compound"
    if ckind == "prony_spectrum":
        Er = _num(comp, "E_rubbery_Pa", w, positive=True)
        Eg = _num(comp, "E_glassy_Pa", w, positive=True)
        Ek = _num(comp, "E_knee_Pa", w, positive=True)
        if not Er < Ek < Eg:
            raise SpecError("compound.E_knee_Pa", "need E_rubbery_Pa < E_knee_Pa < E_glassy_Pa")
        a1 = _num(comp, "alpha_glass", w, positive=True)
        a2 = _num(comp, "alpha_tail", w, positive=True)
        lk = _num(comp, "log10_tau_knee", w)
        lm = _num(comp, "log10_tau_max", w)
        if not lm > lk:
            raise SpecError("compound.log10_tau_max", "must exceed log10_tau_knee")
        mod = _wrap(w, lambda: _mod.prony_from_spectrum(Er, Eg, Ek, lk, a1, a2, lm, shift))
    elif ckind == "prony":
        for key in ("E_i_Pa", "tau_i_s"):
            if not isinstance(comp.get(key), list):
                raise SpecError(f"compound.{key}", "missing or not a list")
        mod = _wrap(w, lambda: _mod.PronyModulus(_num(comp, "E_inf_Pa", w), tuple(comp["E_i_Pa"]),
                                                 tuple(comp["tau_i_s"]), shift))
    elif ckind == "dma":
        p = _path(comp, w, base_dir)
        mod = _wrap(w, lambda: _mod.load_dma_table(p, shift))
    else:
        raise SpecError("compound.kind", f"unknown kind {ckind!r} (prony_spectrum, prony, dma)")
    th = comp.get("thermal", {})
    if not isinstance(th, dict):
        raise SpecError("compound.thermal", "must be a table")
    thermal = _wrap("compound.thermal", lambda: Thermal(
        _num(th, "rho_kg_m3", "compound.thermal", 1200.0), _num(th, "cv_J_kgK", "compound.thermal", 1500.0),
        _num(th, "Dth_m2_s", "compound.thermal", 1.0e-7)))

    cond = _section(data, "conditions")
    Ts = cond.get("temperatures_C")
    if not isinstance(Ts, list) or not Ts or any(isinstance(t, bool) or not isinstance(t, (int, float)) for t in Ts):
        raise SpecError("conditions.temperatures_C", "must be a non-empty list of numbers")
    if any(t <= shift.T_ref_C - 40 for t in Ts) or any(t > 300 for t in Ts):
        raise SpecError("conditions.temperatures_C", "outside the range the shift supports")
    p0 = _num(cond, "pressure_Pa", "conditions", positive=True)
    ps = cond.get("pressures_Pa")
    if ps is not None:
        if (not isinstance(ps, list) or len(ps) < 2
                or any(isinstance(p, bool) or not isinstance(p, (int, float)) or not p > 0 for p in ps)):
            raise SpecError("conditions.pressures_Pa", "must be a list of at least two positive numbers")
        if any(b <= a for a, b in zip(ps, ps[1:])):
            raise SpecError("conditions.pressures_Pa", "must increase")
        ps = tuple(float(p) for p in ps)
    vmin = _num(cond, "v_min_mps", "conditions", 1e-8, positive=True)
    vmax = _num(cond, "v_max_mps", "conditions", 50.0, positive=True)
    if not vmax > vmin:
        raise SpecError("conditions.v_max_mps", "must exceed v_min_mps")
    nv = _num(cond, "n_v", "conditions", 60, positive=True, integer=True)
    if nv < 2:
        raise SpecError("conditions.n_v", "must be >= 2")
    nu = _num(cond, "nu", "conditions", 0.5)
    if not 0 <= nu <= 0.5:
        raise SpecError("conditions.nu", "must lie in [0, 0.5]")
    num = data.get("numerics", {})
    n_q = _num(num, "n_q", "numerics", 120, positive=True, integer=True)
    n_phi = _num(num, "n_phi", "numerics", 16, positive=True, integer=True)
    return BranchSpec(rough, mod, thermal, tuple(float(t) for t in Ts), p0, np.logspace(np.log10(vmin), np.log10(vmax), nv),
                      nu, n_q, n_phi, ps)


def load_spec(path: str) -> BranchSpec:
    from ..io import read_text_file
    from ..params import ParameterError

    try:
        data = tomllib.loads(read_text_file(path, "spec"))
    except ParameterError as e:
        raise SpecError("spec", e.problem) from None
    except tomllib.TOMLDecodeError as e:
        raise SpecError("spec", f"invalid TOML ({e})") from None
    return parse_spec(data, os.path.dirname(os.path.abspath(path)))
