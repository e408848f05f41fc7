"""Footprint geometry and pressure (MODEL.md section 6).

The footprint is fixed relative to the rim, x along the heading (x > 0 the
leading edge, where tread enters when rolling forward), y across (y > 0 to
the wheel's left).  For each tread row j it is an interval
[c_j - a_j, c_j + a_j] along x with a relative pressure profile over the
row's normalized coordinate xi in [-1, 1].  The load sets the length:
a_j = L alpha_j with L chosen so that the area is F_N / p for the mean
pressure p; the width is fixed.  The kernels weigh every tread column's
normal force by its overlap with the interval and rescale the sum to F_N,
so the load is exact at all times however coarse the mesh.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._jit import njit
from .params import FootprintParams, LatticeParams, ParameterError

N_PROFILE = 33
_SUB = 16  # sub-samples across a row band for its shape factor


@dataclass(frozen=True)
class FootprintGeometry:
    """Per tread row: `alpha` (half length / L), `centre` (centre / L),
    `cover` (fraction of the row band inside the footprint's width), and
    `profile` (n_rows, N_PROFILE): relative pressure on xi = -1..1."""

    alpha: np.ndarray
    centre: np.ndarray
    cover: np.ndarray
    profile: np.ndarray
    row_y_m: np.ndarray
    row_width_m: float
    pressure_Pa: float

    def __post_init__(self):
        # The area per unit L, sum_j 2 alpha_j dy cover_j: asked for at every advance.
        object.__setattr__(self, "_area_per_L", 2.0 * self.row_width_m * float(np.sum(self.alpha * self.cover)))

    def length_scale_m(self, normal_load_N: float) -> float:
        """L such that sum_j 2 a_j dy cover_j = F_N / p."""
        return length_scale(normal_load_N, self.pressure_Pa, self._area_per_L)

    def half_lengths_m(self, normal_load_N: float) -> np.ndarray:
        return self.alpha * self.length_scale_m(normal_load_N)


@njit(fastmath=False)
def probe_positions(abs_centre, alpha, L, margin_m, index, out):
    """len(out) positions (m) equally spaced over the longest reach of the rows
    (|centre| + alpha, times the length scale L) and margin_m beyond each end, in
    np.linspace's operations (index: 0, 1, ..., len(out) - 1 as floats)."""
    half = -math.inf
    for i in range(len(alpha)):
        half = max(half, abs_centre[i] * L + alpha[i] * L)
    half += margin_m
    step = (half - (-half)) / (len(out) - 1)
    for k in range(len(out)):
        out[k] = index[k] * step + (-half)
    out[-1] = half


@njit(fastmath=False)
def length_scale(normal_load_N, pressure_Pa, area_per_L):
    """`FootprintGeometry.length_scale_m` (m) from the load (N), the mean pressure (Pa) and
    the area per unit L (m): compiled, so that the tire's compiled call shares it."""
    return max(normal_load_N, 0.0) / pressure_Pa / area_per_L


def tread_row_y(lattice: LatticeParams) -> np.ndarray:
    """Lateral position of each tread row's centre line (m)."""
    dy = lattice.tread_width_m / lattice.ny_tread
    return -0.5 * lattice.tread_width_m + dy * (np.arange(lattice.ny_tread) + 0.5)


def footprint_geometry(p: FootprintParams, lattice: LatticeParams) -> FootprintGeometry:
    """Prepare the footprint for the kernels; errors name the offending field."""
    y = tread_row_y(lattice)
    dy = lattice.tread_width_m / lattice.ny_tread
    half_w = 0.5 * p.width_m
    n = len(y)
    alpha = np.zeros(n)
    centre = np.zeros(n)
    cover = np.zeros(n)
    xi = np.linspace(-1.0, 1.0, N_PROFILE)
    profile = np.ones((n, N_PROFILE))
    pmap = _load_map(p.pressure_map_csv) if p.shape == "map" else None
    for j in range(n):
        ys = y[j] + dy * ((np.arange(_SUB) + 0.5) / _SUB - 0.5)
        inside = np.abs(ys) < half_w
        cover[j] = inside.mean()
        if not inside.any():
            continue
        eta = ys[inside] / half_w
        if p.shape == "rectangle":
            alpha[j] = 1.0
        elif p.shape == "ellipse":
            alpha[j] = float(np.mean(np.sqrt(1.0 - eta ** 2)))
        elif p.shape == "trapezoid":
            kappa = (p.trapezoid_ratio - 1.0) / (p.trapezoid_ratio + 1.0)
            alpha[j] = float(np.mean(1.0 + kappa * eta))
        else:
            alpha[j], centre[j], profile[j] = _map_row(pmap, float(np.mean(eta)), xi)
    if not np.any(alpha * cover > 0):
        raise ParameterError("footprint.width_m", "the footprint covers no tread row")
    profile *= 1.0 + p.inlet_gradient * xi[None, :]
    # Mean relative pressure over the contact must be 1: normalize by area.
    mean = np.sum(cover * alpha * profile.mean(axis=1)) / np.sum(cover * alpha)
    profile /= mean
    return FootprintGeometry(alpha, centre, cover, profile, y, dy, p.pressure_Pa)


def _load_map(path: str | None) -> np.ndarray:
    import io
    import warnings

    from .io import read_text_file

    if not path:
        raise ParameterError("footprint.pressure_map_csv", f"no such file: {path}")
    text = read_text_file(path, "footprint.pressure_map_csv")
    try:
        with warnings.catch_warnings():  # an empty file: numpy warns before the error below
            warnings.simplefilter("ignore")
            grid = np.loadtxt(io.StringIO(text), delimiter=",", comments="#", ndmin=2)
    except ValueError as exc:
        raise ParameterError("footprint.pressure_map_csv", f"{path}: not a numeric CSV grid ({exc})") from None
    if grid.shape[0] < 2 or grid.shape[1] < 3 or np.any(grid < 0) or not np.all(np.isfinite(grid)) or grid.max() <= 0:
        raise ParameterError("footprint.pressure_map_csv", f"{path}: need a grid of >= 2 x 3 non-negative values, some > 0")
    return grid


def _map_row(grid: np.ndarray, eta: float, xi: np.ndarray):
    """Shape factor, centre and profile of one row of a pressure map.

    The map spans y = -w/2..w/2 (rows) and x = -1..1 in units of L (columns);
    its mean over the footprint is normalized later.
    """
    ny, nx = grid.shape
    gy = (eta + 1.0) * 0.5 * (ny - 1)
    k = min(int(gy), ny - 2)
    w = gy - k
    row = (1 - w) * grid[k] + w * grid[k + 1]
    xs = np.linspace(-1.0, 1.0, nx)
    nz = np.nonzero(row > 0)[0]
    if len(nz) == 0:
        return 0.0, 0.0, np.ones_like(xi)
    dx = xs[1] - xs[0]
    lo, hi = xs[nz[0]] - 0.5 * dx, xs[nz[-1]] + 0.5 * dx
    lo, hi = max(lo, -1.0), min(hi, 1.0)
    a, c = 0.5 * (hi - lo), 0.5 * (hi + lo)
    prof = np.interp(c + a * xi, xs, row)
    # Absolute map values: rows keep their pressure ratio (the caller normalizes
    # the mean over the whole footprint); the floor keeps holes in a row loaded.
    prof = np.maximum(prof, 1e-3 * row.max())
    return a, c, prof
