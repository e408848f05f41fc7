"""The check of the cold-hot law: one tread block through the footprint.

Model (self-contained, not the tire lattice): the block is a shear spring of
stiffness ``k_Pa_per_m`` per unit area (tread rubber plus belt compliance lumped).
Its top moves with the belt, which slides over the road at ``v_s = s v_c`` (braking
slip s); its bottom, of negligible mass, sticks or slides. It enters the footprint
unstressed and stays in it for ``L / v_R``, ``v_R = (1 - s) v_c``. With ``u`` the
shear displacement and ``v`` the bottom's sliding speed,

    du/dt = v_s - v,      k u = sigma(t) mu(v, history).

Backward Euler: ``k (u_n + (v_s - v) dt) = sigma mu(v)`` is solved for
``v in [0, v_s + u_n/dt]`` each step (friction is a stiff damper at low speed, so the
step is implicit in v). ``sigma(t)`` is the local pressure (uniform or parabolic,
mean ``pressure_Pa``); mu is computed by the theory at the nominal pressure
``theory.sigma0`` and applied to the local pressure.

Two friction laws:

* full theory: mu from :func:`mjtire.theory.friction.contact_kernel` with the
  flash temperature T_q(t) of the block's own sliding history
  (:class:`mjtire.theory.transient.TransientFlash`). Each step is implicit in both
  v and T_q: the step's own heat source enters its end temperature, T_q(v) is the
  fixed point ``T = T_hist + S(v) f(v, T)`` at each trial speed, and v is the
  smallest root of ``k (u + (v_s - v) dt) - sigma mu(v, T_q(v))`` at or above the
  previous step's speed (scanned from 1e-14 m/s when the block slows down);
* cold-hot law (MODEL.md section 2): ``mu = mu_cold(v) exp(-r/r0) + mu_hot(v)
  (1 - exp(-r/r0))``, ``r`` the slid distance, ``r0 = r0_over_D * D``; branch tables
  from the same theory at T0; the smallest root in v is taken (stick before slip).

The mu-slip point of a run is ``int tau dt / int sigma dt`` over the passage.

Slip events: once flash heating makes friction fall with speed, the massless
bottom breaks loose and slides several mm within a single step (both laws). The
step's speed is then ~mm/dt and its peak flash temperature grows slowly as dt
shrinks (~170/200/230 K at 300/600/1200 steps, s = 0.07, 27 m/s, 80 C), but it
lasts one step: the mu-slip points change by ~1 % per doubling of ``n_steps``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .transient import TransientFlash

__all__ = ["SingleBlockParams", "SingleBlockResult", "single_block_check", "DEFAULT_SLIPS"]

DEFAULT_SLIPS = (0.005, 0.0075, 0.01, 0.03, 0.05, 0.07, 0.09, 0.12, 0.15, 0.25)


@dataclass(frozen=True)
class SingleBlockParams:
    """``v_c_mps`` car speed (m/s), ``T0_C`` background temperature (C),
    ``footprint_length_m`` (m), ``pressure_Pa`` mean pressure (Pa),
    ``pressure_profile`` 'uniform' or 'parabolic', ``k_Pa_per_m`` shear stiffness
    per unit area (Pa/m), ``n_steps`` time steps per passage, ``r0_over_D``;
    ``eta_Pa_s_per_m`` an optional damping on the sliding speed (radiation damping
    ``rho c_s / 2`` of the quasi-dynamic approximation; 0, the default, is the massless
    bottom): ``k u = sigma mu + eta v``, the recorded stress is the friction ``k u - eta v``."""

    v_c_mps: float = 27.0
    T0_C: float = 60.0
    footprint_length_m: float = 0.1
    pressure_Pa: float = 0.3e6
    pressure_profile: str = "uniform"
    k_Pa_per_m: float = 1.0e8
    n_steps: int = 600
    r0_over_D: float = 0.2
    slips: tuple = DEFAULT_SLIPS
    eta_Pa_s_per_m: float = 0.0

    def validate(self) -> None:
        for n in ("v_c_mps", "footprint_length_m", "pressure_Pa", "k_Pa_per_m", "r0_over_D"):
            if not (getattr(self, n) > 0):
                raise ValueError(f"{n}: must be positive")
        if self.pressure_profile not in ("uniform", "parabolic"):
            raise ValueError("pressure_profile: must be 'uniform' or 'parabolic'")
        if not (self.eta_Pa_s_per_m >= 0):
            raise ValueError("eta_Pa_s_per_m: must be >= 0")
        if int(self.n_steps) < 10:
            raise ValueError("n_steps: must be >= 10")
        if any(not (0 < s < 1) for s in self.slips):
            raise ValueError("slips: each must lie in (0, 1)")


@dataclass
class SingleBlockResult:
    """Per slip s_i: time ``t[i]`` (s), shear stress ``tau_full[i]``/``tau_law[i]`` (Pa),
    local pressure ``sigma[i]`` (Pa), sliding speed ``v_full[i]``/``v_law[i]`` (m/s),
    largest flash-temperature rise ``dT_full[i]`` (K); the mu-slip curves
    ``mu_full``, ``mu_law``; D (m), r0 (m)."""

    params: SingleBlockParams
    slips: np.ndarray
    D_m: float
    r0_m: float
    t: list = field(default_factory=list)
    sigma: list = field(default_factory=list)
    tau_full: list = field(default_factory=list)
    tau_law: list = field(default_factory=list)
    v_full: list = field(default_factory=list)
    v_law: list = field(default_factory=list)
    dT_full: list = field(default_factory=list)
    mu_full: np.ndarray = None
    mu_law: np.ndarray = None

    @property
    def max_abs_difference(self) -> float:
        return float(np.max(np.abs(self.mu_full - self.mu_law)))


def _pressure(p: SingleBlockParams, xi: np.ndarray) -> np.ndarray:
    if p.pressure_profile == "uniform":
        return np.full_like(xi, p.pressure_Pa)
    return 1.5 * p.pressure_Pa * (1.0 - (2.0 * xi - 1.0) ** 2)


_V_MIN = 1e-14


def _solve_law(k, u, vs, dt, sig, r, r0, lv_tab, cold_tab, hot_tab, eta=0.0):
    """Smallest root v of k (u + (vs - v) dt) - eta v - sig mu_law(v, r + v dt)."""
    vmax = (k * (u + vs * dt)) / (k * dt + eta)
    if sig <= 0 or vmax <= _V_MIN:
        return max(vmax, 0.0)

    def g(v):
        lv = np.log10(v)
        rr = r + v * dt
        e = np.exp(-rr / r0)
        mu = np.interp(lv, lv_tab, cold_tab) * e + np.interp(lv, lv_tab, hot_tab) * (1 - e)
        return k * (u + (vs - v) * dt) - eta * v - sig * mu

    cand = np.geomspace(_V_MIN, vmax, 160)
    gv = np.array([g(c) for c in cand])
    idx = np.nonzero(gv <= 0)[0]
    if idx.size == 0:
        return vmax
    j = idx[0]
    if j == 0:
        return _V_MIN
    lo, hi = np.log10(cand[j - 1]), np.log10(cand[j])
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        if g(10 ** mid) > 0:
            lo = mid
        else:
            hi = mid
    return 10 ** (0.5 * (lo + hi))


def single_block_check(theory, params: SingleBlockParams | None = None, n_table: int = 100) -> SingleBlockResult:
    """Run the single-block comparison (full time-dependent theory vs cold-hot law)
    for every slip in ``params.slips``."""
    p = params or SingleBlockParams()
    p.validate()
    D = theory.D_m
    r0 = p.r0_over_D * D
    v_tab = np.logspace(np.log10(_V_MIN), np.log10(max(p.v_c_mps, 1.0) * 1.2), n_table)
    br = theory.branches(v_tab, p.T0_C)
    lv_tab = np.log10(v_tab)
    res = SingleBlockResult(p, np.asarray(p.slips, float), D, r0)
    mu_full, mu_law = [], []
    n = int(p.n_steps)
    k = p.k_Pa_per_m
    for s in p.slips:
        vs = s * p.v_c_mps
        t_pass = p.footprint_length_m / ((1.0 - s) * p.v_c_mps)
        dt = t_pass / n
        t = (np.arange(n) + 1) * dt
        sig = _pressure(p, (np.arange(n) + 0.5) / n)
        # cold-hot law
        u = r = 0.0
        tau_l = np.empty(n)
        v_l = np.empty(n)
        for i in range(n):
            v = _solve_law(k, u, vs, dt, sig[i], r, r0, lv_tab, br.mu_cold, br.mu_hot, p.eta_Pa_s_per_m)
            u = u + (vs - v) * dt
            r += v * dt
            tau_l[i] = k * u - p.eta_Pa_s_per_m * v
            v_l[i] = v
        # full theory
        tf = TransientFlash(theory, p.T0_C, n)
        u = 0.0
        v_prev = 0.0
        tau_f = np.empty(n)
        v_f = np.empty(n)
        dT = np.empty(n)
        for i in range(n):
            v, _, T = tf.block_step(k, u, vs, dt, sig[i], v_prev, p.eta_Pa_s_per_m)
            u = u + (vs - v) * dt
            tau_f[i] = k * u - p.eta_Pa_s_per_m * v
            v_f[i] = v
            dT[i] = float(np.max(T) - p.T0_C)
            v_prev = v
        res.t.append(t)
        res.sigma.append(sig)
        res.tau_full.append(tau_f)
        res.tau_law.append(tau_l)
        res.v_full.append(v_f)
        res.v_law.append(v_l)
        res.dT_full.append(dT)
        mu_full.append(tau_f.sum() / sig.sum())
        mu_law.append(tau_l.sum() / sig.sum())
    res.mu_full = np.asarray(mu_full)
    res.mu_law = np.asarray(mu_law)
    return res
