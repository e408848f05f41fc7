"""Compiled kernels: the body lattice, the tread columns and implicit friction.

Arrays in, preallocated arrays out; nothing is allocated per step.  The
state is expressed in the rim's frame: u is a block's displacement from its
rim-fixed rest position, so a block's velocity over the road is
v_slip + du/dt (MODEL.md section 4: the rim rows move with the slip
velocity).  The rim's acceleration appears as the inertial force -m a_slip.

One call of `advance` makes `n_body` body steps of length
dt * body_substeps; within each, the tread columns near the footprint make
`body_substeps` backward-Euler steps of length dt against the body's
motion extrapolated from the start of the body step, and the body then
makes one trapezoidal step under the tread's mean reaction (a staggered,
multi-rate scheme: the stiff parts are implicit, so accuracy alone sets dt).
"""

from __future__ import annotations

import math

from .._jit import njit
from ..friction import sliding_speed

# Layout of the `out` array returned by `advance` (averages over the call).
OUT_RIM_X, OUT_RIM_Y, OUT_ROAD_X, OUT_ROAD_Y, OUT_MZ = 0, 1, 2, 3, 4
OUT_FRICTION_WORK, OUT_DAMPING_WORK, OUT_ROLL, OUT_STEP = 5, 6, 7, 8
OUT_ERROR, OUT_ERR_ROW, OUT_ERR_COL, OUT_ERR_SUBSTEP = 9, 10, 11, 12
OUT_CONTACT_COLUMNS, OUT_SLIDING_FRACTION, OUT_RIM_WORK = 13, 14, 15
OUT_SIZE = 16

ERR_NONE, ERR_FRICTION, ERR_BODY = 0, 1, 2


@njit
def body_internal_force(u, v, k_row, c_row, k_link, c_link, out):
    """out = -(K u + C v) for one direction: (Nx, Ny) arrays."""
    nx, ny = u.shape
    for i in range(nx):
        ip = i + 1 if i + 1 < nx else 0
        im = i - 1 if i > 0 else nx - 1
        for j in range(ny):
            f = k_row[j] * (u[ip, j] + u[im, j] - 2.0 * u[i, j]) + c_row[j] * (v[ip, j] + v[im, j] - 2.0 * v[i, j])
            below_u = u[i, j - 1] if j > 0 else 0.0
            below_v = v[i, j - 1] if j > 0 else 0.0
            above_u = u[i, j + 1] if j + 1 < ny else 0.0
            above_v = v[i, j + 1] if j + 1 < ny else 0.0
            f += k_link[j] * (below_u - u[i, j]) + c_link[j] * (below_v - v[i, j])
            f += k_link[j + 1] * (above_u - u[i, j]) + c_link[j + 1] * (above_v - v[i, j])
            out[i, j] = f


@njit
def damping_power(v, c_row, c_link):
    """Power dissipated by the body's dampers at velocities v (Nx, Ny), W."""
    nx, ny = v.shape
    p = 0.0
    for i in range(nx):
        ip = i + 1 if i + 1 < nx else 0
        for j in range(ny):
            dvi = v[ip, j] - v[i, j]
            p += c_row[j] * dvi * dvi
            below = v[i, j - 1] if j > 0 else 0.0
            p += c_link[j] * (v[i, j] - below) ** 2
        p += c_link[ny] * v[i, ny - 1] ** 2
    return p


@njit
def body_solve(rhs, P, cyc_c, cyc_inv, cyc_q, cyc_fac, cyc_vl, work, out):
    """out = A^-1 rhs for one direction (see layout.body_operator)."""
    nx, ny = rhs.shape
    # Into the j-modes: work[i, m] = sum_j P[m, j] rhs[i, j].
    for i in range(nx):
        for m in range(ny):
            s = 0.0
            for j in range(ny):
                s += P[m, j] * rhs[i, j]
            work[i, m] = s
    # Periodic tridiagonal solve along i for each mode (Thomas + Sherman-Morrison).
    for m in range(ny):
        c = cyc_c[m]
        inv = cyc_inv[m]
        work[0, m] = work[0, m] * inv[0]
        for i in range(1, nx):
            work[i, m] = (work[i, m] + work[i - 1, m]) * inv[i]
        for i in range(nx - 2, -1, -1):
            work[i, m] -= c[i] * work[i + 1, m]
        corr = (work[0, m] + cyc_vl[m] * work[nx - 1, m]) * cyc_fac[m]
        q = cyc_q[m]
        for i in range(nx):
            work[i, m] -= corr * q[i]
    # Back: out[i, j] = sum_m P[m, j] work[i, m].
    for i in range(nx):
        for j in range(ny):
            s = 0.0
            for m in range(ny):
                s += P[m, j] * work[i, m]
            out[i, j] = s


@njit
def column_loads(x_col, half_pitch, pitch, a_row, c_row_m, cover, profile):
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
    npf = profile.shape[0]
    g = (xi + 1.0) * 0.5 * (npf - 1)
    k = int(g)
    if k >= npf - 1:
        k = npf - 2
    if k < 0:
        k = 0
    w = g - k
    return (hi - lo) * cover * ((1.0 - w) * profile[k] + w * profile[k + 1])


@njit
def release_columns(kk_from, kk_to, step, hb, nd, bv, f_tread, tv, last, t_mass, att_i0, att_w, tread_rows):
    """Columns kk_from..kk_to that were integrated in the previous step but have
    left the window rejoin the body: their momentum relative to it goes to the
    body blocks as an impulse (spread over the body step), so that dropping a
    column that still rings conserves momentum; its remaining elastic energy
    counts as dissipated (its damping would have taken it)."""
    nx = bv.shape[1]
    nt, ns, nc = tv.shape[1], tv.shape[2], tv.shape[3]
    for jt in range(nt):
        jb = tread_rows[jt]
        for kk in range(kk_from, kk_to + 1):
            k = kk % nc
            if last[jt, k] != step - 1:
                continue
            last[jt, k] = -10
            i0 = att_i0[k]
            i1 = i0 + 1 if i0 + 1 < nx else 0
            w1 = att_w[k]
            for d in range(nd):
                vb = (1.0 - w1) * bv[d, i0, jb] + w1 * bv[d, i1, jb]
                p = 0.0
                for l in range(ns):
                    p += t_mass[l] * (tv[d, jt, l, k] - vb)
                f_tread[d, i0, jb] += (1.0 - w1) * p / hb
                f_tread[d, i1, jb] += w1 * p / hb


@njit
def tread_run(jt, ka, n, kk0, step, tau, body_substeps, h, inv_h, inv_h2, nd,
              bu, bv, f_tread, tu, tv, r, nu_prev, last, contact, load, stress,
              t_mass, t_k, t_c, t_sub, t_fac_c, t_fac_inv, green,
              att_i0, att_w, jb, y_row, scale,
              fric_table, lv0, dlv, r0, pitch, dx, area,
              v_slip_x, v_slip_y, a_slip_x, a_slip_y, roll,
              s_ub, s_vb, s_u, s_f, out):
    """One tread step for the n consecutive columns ka.. of tread row jt.

    Backward Euler for each column with the body's motion as boundary, the
    friction on the bottom slice solved implicitly (see `sliding_speed`).
    The column sweeps run across columns in the inner loop (vectorized);
    the friction solve is per column.  nd = 1 integrates x only (straight
    running: the lateral state stays exactly zero).  Returns -1, or the column whose
    friction solve saw non-finite input.
    """
    nx = bu.shape[1]
    ns = tu.shape[2]
    g_b = green[ns - 1]
    # Body motion at each column's attachment, fresh columns, loads.
    for q in range(n):
        k = ka + q
        i0 = att_i0[k]
        i1 = i0 + 1 if i0 + 1 < nx else 0
        w1 = att_w[k]
        w0 = 1.0 - w1
        for d in range(nd):
            s_ub[d, q] = w0 * (bu[d, i0, jb] + bv[d, i0, jb] * tau) + w1 * (bu[d, i1, jb] + bv[d, i1, jb] * tau)
            s_vb[d, q] = w0 * bv[d, i0, jb] + w1 * bv[d, i1, jb]
        if last[jt, k] != step - 1:
            # Fresh column: at rest on the body, unstressed.
            for d in range(nd):
                ub = s_ub[d, q] - s_vb[d, q] * h
                for l in range(ns):
                    tu[d, jt, l, k] = ub
                    tv[d, jt, l, k] = s_vb[d, q]
            contact[jt, k] = 0
            r[jt, k] = 0.0
            nu_prev[jt, k] = 0.0
        last[jt, k] = step
        nload = load[jt, k] * scale
        load[jt, k] = nload
        if nload > 0.0 and contact[jt, k] == 0:
            r[jt, k] = 0.0  # a block entering the footprint starts cold
        contact[jt, k] = 1 if nload > 0.0 else 0
    # Unconstrained step: right-hand side built inside the Thomas forward sweep.
    for d in range(nd):
        a_in = a_slip_x if d == 0 else a_slip_y
        for l in range(ns):
            ml = t_mass[l]
            cl = t_c[l]
            cl1 = t_c[l + 1] if l + 1 < ns else 0.0
            lb = l + 1 if l + 1 < ns else l
            sub_l = t_sub[l]
            inv_l = t_fac_inv[l]
            if l == 0:
                for q in range(n):
                    k = ka + q
                    u0 = tu[d, jt, 0, k]
                    cu = cl * u0 + cl1 * (u0 - tu[d, jt, lb, k])
                    rhs = ml * ((u0 + h * tv[d, jt, 0, k]) * inv_h2 - a_in) + cu * inv_h
                    rhs += t_k[0] * s_ub[d, q] + t_c[0] * s_vb[d, q]
                    s_u[d, 0, q] = rhs * inv_l
            else:
                for q in range(n):
                    k = ka + q
                    u0 = tu[d, jt, l, k]
                    cu = cl * (u0 - tu[d, jt, l - 1, k]) + cl1 * (u0 - tu[d, jt, lb, k])
                    rhs = ml * ((u0 + h * tv[d, jt, l, k]) * inv_h2 - a_in) + cu * inv_h
                    s_u[d, l, q] = (rhs - sub_l * s_u[d, l - 1, q]) * inv_l
        for l in range(ns - 2, -1, -1):
            fc = t_fac_c[l]
            for q in range(n):
                s_u[d, l, q] -= fc * s_u[d, l + 1, q]
    # Friction on the bottom slices in contact.
    for q in range(n):
        k = ka + q
        fx = 0.0
        fy = 0.0
        nload = load[jt, k]
        if nload > 0.0:
            w_tx = v_slip_x + (s_u[0, ns - 1, q] - tu[0, jt, ns - 1, k]) * inv_h
            w_ty = v_slip_y + (s_u[1, ns - 1, q] - tu[1, jt, ns - 1, k]) * inv_h if nd == 2 else 0.0
            wt = math.sqrt(w_tx * w_tx + w_ty * w_ty)
            # Cold weight at mid-step slid distance (predicted with the
            # previous step's speed): second order in the step.
            cw = math.exp(-(r[jt, k] + 0.5 * h * nu_prev[jt, k]) / r0)
            nu = sliding_speed(wt, g_b * nload * inv_h, cw, fric_table, lv0, dlv, nu_prev[jt, k])
            if nu < 0.0:
                return k
            if wt > 0.0:
                # From nu + (g_b / h) mu N = wt: no second mu lookup.
                fmag = (wt - nu) * h / g_b
                fx = -fmag * w_tx / wt
                fy = -fmag * w_ty / wt
                out[OUT_FRICTION_WORK] += fmag * nu * h
            r[jt, k] += nu * h
            nu_prev[jt, k] = nu
            out[OUT_CONTACT_COLUMNS] += 1.0
            if nu > 1e-3:
                out[OUT_SLIDING_FRACTION] += 1.0
            x_col = (kk0 + q + 0.5) * pitch - 0.5 * dx - roll
            out[OUT_ROAD_X] += fx
            out[OUT_ROAD_Y] += fy
            out[OUT_MZ] += x_col * fy - y_row * fx
        s_f[0, q] = fx
        s_f[1, q] = fy
        stress[0, jt, k] = fx / area
        stress[1, jt, k] = fy / area
    # Final state and the top springs' reaction on the body.
    for d in range(nd):
        for l in range(ns):
            gl = green[l]
            for q in range(n):
                k = ka + q
                u1 = s_u[d, l, q] + s_f[d, q] * gl
                tv[d, jt, l, k] = (u1 - tu[d, jt, l, k]) * inv_h
                tu[d, jt, l, k] = u1
        for q in range(n):
            k = ka + q
            ftop = t_k[0] * (tu[d, jt, 0, k] - s_ub[d, q]) + t_c[0] * (tv[d, jt, 0, k] - s_vb[d, q])
            i0 = att_i0[k]
            i1 = i0 + 1 if i0 + 1 < nx else 0
            w1 = att_w[k]
            f_tread[d, i0, jb] += (1.0 - w1) * ftop / body_substeps
            f_tread[d, i1, jb] += w1 * ftop / body_substeps
    return -1


@njit
def advance(n_body, body_substeps, dt,
            bu, bv, mass, k_row, c_row, k_link, c_link,
            P, cyc_c, cyc_inv, cyc_q, cyc_fac, cyc_vl,
            f_tread, f_int, rhs, dv, work,
            tu, tv, r, nu_prev, last, contact, load, stress, s_ub, s_vb, s_u, s_f,
            t_mass, t_k, t_c, t_sub, t_fac_c, t_fac_inv, green,
            att_i0, att_w, tread_rows, row_y,
            fp_alpha, fp_centre, fp_cover, fp_profile, length_scale,
            fric_table, lv0, dlv, r0,
            pitch, dx, area, relax_m, lead_m,
            v_slip_x, v_slip_y, a_slip_x, a_slip_y, v_roll, normal_load,
            roll0, step0, nd, out):
    """Advance the tire by n_body body steps at constant wheel kinematics.

    bu, bv (2, Nx, Ny): body displacement and velocity (rim frame).
    tu, tv (2, nt, n, Nc): tread slices (columns innermost, so that the
    column sweeps vectorize across columns); r (nt, Nc) slid distance;
    last (nt, Nc) the tread step at which a column was last integrated (a
    column not integrated in the previous step starts afresh at rest);
    contact (nt, Nc) 1 while in the footprint; load (nt, Nc) normal force;
    stress (2, nt, Nc) friction stress on the road (Pa, force on the tread).
    roll0: material offset s (m), the distance the sheet has rolled
    through the footprint.  nd = 2 integrates x and y, nd = 1 x only (no
    lateral slip yet: the y state is zero and stays so).  Results go to `out`
    (see OUT_* indices).
    """
    nx, ny = bu.shape[1], bu.shape[2]
    nt, nc = tu.shape[1], tu.shape[3]
    circ = nx * dx
    h = dt
    inv_h = 1.0 / h
    inv_h2 = inv_h * inv_h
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
    if v_roll >= 0.0:
        x_lo, x_hi = -x_max - relax_m, x_max + lead_m
    else:
        x_lo, x_hi = -x_max - lead_m, x_max + relax_m
    half_pitch = 0.5 * pitch
    sum_rim_x = 0.0
    sum_rim_y = 0.0
    for _ in range(n_body):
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
            for jt in range(nt):
                a = fp_alpha[jt] * length_scale
                cm = fp_centre[jt] * length_scale
                for kk in range(kk_lo, kk_hi + 1):
                    k = kk % nc
                    x_col = (kk + 0.5) * pitch - 0.5 * dx - roll
                    wgt = column_loads(x_col, half_pitch, pitch, a, cm, fp_cover[jt], fp_profile[jt])
                    load[jt, k] = wgt
                    total += wgt
            scale = normal_load / total if total > 0.0 else 0.0
            # Columns just outside the window (it moves by < margin columns a step).
            margin = 3 + int(abs(v_roll) * h / pitch)
            release_columns(kk_lo - margin, kk_lo - 1, step, hb, nd, bv, f_tread, tv, last, t_mass, att_i0, att_w, tread_rows)
            release_columns(kk_hi + 1, kk_hi + margin, step, hb, nd, bv, f_tread, tv, last, t_mass, att_i0, att_w, tread_rows)
            # Pass 2: dynamics of every column in the window, row by row, in
            # runs of consecutive columns (the window may wrap around k = 0).
            n_win = min(kk_hi - kk_lo + 1, nc)  # a footprint longer than the tire is cut
            k_start = kk_lo % nc
            first = min(n_win, nc - k_start)
            for jt in range(nt):
                for seg in range(2):
                    ka = k_start if seg == 0 else 0
                    n = first if seg == 0 else n_win - first
                    if n <= 0:
                        continue
                    kk0 = kk_lo if seg == 0 else kk_lo + first
                    err = tread_run(jt, ka, n, kk0, step, tau, body_substeps, h, inv_h, inv_h2, nd,
                                    bu, bv, f_tread, tu, tv, r, nu_prev, last, contact, load, stress,
                                    t_mass, t_k, t_c, t_sub, t_fac_c, t_fac_inv, green,
                                    att_i0, att_w, tread_rows[jt], row_y[jt], scale,
                                    fric_table, lv0, dlv, r0, pitch, dx, area,
                                    v_slip_x, v_slip_y, a_slip_x, a_slip_y, roll,
                                    s_ub, s_vb, s_u, s_f, out)
                    if err >= 0:
                        out[OUT_ERROR] = ERR_FRICTION
                        out[OUT_ERR_ROW] = jt
                        out[OUT_ERR_COL] = err
                        out[OUT_ERR_SUBSTEP] = step
                        return
        # Body: trapezoidal step under the tread's mean reaction and inertia.
        for d in range(nd):
            a_in = a_slip_x if d == 0 else a_slip_y
            for i in range(nx):
                for j in range(ny):
                    work[i, j] = bu[d, i, j] + 0.5 * hb * bv[d, i, j]
            body_internal_force(work, bv[d], k_row[d], c_row[d], k_link[d], c_link[d], f_int)
            for i in range(nx):
                for j in range(ny):
                    rhs[i, j] = hb * (f_tread[d, i, j] - mass[j] * a_in + f_int[i, j])
            body_solve(rhs, P[d], cyc_c[d], cyc_inv[d], cyc_q[d], cyc_fac[d], cyc_vl[d], work, dv)
            rim = 0.0
            for i in range(nx):
                for j in range(ny):
                    u_mid = bu[d, i, j] + 0.5 * hb * (bv[d, i, j] + 0.5 * dv[i, j])
                    v_mid = bv[d, i, j] + 0.5 * dv[i, j]
                    work[i, j] = v_mid
                    bu[d, i, j] += hb * (bv[d, i, j] + 0.5 * dv[i, j])
                    bv[d, i, j] += dv[i, j]
                    if j == 0:
                        rim += k_link[d, 0] * u_mid + c_link[d, 0] * v_mid
                    if j == ny - 1:
                        rim += k_link[d, ny] * u_mid + c_link[d, ny] * v_mid
            if not math.isfinite(rim):
                out[OUT_ERROR] = ERR_BODY
                out[OUT_ERR_ROW] = d
                out[OUT_ERR_SUBSTEP] = step
                return
            if d == 0:
                sum_rim_x += rim
                out[OUT_RIM_WORK] += -rim * v_slip_x * hb
            else:
                sum_rim_y += rim
                out[OUT_RIM_WORK] += -rim * v_slip_y * hb
            out[OUT_DAMPING_WORK] += hb * damping_power(work, c_row[d], c_link[d])
        if roll > circ:
            roll -= circ
        elif roll < 0.0:
            roll += circ
    n_tread = n_body * body_substeps
    out[OUT_RIM_X] = sum_rim_x / n_body
    out[OUT_RIM_Y] = sum_rim_y / n_body
    n_contact = out[OUT_CONTACT_COLUMNS]
    out[OUT_ROAD_X] /= n_tread
    out[OUT_ROAD_Y] /= n_tread
    out[OUT_MZ] /= n_tread
    out[OUT_ROLL] = roll
    out[OUT_STEP] = step
    out[OUT_CONTACT_COLUMNS] = n_contact / n_tread
    out[OUT_SLIDING_FRACTION] = out[OUT_SLIDING_FRACTION] / n_contact if n_contact > 0 else 0.0
