"""Contact mechanics of Persson's theory: spectral integrals, G(q), P(q), q_m.

Grids: wavevectors ``q`` log-spaced on ``[q0, q1]`` with trapezoid weights in q;
the azimuth integral ``int_0^{2pi} dphi`` uses the symmetry of
``cos(phi) Im E(q v cos phi)`` and ``|E|^2`` (both even under phi -> pi - phi and
phi -> -phi) as ``4 int_0^{pi/2}`` with Gauss-Legendre nodes.

    Lambda(q) = int_0^{2pi} dphi cos(phi) Im E(q v cos phi, T_q)      (Pa)
    Psi(q)    = int_0^{2pi} dphi |E(q v cos phi, T_q)|^2              (Pa^2)
    G(q)      = 1/8 int_{q0}^{q} dq' q'^3 C(q') Psi(q') / ((1 - nu^2) sigma0)^2
    P(q)      = erf(1 / (2 sqrt(G(q))))
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.special import erf

from ._jit import jit

__all__ = ["Grid", "make_grid", "spectral_integrals", "G_of_q", "P_of_q", "macroasperity_q"]


@dataclass(frozen=True)
class Grid:
    """Quadrature grid: ``q`` (1/m), trapezoid weights ``wq`` (1/m), ``C`` (m^4) at q,
    azimuth nodes ``cphi = cos(phi)`` and weights ``wphi`` (already times 4, so that
    sums approximate ``int_0^{2pi}``)."""

    q: np.ndarray
    wq: np.ndarray
    C: np.ndarray
    cphi: np.ndarray
    wphi: np.ndarray


def make_grid(roughness, n_q: int = 120, n_phi: int = 16) -> Grid:
    q = np.geomspace(roughness.q0, roughness.q1, n_q)
    wq = np.zeros_like(q)
    dq = np.diff(q)
    wq[:-1] += 0.5 * dq
    wq[1:] += 0.5 * dq
    x, w = np.polynomial.legendre.leggauss(n_phi)
    phi = 0.25 * np.pi * (x + 1.0)
    return Grid(q, wq, np.asarray(roughness.C(q), float), np.cos(phi), 4.0 * 0.25 * np.pi * w)


@jit
def _interp_table(lw, lw0, dlw, tab):
    x = (lw - lw0) / dlw
    n = tab.shape[0]
    if x <= 0.0:
        return tab[0]
    if x >= n - 1:
        return tab[n - 1]
    i = int(x)
    f = x - i
    return tab[i] * (1.0 - f) + tab[i + 1] * f


@jit
def _spectral(q, v, log_aT, cphi, wphi, lw0, dlw, Ep, Epp, lam, psi):
    """Fill lam[i] = Lambda(q_i), psi[i] = Psi(q_i) for sliding speed v (m/s)
    and shift log10 a_T(T_q) per q (array)."""
    lv = math.log10(v)
    for i in range(q.shape[0]):
        base = math.log10(q[i]) + lv + log_aT[i]
        s1 = 0.0
        s2 = 0.0
        for j in range(cphi.shape[0]):
            lw = base + math.log10(cphi[j])
            e1 = _interp_table(lw, lw0, dlw, Ep)
            e2 = _interp_table(lw, lw0, dlw, Epp)
            s1 += wphi[j] * cphi[j] * e2
            s2 += wphi[j] * (e1 * e1 + e2 * e2)
        lam[i] = s1
        psi[i] = s2


def spectral_integrals(grid: Grid, table, v: float, log_aT) -> tuple[np.ndarray, np.ndarray]:
    """Lambda(q) (Pa) and Psi(q) (Pa^2) on the grid for speed v (m/s); ``log_aT``
    scalar or per-q array of log10 shift factors."""
    la = np.broadcast_to(np.asarray(log_aT, float), grid.q.shape).copy()
    lam = np.empty_like(grid.q)
    psi = np.empty_like(grid.q)
    _spectral(grid.q, float(v), la, grid.cphi, grid.wphi, table.lw0, table.dlw, table.E_storage, table.E_loss, lam, psi)
    return lam, psi


def G_of_q(grid: Grid, psi: np.ndarray, sigma0_Pa: float, nu: float = 0.5) -> np.ndarray:
    """G(q) by the trapezoid rule from q0 (G(q0) = 0)."""
    integrand = grid.q ** 3 * grid.C * psi / ((1.0 - nu * nu) * sigma0_Pa) ** 2
    G = np.zeros_like(grid.q)
    G[1:] = np.cumsum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(grid.q))
    return G / 8.0


def P_of_q(G: np.ndarray) -> np.ndarray:
    """Relative contact area ``P = erf(1/(2 sqrt G))`` (P = 1 where G = 0)."""
    with np.errstate(divide="ignore"):
        return np.where(G > 0, erf(1.0 / (2.0 * np.sqrt(np.maximum(G, 1e-300)))), 1.0)


def macroasperity_q(q: np.ndarray, P: np.ndarray, edge: float = 1.05) -> float:
    """Macroasperity wavevector q_m (1/m).

    With ``zeta = q/q0``, ``log P(zeta)`` first drops steeply (the large-scale
    contact breaks up over the long-wavelength part of the spectrum) and then turns
    into a slow, nearly power-law decay. q_m is where ``d^2 log P / d(log zeta)^2``
    has its first maximum (MODEL.md section 3): the convex knee that ends the steep
    initial drop. For a self-affine road with a roll-off this is the roll-off
    corner q_r (the end of the plateau, where G(q) stops growing as q^4).

    One reading is left out: the spectrum starts abruptly at q0 (C jumps from 0 to
    C0), and when the plateau is rough P can fall from 1 to ~0.8 within a few per
    cent of q0, which puts a spike of ``d^2 log P`` right at the lower edge. That
    is a cut-off artefact (it moves with the arbitrary q0 and would make the
    "macroasperity contacts" cover most of the nominal area), so maxima below
    ``edge * q0`` are skipped when a later maximum exists; without one (no
    roll-off, ``qr = q0``) the edge maximum is returned.

    Second differences on the given grid if it is uniform in log q (else after
    resampling to a fine uniform log grid), lightly smoothed. Returns q1 if there
    is no maximum at all.
    """
    x = np.log(q)
    y = np.log(np.maximum(P, 1e-300))
    dx = np.diff(x)
    if x.size >= 1000 and np.allclose(dx, dx[0], rtol=1e-6, atol=0.0):
        xf, yf = x, y  # already uniform in log q: resampling would only add kinks
    else:
        xf = np.linspace(x[0], x[-1], max(4 * x.size, 4000))
        yf = np.interp(xf, x, y)
    h = xf[1] - xf[0]
    d2 = np.zeros_like(yf)
    d2[1:-1] = (yf[2:] - 2 * yf[1:-1] + yf[:-2]) / (h * h)
    # light smoothing (a 5-point moving average) against interpolation kinks
    d2 = np.convolve(d2, np.ones(5) / 5, mode="same")
    maxima = [k for k in range(3, xf.size - 3) if d2[k] > 0 and d2[k] >= d2[k - 1] and d2[k] > d2[k + 1]]
    if not maxima:
        return float(q[-1])
    inner = [k for k in maxima if xf[k] > x[0] + np.log(edge)]
    return float(np.exp(xf[inner[0]] if inner else xf[maxima[0]]))
