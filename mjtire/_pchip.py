"""Monotone piecewise cubic (PCHIP) resampling, compiled.

The friction tables are PCHIP-resampled from the branches files at every
run's start (a tire's heat resamples them at each of its 300 or so
temperature bins).  scipy's `PchipInterpolator` costs its import, a third of
a second of `mjtire run`'s two; this is the same interpolant in the same
operations (Fritsch-Butland derivatives, Moler's one-sided end slopes, the
Hermite cubic's coefficients and their evaluation as scipy's PPoly does
it), compiled without contraction, so it gives the same bits
(tests/test_friction.py compares the two).  In numpy, with its temporaries,
it took 8-17 ms of a quarter car's 23-30 ms start.
"""

from __future__ import annotations

import numpy as np

from ._jit import njit


@njit(inline="always", fastmath=False)
def _sign(v):
    """np.sign: -1, 0 or 1, NaN for NaN."""
    if v > 0.0:
        return 1.0
    if v < 0.0:
        return -1.0
    return v if v != v else 0.0


@njit(inline="always", fastmath=False)
def _end_slope(h0, h1, m0, m1):
    """The one-sided three-point slope at an end, kept from overshooting (Moler, pchiptx)."""
    d = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    if _sign(d) != _sign(m0):
        return 0.0
    if _sign(m0) != _sign(m1) and abs(d) > 3.0 * abs(m0):
        return 3.0 * m0
    return d


@njit(fastmath=False)  # IEEE operations one by one, as numpy's: scipy's bits
def _pchip_columns(x, y, x_new, out):
    """Each column of y (n, m), sampled at the nodes x (n,), at x_new (k,), into out (k, m)."""
    n, m = y.shape
    mk = np.empty((n - 1, m))
    dk = np.empty((n, m))
    c = np.empty((n - 1, 4, m))  # per interval, the cubic's coefficients of each column
    for i in range(n - 1):
        h = x[i + 1] - x[i]
        for j in range(m):
            mk[i, j] = (y[i + 1, j] - y[i, j]) / h
    if n == 2:  # two nodes: the line through them
        dk[0] = mk[0]
        dk[1] = mk[0]
    else:
        for i in range(1, n - 1):
            h0, h1 = x[i] - x[i - 1], x[i + 1] - x[i]
            w1 = 2 * h1 + h0
            w2 = h1 + 2 * h0
            for j in range(m):
                if _sign(mk[i, j]) != _sign(mk[i - 1, j]) or mk[i, j] == 0 or mk[i - 1, j] == 0:
                    dk[i, j] = 0.0  # an extremum or a flat side
                else:
                    dk[i, j] = 1.0 / ((w1 / mk[i - 1, j] + w2 / mk[i, j]) / (w1 + w2))
        for j in range(m):
            dk[0, j] = _end_slope(x[1] - x[0], x[2] - x[1], mk[0, j], mk[1, j])
            dk[n - 1, j] = _end_slope(x[n - 1] - x[n - 2], x[n - 2] - x[n - 3], mk[n - 2, j], mk[n - 3, j])
    # The Hermite cubic on each interval, highest power first (scipy's CubicHermiteSpline).
    for i in range(n - 1):
        h = x[i + 1] - x[i]
        for j in range(m):
            t = (dk[i, j] + dk[i + 1, j] - 2 * mk[i, j]) / h
            c[i, 0, j] = t / h
            c[i, 1, j] = (mk[i, j] - dk[i, j]) / h - t
            c[i, 2, j] = dk[i, j]
            c[i, 3, j] = y[i, j]
    # Each point's interval, the last one closed, ends extended (np.searchsorted(side="right") - 1).
    at = np.empty(x_new.shape[0], dtype=np.int64)
    for p in range(x_new.shape[0]):
        lo, hi = 0, n
        while lo < hi:
            mid = (lo + hi) // 2
            if x[mid] <= x_new[p]:
                lo = mid + 1
            else:
                hi = mid
        at[p] = min(max(lo - 1, 0), n - 2)
    for j in range(m):  # a column at a time: `out` is laid out for that (`pchip`, `friction._on_grid`)
        for p in range(x_new.shape[0]):  # evaluated as PPoly does
            i = at[p]
            s = x_new[p] - x[i]
            ss = s * s
            v = c[i, 3, j] + c[i, 2, j] * s
            v = v + c[i, 1, j] * ss
            out[p, j] = v + c[i, 0, j] * (ss * s)


def pchip(x, y, x_new, axis: int = -1) -> np.ndarray:
    """y (sampled at the strictly increasing nodes x along `axis`) at x_new (1-D), by
    the monotone piecewise cubic through them: no overshoot between the nodes, C1 at
    them, extrapolated by the end pieces.  The result has x_new's length on `axis`."""
    x, y, x_new = _checked(x, y, x_new, axis)
    yy = np.moveaxis(y, axis, 0)
    rest = yy.shape[1:]
    yy = yy.reshape(len(x), -1)
    out = np.empty((yy.shape[1], len(x_new))).T
    _pchip_columns(x, np.ascontiguousarray(yy), x_new, out)
    return np.moveaxis(out.reshape((len(x_new),) + rest), 0, axis % y.ndim)


def pchip_into(x, y, x_new, out) -> None:
    """`pchip(x, y, x_new, axis=0)` of y (n, m) written into out (len(x_new), m), a view
    into the caller's array (fastest where out[:, j] is contiguous)."""
    x, y, x_new = _checked(x, y, x_new, 0)
    if y.ndim != 2 or out.shape != (len(x_new), y.shape[1]):
        raise ValueError(f"pchip_into needs y (n, m) and out (len(x_new), m), got {y.shape} and {out.shape}")
    _pchip_columns(x, np.ascontiguousarray(y), x_new, out)


def _checked(x, y, x_new, axis):
    """(x, y, x_new) as float arrays, or ValueError for what `pchip` cannot interpolate."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    x_new = np.asarray(x_new, dtype=float)
    if x.ndim != 1 or len(x) < 2 or y.shape[axis] != len(x) or x_new.ndim != 1:
        raise ValueError(f"pchip needs 1-D nodes (2 or more), y of their length along axis {axis} and 1-D x_new")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError("pchip: the nodes and values must be finite")
    if np.any(np.diff(x) <= 0):
        raise ValueError("pchip: the nodes must increase strictly")
    return x, y, x_new
