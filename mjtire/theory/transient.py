"""Time-dependent flash temperature along a sliding history (MODEL.md section 3).

:class:`TransientFlash` advances T_q(t) step by step for a history of sliding
speeds. The heat source f(q', t') is piecewise constant on each step and stored as
its projection ``g_j(k) = sum_q' B(q', k) f_j(q') wq'`` on the k grid, so that

    T_q(t_n+1) = T0 + sum_k A(q, k) wk / pi * sum_{j <= n} g_j(k) int_j Gamma exp(-Dth k^2 (t_n+1 - t')) dt'

(:func:`mjtire.theory.flash.history_heat`). The sum splits into the past steps
``j < n`` (known: ``T_hist``) and the step being solved, whose source depends on
its own end temperature and speed:

    T = T_hist + S(v) f(v, T),    S(v) = A wk/pi diag(e(k; v)) B^T diag(wq),

``e(k; v) = int_step Gamma exp(-Dth k^2 (t_n+1 - t')) dt'``. The step is implicit in
T (backward Euler in the source): at a given speed the fixed point is solved by
damped Picard iteration (beta = 0.7, halved whenever the residual grows, stop at
``tol_K``). An explicit (lagged) source is unstable here: for k >> 1/sqrt(Dth dt)
the step's own heat equilibrates within the step, ``e -> 1/(Dth k^2)``, so the gain
of the lag map T_n -> T_n+1 does not shrink with dt and exceeds one once the
flash heating is strong (the 80 C compound breaking loose at 27 m/s).

For the single block (:meth:`TransientFlash.block_step`) the speed is unknown too:
``R(v) = k (u + (v_s - v) dt) - sigma mu(v, T(v))`` with T(v) the self-consistent
temperature above; its smallest root at or above the previous step's speed is
bracketed by doubling v, or, when that speed is already too fast, by scanning up
from 1e-14 m/s; then Illinois false position in log v. The past steps' Gamma
depends on the step's end position ``x_n + v dt``: that is a second, outer
fixed point (in the slid distance of the step), solved by the same bracketing.
All of this is in numba (:func:`_self_consistent`, :func:`_solve_speed`).
"""
from __future__ import annotations

import math

import numpy as np

from ._jit import jit
from .flash import _AB, history_heat, interval_weights
from .friction import contact_kernel

__all__ = ["TransientFlash", "constant_speed_history"]

V_MIN = 1e-14
_T_STEP = 0.05     # K, spacing of the log10 a_T table
_T_SPAN = 6000.0   # K above T0 covered by the table (clamped beyond)


@jit
def _self_consistent(v, Th, es, Aw, BTw, hc, iqm, fqm, q, wq, C, cphi, wphi, lw0, dlw, Ep, Epp, s0eff,
                     T_lo, dTt, la_tab, T, la, lam, P, f, g, Tn, tol, maxit):
    """Solve ``T = Th + Aw (es * (BTw f(v, T)))`` in place (T: warm start in, solution
    out). Leaves Lambda, P, f and g = BTw f of the final T; returns mu."""
    nq = q.shape[0]
    nk = es.shape[0]
    nt = la_tab.shape[0]
    beta = 0.7
    last = 1e300
    mu = 0.0
    for _ in range(maxit):
        for i in range(nq):
            x = (T[i] - T_lo) / dTt
            if x <= 0.0:
                la[i] = la_tab[0]
            elif x >= nt - 1:
                la[i] = la_tab[nt - 1]
            else:
                j = int(x)
                r = x - j
                la[i] = la_tab[j] * (1.0 - r) + la_tab[j + 1] * r
        mu = contact_kernel(q, wq, C, v, la, cphi, wphi, lw0, dlw, Ep, Epp, s0eff, lam, P)
        if iqm + 1 < nq:
            Pm = P[iqm] * (1.0 - fqm) + P[iqm + 1] * fqm
        else:
            Pm = P[nq - 1]
        for i in range(nq):
            f[i] = v * hc[i] * P[i] * lam[i] / Pm
        for m in range(nk):
            s = 0.0
            for i in range(nq):
                s += BTw[m, i] * f[i]
            g[m] = s
        res = 0.0
        for i in range(nq):
            s = Th[i]
            for m in range(nk):
                s += Aw[i, m] * es[m] * g[m]
            Tn[i] = s
            d = abs(s - T[i])
            if d > res:
                res = d
        if res < tol:
            break
        if res > last:
            beta = max(0.5 * beta, 0.02)
        last = res
        for i in range(nq):
            T[i] += beta * (Tn[i] - T[i])
    return mu


@jit
def _residual(v, kspr, u, vs, dt, sig, D, ck, ones, Th, es, Aw, BTw, hc, iqm, fqm, q, wq, C, cphi, wphi,
              lw0, dlw, Ep, Epp, s0eff, T_lo, dTt, la_tab, T, la, lam, P, f, g, Tn, tol, maxit):
    """``R(v) = k (u + (vs - v) dt) - sig mu(v, T(v))``; leaves the state of v in the buffers."""
    nk = es.shape[0]
    for m in range(nk):
        es[m] = 0.0
    d = v * dt
    interval_weights(0.0, dt, 0.0, d, dt, d, D, ck, ones, es)
    mu = _self_consistent(v, Th, es, Aw, BTw, hc, iqm, fqm, q, wq, C, cphi, wphi, lw0, dlw, Ep, Epp, s0eff,
                          T_lo, dTt, la_tab, T, la, lam, P, f, g, Tn, tol, maxit)
    return kspr * (u + (vs - v) * dt) - sig * mu


@jit
def _solve_speed(kspr, u, vs, dt, sig, v_prev, D, ck, ones, Th, es, Aw, BTw, hc, iqm, fqm, q, wq, C, cphi,
                 wphi, lw0, dlw, Ep, Epp, s0eff, T_lo, dTt, la_tab, T, la, lam, P, f, g, Tn, tol, maxit):
    """Smallest root v >= (about) v_prev of R(v) (see module docstring), in
    [V_MIN, vs + u/dt]; returns (v, mu); the buffers hold the state of that v."""
    vmax = vs + u / dt
    T0 = T.copy()
    if vmax <= V_MIN:
        v = max(vmax, V_MIN)
        _residual(v, kspr, u, vs, dt, sig, D, ck, ones, Th, es, Aw, BTw, hc, iqm, fqm, q, wq, C, cphi, wphi,
                  lw0, dlw, Ep, Epp, s0eff, T_lo, dTt, la_tab, T, la, lam, P, f, g, Tn, tol, maxit)
        return max(vmax, 0.0), 0.0
    rlo = _residual(V_MIN, kspr, u, vs, dt, sig, D, ck, ones, Th, es, Aw, BTw, hc, iqm, fqm, q, wq, C, cphi,
                    wphi, lw0, dlw, Ep, Epp, s0eff, T_lo, dTt, la_tab, T, la, lam, P, f, g, Tn, tol, maxit)
    if rlo <= 0.0:  # stuck
        return V_MIN, (kspr * (u + (vs - V_MIN) * dt) - rlo) / sig
    # bracket [lo, hi] with R(lo) > 0 >= R(hi)
    lo = V_MIN
    v0 = min(max(v_prev, V_MIN), vmax)
    r0 = _residual(v0, kspr, u, vs, dt, sig, D, ck, ones, Th, es, Aw, BTw, hc, iqm, fqm, q, wq, C, cphi, wphi,
                   lw0, dlw, Ep, Epp, s0eff, T_lo, dTt, la_tab, T, la, lam, P, f, g, Tn, tol, maxit)
    if r0 > 0.0:
        lo, rlo = v0, r0
        hi = v0
        rhi = r0
        while rhi > 0.0:
            lo, rlo = hi, rhi
            if hi >= vmax:
                break
            hi = min(2.0 * hi, vmax)
            rhi = _residual(hi, kspr, u, vs, dt, sig, D, ck, ones, Th, es, Aw, BTw, hc, iqm, fqm, q, wq, C,
                            cphi, wphi, lw0, dlw, Ep, Epp, s0eff, T_lo, dTt, la_tab, T, la, lam, P, f, g, Tn,
                            tol, maxit)
    else:
        for i in range(T.shape[0]):
            T[i] = T0[i]
        hi = V_MIN
        rhi = rlo
        while rhi > 0.0:
            lo, rlo = hi, rhi
            hi = min(2.0 * hi, v0)
            rhi = _residual(hi, kspr, u, vs, dt, sig, D, ck, ones, Th, es, Aw, BTw, hc, iqm, fqm, q, wq, C,
                            cphi, wphi, lw0, dlw, Ep, Epp, s0eff, T_lo, dTt, la_tab, T, la, lam, P, f, g, Tn,
                            tol, maxit)
            if hi >= v0:
                break
    if rhi > 0.0:  # R(vmax) = -sig mu > 0 only if mu < 0: cannot happen; take vmax
        hi = vmax
    # Illinois false position in ln v
    a = math.log(lo)
    b = math.log(hi)
    fa = rlo
    fb = rhi
    side = 0
    c = b
    fc = fb
    ftol = 1e-9 * sig
    for _ in range(100):
        if b - a < 1e-10 or abs(fb) < ftol:
            break
        c = (a * fb - b * fa) / (fb - fa)
        if not (a < c < b):
            c = 0.5 * (a + b)
        fc = _residual(math.exp(c), kspr, u, vs, dt, sig, D, ck, ones, Th, es, Aw, BTw, hc, iqm, fqm, q, wq, C,
                       cphi, wphi, lw0, dlw, Ep, Epp, s0eff, T_lo, dTt, la_tab, T, la, lam, P, f, g, Tn, tol,
                       maxit)
        if abs(fc) < ftol:
            a = c
            b = c
            fb = fc
            break
        if fc > 0.0:
            a, fa = c, fc
            if side == 1:
                fb *= 0.5
            side = 1
        else:
            b, fb = c, fc
            if side == -1:
                fa *= 0.5
            side = -1
    v = math.exp(b)
    r = _residual(v, kspr, u, vs, dt, sig, D, ck, ones, Th, es, Aw, BTw, hc, iqm, fqm, q, wq, C, cphi, wphi,
                  lw0, dlw, Ep, Epp, s0eff, T_lo, dTt, la_tab, T, la, lam, P, f, g, Tn, tol, maxit)
    return v, (kspr * (u + (vs - v) * dt) - r) / sig


class TransientFlash:
    """Flash temperature bookkeeping for one rubber element (up to ``n_max`` steps).

    ``tol_K``: convergence of the per-step fixed point in T_q (K)."""

    def __init__(self, theory, T0_C: float, n_max: int, tol_K: float = 1e-3, max_iter: int = 300):
        self.theory = theory
        self.T0 = float(T0_C)
        gr = theory.grid
        q = gr.q
        A, B = _AB(q, theory.k)
        self.Aw = np.ascontiguousarray(A * (theory.wk / np.pi)[None, :])
        self.BTw = np.ascontiguousarray((B * gr.wq[:, None]).T)
        self.ck = theory.thermal.Dth_m2_s * theory.k ** 2
        self.D = theory.D_m
        self.hc = q ** 4 * gr.C / (theory.thermal.rho_cv * (1.0 - theory.nu ** 2))
        lq = np.log(q)
        x = float(np.clip((np.log(theory.q_m) - lq[0]) / (lq[1] - lq[0]), 0.0, q.size - 1))
        # P(q_m) by linear interpolation in ln q (the grid is log-uniform)
        self.iqm = min(int(x), q.size - 1)
        self.fqm = x - self.iqm
        self.T_lo = self.T0 - 1.0
        Tt = self.T_lo + _T_STEP * np.arange(int(_T_SPAN / _T_STEP) + 2)
        self.la_tab = np.ascontiguousarray(np.asarray(theory.modulus.shift.log10_aT(Tt), float))
        self.tol = float(tol_K)
        self.max_iter = int(max_iter)
        nk = theory.k.size
        self.t = np.zeros(n_max + 2)
        self.x = np.zeros(n_max + 2)
        self.g = np.zeros((n_max + 1, nk))
        self.n = 0
        self._out = np.zeros(nk)
        self._ones = np.ones(nk)
        self._es = np.zeros(nk)
        nq = q.size
        self.T = np.full(nq, self.T0)
        self._la = np.empty(nq)
        self.lam = np.empty(nq)
        self.P = np.empty(nq)
        self._f = np.empty(nq)
        self._gbuf = np.zeros(nk)
        self._Tn = np.empty(nq)

    # -- pieces ----------------------------------------------------------------
    def history_temperature(self, dt: float, x_now: float) -> np.ndarray:
        """T_q (C) at the end of the next step (length dt) from the past steps only,
        with the element at slid distance x_now (m) then."""
        n = self.n
        history_heat(n, self.t, self.x, self.g, self.t[n] + dt, np.array([x_now, self.D]), self.ck, self._out)
        return self.T0 + self.Aw @ self._out

    def _args(self):
        th = self.theory
        gr, tb = th.grid, th.table
        return (self.Aw, self.BTw, self.hc, self.iqm, self.fqm, gr.q, gr.wq, gr.C, gr.cphi, gr.wphi, tb.lw0,
                tb.dlw, tb.E_storage, tb.E_loss, th.s0eff, self.T_lo, _T_STEP, self.la_tab, self.T, self._la,
                self.lam, self.P, self._f, self._gbuf, self._Tn, self.tol, self.max_iter)

    def _commit(self, v: float, dt: float) -> None:
        n = self.n
        self.g[n] = self._gbuf if v > 0 else 0.0
        self.t[n + 1] = self.t[n] + dt
        self.x[n + 1] = self.x[n] + v * dt
        self.n = n + 1

    # -- steps -----------------------------------------------------------------
    def speed_step(self, v: float, dt: float) -> tuple[float, np.ndarray]:
        """Advance one step of length dt (s) at the given sliding speed v (m/s);
        returns (mu, T_q [C]) at its end (T_q self-consistent with the step's source)."""
        v = max(float(v), V_MIN)
        Th = self.history_temperature(dt, self.x[self.n] + v * dt)
        self._es[:] = 0.0
        interval_weights(0.0, dt, 0.0, v * dt, dt, v * dt, self.D, self.ck, self._ones, self._es)
        a = self._args()
        self.T[:] = np.maximum(self.T, Th)
        mu = _self_consistent(v, Th, self._es, *a)
        self._commit(v, dt)
        return mu, self.T.copy()

    def block_step(self, kspr: float, u: float, vs: float, dt: float, sig: float, v_prev: float,
                   eta: float = 0.0):
        """One step of the single block (see :mod:`mjtire.theory.single_block`):
        spring ``kspr`` (Pa/m), shear displacement u (m) at the step's start, belt
        sliding speed vs (m/s), local pressure sig (Pa), damping ``eta`` (Pa s/m) on the
        sliding speed. Returns (v, mu, T_q [C])."""
        if eta > 0.0:
            # k (u + (vs - v) dt) - eta v = k' (u' - v dt) with k' = k + eta/dt
            ke = kspr + eta / dt
            u, vs, kspr = kspr * (u + vs * dt) / ke, 0.0, ke
        if sig <= 0.0:
            v = max(vs + u / dt, 0.0)
            self._gbuf[:] = 0.0
            self._commit(v, dt)
            return v, 0.0, self.T.copy()
        a = self._args()
        xn = self.x[self.n]
        D = self.D
        tol_d = 1e-4 * D
        T_start = self.T.copy()

        def solve(d):
            Th = self.history_temperature(dt, xn + d)
            self.T[:] = np.maximum(T_start, Th)
            v, mu = _solve_speed(kspr, u, vs, dt, sig, v_prev, D, self.ck, self._ones, Th, self._es, *a)
            return v, mu, v * dt - d

        d0 = max(v_prev, 0.0) * dt
        v, mu, G0 = solve(d0)
        if abs(G0) > tol_d:
            # the step's own slid distance d enters the past steps' Gamma: root of G(d) = d(v(d)) - d,
            # G(0) >= 0 >= G(dmax); bracket from d0 and the first image, then Illinois
            dmax = max(vs + u / dt, 0.0) * dt
            if G0 > 0:
                lo, glo, hi = d0, G0, min(d0 + G0, dmax)
            else:
                lo, glo, hi = max(d0 + G0, 0.0), None, d0
            g1 = solve(hi if G0 > 0 else lo)[2]
            if G0 > 0:
                ghi = g1
                while ghi > 0 and hi < dmax:
                    lo, glo = hi, ghi
                    hi = min(dmax, 2 * hi + tol_d)
                    ghi = solve(hi)[2]
                if ghi > 0:
                    ghi = -abs(ghi)
            else:
                glo = g1
                ghi = G0
                while glo < 0 and lo > 0:
                    hi, ghi = lo, glo
                    lo = max(0.0, lo - 2 * (hi - lo) - tol_d)
                    glo = solve(lo)[2]
                if glo < 0:
                    glo = abs(glo)
            side = 0
            best = None
            for _ in range(40):
                c = (lo * ghi - hi * glo) / (ghi - glo)
                if not (lo < c < hi):
                    c = 0.5 * (lo + hi)
                v, mu, gc = solve(c)
                if best is None or abs(gc) < abs(best[3]):
                    best = (v, mu, self.T.copy(), gc, self._gbuf.copy())
                if abs(gc) < tol_d or hi - lo < tol_d:
                    break
                if gc > 0:
                    lo, glo = c, gc
                    if side == 1:
                        ghi *= 0.5
                    side = 1
                else:
                    hi, ghi = c, gc
                    if side == -1:
                        glo *= 0.5
                    side = -1
            v, mu, T, _, gb = best
            self.T[:] = T
            self._gbuf[:] = gb
        self._commit(v, dt)
        return v, mu, self.T.copy()


def constant_speed_history(theory, v: float, T0_C: float, distance_m: float, n_steps: int):
    """Slide at constant speed v (m/s) over ``distance_m``; returns (t [s], x [m],
    mu(t), max T_q rise [K]) with the full time-dependent flash temperature."""
    dt = distance_m / v / n_steps
    tf = TransientFlash(theory, T0_C, n_steps)
    mu = np.empty(n_steps)
    dT = np.empty(n_steps)
    for i in range(n_steps):
        mu[i], T = tf.speed_step(v, dt)
        dT[i] = np.max(T) - T0_C
    return tf.t[1:n_steps + 1].copy(), tf.x[1:n_steps + 1].copy(), mu, dT
