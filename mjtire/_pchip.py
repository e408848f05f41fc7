"""Monotone piecewise cubic (PCHIP) resampling in numpy.

The friction tables are PCHIP-resampled from the branches files at every
run's start.  scipy's `PchipInterpolator` costs its import, a third of a
second of `mjtire run`'s two; this is the same interpolant in the same
operations (Fritsch-Butland derivatives, Moler's one-sided end slopes, the
Hermite cubic's coefficients and their evaluation as scipy's PPoly does
it), so it gives the same bits (tests/test_friction.py compares the two).
"""

from __future__ import annotations

import numpy as np


def _end_slope(h0, h1, m0, m1):
    """The one-sided three-point slope at an end, kept from overshooting (Moler, pchiptx)."""
    d = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    mask = np.sign(d) != np.sign(m0)
    mask2 = (np.sign(m0) != np.sign(m1)) & (np.abs(d) > 3.0 * np.abs(m0))
    mmm = (~mask) & mask2
    d[mask] = 0.0
    d[mmm] = 3.0 * m0[mmm]
    return d


def _slopes(h, y):
    """The interpolant's slopes at the nodes, y (n, m), h (n - 1, 1) the spacings."""
    mk = (y[1:] - y[:-1]) / h
    if len(y) == 2:  # two nodes: the line through them
        return np.stack([mk[0], mk[0]])
    smk = np.sign(mk)
    flat = (smk[1:] != smk[:-1]) | (mk[1:] == 0) | (mk[:-1] == 0)  # an extremum or a flat side: 0
    w1 = 2 * h[1:] + h[:-1]
    w2 = h[1:] + 2 * h[:-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        whmean = (w1 / mk[:-1] + w2 / mk[1:]) / (w1 + w2)
    dk = np.zeros_like(y)
    dk[1:-1][~flat] = 1.0 / whmean[~flat]
    dk[0] = _end_slope(h[0], h[1], mk[0], mk[1])
    dk[-1] = _end_slope(h[-1], h[-2], mk[-1], mk[-2])
    return dk


def pchip(x, y, x_new, axis: int = -1) -> np.ndarray:
    """y (sampled at the strictly increasing nodes x along `axis`) at x_new (1-D), by
    the monotone piecewise cubic through them: no overshoot between the nodes, C1 at
    them, extrapolated by the end pieces.  The result has x_new's length on `axis`."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    x_new = np.asarray(x_new, dtype=float)
    if x.ndim != 1 or len(x) < 2 or y.shape[axis] != len(x) or x_new.ndim != 1:
        raise ValueError(f"pchip needs 1-D nodes (2 or more), y of their length along axis {axis} and 1-D x_new")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError("pchip: the nodes and values must be finite")
    h = np.diff(x)
    if np.any(h <= 0):
        raise ValueError("pchip: the nodes must increase strictly")
    yy = np.moveaxis(y, axis, 0)
    rest = yy.shape[1:]
    yy = yy.reshape(len(x), -1)
    hr = h[:, None]
    dk = _slopes(hr, yy)
    # The Hermite cubic on each interval, highest power first (scipy's CubicHermiteSpline).
    slope = np.diff(yy, axis=0) / hr
    t = (dk[:-1] + dk[1:] - 2 * slope) / hr
    c0, c1, c2, c3 = t / hr, (slope - dk[:-1]) / hr - t, dk[:-1], yy[:-1]
    # Each point on its interval, the last one closed, ends extended; evaluated as PPoly does.
    i = np.clip(np.searchsorted(x, x_new, side="right") - 1, 0, len(x) - 2)
    s = (x_new - x[i])[:, None]
    ss = s * s
    out = c3[i] + c2[i] * s
    out = out + c1[i] * ss
    out = out + c0[i] * (ss * s)
    return np.moveaxis(out.reshape((len(x_new),) + rest), 0, axis % y.ndim)
