"""Springs, masses and the prefactored implicit operators of the lattice.

Everything here is computed once per tire (numpy, the cyclic factors'
recurrences compiled; no MuJoCo) and handed to the kernels as arrays.
Directions are indexed d = 0 (x, circumferential) and d = 1 (y, lateral).

Body (MODEL.md section 4).  Rows j = 0..Ny-1 across the sheet; links
j = 0..Ny join row j-1 to row j, link 0 and link Ny being the rim springs.
In x the springs along i are elongation springs (k) and the links are
bending springs (k'); in y the springs along i bend (k') and the links
stretch (k).  From the membrane moduli E, G (N/m) of each region:
k_along_i = modulus * dy_row / dx and k_link = modulus * dx / dy_link.

The trapezoidal step of M u'' + C u' + K u = f needs the solve
A dv = r with A = M + dt/2 C + dt^2/4 K = I (x) B + L (x) D, B tridiagonal
in j, D diagonal in j, L the periodic second difference in i.  With
D^-1/2 B D^-1/2 = Q Lambda Q^T, A is diagonalized in j by P = Q^T D^-1/2,
leaving for every j-mode m a constant periodic tridiagonal system in i,
(Lambda_m + 2) z_i - z_(i-1) - z_(i+1) = g_i, solved in O(Nx) with
Sherman-Morrison.  Cost per solve: 2 Nx Ny^2 + 8 Nx Ny flops.  A symmetric
body's modes are even or odd across the width (`_modes`, even first): a
mirrored step's load is even, and it solves the even modes alone.

Tread columns (MODEL.md section 5): slices l = 0 (top, joined to the body)
.. n-1 (bottom, on the road); spring l joins slice l-1 (or the body) to
slice l.  A BDF2 step (and the backward-Euler step that restarts it) has
the constant tridiagonal matrix beta^2 M + beta C + K, factored once;
`green` is its response to a unit force on the bottom slice, used by the
implicit friction solve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._jit import njit
from ..params import LatticeParams, ParameterError, TreadParams


@dataclass(frozen=True)
class BodyLayout:
    mass: np.ndarray  # (Ny,) kg per block
    k_row: np.ndarray  # (2, Ny) springs along i, N/m
    c_row: np.ndarray  # (2, Ny) N s/m
    k_link: np.ndarray  # (2, Ny + 1) springs across rows, N/m
    c_link: np.ndarray  # (2, Ny + 1)
    tread_rows: np.ndarray  # (ny_tread,) body row index of each tread row
    dx_m: float
    dy_row_m: np.ndarray  # (Ny,)
    nx_blocks: int

    def describe_springs(self) -> dict[str, float]:
        """The eight spring and damper values of this mesh (tread, sidewall)."""
        t = int(self.tread_rows[0])
        return {
            "tread k (x, along i) N/m": float(self.k_row[0, t]),
            "tread gamma (x, along i) N s/m": float(self.c_row[0, t]),
            "tread k' (x, across) N/m": float(self.k_link[0, t + 1]),
            "tread gamma' (x, across) N s/m": float(self.c_link[0, t + 1]),
            "sidewall k (y, across) N/m": float(self.k_link[1, 0]),
            "sidewall gamma (y, across) N s/m": float(self.c_link[1, 0]),
            "sidewall k' (x, across) N/m": float(self.k_link[0, 0]),
            "sidewall gamma' (x, across) N s/m": float(self.c_link[0, 0]),
        }


def body_layout(p: LatticeParams) -> BodyLayout:
    ns, nt = p.ny_sidewall, p.ny_tread
    ny = p.ny
    dx = p.circumference_m / p.nx
    dy_t = p.tread_width_m / nt
    dy_s = p.sidewall_height_m / (ns + 1)  # ns + 1 links from rim to tread edge
    is_tread = np.zeros(ny, bool)
    is_tread[ns:ns + nt] = True
    dy_row = np.where(is_tread, dy_t, dy_s)
    mass = np.where(is_tread, p.mass_tread_kg / (p.nx * nt), p.mass_sidewall_kg / (p.nx * 2 * ns))
    E = np.where(is_tread, p.tread_elongation_N_per_m, p.sidewall_elongation_N_per_m)
    tE = np.where(is_tread, p.tread_elongation_damping_s, p.sidewall_elongation_damping_s)
    G = np.where(is_tread, p.tread_bending_N_per_m, p.sidewall_bending_N_per_m)
    tG = np.where(is_tread, p.tread_bending_damping_s, p.sidewall_bending_damping_s)
    # A link is a tread link only between two tread rows.
    link_tread = np.zeros(ny + 1, bool)
    link_tread[ns + 1:ns + nt] = True
    dy_link = np.where(link_tread, dy_t, dy_s)
    El = np.where(link_tread, p.tread_elongation_N_per_m, p.sidewall_elongation_N_per_m)
    tEl = np.where(link_tread, p.tread_elongation_damping_s, p.sidewall_elongation_damping_s)
    Gl = np.where(link_tread, p.tread_bending_N_per_m, p.sidewall_bending_N_per_m)
    tGl = np.where(link_tread, p.tread_bending_damping_s, p.sidewall_bending_damping_s)
    k_row = np.stack([E * dy_row / dx, G * dy_row / dx])
    c_row = np.stack([E * tE * dy_row / dx, G * tG * dy_row / dx])
    k_link = np.stack([Gl * dx / dy_link, El * dx / dy_link])
    c_link = np.stack([Gl * tGl * dx / dy_link, El * tEl * dx / dy_link])
    return BodyLayout(mass, k_row, c_row, k_link, c_link, np.arange(ns, ns + nt), dx, dy_row, p.nx)


def _tridiag(link: np.ndarray) -> np.ndarray:
    """Dense Ny x Ny stiffness of the links (rim links only on the diagonal)."""
    ny = len(link) - 1
    T = np.zeros((ny, ny))
    for j in range(ny):
        T[j, j] = link[j] + link[j + 1]
        if j > 0:
            T[j, j - 1] = T[j - 1, j] = -link[j]
    return T


@dataclass(frozen=True)
class BodyOperator:
    """Prefactored trapezoidal solve for both directions (see module doc)."""

    P: np.ndarray  # (2, Ny, Ny) rows: modes
    cyc_c: np.ndarray  # (2, Nx, Ny) Thomas super-diagonal factors (i-major: the kernel sweeps all modes at once)
    cyc_inv: np.ndarray  # (2, Nx, Ny) Thomas pivots' inverses
    cyc_q: np.ndarray  # (2, Nx, Ny) Sherman-Morrison vector
    cyc_fac: np.ndarray  # (2, Ny) 1 / (1 + v.q)
    cyc_v_last: np.ndarray  # (2, Ny) v[n-1]
    n_even: np.ndarray  # (2,) modes 0..n_even-1 are even across the width, the rest odd (0: not sorted)


def body_operator(b: BodyLayout, nx: int, dt: float) -> BodyOperator:
    ny = len(b.mass)
    a, bb = 0.5 * dt, 0.25 * dt * dt
    P = np.zeros((2, ny, ny))
    cyc_c = np.zeros((2, nx, ny))
    cyc_inv = np.zeros((2, nx, ny))
    cyc_q = np.zeros((2, nx, ny))
    cyc_fac = np.zeros((2, ny))
    cyc_vl = np.zeros((2, ny))
    n_even = np.zeros(2, np.int64)
    for d in range(2):
        B = np.diag(b.mass) + a * _tridiag(b.c_link[d]) + bb * _tridiag(b.k_link[d])
        D = a * b.c_row[d] + bb * b.k_row[d]
        s = 1.0 / np.sqrt(D)
        lam, Q, n_even[d] = _modes(s[:, None] * B * s[None, :])
        P[d] = Q.T * s[None, :]
        for m in range(ny):
            cyc_fac[d, m], cyc_vl[d, m] = _cyclic_factor_into(float(lam[m] + 2.0), -1.0, cyc_c[d, :, m],
                                                              cyc_inv[d, :, m], cyc_q[d, :, m])
    return BodyOperator(P, cyc_c, cyc_inv, cyc_q, cyc_fac, cyc_vl, n_even)


def _modes(M: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """(eigenvalues, eigenvectors as columns, n_even) of the symmetric M.  When M
    is its own mirror across the width (a symmetric body), the modes are found
    apart in the even and the odd subspace, the n_even even ones first: a load
    even across the width moves those alone, so that a mirrored step
    (`kernels.advance`) solves only them.  (One eigh over all of M mixes the
    two sidewalls' nearly equal modes into one-sided ones.)  n_even = 0 when
    M is not symmetric."""
    ny = len(M)
    if not np.array_equal(M, M[::-1, ::-1]):
        lam, Q = np.linalg.eigh(M)
        return lam, Q, 0
    h = ny // 2
    even, odd = np.zeros((ny, ny - h)), np.zeros((ny, h))
    for j in range(h):
        even[j, j] = even[ny - 1 - j, j] = odd[j, j] = math.sqrt(0.5)
        odd[ny - 1 - j, j] = -math.sqrt(0.5)
    if ny % 2:
        even[h, h] = 1.0
    lam_e, v_e = np.linalg.eigh(even.T @ M @ even)
    lam_o, v_o = np.linalg.eigh(odd.T @ M @ odd)
    return np.concatenate([lam_e, lam_o]), np.hstack([even @ v_e, odd @ v_o]), ny - h


@njit(fastmath=False)  # IEEE operations one by one: the bits of the Python floats it replaced
def _cyclic_factor_into(diag, off, c, inv, q):
    """Sherman-Morrison factors of the periodic constant tridiagonal matrix of size n =
    len(c): its Thomas factors into c and inv, the correction's solve into q; returns
    (fac, v_last).  (Compiled: in Python floats a tire's 20 took 1-2 ms of its start.)"""
    n = c.shape[0]
    gamma = -diag
    b = np.full(n, diag)
    b[0] -= gamma
    b[n - 1] -= off * off / gamma
    inv[0] = 1.0 / b[0]
    c[0] = off * inv[0]
    for i in range(1, n):
        inv[i] = 1.0 / (b[i] - off * c[i - 1])
        c[i] = off * inv[i]
    u = np.zeros(n)
    u[0] = gamma
    u[n - 1] = off
    # Thomas: forward, then back.
    q[0] = u[0] * inv[0]
    for i in range(1, n):
        q[i] = (u[i] - off * q[i - 1]) * inv[i]
    for i in range(n - 2, -1, -1):
        q[i] -= c[i] * q[i + 1]
    v_last = off / gamma
    fac = 1.0 / (1.0 + q[0] + v_last * q[n - 1])
    return fac, v_last


SCHEMES = ("bdf2", "backward_euler")
"""Index 0 and 1 of the schemes' arrays in TreadLayout: BDF2, with v_(n+1) =
beta u_(n+1) - history and beta = 3 / (2 h), and the backward-Euler step
(beta = 1 / h) that restarts it where the column's forcing jumps."""


@dataclass(frozen=True)
class TreadLayout:
    mass: np.ndarray  # (n,) kg per slice
    k: np.ndarray  # (n,) spring l joins slice l-1 (body for l = 0) to slice l
    c: np.ndarray  # (n,)
    beta: np.ndarray  # (2,) per scheme (SCHEMES): d v_(n+1) / d u_(n+1)
    sub: np.ndarray  # (2, n) sub-diagonal of the step matrix beta^2 M + beta C + K (index l: between l-1 and l)
    fac_c: np.ndarray  # (2, n) its Thomas factors
    fac_inv: np.ndarray  # (2, n)
    green: np.ndarray  # (2, n) its response to a unit bottom force
    area_m2: float
    pitch_m: float
    decay_time_s: float  # e-folding time of the column's first mode


def tread_layout(t: TreadParams, lat: LatticeParams, dt: float) -> TreadLayout:
    n = t.n_slices
    dx = lat.circumference_m / lat.nx
    pitch = dx / t.columns_per_block
    area = pitch * lat.tread_width_m / lat.ny_tread
    frac = (np.arange(n) + 0.5) / n
    G = t.shear_modulus_top_Pa + (t.shear_modulus_bottom_Pa - t.shear_modulus_top_Pa) * frac
    k = G * area * n / t.height_m
    c = k * t.damping_s
    mass = np.full(n, t.density_kg_per_m3 * area * t.height_m / n)
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    for l in range(n):
        K[l, l] += k[l]
        C[l, l] += c[l]
        if l + 1 < n:
            K[l, l] += k[l + 1]
            C[l, l] += c[l + 1]
            K[l, l + 1] = K[l + 1, l] = -k[l + 1]
            C[l, l + 1] = C[l + 1, l] = -c[l + 1]
    beta = np.array([1.5 / dt, 1.0 / dt])
    sub, fac_c, fac_inv, green = (np.zeros((2, n)) for _ in range(4))
    e = np.zeros(n)
    e[-1] = 1.0
    for s_, b in enumerate(beta):
        A = np.diag(mass) * b ** 2 + C * b + K
        diag = np.diag(A)
        sub[s_, 1:] = np.diag(A, -1)
        fac_inv[s_, 0] = 1.0 / diag[0]
        for l in range(1, n):
            fac_c[s_, l - 1] = sub[s_, l] * fac_inv[s_, l - 1]
            fac_inv[s_, l] = 1.0 / (diag[l] - sub[s_, l] * fac_c[s_, l - 1])
        green[s_] = np.linalg.solve(A, e)
    # First mode of the column with a free bottom and fixed top.
    w2, vec = np.linalg.eigh(K / np.sqrt(np.outer(mass, mass)))
    w1sq = w2[0]
    decay = 2.0 / (t.damping_s * w1sq) if t.damping_s > 0 else math.inf
    if not np.all(np.isfinite(green)) or np.any(green[:, -1] <= 0):
        raise ParameterError("tread", "the tread column matrix is singular")
    return TreadLayout(mass, k, c, beta, sub, fac_c, fac_inv, green, area, pitch, decay)


def column_attachment(lat: LatticeParams, t: TreadParams) -> tuple[np.ndarray, np.ndarray]:
    """Body block index i0 and weight w of block i0 + 1 for each tread column.

    Column k sits at material coordinate (k + 1/2) pitch - dx/2 and body
    block i at i dx, so a column is joined to its two nearest blocks by
    linear interpolation (and passes its reaction back with the same weights).
    """
    ncol = lat.nx * t.columns_per_block
    f = (np.arange(ncol) + 0.5) / t.columns_per_block - 0.5
    i0 = np.floor(f)
    return (i0.astype(np.int64) % lat.nx), f - i0
