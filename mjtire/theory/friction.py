"""Steady kinetic rubber friction of Persson's theory: cold and hot branches.

    mu = 1/2 int_{q0}^{q1} dq q^3 C(q) P(q) Lambda(q) / ((1 - nu^2) sigma0)

with ``Lambda``, ``G``, ``P`` of :mod:`mjtire.theory.contact`.

* cold: ``T_q = T0`` at every scale;
* hot: the steady state of the flash temperature at constant v after long
  sliding, the fixed point ``T_q = T0 + M(v) f(T_q)`` (``M`` from
  :func:`mjtire.theory.flash.steady_kernel`, ``f`` the heat source below). It is
  solved by damped Picard iteration ``T <- T + beta (T0 + M f(T) - T)`` starting
  from the solution at the previous (lower) speed; beta starts at 0.7 and is halved
  whenever the residual grows; it stops when the largest change is below
  ``tol_K`` (default 0.01 K).

    f(q) = v/(rho C_v) q^4 C(q) P(q)/P(q_m) Lambda(q) / (1 - nu^2)     (K m/s)

The macroasperity diameter D = 2 pi / q_m (:meth:`FrictionTheory.D_m`) is taken from
the cold contact at ``D_ref_T_C`` and ``D_ref_v_mps`` unless given.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._jit import jit
from .contact import Grid, _spectral, macroasperity_q, make_grid
from .flash import k_grid, steady_kernel

__all__ = ["Thermal", "FrictionTheory", "Branches"]


@dataclass(frozen=True)
class Thermal:
    """Tread rubber thermal properties: density ``rho_kg_m3``, specific heat
    ``cv_J_kgK``, thermal diffusivity ``Dth_m2_s``."""

    rho_kg_m3: float = 1200.0
    cv_J_kgK: float = 1500.0
    Dth_m2_s: float = 1.0e-7

    @property
    def rho_cv(self) -> float:
        return self.rho_kg_m3 * self.cv_J_kgK

    def validate(self) -> None:
        for n in ("rho_kg_m3", "cv_J_kgK", "Dth_m2_s"):
            if not (getattr(self, n) > 0):
                raise ValueError(f"{n}: must be positive")


@jit
def contact_kernel(q, wq, C, v, log_aT, cphi, wphi, lw0, dlw, Ep, Epp, s0eff, lam, P):
    """mu at speed v (m/s) with per-q shift log_aT; fills Lambda (lam) and P.
    ``s0eff = (1 - nu^2) sigma0`` in Pa."""
    _spectral(q, v, log_aT, cphi, wphi, lw0, dlw, Ep, Epp, lam, P)  # P holds Psi(q) for now
    nq = q.shape[0]
    G = 0.0
    prev = 0.0
    mu = 0.0
    for i in range(nq):
        cur = q[i] ** 3 * C[i] * P[i] / (s0eff * s0eff) / 8.0
        if i > 0:
            G += 0.5 * (cur + prev) * (q[i] - q[i - 1])
        prev = cur
        P[i] = math.erf(1.0 / (2.0 * math.sqrt(G))) if G > 0.0 else 1.0
        mu += 0.5 * wq[i] * q[i] ** 3 * C[i] * P[i] * lam[i] / s0eff
    return mu


@dataclass
class Branches:
    """Branches at one background temperature: ``v_mps``, ``mu_cold``, ``mu_hot``,
    the flash temperature rise ``dT_hot_K[iv, iq]`` on the grid ``q_per_m``, and the
    Picard iteration counts."""

    T0_C: float
    v_mps: np.ndarray
    mu_cold: np.ndarray
    mu_hot: np.ndarray
    q_per_m: np.ndarray
    dT_hot_K: np.ndarray
    iterations: np.ndarray


class FrictionTheory:
    """Persson rubber friction for one compound on one road.

    Parameters
    ----------
    roughness : object with ``q0``, ``q1`` (1/m) and ``C(q)`` (m^4).
    modulus : object with ``shift.log10_aT(T_C)`` and ``table()`` (see modulus.py).
    sigma0_Pa : nominal contact pressure (Pa).
    nu : Poisson ratio (0.5).
    thermal : :class:`Thermal`.
    n_q, n_phi : q and azimuth grid sizes.
    D_m : macroasperity diameter (m); ``None`` computes it from q_m.
    """

    def __init__(self, roughness, modulus, sigma0_Pa: float = 0.2e6, nu: float = 0.5,
                 thermal: Thermal | None = None, n_q: int = 120, n_phi: int = 16,
                 D_m: float | None = None, D_ref_T_C: float = 60.0, D_ref_v_mps: float = 0.01,
                 k_per_decade: int = 12):
        self.roughness = roughness
        self.modulus = modulus
        self.sigma0 = float(sigma0_Pa)
        self.nu = float(nu)
        self.thermal = thermal or Thermal()
        self.grid: Grid = make_grid(roughness, n_q, n_phi)
        self.table = modulus.table()
        self.s0eff = (1.0 - self.nu ** 2) * self.sigma0
        self.k, self.wk = k_grid(self.grid.q[0], self.grid.q[-1], k_per_decade)
        self.D_ref_T_C = D_ref_T_C
        self.D_ref_v_mps = D_ref_v_mps
        self._qm = None if D_m is None else 2 * np.pi / D_m

    # -- contact at given per-q temperatures ---------------------------------
    def contact(self, v: float, T_q_C) -> tuple[float, np.ndarray, np.ndarray]:
        """(mu, Lambda(q) [Pa], P(q)) at speed v (m/s), temperatures T_q (C, scalar or per q)."""
        g = self.grid
        la = np.broadcast_to(self.modulus.shift.log10_aT(T_q_C), g.q.shape).astype(float).copy()
        lam = np.empty_like(g.q)
        P = np.empty_like(g.q)
        mu = contact_kernel(g.q, g.wq, g.C, float(v), la, g.cphi, g.wphi, self.table.lw0, self.table.dlw,
                            self.table.E_storage, self.table.E_loss, self.s0eff, lam, P)
        return mu, lam, P

    @property
    def q_m(self) -> float:
        if self._qm is None:
            # a fine grid of its own: the bend of P(q) can sit within a few % of q0
            fine = make_grid(self.roughness, 3000, self.grid.cphi.size)
            la = np.full(fine.q.shape, float(self.modulus.shift.log10_aT(self.D_ref_T_C)))
            lam = np.empty_like(fine.q)
            P = np.empty_like(fine.q)
            contact_kernel(fine.q, fine.wq, fine.C, float(self.D_ref_v_mps), la, fine.cphi, fine.wphi,
                           self.table.lw0, self.table.dlw, self.table.E_storage, self.table.E_loss,
                           self.s0eff, lam, P)
            self._qm = macroasperity_q(fine.q, P)
        return self._qm

    @property
    def D_m(self) -> float:
        """Macroasperity diameter D = 2 pi / q_m (m)."""
        return float(2 * np.pi / self.q_m)

    def P_at_qm(self, P: np.ndarray) -> float:
        return float(np.interp(np.log(self.q_m), np.log(self.grid.q), P))

    def heat_source(self, v: float, lam: np.ndarray, P: np.ndarray) -> np.ndarray:
        """f(q) in K m/s (see module docstring)."""
        g = self.grid
        return v / self.thermal.rho_cv * g.q ** 4 * g.C * P / self.P_at_qm(P) * lam / (1.0 - self.nu ** 2)

    # -- branches -------------------------------------------------------------
    def mu_cold(self, v, T0_C: float) -> np.ndarray:
        v = np.atleast_1d(np.asarray(v, float))
        return np.array([self.contact(vi, T0_C)[0] for vi in v])

    def hot_state(self, v: float, T0_C: float, T_start=None, tol_K: float = 0.01, max_iter: int = 300):
        """Steady hot state at speed v: (mu_hot, T_q - T0 per q [K], iterations)."""
        M = steady_kernel(self.grid.q, v, self.D_m, self.thermal.Dth_m2_s, self.k, self.wk)
        Mw = M * self.grid.wq[None, :]
        T = np.full(self.grid.q.shape, T0_C, float) if T_start is None else np.array(T_start, float)
        beta = 0.7
        last = np.inf
        it = 0
        for it in range(1, max_iter + 1):  # noqa: B007 (returned: the iteration count)
            mu, lam, P = self.contact(v, T)
            Tn = T0_C + Mw @ self.heat_source(v, lam, P)
            res = np.max(np.abs(Tn - T))
            if res < tol_K:
                T = Tn
                break
            if res > last:
                beta = max(beta * 0.5, 0.02)
            last = res
            T = T + beta * (Tn - T)
        mu, lam, P = self.contact(v, T)
        return mu, T - T0_C, it

    def branches(self, v, T0_C: float, tol_K: float = 0.01) -> Branches:
        """Cold and hot branches at background temperature T0_C for speeds v
        (m/s, increasing)."""
        v = np.asarray(v, float)
        cold = self.mu_cold(v, T0_C)
        hot = np.empty_like(v)
        dT = np.zeros((v.size, self.grid.q.size))
        its = np.zeros(v.size, int)
        T = None
        for i, vi in enumerate(v):
            hot[i], dT[i], its[i] = self.hot_state(vi, T0_C, T_start=T, tol_K=tol_K)
            T = T0_C + dT[i]
        return Branches(float(T0_C), v, cold, hot, self.grid.q.copy(), dT, its)
