"""Lowest vibration modes of the free-rolling body (rim held, no road contact).

The sheet is uniform around the circumference, so its modes are Fourier
modes in i; the circumferentially uniform one (n = 0) is the lowest: in x
the belt rotating against the rim on the sidewalls (the in-plane
rotational mode), in y the belt moving sideways (the lateral mode).  For
n = 0 the springs along i are idle and each direction is an Ny-degree of
freedom system M q'' + C q' + K q = 0 across the rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .layout import BodyLayout, _tridiag


@dataclass(frozen=True)
class Mode:
    frequency_Hz: float
    damping_ratio: float


def lowest_mode(body: BodyLayout, direction: int, n: int = 0) -> Mode:
    """Lowest mode of Fourier order n in direction 0 (x, rotational) or 1 (y, lateral).

    From the complex eigenvalues lambda of the first-order system:
    f = |lambda| / 2 pi and zeta = -Re(lambda) / |lambda|.
    """
    nx = body.nx_blocks
    lam_i = 2.0 - 2.0 * np.cos(2.0 * np.pi * n / nx)
    d = direction
    M = np.diag(body.mass)
    K = _tridiag(body.k_link[d]) + lam_i * np.diag(body.k_row[d])
    C = _tridiag(body.c_link[d]) + lam_i * np.diag(body.c_row[d])
    ny = len(body.mass)
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((ny, ny)), np.eye(ny)], [-Minv @ K, -Minv @ C]])
    ev = np.linalg.eigvals(A)
    ev = ev[np.imag(ev) > 1e-9] if np.any(np.imag(ev) > 1e-9) else ev
    k = int(np.argmin(np.abs(ev)))
    w = abs(ev[k])
    return Mode(float(w / (2 * np.pi)), float(-ev[k].real / w))
