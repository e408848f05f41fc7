"""Flash temperature T_q (MODEL.md section 3).

    T_q(t) = T0 + int_0^t dt' Gamma(t, t') int_0^inf dq' f(q', t') K(q, q', t - t')
    K(q, q', tau) = (1/pi) int_0^inf dk [4 q^2/(k^2 + 4 q^2)] [4 q'/(k^2 + 4 q'^2)] exp(-Dth k^2 tau)
    Gamma = h(w), w = [x(t) - x(t')]/D  (D = 2R the macroasperity diameter)
    h(w) = 1 - (2/pi) w sqrt(1 - w^2) - (2/pi) arcsin(w) for w < 1, else 0.

The k integral is done on a log-spaced k grid (``k = exp(s)``, ``dk = k ds``,
trapezoid in s) spanning ``[q0/100, 100 q1]``.

Steady state at constant v (the hot branch): with ``s = t - t'`` and
``x(t) - x(t') = v s`` the time integral is
``int_0^{D/v} ds h(v s/D) exp(-Dth k^2 s) = (D/v) Hh(Dth k^2 D / v)`` with
``Hh(a) = int_0^1 h(w) exp(-a w) dw``, so ``T_q - T0 = sum_q' M[q, q'] f(q') wq'``
with the matrix of :func:`steady_kernel`.

Time-dependent (single block): f is piecewise constant on each time step; the
exponential is integrated exactly over each step and Gamma is taken at the step's
mid position, or at the mid positions of sub-intervals when the step slides farther
than 0.02 D (:func:`history_heat`, :func:`interval_weights`).
"""
from __future__ import annotations

import math

import numpy as np

from ._jit import jit

__all__ = ["h_gamma", "Hh", "k_grid", "steady_kernel", "history_heat", "interval_weights"]


def h_gamma(w) -> np.ndarray:
    """Overlap function h(w) of two discs of radius R displaced by 2 R w."""
    w = np.clip(np.asarray(w, float), 0.0, 1.0)
    return np.where(w < 1.0, 1.0 - (2 / np.pi) * (w * np.sqrt(1 - w * w) + np.arcsin(w)), 0.0)


_XG, _WG = np.polynomial.legendre.leggauss(200)
_XG = 0.5 * (_XG + 1.0)
_WG = 0.5 * _WG
_HG = h_gamma(_XG)


def Hh(a) -> np.ndarray:
    """``Hh(a) = int_0^1 h(w) exp(-a w) dw``, a >= 0 (Gauss-Legendre for a < 60,
    the Laplace asymptotic series ``1/a - (4/pi)/a^2 + (4/pi)/a^4`` beyond)."""
    a = np.asarray(a, float)
    out = np.empty_like(a)
    small = a < 60.0
    if np.any(small):
        out[small] = np.exp(-np.outer(a[small], _XG)) @ (_WG * _HG)
    big = ~small
    ab = a[big]
    out[big] = 1.0 / ab - (4 / np.pi) / ab ** 2 + (4 / np.pi) / ab ** 4
    return out


def k_grid(q0: float, q1: float, per_decade: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """Log-spaced k (1/m) and weights for ``int_0^inf dk`` (trapezoid in ln k)."""
    lo, hi = np.log10(q0) - 2.0, np.log10(q1) + 2.0
    n = int(round((hi - lo) * per_decade)) + 1
    k = np.logspace(lo, hi, n)
    ds = np.log(k[1] / k[0])
    w = k * ds
    w[0] *= 0.5
    w[-1] *= 0.5
    return k, w


def _AB(q, k):
    A = 4 * q[:, None] ** 2 / (k[None, :] ** 2 + 4 * q[:, None] ** 2)
    B = 4 * q[:, None] / (k[None, :] ** 2 + 4 * q[:, None] ** 2)
    return A, B


def steady_kernel(q: np.ndarray, v: float, D_m: float, Dth_m2_s: float, k=None, wk=None) -> np.ndarray:
    """Matrix ``M[i, j]`` (s) with ``T_q(q_i) - T0 = sum_j M[i, j] f(q_j) wq_j`` at
    steady sliding speed v (m/s)."""
    if k is None:
        k, wk = k_grid(q[0], q[-1])
    A, B = _AB(q, k)
    Hk = (D_m / v) * Hh(Dth_m2_s * k * k * D_m / v)
    return (A * (wk * Hk / np.pi)[None, :]) @ B.T


@jit
def _h_scalar(w):
    if w >= 1.0:
        return 0.0
    if w <= 0.0:
        return 1.0
    return 1.0 - (2.0 / math.pi) * (w * math.sqrt(1.0 - w * w) + math.asin(w))


# an interval whose slid distance exceeds _SUB * D is split into equal sub-intervals
# (Gamma at each one's mid position): a slip event can move the block by ~D in one step
_SUB = 0.02
_NSUB_MAX = 400


@jit
def interval_weights(t0, t1, x0, x1, t_now, x_now, D, ck, g, out):
    """``out[k] += g[k] * int_{t0}^{t1} Gamma(t_now, t') exp(-ck (t_now - t')) dt'`` for
    one interval with x linear in t' from x0 to x1 (Gamma by the midpoint rule on
    sub-intervals of at most ``_SUB * D`` slid distance, the exponential exactly)."""
    if (x_now - x1) >= D:
        return
    nk = ck.shape[0]
    dx = x1 - x0
    nsub = 1
    if dx > _SUB * D:
        nsub = min(int(dx / (_SUB * D)) + 1, _NSUB_MAX)
    h = (t1 - t0) / nsub
    for s in range(nsub):
        gam = _h_scalar((x_now - (x0 + (s + 0.5) * dx / nsub)) / D)
        if gam <= 0.0:
            continue
        tau1 = t_now - (t0 + (s + 1) * h)
        for m in range(nk):
            c = ck[m]
            cdt = c * h
            if cdt < 1e-8:
                e = h * math.exp(-c * tau1)
            else:
                e = math.exp(-c * tau1) * (-math.expm1(-cdt)) / c
            out[m] += gam * e * g[m]


@jit
def history_heat(n, t, x, g, t_now, x_now, ck, out):
    """Heat term per k for the time-dependent flash temperature.

    Intervals ``[t[j], t[j+1]]``, ``j < n``, carry ``g[j, :] = sum_q' B(q', k) f_j(q') wq'``
    (K/s per k). Writes ``out[k] = sum_j int_{interval j} Gamma(t_now, t') exp(-ck (t_now - t')) dt' g[j, k]``
    with ``ck = Dth k^2`` (:func:`interval_weights`; ``x_now = [x, D]``).
    The temperature is then ``T_q = T0 + sum_k A(q, k) wk/pi out[k]``.
    """
    nk = ck.shape[0]
    for m in range(nk):
        out[m] = 0.0
    D = x_now[1]
    xn = x_now[0]
    for j in range(n):
        interval_weights(t[j], t[j + 1], x[j], x[j + 1], t_now, xn, D, ck, g[j], out)
