"""Compiled kernels: the body lattice, the tread columns and implicit friction.

Arrays in, preallocated arrays out; nothing is allocated per step.  The
state is expressed in the rim's frame: u is a block's displacement from its
rim-fixed rest position, so a block's velocity over the road is
v_slip + du/dt (MODEL.md section 4: the rim rows move with the slip
velocity).  The rim's acceleration appears as the inertial force -m a_slip.

One call of `advance` makes `n_body` body steps of length
dt * body_substeps; within each, the tread columns near the footprint make
`body_substeps` BDF2 steps of length dt against the body's
motion extrapolated from the start of the body step, and the body then
makes one trapezoidal step under the tread's mean reaction (a staggered,
multi-rate scheme: the stiff parts are implicit, so accuracy alone sets dt).
"""

from __future__ import annotations

import math

from .._jit import njit
from ..friction import column_sliding_speed, pressure_node

# Layout of the `out` array returned by `advance` (averages over the call).
OUT_RIM_X, OUT_RIM_Y, OUT_ROAD_X, OUT_ROAD_Y, OUT_MZ = 0, 1, 2, 3, 4
OUT_FRICTION_WORK, OUT_DAMPING_WORK, OUT_ROLL, OUT_STEP = 5, 6, 7, 8
OUT_ERROR, OUT_ERR_ROW, OUT_ERR_COL, OUT_ERR_SUBSTEP = 9, 10, 11, 12
OUT_CONTACT_COLUMNS, OUT_SLIDING_FRACTION, OUT_RIM_WORK = 13, 14, 15
OUT_OMEGA, OUT_ALPHA = 16, 17  # spin and spin acceleration at the end (spin coupling)
OUT_MIRRORED = 18  # 1.0 when the call integrated half the rows (`advance`'s mirror)
OUT_SIZE = 19

ERR_NONE, ERR_FRICTION, ERR_BODY, ERR_SPIN = 0, 1, 2, 3


@njit
def body_internal_force(u, v, k_row, c_row, k_link, c_link, j_end, out):
    """out = -(K u + C v) for one direction: (Nx, Ny) arrays, in the rows j < j_end
    (Ny: all of them; a mirrored step's first half, u and v being even).

    The rim (j = 0) and the top (j = Ny - 1) rows are written apart, so that
    the inner loop over the interior rows has no branch and vectorizes."""
    nx, ny = u.shape
    for i in range(nx):
        ip = i + 1 if i + 1 < nx else 0
        im = i - 1 if i > 0 else nx - 1
        ui, vi, up, vp, um, vm, fo = u[i], v[i], u[ip], v[ip], u[im], v[im], out[i]
        for j in (0, ny - 1):
            if j >= j_end:
                continue
            f = k_row[j] * (up[j] + um[j] - 2.0 * ui[j]) + c_row[j] * (vp[j] + vm[j] - 2.0 * vi[j])
            below_u = ui[j - 1] if j > 0 else 0.0
            below_v = vi[j - 1] if j > 0 else 0.0
            above_u = ui[j + 1] if j + 1 < ny else 0.0
            above_v = vi[j + 1] if j + 1 < ny else 0.0
            f += k_link[j] * (below_u - ui[j]) + c_link[j] * (below_v - vi[j])
            f += k_link[j + 1] * (above_u - ui[j]) + c_link[j + 1] * (above_v - vi[j])
            fo[j] = f
        for j in range(1, min(j_end, ny - 1)):
            f = k_row[j] * (up[j] + um[j] - 2.0 * ui[j]) + c_row[j] * (vp[j] + vm[j] - 2.0 * vi[j])
            f += k_link[j] * (ui[j - 1] - ui[j]) + c_link[j] * (vi[j - 1] - vi[j])
            f += k_link[j + 1] * (ui[j + 1] - ui[j]) + c_link[j + 1] * (vi[j + 1] - vi[j])
            fo[j] = f


@njit
def damping_power(v, c_row, c_link):
    """Power dissipated by the body's dampers at velocities v (Nx, Ny), W.

    Summed per block column first: one running sum over all blocks is a chain
    of dependent additions (without reassociation the compiler keeps their
    order), which took 4 % of the tire's time."""
    nx, ny = v.shape
    p = 0.0
    for i in range(nx):
        ip = i + 1 if i + 1 < nx else 0
        s = c_link[ny] * v[i, ny - 1] ** 2 + c_link[0] * v[i, 0] ** 2
        for j in range(ny):
            dvi = v[ip, j] - v[i, j]
            s += c_row[j] * dvi * dvi
        for j in range(1, ny):
            dvl = v[i, j] - v[i, j - 1]
            s += c_link[j] * dvl * dvl
        p += s
    return p


@njit
def body_solve(rhs, P, cyc_c, cyc_inv, cyc_q, cyc_fac, cyc_vl, n_modes, j_end, work, out):
    """out = A^-1 rhs for one direction (see layout.body_operator), through the
    j-modes 0..n_modes - 1 alone: all of them (n_modes = Ny), or the even ones
    for a load even across the width (`advance`'s mirrored step; the odd
    modes' share is then round-off: only the rows j < j_end of rhs are read
    and of out written, the others being their mirrors).

    The sweeps along i carry the modes at once (independent recurrences,
    contiguous in memory).
    """
    nx, ny = rhs.shape
    # Into the j-modes: work[i, m] = sum_j P[m, j] rhs[i, j]; with j_end < Ny the load
    # and the (even) modes are even, and the first half of the rows counts twice.
    n_pairs = ny - j_end
    for i in range(nx):
        for m in range(n_modes):
            s = 0.0
            if n_pairs > 0:
                for j in range(n_pairs):
                    s += P[m, j] * rhs[i, j]
                s *= 2.0
                for j in range(n_pairs, j_end):  # the middle row of an odd Ny
                    s += P[m, j] * rhs[i, j]
            else:
                for j in range(ny):
                    s += P[m, j] * rhs[i, j]
            work[i, m] = s
    # Periodic tridiagonal solve along i for each mode (Thomas + Sherman-Morrison).
    for m in range(n_modes):
        work[0, m] *= cyc_inv[0, m]
    for i in range(1, nx):
        for m in range(n_modes):
            work[i, m] = (work[i, m] + work[i - 1, m]) * cyc_inv[i, m]
    for i in range(nx - 2, -1, -1):
        for m in range(n_modes):
            work[i, m] -= cyc_c[i, m] * work[i + 1, m]
    for m in range(n_modes):
        # The Sherman-Morrison correction's factor, per mode (kept in out's first row).
        out[0, m] = (work[0, m] + cyc_vl[m] * work[nx - 1, m]) * cyc_fac[m]
    for i in range(nx):
        for m in range(n_modes):
            work[i, m] -= out[0, m] * cyc_q[i, m]
    # Back: out[i, j] = sum_m P[m, j] work[i, m].
    for i in range(nx):
        for j in range(j_end):
            s = 0.0
            for m in range(n_modes):
                s += P[m, j] * work[i, m]
            out[i, j] = s


@njit(inline="always")
def mirror_body_rows(a, j_end):
    """a[i, Ny - 1 - j] = a[i, j] for the rows j a mirrored body step left out (j < Ny - j_end)."""
    nx, ny = a.shape
    for i in range(nx):
        for j in range(ny - j_end):
            a[i, ny - 1 - j] = a[i, j]


@njit(inline="always")
def column_index(k, jt, nt, nc):
    """Index of column k of tread row jt in the tread state (and of window slot k
    in the scratch arrays): the rows jt < (nt + 1) // 2 first, rows innermost
    (k * nh + jt), then the others, their mirrors, in mirror order (row
    nt - 1 - jt at nc * nh + k * (nt - nh) + jt).  So each half's columns of a
    window are one contiguous run, across which the column sweeps vectorize
    (with rows outside, 6 runs of 23 columns took a third longer), a mirrored
    step (`advance`) sweeps the first half alone, and with nt even the second
    half is the first's mirror shifted by nc * nh."""
    nh = (nt + 1) // 2
    if jt < nh:
        return k * nh + jt
    return nc * nh + k * (nt - nh) + nt - 1 - jt


@njit(inline="always")
def half_run(half, ka, q0, n, nt, nc):
    """(first state index, first slot, length) of half `half` (0: the rows below
    (nt + 1) // 2, 1: the others) of a window run of n columns from column ka,
    slot q0 (`column_index`)."""
    nh = (nt + 1) // 2
    if half == 0:
        return ka * nh, q0 * nh, n * nh
    nb = nt - nh
    return nc * nh + ka * nb, nc * nh + q0 * nb, n * nb


@njit(inline="always")
def mirror_of(jt, n_rows, nt):
    """The row whose force row jt's also gives when only rows < n_rows are
    integrated (n_rows < nt: mirrored, `advance`), else -1 (none, or the middle row)."""
    return nt - 1 - jt if n_rows < nt and 2 * jt + 1 < nt else -1


@njit(inline="always")
def mirror_body_row(jt, n_rows, nt, tread_rows):
    """The body row of row jt's mirror (`mirror_of`), -1 for none."""
    mt = mirror_of(jt, n_rows, nt)
    return tread_rows[mt] if mt >= 0 else -1


@njit(inline="always")
def add_to_body(f_tread, d, i0, i1, w1, jb, jm, f, div):
    """f / div onto the two body blocks a column hangs from (i0, and i1 with weight w1)
    in body row jb, and in row jm too (its mirror's; -1: none)."""
    f_tread[d, i0, jb] += (1.0 - w1) * f / div
    f_tread[d, i1, jb] += w1 * f / div
    if jm >= 0:
        f_tread[d, i0, jm] += (1.0 - w1) * f / div
        f_tread[d, i1, jm] += w1 * f / div


@njit(inline="always")
def column_loads(x_col, half_pitch, pitch, a_row, c_row_m, cover, profiles, row):
    """Normal-load weight of a tread column at x_col (m) in a row [c - a, c + a].

    A column carries load while at least half of it is on the road, so that
    it grips from the moment its centre passes the edge, as a brush bristle
    does (counting it from first touch would over-predict the slip stiffness
    by 2 pitch / L).  Its weight is its overlap with the row times the local
    pressure; the caller rescales the weights to sum to F_N.
    """
    if a_row <= 0.0 or cover <= 0.0:
        return 0.0
    lo = max(x_col - half_pitch, c_row_m - a_row)
    hi = min(x_col + half_pitch, c_row_m + a_row)
    if hi - lo < 0.5 * min(pitch, 2.0 * a_row):
        return 0.0
    xi = (0.5 * (lo + hi) - c_row_m) / a_row
    npf = profiles.shape[1]
    g = (xi + 1.0) * 0.5 * (npf - 1)
    k = int(g)
    if k >= npf - 1:
        k = npf - 2
    if k < 0:
        k = 0
    w = g - k
    return (hi - lo) * cover * ((1.0 - w) * profiles[row, k] + w * profiles[row, k + 1])


@njit(inline="always")
def release_columns(kk_from, kk_to, step, hb, nd, bv, f_tread, tv, tv1, last, t_mass, att_i0, att_w, tread_rows,
                    n_rows):
    """Columns kk_from..kk_to that were integrated in the previous step but have
    left the window rejoin the body: their momentum relative to it goes to the
    body blocks as an impulse (spread over the body step), so that dropping a
    column that still rings conserves momentum; its remaining elastic energy
    counts as dissipated (its damping would have taken it).  The momentum is
    BDF2's, m (3 v_n - v_(n-1)) / 2: the quantity its steps conserve.  Rows
    n_rows.. are mirrored (`advance`): each computed row's impulse goes to
    its mirror's body row too."""
    nx = bv.shape[1]
    ns = tv.shape[1]
    nt, nc = last.shape[0], last.shape[1]
    for jt in range(n_rows):
        jb, jm = tread_rows[jt], mirror_body_row(jt, n_rows, nt, tread_rows)
        for kk in range(kk_from, kk_to + 1):
            k = kk % nc
            if last[jt, k] != step - 1:
                continue
            last[jt, k] = -10
            i0 = att_i0[k]
            i1 = i0 + 1 if i0 + 1 < nx else 0
            w1 = att_w[k]
            f = column_index(k, jt, nt, nc)
            for d in range(nd):
                vb = (1.0 - w1) * bv[d, i0, jb] + w1 * bv[d, i1, jb]
                p = 0.0
                for l in range(ns):
                    p += t_mass[l] * (1.5 * tv[d, l, f] - 0.5 * tv1[d, l, f] - vb)
                add_to_body(f_tread, d, i0, i1, w1, jb, jm, p, hb)


@njit(inline="always")
def column_restart(d, f, q, h, a_in, ub, vb, tu, tv, t_mass, t_k, t_c, t_sub, t_fac_c, t_fac_inv, s_u, s_g):
    """The unconstrained backward-Euler step (scheme 1) of the column at state index f
    into its slot q, s_u[d, :, q], with s_g[d, :, q] = u_n / h so that v = u / h - s_g
    as for BDF2."""
    ns = tu.shape[1]
    inv_h = 1.0 / h
    for l in range(ns):
        s_g[d, l, q] = tu[d, l, f] * inv_h
    for l in range(ns):
        g = s_g[d, l, q]
        rhs = t_mass[l] * (inv_h * g + tv[d, l, f] * inv_h - a_in)
        if l + 1 < ns:
            rhs += t_c[l + 1] * (g - s_g[d, l + 1, q])
        if l == 0:
            rhs += t_c[0] * g + t_k[0] * ub + t_c[0] * vb
            s_u[d, 0, q] = rhs * t_fac_inv[1, 0]
        else:
            rhs += t_c[l] * (g - s_g[d, l - 1, q])
            s_u[d, l, q] = (rhs - t_sub[1, l] * s_u[d, l - 1, q]) * t_fac_inv[1, l]
    for l in range(ns - 2, -1, -1):
        s_u[d, l, q] -= t_fac_c[1, l] * s_u[d, l + 1, q]


@njit(inline="always")
def window_run(seg, kk_lo, k_start, first, n_win):
    """Run seg of the column window (it may wrap around k = 0: run 0 from k_start,
    run 1 from 0): its first column k, its number of columns, its first slot q (run
    1's slots follow run 0's) and its first column's unwrapped index kk."""
    if seg == 0:
        return k_start, first, 0, kk_lo
    return 0, n_win - first, first, kk_lo + first


@njit(_nrt=False)
def tread_step(kk_lo, n_win, k_start, first, step, tau, body_substeps, h, nd,
               bu, bv, f_tread, tu, tv, tu1, tv1, r, nu_prev, nu_prev2, last, contact, load, stress,
               t_mass, t_k, t_c, t_beta, t_sub, t_fac_c, t_fac_inv, green,
               att_i0, att_w, tread_rows, row_y, scale,
               tables, lv0, dlv, r0s, kinks, surface, n_p, lnp0, dlnp, probe_x0, probe_inv_dx, pitch, dx, area,
               v_slip_x, v_slip_y, a_slip_x, a_slip_y, omega_n, roll,
               s_ub, s_vb, s_u, s_g, s_f, s_sch, n_rows, out):
    """One tread step for the n_win columns of the window in every tread row,
    from column kk_lo (k_start = kk_lo mod Nc; the first `first` of them lie
    before the wrap to k = 0).  One call for all rows (a call's array
    arguments cost two atomic reference counts each where they are counted).

    BDF2 for each column with the body's motion as boundary: with
    beta = 3 / (2 h) and g(x) = (4 x_n - x_(n-1)) / (2 h), the new velocity
    is v = beta u - g(u) and the acceleration beta v - g(v), so the step
    solves the constant tridiagonal (beta^2 M + beta C + K) u = rhs.  Where
    a column's forcing jumps (its friction switches on entering the
    footprint or off leaving it) its history belongs to the other side of
    the jump and would cost BDF2 its order, so that one step is backward
    Euler (`column_restart`, scheme 1 of layout.SCHEMES).  The friction on
    the bottom slice is solved implicitly at the step's end (see
    `sliding_speed`), against the rim's slip velocity at the column: the
    rim's own plus the spin about the road normal, omega_n (-y, x) (turn
    slip, camber spin, a steered wheel at standstill).  The column sweeps
    run in the inner loop across the window's columns of each half of the
    rows, one contiguous run of the state (`column_index`; the scratch
    arrays hold the window's slots likewise, q counted from kk_lo),
    vectorized; the friction solve is per column, row by row, so that its
    sums keep their order.  With a law over
    pressure (n_p > 1 tables per surface, uniform in ln p from lnp0 by
    dlnp) each column evaluates it at its own pressure, its load over its
    area, between the two nearest tables (linear in ln p, r0 too); n_p = 1
    is the pressure-independent law.  nd = 1 integrates x only (straight
    running: the lateral state stays exactly zero).  The new state is
    written over the history (tu1, tv1), which the step no longer needs;
    the caller then swaps the pairs' names (a copy of the history took 10 %
    of the tire's time).  Only rows 0..n_rows - 1 are computed: with
    n_rows = (nt + 1) // 2 < nt the others mirror them (`advance`), each
    computed row's force counting for its mirror too, and the sweeps run
    over the first half of the state alone.  Returns -1, or
    row * Nc + column of the column whose friction solve saw non-finite
    input.
    """
    nx = bu.shape[1]
    ns = tu.shape[1]
    beta = t_beta[0]
    half_inv_h = 0.5 / h
    nt, nc = r.shape[0], r.shape[1]
    halves = 1 if n_rows < nt else 2
    for seg in range(2):
        ka, n, q0, _ = window_run(seg, kk_lo, k_start, first, n_win)
        if n <= 0:
            continue
        # Body motion at each column's attachment, fresh columns, loads, schemes.
        for q in range(n):
            k = ka + q
            i0 = att_i0[k]
            i1 = i0 + 1 if i0 + 1 < nx else 0
            w1 = att_w[k]
            w0 = 1.0 - w1
            for jt in range(n_rows):
                jb = tread_rows[jt]
                s = column_index(q0 + q, jt, nt, nc)
                f = column_index(k, jt, nt, nc)
                for d in range(nd):
                    s_ub[d, s] = w0 * (bu[d, i0, jb] + bv[d, i0, jb] * tau) + w1 * (bu[d, i1, jb] + bv[d, i1, jb] * tau)
                    s_vb[d, s] = w0 * bv[d, i0, jb] + w1 * bv[d, i1, jb]
                if last[jt, k] != step - 1:
                    # Fresh column: at rest on the body, unstressed, moving with it
                    # for the two steps of history BDF2 needs.
                    for d in range(nd):
                        vb = s_vb[d, s]
                        ub = s_ub[d, s] - vb * h
                        for l in range(ns):
                            tu[d, l, f] = ub
                            tu1[d, l, f] = ub - vb * h
                            tv[d, l, f] = vb
                            tv1[d, l, f] = vb
                    contact[jt, k] = 0
                last[jt, k] = step
                nload = load[jt, k] * scale
                load[jt, k] = nload
                now = 1 if nload > 0.0 else 0
                s_sch[s] = 1 if now != contact[jt, k] else 0
                if now == 1 and contact[jt, k] == 0:
                    r[jt, k] = 0.0  # a block entering the footprint starts cold
                    nu_prev[jt, k] = 0.0
                    nu_prev2[jt, k] = 0.0
                contact[jt, k] = now
        for half in range(halves):
            fa, o, m = half_run(half, ka, q0, n, nt, nc)  # the run's first state index and slot
            if m == 0:
                continue
            # Unconstrained BDF2 step: right-hand side built inside the Thomas forward sweep.
            # The loops run over views of the run, indexed from 0: with an offset index the
            # compiler kept numba's negative-index check in every load (perf: the history
            # shift took 17 % of the tire's time, then 6 %).
            for d in range(nd):
                a_in = a_slip_x if d == 0 else a_slip_y
                for l in range(ns):
                    g_l, u_n, u_p = s_g[d, l, o:o + m], tu[d, l, fa:fa + m], tu1[d, l, fa:fa + m]
                    for q in range(m):
                        g_l[q] = (4.0 * u_n[q] - u_p[q]) * half_inv_h
                for l in range(ns):
                    ml = t_mass[l]
                    cl = t_c[l]
                    cl1 = t_c[l + 1] if l + 1 < ns else 0.0
                    lb = l + 1 if l + 1 < ns else l
                    la = l - 1 if l > 0 else l
                    sub_l = t_sub[0, l]
                    inv_l = t_fac_inv[0, l]
                    g_l, g_b, g_a = s_g[d, l, o:o + m], s_g[d, lb, o:o + m], s_g[d, la, o:o + m]
                    v_n, v_p = tv[d, l, fa:fa + m], tv1[d, l, fa:fa + m]
                    x_l, x_a = s_u[d, l, o:o + m], s_u[d, la, o:o + m]
                    if l == 0:
                        ub, vb = s_ub[d, o:o + m], s_vb[d, o:o + m]
                        for q in range(m):
                            g = g_l[q]
                            gv = (4.0 * v_n[q] - v_p[q]) * half_inv_h
                            rhs = ml * (beta * g + gv - a_in) + cl1 * (g - g_b[q])
                            rhs += cl * g + t_k[0] * ub[q] + t_c[0] * vb[q]
                            x_l[q] = rhs * inv_l
                    else:
                        for q in range(m):
                            g = g_l[q]
                            gv = (4.0 * v_n[q] - v_p[q]) * half_inv_h
                            rhs = ml * (beta * g + gv - a_in) + cl1 * (g - g_b[q])
                            rhs += cl * (g - g_a[q])
                            x_l[q] = (rhs - sub_l * x_a[q]) * inv_l
                for l in range(ns - 2, -1, -1):
                    fc = t_fac_c[0, l]
                    x_l, x_b = s_u[d, l, o:o + m], s_u[d, l + 1, o:o + m]
                    for q in range(m):
                        x_l[q] -= fc * x_b[q]
                for q in range(m):
                    if s_sch[o + q] == 1:
                        column_restart(d, fa + q, o + q, h, a_in, s_ub[d, o + q], s_vb[d, o + q], tu, tv,
                                       t_mass, t_k, t_c, t_sub, t_fac_c, t_fac_inv, s_u, s_g)
    # Friction on the bottom slices in contact.
    mirrored = n_rows < nt
    for jt in range(n_rows):
        y_row = row_y[jt]
        w_row = 2.0 if mirror_of(jt, n_rows, nt) >= 0 else 1.0  # the row and its mirror
        for seg in range(2):
            ka, n, q0, kk0 = window_run(seg, kk_lo, k_start, first, n_win)
            for q in range(n):
                k = ka + q
                s = column_index(q0 + q, jt, nt, nc)
                fx = 0.0
                fy = 0.0
                nload = load[jt, k]
                if nload > 0.0:
                    bq = t_beta[s_sch[s]]
                    comp = bq * green[s_sch[s], ns - 1]  # bottom speed per unit bottom force
                    x_col = (kk0 + q + 0.5) * pitch - 0.5 * dx - roll
                    w_tx = v_slip_x - omega_n * y_row + bq * s_u[0, ns - 1, s] - s_g[0, ns - 1, s]
                    w_ty = v_slip_y + omega_n * x_col + bq * s_u[1, ns - 1, s] - s_g[1, ns - 1, s] if nd == 2 else 0.0
                    wt = math.sqrt(w_tx * w_tx + w_ty * w_ty)
                    nu0 = nu_prev[jt, k]
                    # The road under the column: the surface of its nearest probe.
                    sid = 0
                    if tables.shape[0] > n_p:
                        ip = int(round((x_col - probe_x0) * probe_inv_dx))
                        sid = surface[jt, min(max(ip, 0), surface.shape[1] - 1)]
                    # The law at the column's pressure: tables ia and ib = ia + 1 blended by wp.
                    if n_p == 1:
                        ia, ib, wp = sid, sid, 0.0
                        r0 = r0s[sid]
                    else:
                        ip, wp = pressure_node(math.log(nload / area), lnp0, dlnp, n_p)
                        ia = sid * n_p + ip
                        ib = ia + 1
                        r0 = (1.0 - wp) * r0s[ia] + wp * r0s[ib]
                    # Guess: nu extrapolated linearly in ln nu from the last two steps.
                    nu1 = nu_prev2[jt, k]
                    guess = nu0 * nu0 / nu1 if nu1 > 0.0 else nu0
                    if not (0.25 * nu0 < guess < 4.0 * nu0):
                        guess = nu0
                    # Cold weight at the step's end: the slid distance's trapezoidal
                    # step with the guessed speed.  (Predicting it with the previous
                    # step's speed alone, r + h nu0, cost the tread step its order
                    # where columns break loose: the peak's mean mu moved 0.67 % per
                    # halving against 0.06 % with this; tests/test_convergence.py.)
                    cw = math.exp(-(r[jt, k] + 0.5 * h * (nu0 + guess)) / r0)
                    nu = column_sliding_speed(wt, comp * nload, cw, tables, ia, ib, wp, n_p, lv0, dlv, kinks, guess)
                    if s_sch[s] == 1 and nu > 0.0:
                        # Entering: no previous speed to predict with; once more with this one.
                        cw = math.exp(-(r[jt, k] + h * nu) / r0)
                        nu = column_sliding_speed(wt, comp * nload, cw, tables, ia, ib, wp, n_p, lv0, dlv, kinks, nu)
                    if nu < 0.0:
                        return jt * nc + k
                    if wt > 0.0:
                        # From nu + comp mu N = wt: no second mu lookup.
                        fmag = (wt - nu) / comp
                        fx = -fmag * w_tx / wt
                        fy = -fmag * w_ty / wt
                        out[OUT_FRICTION_WORK] += w_row * (fmag * nu * h)
                    # Slid distance: trapezoidal, or backward Euler with the step's scheme.
                    r[jt, k] += h * nu if s_sch[s] == 1 else 0.5 * h * (nu0 + nu)
                    nu_prev2[jt, k] = nu0
                    nu_prev[jt, k] = nu
                    out[OUT_CONTACT_COLUMNS] += w_row
                    if nu > 1e-3:
                        out[OUT_SLIDING_FRACTION] += w_row
                    out[OUT_ROAD_X] += w_row * fx
                    out[OUT_ROAD_Y] += w_row * fy
                    if not mirrored:  # mirrored: fy = 0 and the rows' -y fx cancel
                        out[OUT_MZ] += x_col * fy - y_row * fx
                s_f[0, s] = fx
                s_f[1, s] = fy
                stress[0, jt, k] = fx / area
                stress[1, jt, k] = fy / area
    # The new state, into the previous step's slots (tu1, tv1): the caller swaps the pairs.
    beta0, beta1 = t_beta[0], t_beta[1]
    for seg in range(2):
        ka, n, q0, _ = window_run(seg, kk_lo, k_start, first, n_win)
        for half in range(halves if n > 0 else 0):
            fa, o, m = half_run(half, ka, q0, n, nt, nc)
            for d in range(nd):
                f_d, sch = s_f[d, o:o + m], s_sch[o:o + m]
                for l in range(ns):
                    x_l, g_l = s_u[d, l, o:o + m], s_g[d, l, o:o + m]
                    u_p, v_p = tu1[d, l, fa:fa + m], tv1[d, l, fa:fa + m]
                    green0, green1 = green[0, l], green[1, l]
                    for q in range(m):
                        restart = sch[q] == 1
                        u1 = x_l[q] + f_d[q] * (green1 if restart else green0)
                        u_p[q] = u1
                        v_p[q] = (beta1 if restart else beta0) * u1 - g_l[q]
    # The top springs' reaction on the body, row by row (the sums' order).
    for d in range(nd):
        for jt in range(n_rows):
            jb, jm = tread_rows[jt], mirror_body_row(jt, n_rows, nt, tread_rows)
            for seg in range(2):
                ka, n, q0, _ = window_run(seg, kk_lo, k_start, first, n_win)
                for q in range(n):
                    k = ka + q
                    s = column_index(q0 + q, jt, nt, nc)
                    f = column_index(k, jt, nt, nc)
                    ftop = t_k[0] * (tu1[d, 0, f] - s_ub[d, s]) + t_c[0] * (tv1[d, 0, f] - s_vb[d, s])
                    i0 = att_i0[k]
                    i1 = i0 + 1 if i0 + 1 < nx else 0
                    w1 = att_w[k]
                    add_to_body(f_tread, d, i0, i1, w1, jb, jm, ftop, body_substeps)
    return -1


@njit(inline="always")
def swap_window(kk_lo, n_win, nd, tu, tu1, tv, tv1, nt, nc):
    """Exchange the two pairs' values for the columns of the last step's window
    kk_lo..kk_lo + n_win - 1, every row: the live columns (the others are dead:
    a column re-entering the window starts afresh), in contiguous runs per half
    of the rows (`half_run`).  Directions d >= nd hold zeros in both pairs."""
    ns = tu.shape[1]
    k_start = kk_lo % nc
    first = min(n_win, nc - k_start)
    for seg in range(2):
        ka, n, _, _ = window_run(seg, kk_lo, k_start, first, n_win)
        for half in range(2 if n > 0 else 0):
            fa, _, m = half_run(half, ka, 0, n, nt, nc)
            for d in range(nd):
                for l in range(ns):
                    u, u1, v, v1 = tu[d, l, fa:fa + m], tu1[d, l, fa:fa + m], tv[d, l, fa:fa + m], tv1[d, l, fa:fa + m]
                    for q in range(m):
                        x, y = u[q], v[q]
                        u[q], v[q] = u1[q], v1[q]
                        u1[q], v1[q] = x, y


@njit(inline="always")
def surface_mirrored(surface):
    """Whether each tread row's road surfaces are its mirror row's."""
    nt, n = surface.shape[0], surface.shape[1]
    for jt in range(nt // 2):
        for i in range(n):
            if surface[jt, i] != surface[nt - 1 - jt, i]:
                return False
    return True


@njit(inline="always")
def copy_to_mirrors(kk_from, kk_to, kk_lo, n_win, tu, tv, tu1, tv1, r, nu_prev, nu_prev2, last, contact, load,
                    stress):
    """Each mirror row nt - 1 - jt takes the state of row jt < nt // 2 after a
    mirrored call (x only: the lateral state is zero in every row): the columns'
    own values for kk_from..kk_to (every column the call integrated or
    released), the slices for the live columns, the last step's window
    kk_lo..kk_lo + n_win - 1 (the others start afresh when they re-enter)."""
    ns = tu.shape[1]
    nt, nc = last.shape[0], last.shape[1]
    nh = (nt + 1) // 2
    nb = nt - nh
    for kk in range(kk_from, min(kk_to, kk_from + nc - 1) + 1):
        k = kk % nc
        for jt in range(nb):
            jm = nt - 1 - jt
            stress[0, jm, k] = stress[0, jt, k]
            stress[1, jm, k] = stress[1, jt, k]
            r[jm, k] = r[jt, k]
            nu_prev[jm, k] = nu_prev[jt, k]
            nu_prev2[jm, k] = nu_prev2[jt, k]
            last[jm, k] = last[jt, k]
            contact[jm, k] = contact[jt, k]
            load[jm, k] = load[jt, k]
    k_start = kk_lo % nc
    first = min(n_win, nc - k_start)
    for seg in range(2):
        ka, n, _, _ = window_run(seg, kk_lo, k_start, first, n_win)
        if n <= 0:
            continue
        if nh == nb:  # the second half is the first's mirror shifted by nc * nh (`column_index`)
            fa, fb, m = ka * nh, nc * nh + ka * nh, n * nh
            for arr in (tu, tv, tu1, tv1):
                for l in range(ns):
                    src, dst = arr[0, l, fa:fa + m], arr[0, l, fb:fb + m]
                    for q in range(m):
                        dst[q] = src[q]
        else:
            for q in range(n):
                for jt in range(nb):
                    f, g = column_index(ka + q, jt, nt, nc), column_index(ka + q, nt - 1 - jt, nt, nc)
                    for l in range(ns):
                        tu[0, l, g] = tu[0, l, f]
                        tv[0, l, g] = tv[0, l, f]
                        tu1[0, l, g] = tu1[0, l, f]
                        tv1[0, l, g] = tv1[0, l, f]


# The mirror rows' copy a mirrored call leaves due: whether one is, the columns (kk, unwrapped)
# whose own values it covers, and the last window's start and width (its live columns' slices).
MIRROR_DUE, MIRROR_FROM, MIRROR_TO, MIRROR_WIN_LO, MIRROR_WIN_N = 0, 1, 2, 3, 4
MIRROR_DUE_SIZE = 5


@njit(inline="always")
def mirror_rows_due(due, kk_from, kk_to, kk_lo, n_win):
    """Leave the mirror rows' copy of a mirrored call due (`copy_to_mirrors`'s
    arguments), joined to one already due: the copy costs a twentieth of the
    call and is needed only when the mirror rows are next read."""
    if due[MIRROR_DUE] != 0:
        kk_from, kk_to = min(kk_from, due[MIRROR_FROM]), max(kk_to, due[MIRROR_TO])
    due[MIRROR_DUE], due[MIRROR_FROM], due[MIRROR_TO] = 1, kk_from, kk_to
    due[MIRROR_WIN_LO], due[MIRROR_WIN_N] = kk_lo, n_win


@njit(_nrt=False)
def copy_due_mirrors(due, tu, tv, tu1, tv1, r, nu_prev, nu_prev2, last, contact, load, stress):
    """Give the mirror rows the computed rows' state if mirrored calls left that due."""
    if due[MIRROR_DUE] != 0:
        copy_to_mirrors(due[MIRROR_FROM], due[MIRROR_TO], due[MIRROR_WIN_LO], due[MIRROR_WIN_N], tu, tv, tu1, tv1, r,
                        nu_prev, nu_prev2, last, contact, load, stress)
        for i in range(MIRROR_DUE_SIZE):
            due[i] = 0


@njit(_nrt=False)
def advance(n_body, body_substeps, dt,
            bu, bv, mass, k_row, c_row, k_link, c_link,
            P, cyc_c, cyc_inv, cyc_q, cyc_fac, cyc_vl, n_even,
            f_tread, f_int, rhs, dv, work,
            tu, tv, tu1, tv1, r, nu_prev, nu_prev2, last, contact, load, stress, mirror_due,
            s_ub, s_vb, s_u, s_g, s_f, s_sch,
            t_mass, t_k, t_c, t_beta, t_sub, t_fac_c, t_fac_inv, green,
            att_i0, att_w, tread_rows, row_y,
            fp_alpha, fp_centre, fp_cover, fp_profile, length_scale,
            tables, lv0, dlv, r0s, kinks, surface, n_p, lnp0, dlnp,
            pitch, dx, area, relax_m, lead_m,
            v_slip_x, v_slip_y, a_car_x, a_slip_y, v_roll, omega_n, normal_load, load_grad,
            spin_inertia, spin_torque, radius, alpha0,
            roll0, step0, nd, mirror, out):
    """Advance the tire by n_body body steps at constant wheel kinematics.

    omega_n (rad/s) is the rim's spin about the road normal: the footprint's
    points slip by omega_n (-y, x) on top of (v_slip_x, v_slip_y); nd must be
    2 when it is not zero.  The rim's acceleration enters as the inertial force of the slip
    acceleration a_car_x - radius alpha (car acceleration minus the rolling
    velocity's).  With spin_inertia = 0 the spin is held at v_roll / radius
    and alpha = alpha0.  With spin_inertia > 0 (kg m^2) the spin is
    integrated with the tire, one explicit step per body step:
    I domega/dt = spin_torque - radius F_rim_x, from omega = v_roll / radius
    and alpha0; the car's speed v_slip_x + v_roll stays fixed.  The rim then
    feels the tire's reaction within the step, not a step later, which keeps
    long host steps stable.

    bu, bv (2, Nx, Ny): body displacement and velocity (rim frame).
    tu, tv (2, n, Nc * nt): tread slices, slice l of column k in row jt at
    [d, l, column_index(k, jt, nt, Nc)], tu1, tv1 the previous step's
    (BDF2's history); r (nt, Nc) slid distance, nu_prev, nu_prev2 the sliding
    speed of the last two steps;
    last (nt, Nc) the tread step at which a column was last integrated (a
    column not integrated in the previous step starts afresh at rest);
    contact (nt, Nc) 1 while in the footprint; load (nt, Nc) normal force;
    stress (2, nt, Nc) friction stress on the road (Pa, force on the tread);
    mirror_due (MIRROR_DUE_SIZE,) int64: the mirror rows' copy that mirrored
    calls leave due (`mirror_rows_due`, `copy_due_mirrors`).
    tables (n_surf * n_p, 2, n), r0s, kinks: the friction law of each road
    surface, at n_p pressures uniform in ln p from lnp0 (Pa) by dlnp (n_p = 1:
    independent of pressure); surface (nt, n_probes): the surface index under
    each probe of each row.  load_grad (1/m): camber's lateral load shift, each
    row's load weighed by max(0, 1 + load_grad y) before the total is
    rescaled to F_N (0: none).
    roll0: material offset s (m), the distance the sheet has rolled
    through the footprint.  nd = 2 integrates x and y, nd = 1 x only (no
    lateral slip yet: the y state is zero and stays so).  Results go to `out`
    (see OUT_* indices).

    mirror: the tire is mirror-symmetric across its centre line (footprint
    rows, their body rows, the body; `Tire`) and so is its state.  Then
    straight running on it (nd = 1, no spin about the road normal, no
    camber's load shift, each row on its mirror's surfaces) has a
    mirror-symmetric solution, and only the rows jt < (nt + 1) / 2 are
    integrated: each one's force also acts for its mirror, whose state is
    copied from it when next needed: by a call that is not mirrored, at its
    start, or by the tire's readers (`copy_due_mirrors`); out[OUT_MIRRORED]
    says whether the call was mirrored.  Unmirrored,
    the two rows agree to round-off (1e-14 relative, at slips up to 0.15;
    a locked wheel's stick-slip amplifies it to 5e-4).
    """
    nx, ny = bu.shape[1], bu.shape[2]
    nt, nc = r.shape[0], r.shape[1]
    mirrored = mirror and nd == 1 and omega_n == 0.0 and load_grad == 0.0 and surface_mirrored(surface)
    if not mirrored:
        copy_due_mirrors(mirror_due, tu, tv, tu1, tv1, r, nu_prev, nu_prev2, last, contact, load, stress)
    n_rows = (nt + 1) // 2 if mirrored else nt
    # The body's load is then even across its width: its even modes carry it (layout._modes).
    n_modes = n_even[0] if mirrored and n_even[0] > 0 else ny
    j_end = (ny + 1) // 2 if n_modes < ny else ny  # the body rows stepped (`mirror_body_rows`)
    circ = nx * dx
    h = dt
    hb = dt * body_substeps
    for q in range(OUT_SIZE):
        out[q] = 0.0
    roll = roll0
    step = step0
    # Window of integrated columns, in footprint coordinates (x > 0 leading).
    x_max = 0.0
    for jt in range(nt):
        e = abs(fp_centre[jt] * length_scale) + fp_alpha[jt] * length_scale
        if e > x_max:
            x_max = e
    # Road-surface probes (Tire.surface_probe_x_m): equally spaced over the
    # footprint and two pitches beyond each end.
    probe_half = x_max + 2.0 * pitch
    probe_x0 = -probe_half
    probe_inv_dx = (surface.shape[1] - 1) / (2.0 * probe_half)
    if v_roll >= 0.0:
        x_lo, x_hi = -x_max - relax_m, x_max + lead_m
    else:
        x_lo, x_hi = -x_max - lead_m, x_max + relax_m
    half_pitch = 0.5 * pitch
    sum_rim_x = 0.0
    sum_rim_y = 0.0
    spin = spin_inertia > 0.0
    v_car_x = v_slip_x + v_roll
    omega = v_roll / radius
    alpha = alpha0
    a_slip_x = a_car_x - radius * alpha
    swapped = False
    kk_first, kk_last = 1 << 62, -(1 << 62)  # the columns the window touched, with its margins
    kk_lo, n_win = 0, 0
    for _ in range(n_body):
        if spin:
            if not math.isfinite(omega):  # stop before the column window's indices overflow
                out[OUT_ERROR] = ERR_SPIN
                out[OUT_ERR_SUBSTEP] = step
                return
            v_roll = omega * radius
            v_slip_x = v_car_x - v_roll
            a_slip_x = a_car_x - radius * alpha
        for d in range(nd):
            for i in range(nx):
                for j in range(ny):
                    f_tread[d, i, j] = 0.0
        for sub in range(body_substeps):
            tau = (sub + 1) * h  # end of this tread step, from the body step's start
            step += 1
            roll += v_roll * h
            kk_lo = int(math.ceil((x_lo + roll + 0.5 * dx) / pitch - 0.5))
            kk_hi = int(math.floor((x_hi + roll + 0.5 * dx) / pitch - 0.5))
            # Pass 1: raw loads, to rescale so that the total is F_N exactly.
            total = 0.0
            for jt in range(n_rows):
                w_row = 2.0 if mirror_of(jt, n_rows, nt) >= 0 else 1.0
                a = fp_alpha[jt] * length_scale
                cm = fp_centre[jt] * length_scale
                shift = max(1.0 + load_grad * row_y[jt], 0.0)
                for kk in range(kk_lo, kk_hi + 1):
                    k = kk % nc
                    x_col = (kk + 0.5) * pitch - 0.5 * dx - roll
                    wgt = column_loads(x_col, half_pitch, pitch, a, cm, fp_cover[jt], fp_profile, jt)
                    if load_grad != 0.0:
                        wgt *= shift
                    load[jt, k] = wgt
                    total += w_row * wgt
            scale = normal_load / total if total > 0.0 else 0.0
            # Columns just outside the window (it moves by < margin columns a step).
            margin = min(3 + int(abs(v_roll) * h / pitch), nc)  # bounded even for a runaway spin
            kk_first = min(kk_first, kk_lo - margin)
            kk_last = max(kk_last, kk_hi + margin)
            for kk_a, kk_b in ((kk_lo - margin, kk_lo - 1), (kk_hi + 1, kk_hi + margin)):
                release_columns(kk_a, kk_b, step, hb, nd, bv, f_tread, tv, tv1, last, t_mass, att_i0, att_w, tread_rows,
                                n_rows)
            # Pass 2: dynamics of every column in the window.
            n_win = min(kk_hi - kk_lo + 1, nc)  # a footprint longer than the tire is cut
            k_start = kk_lo % nc
            first = min(n_win, nc - k_start)
            err = tread_step(kk_lo, n_win, k_start, first, step, tau, body_substeps, h, nd,
                             bu, bv, f_tread, tu, tv, tu1, tv1, r, nu_prev, nu_prev2, last, contact, load, stress,
                             t_mass, t_k, t_c, t_beta, t_sub, t_fac_c, t_fac_inv, green,
                             att_i0, att_w, tread_rows, row_y, scale,
                             tables, lv0, dlv, r0s, kinks, surface, n_p, lnp0, dlnp, probe_x0, probe_inv_dx,
                             pitch, dx, area,
                             v_slip_x, v_slip_y, a_slip_x, a_slip_y, omega_n, roll,
                             s_ub, s_vb, s_u, s_g, s_f, s_sch, n_rows, out)
            if err >= 0:
                out[OUT_ERROR] = ERR_FRICTION
                out[OUT_ERR_ROW] = err // nc
                out[OUT_ERR_COL] = err % nc
                out[OUT_ERR_SUBSTEP] = step
                return
            # The new state is in the history's arrays: swap the names, not the values.
            tu, tu1 = tu1, tu
            tv, tv1 = tv1, tv
            swapped = not swapped
        # Body: trapezoidal step under the tread's mean reaction and inertia.  Mirrored, the
        # load and the body are even across the width: the rows j < j_end are stepped and
        # copied to their mirrors (the body is a sixth of a mirrored call's time).
        for d in range(nd):
            a_in = a_slip_x if d == 0 else a_slip_y
            for i in range(nx):
                for j in range(j_end):
                    work[i, j] = bu[d, i, j] + 0.5 * hb * bv[d, i, j]
            mirror_body_rows(work, j_end)
            body_internal_force(work, bv[d], k_row[d], c_row[d], k_link[d], c_link[d], j_end, f_int)
            for i in range(nx):
                for j in range(j_end):
                    rhs[i, j] = hb * (f_tread[d, i, j] - mass[j] * a_in + f_int[i, j])
            body_solve(rhs, P[d], cyc_c[d], cyc_inv[d], cyc_q[d], cyc_fac[d], cyc_vl[d], n_modes, j_end, work, dv)
            rim = 0.0
            for i in range(nx):
                for j in range(j_end):
                    u_mid = bu[d, i, j] + 0.5 * hb * (bv[d, i, j] + 0.5 * dv[i, j])
                    v_mid = bv[d, i, j] + 0.5 * dv[i, j]
                    work[i, j] = v_mid
                    bu[d, i, j] += hb * (bv[d, i, j] + 0.5 * dv[i, j])
                    bv[d, i, j] += dv[i, j]
                    if j == 0:
                        rim += k_link[d, 0] * u_mid + c_link[d, 0] * v_mid
                        if j_end < ny:  # the top row, row 0's mirror
                            rim += k_link[d, ny] * u_mid + c_link[d, ny] * v_mid
                    if j == ny - 1:
                        rim += k_link[d, ny] * u_mid + c_link[d, ny] * v_mid
            mirror_body_rows(bu[d], j_end)
            mirror_body_rows(bv[d], j_end)
            mirror_body_rows(work, j_end)
            if not math.isfinite(rim):
                out[OUT_ERROR] = ERR_BODY
                out[OUT_ERR_ROW] = d
                out[OUT_ERR_SUBSTEP] = step
                return
            if d == 0:
                sum_rim_x += rim
                out[OUT_RIM_WORK] += -rim * v_slip_x * hb
                if spin:
                    alpha = (spin_torque - radius * rim) / spin_inertia
                    omega += alpha * hb
            else:
                sum_rim_y += rim
                out[OUT_RIM_WORK] += -rim * v_slip_y * hb
            out[OUT_DAMPING_WORK] += hb * damping_power(work, c_row[d], c_link[d])
        if roll > circ or roll < 0.0:
            roll -= circ * math.floor(roll / circ)  # whole turns, however fast the spin
    if mirrored:
        mirror_rows_due(mirror_due, kk_first, kk_last, kk_lo, n_win)
    if swapped:
        # An odd number of steps: the caller's arrays hold the pairs the other way round.
        swap_window(kk_lo, n_win, nd, tu, tu1, tv, tv1, nt, nc)
    n_tread = n_body * body_substeps
    out[OUT_RIM_X] = sum_rim_x / n_body
    out[OUT_RIM_Y] = sum_rim_y / n_body
    n_contact = out[OUT_CONTACT_COLUMNS]
    out[OUT_ROAD_X] /= n_tread
    out[OUT_ROAD_Y] /= n_tread
    out[OUT_MZ] /= n_tread
    out[OUT_ROLL] = roll
    out[OUT_STEP] = step
    out[OUT_OMEGA] = omega
    out[OUT_ALPHA] = alpha
    out[OUT_MIRRORED] = 1.0 if mirrored else 0.0
    out[OUT_CONTACT_COLUMNS] = n_contact / n_tread
    out[OUT_SLIDING_FRACTION] = out[OUT_SLIDING_FRACTION] / n_contact if n_contact > 0 else 0.0
