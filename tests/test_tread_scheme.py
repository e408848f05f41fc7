"""Order of the tread column's time scheme, on cases with a known answer.

`kernels.tread_step` drives one tread column: its top slice on a body
block whose motion is prescribed, its bottom slice on the road or free.
The references are independent of the kernel: the column's linear ODE
solved by scipy to 1e-11, or a damped oscillator's closed form.  BDF2
with the implicit friction must converge at second order: halving the
step divides the error by about four (backward Euler would halve it).
"""

import dataclasses
import math

import numpy as np
from scipy.integrate import solve_ivp

from mjtire.friction import GRID_LOG10_V_MIN, GRID_N, FrictionLaw
from mjtire.lattice import kernels as K
from mjtire.lattice.layout import tread_layout
from mjtire.params import TireParams


def _column(n_slices: int, dt: float):
    p = TireParams()
    tread = dataclasses.replace(p.tread, n_slices=n_slices)
    return tread_layout(tread, p.lattice, dt)


def drive_column(layout, dt, t_end, base=lambda t: (0.0, 0.0), v_slip=0.0, load_N=0.0, law=None):
    """Step one column (row 0, column 0, on body block 0) to t_end.

    base(t) -> (x_b, v_b): the body block's prescribed motion (m, m/s), the
    rim slipping at v_slip over the road, the bottom slice loaded with load_N.
    Returns the times and, per step, the top spring's force on the body (N),
    the bottom slice's displacement (m) and the friction force (N).
    """
    ns = len(layout.mass)
    bu, bv, f_tread = np.zeros((2, 2, 1)), np.zeros((2, 2, 1)), np.zeros((2, 2, 1))
    tu, tv, tu1, tv1 = (np.zeros((2, ns, 1)) for _ in range(4))
    r, nu, nu1, load = (np.zeros((1, 1)) for _ in range(4))
    last, contact, stress = np.full((1, 1), -10, np.int64), np.zeros((1, 1), np.int8), np.zeros((2, 1, 1))
    law = law or _flat_law(1.0, 1.0)
    tables, kinks, r0s = law.table[None], law.kink[None], np.array([law.r0_m])
    surface = np.zeros((1, 2), np.int64)
    s_ub, s_vb, s_f, s_sch = np.zeros((2, 1)), np.zeros((2, 1)), np.zeros((2, 1)), np.zeros(1, np.int64)
    s_u, s_g, out = np.zeros((2, ns, 1)), np.zeros((2, ns, 1)), np.zeros(K.OUT_SIZE)
    att_i0, att_w = np.zeros(1, np.int64), np.zeros(1)
    rows, y_rows = np.zeros(1, np.int64), np.zeros(1)
    steps = int(round(t_end / dt))
    times, top, bottom, friction = (np.zeros(steps) for _ in range(4))
    for n in range(steps):
        t = (n + 1) * dt
        bu[0, :, 0], bv[0, :, 0] = base(t)
        f_tread.fill(0.0)
        load[0, 0] = load_N
        err = K.tread_step(0, 1, 0, 1, n + 1, 0.0, 1, dt, 1, bu, bv, f_tread, tu, tv, tu1, tv1,
                           r, nu, nu1, last, contact, load, stress, layout.mass, layout.k, layout.c, layout.beta,
                           layout.sub, layout.fac_c, layout.fac_inv, layout.green, att_i0, att_w, rows, y_rows, 1.0,
                           tables, law.log10v_min, law.dlog10v, r0s, kinks, surface, 1, 0.0, 1.0, -1.0, 0.5,
                           layout.pitch_m, 1.0, layout.area_m2, v_slip, 0.0, 0.0, 0.0, 0.0, 0.0,
                           s_ub, s_vb, s_u, s_g, s_f, s_sch, 1, out)
        assert err == -1
        tu, tu1, tv, tv1 = tu1, tu, tv1, tv  # the new state is written to the history's arrays
        times[n], top[n] = t, f_tread[0, 0, 0]
        bottom[n], friction[n] = tu[0, ns - 1, 0], stress[0, 0, 0] * layout.area_m2
    return times, top, bottom, friction


def _flat_law(mu_cold, mu_hot, r0_m=1e-3):
    """Branches constant in v (above the table's foot at 1e-8 m/s)."""
    table = np.empty((2, GRID_N))
    table[0], table[1] = mu_cold, mu_hot
    return FrictionLaw(table, GRID_LOG10_V_MIN, 10.0 / (GRID_N - 1), r0_m, 5 * r0_m, 80.0)


def _order(errors):
    return [math.log2(a / b) for a, b in zip(errors, errors[1:])]


def test_free_column_under_a_prescribed_base_motion_converges_at_second_order():
    """Base x_b = A (1 - cos w t)^2 (starting smoothly: a fresh column starts at
    rest on its block), column free at the bottom: the top spring's force
    against the chain's linear ODE solved to 1e-11."""
    A, w, t_end = 1e-3, 2 * math.pi * 250.0, 6e-3

    def base(t):
        cw = 1 - math.cos(w * t)
        return A * cw * cw, 2 * A * w * cw * math.sin(w * t)

    ref_layout = _column(10, 1e-4)
    m, k, c = ref_layout.mass, ref_layout.k, ref_layout.c
    ns = len(m)

    def rhs(t, y):
        u, v = y[:ns], y[ns:]
        xb, vb = base(t)
        below_u, below_v = np.concatenate(([xb], u[:-1])), np.concatenate(([vb], v[:-1]))
        f = k * (below_u - u) + c * (below_v - v)
        f[:-1] -= k[1:] * (u[:-1] - u[1:]) + c[1:] * (v[:-1] - v[1:])
        return np.concatenate((v, f / m))

    errors = []
    for dt in (1e-4, 5e-5, 2.5e-5):
        times, top, _, _ = drive_column(_column(10, dt), dt, t_end, base=base)
        sol = solve_ivp(rhs, (0.0, t_end), np.zeros(2 * ns), t_eval=times, rtol=1e-11, atol=1e-15, method="DOP853")
        u0, v0 = sol.y[0], sol.y[ns]
        xb = np.array([base(t) for t in times])
        exact_top = k[0] * (u0 - xb[:, 0]) + c[0] * (v0 - xb[:, 1])
        errors.append(np.max(np.abs(top - exact_top)) / np.max(np.abs(exact_top)))
    orders = _order(errors)
    # 15 % at the default step: the column's first mode (570 Hz) gets 17 steps a period.
    assert errors[0] < 0.2
    assert min(orders) > 1.8, (errors, orders)


def test_single_slice_sliding_on_the_road_matches_the_damped_oscillator():
    """One slice on a rim slipping at V with constant friction mu N: it settles
    as a damped oscillator, u = -(mu N / k) (1 - e^(-z w t)(cos w_d t + z / sqrt(1 - z^2) sin w_d t))."""
    V, N, mu = 10.0, 20.0, 0.9
    errors = []
    for dt in (1e-4, 5e-5, 2.5e-5):
        lay = _column(1, dt)
        m, k, c = lay.mass[0], lay.k[0], lay.c[0]
        times, _, bottom, friction = drive_column(lay, dt, 5e-3, v_slip=V, load_N=N, law=_flat_law(mu, mu))
        w0 = math.sqrt(k / m)
        z = c / (2 * math.sqrt(k * m))
        wd = w0 * math.sqrt(1 - z * z)
        exact = -(mu * N / k) * (1 - np.exp(-z * w0 * times) * (np.cos(wd * times) + z / math.sqrt(1 - z * z)
                                                                  * np.sin(wd * times)))
        assert np.allclose(friction, -mu * N, rtol=1e-3)  # sliding all along at the branch's value
        errors.append(np.max(np.abs(bottom - exact)) / (mu * N / k))
    orders = _order(errors)
    assert min(orders) > 1.8, (errors, orders)


def test_slid_distance_and_the_cold_hot_weight_converge_at_second_order():
    """The same slice with mu = mu_hot + (mu_cold - mu_hot) exp(-r / r0), r the
    distance slid over the road (V t + u): against the nonlinear ODE solved to
    1e-12.  Entering the road is a jump in the forcing: the backward-Euler
    restart and the slid distance's first step keep the scheme second order."""
    V, N, mu_c, mu_h, r0 = 10.0, 20.0, 1.4, 0.8, 1e-2
    law = _flat_law(mu_c, mu_h, r0)
    errors = []
    for dt in (1e-4, 5e-5, 2.5e-5):
        lay = _column(1, dt)
        m, k, c = lay.mass[0], lay.k[0], lay.c[0]
        times, _, bottom, friction = drive_column(lay, dt, 5e-3, v_slip=V, load_N=N, law=law)

        def rhs(t, y, m=m, k=k, c=c):
            u, v, r = y
            mu_r = mu_h + (mu_c - mu_h) * math.exp(-r / r0)
            return [v, (-k * u - c * v - mu_r * N) / m, V + v]

        sol = solve_ivp(rhs, (0.0, 5e-3), [0.0, 0.0, 0.0], t_eval=times, rtol=1e-12, atol=1e-16, method="DOP853")
        errors.append(np.max(np.abs(bottom - sol.y[0])) / np.max(np.abs(sol.y[0])))
        mu_r = mu_h + (mu_c - mu_h) * np.exp(-sol.y[2] / r0)
        assert np.max(np.abs(friction + N * mu_r)) < 5e-3 * mu_c * N  # the force is mu(r) N along the way
    orders = _order(errors)
    assert errors[0] < 0.06
    assert min(orders) > 1.8, (errors, orders)
