"""Time-dependent flash temperature along a sliding history (MODEL.md section 3).

:class:`TransientFlash` advances T_q(t) step by step for a history of sliding
speeds: the heat source f(q', t') of each past step is stored as its projection
``g_j(k) = sum_q' B(q', k) f_j(q') wq'`` on the k grid, and

    T_q(t_now) = T0 + sum_k A(q, k) wk / pi * sum_j Gamma_j int_j exp(-Dth k^2 (t_now - t')) dt' g_j(k)

(:func:`mjtire.theory.flash.history_heat`). The step being solved is included with
the previous step's source as its estimate (its own source is not yet known); the
error of that lag vanishes as dt -> 0.
"""
from __future__ import annotations

import numpy as np

from .flash import _AB, history_heat

__all__ = ["TransientFlash", "constant_speed_history"]


class TransientFlash:
    """Flash temperature bookkeeping for one rubber element (up to ``n_max`` steps)."""

    def __init__(self, theory, T0_C: float, n_max: int):
        self.theory = theory
        self.T0 = float(T0_C)
        q = theory.grid.q
        A, B = _AB(q, theory.k)
        self.Aw = A * (theory.wk / np.pi)[None, :]
        self.B = B
        self.ck = theory.thermal.Dth_m2_s * theory.k ** 2
        self.D = theory.D_m
        self.t = np.zeros(n_max + 2)
        self.x = np.zeros(n_max + 2)
        self.g = np.zeros((n_max + 1, theory.k.size))
        self.n = 0
        self._out = np.zeros(theory.k.size)

    def temperature(self, dt: float, v_guess: float) -> np.ndarray:
        """T_q (C, per q) at the end of the next step of length dt (s), with the
        element's slid distance predicted with speed ``v_guess`` (m/s)."""
        n = self.n
        t_now = self.t[n] + dt
        x_now = self.x[n] + v_guess * dt
        self.g[n] = self.g[n - 1] if n > 0 else 0.0
        self.t[n + 1] = t_now
        self.x[n + 1] = x_now
        history_heat(n + 1, self.t, self.x, self.g, t_now, np.array([x_now, self.D]), self.ck, self._out)
        return self.T0 + self.Aw @ self._out

    def commit(self, v: float, dt: float, lam: np.ndarray, P: np.ndarray) -> None:
        """Store the step just solved: speed v (m/s) over dt (s), with the
        spectral integral Lambda and contact area P it produced."""
        n = self.n
        f = self.theory.heat_source(max(v, 1e-300), lam, P) if v > 0 else np.zeros_like(lam)
        self.g[n] = self.B.T @ (f * self.theory.grid.wq)
        self.t[n + 1] = self.t[n] + dt
        self.x[n + 1] = self.x[n] + v * dt
        self.n = n + 1


def constant_speed_history(theory, v: float, T0_C: float, distance_m: float, n_steps: int):
    """Slide at constant speed v (m/s) over ``distance_m``; returns (t [s], x [m],
    mu(t), max T_q rise [K]) with the full time-dependent flash temperature."""
    dt = distance_m / v / n_steps
    tf = TransientFlash(theory, T0_C, n_steps)
    mu = np.empty(n_steps)
    dT = np.empty(n_steps)
    for i in range(n_steps):
        T = tf.temperature(dt, v)
        mu[i], lam, P = theory.contact(v, T)
        dT[i] = np.max(T) - T0_C
        tf.commit(v, dt, lam, P)
    return tf.t[1:n_steps + 1].copy(), tf.x[1:n_steps + 1].copy(), mu, dT
