"""Road roughness power spectra C(q).

C(q) is the isotropic 2D surface roughness power spectrum in m^4, defined so that
the mean-square height is

    h_rms^2 = integral d^2q C(q) = 2 pi integral_0^inf dq q C(q).

Three sources:

* :class:`SelfAffineRoughness`: a self-affine (fractal) surface with a roll-off,
  ``C(q) = C0`` for ``q0 <= q < qr`` and ``C0 (q/qr)^(-2(H+1))`` for
  ``qr <= q <= q1``, zero outside ``[q0, q1]``. ``C0`` follows from ``h_rms``.
* :func:`from_profile_1d` / :func:`from_profile_2d`: periodograms of measured
  height profiles (1D line scans are converted to the isotropic 2D spectrum).
* :func:`load_table` / :class:`TabulatedRoughness`: a (q, C) table, interpolated
  log-log.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..io import read_numeric_columns

__all__ = [
    "SelfAffineRoughness",
    "TabulatedRoughness",
    "from_profile_1d",
    "from_profile_2d",
    "convert_1d_to_2d",
    "load_table",
    "passenger_asphalt",
]


@dataclass(frozen=True)
class SelfAffineRoughness:
    """Self-affine road with a roll-off.

    Attributes
    ----------
    H : Hurst exponent (dimensionless, 0 < H < 1; asphalt ~0.8).
    h_rms_m : rms height over ``[q0, q1]`` in m.
    q0_per_m : smallest wavevector (long-wavelength cut-off) in 1/m.
    q1_per_m : largest wavevector (short-wavelength cut-off) in 1/m.
    qr_per_m : roll-off wavevector in 1/m (``q0 <= qr < q1``); ``None`` means
        ``qr = q0`` (no roll-off plateau).
    """

    H: float
    h_rms_m: float
    q0_per_m: float
    q1_per_m: float
    qr_per_m: float | None = None

    def validate(self) -> None:
        if not (0.0 < self.H < 1.0):
            raise ValueError("H: must lie in (0, 1)")
        if not (self.h_rms_m > 0.0):
            raise ValueError("h_rms_m: must be positive")
        if not (self.q0_per_m > 0.0):
            raise ValueError("q0_per_m: must be positive")
        if not (self.q1_per_m > self.q0_per_m):
            raise ValueError("q1_per_m: must exceed q0_per_m")
        qr = self.qr
        if not (self.q0_per_m <= qr < self.q1_per_m):
            raise ValueError("qr_per_m: must lie in [q0_per_m, q1_per_m)")

    @property
    def qr(self) -> float:
        return self.q0_per_m if self.qr_per_m is None else float(self.qr_per_m)

    @property
    def q0(self) -> float:
        return float(self.q0_per_m)

    @property
    def q1(self) -> float:
        return float(self.q1_per_m)

    @property
    def C0(self) -> float:
        """Plateau value C(q0..qr) in m^4 fixed by h_rms (closed form)."""
        H, q0, qr, q1 = self.H, self.q0_per_m, self.qr, self.q1_per_m
        # 2 pi [ C0 (qr^2 - q0^2)/2 + C0 qr^(2H+2) int_qr^q1 q^(-2H-1) dq ]
        plateau = 0.5 * (qr * qr - q0 * q0)
        tail = qr ** (2 * H + 2) * (qr ** (-2 * H) - q1 ** (-2 * H)) / (2 * H)
        return self.h_rms_m ** 2 / (2.0 * np.pi * (plateau + tail))

    def C(self, q) -> np.ndarray:
        """Power spectrum in m^4 at wavevectors ``q`` (1/m)."""
        q = np.asarray(q, dtype=float)
        c = self.C0 * np.where(q < self.qr, 1.0, (np.maximum(q, 1e-300) / self.qr) ** (-2.0 * (self.H + 1.0)))
        return np.where((q >= self.q0_per_m * (1 - 1e-12)) & (q <= self.q1_per_m * (1 + 1e-12)), c, 0.0)


@dataclass(frozen=True)
class TabulatedRoughness:
    """C(q) from a table, interpolated linearly in (log q, log C).

    ``q_per_m`` increasing, ``C_m4`` positive. ``q0``/``q1`` default to the table
    ends and may be narrowed (e.g. a yield cut-off q1 inside the measured range).
    """

    q_per_m: tuple
    C_m4: tuple
    q0_per_m: float | None = None
    q1_per_m: float | None = None

    def validate(self) -> None:
        q = np.asarray(self.q_per_m, float)
        c = np.asarray(self.C_m4, float)
        if q.ndim != 1 or q.size < 2 or q.shape != c.shape:
            raise ValueError("C_m4: table needs >= 2 (q, C) rows of equal length")
        if np.any(np.diff(q) <= 0) or q[0] <= 0:
            raise ValueError("q_per_m: must be positive and increasing")
        if np.any(c <= 0):
            raise ValueError("C_m4: must be positive")
        if not (q[0] * (1 - 1e-9) <= self.q0 < self.q1 <= q[-1] * (1 + 1e-9)):
            raise ValueError("q1_per_m: [q0, q1] must lie inside the table")

    @property
    def q0(self) -> float:
        return float(self.q_per_m[0] if self.q0_per_m is None else self.q0_per_m)

    @property
    def q1(self) -> float:
        return float(self.q_per_m[-1] if self.q1_per_m is None else self.q1_per_m)

    def C(self, q) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        lq = np.log(np.asarray(self.q_per_m, float))
        lc = np.log(np.asarray(self.C_m4, float))
        c = np.exp(np.interp(np.log(np.maximum(q, 1e-300)), lq, lc))
        return np.where((q >= self.q0 * (1 - 1e-12)) & (q <= self.q1 * (1 + 1e-12)), c, 0.0)

    def h_rms(self) -> float:
        q = np.geomspace(self.q0, self.q1, 2000)
        return float(np.sqrt(2 * np.pi * np.trapezoid(q * self.C(q), q)))


def _periodogram_1d(h: np.ndarray, dx: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided wavevectors q_k > 0 and the 1D PSD C1(q_k) in m^3.

    Convention: ``C1(q) = (1/2pi) int dx <h(x) h(0)> exp(-i q x)`` so that
    ``h_rms^2 = int_{-inf}^{inf} C1 dq = 2 int_0^inf C1 dq``. The periodogram
    estimate for N samples of spacing dx (length L = N dx) is
    ``C1(q_k) = dx^2 / (2 pi L) |FFT(h)_k|^2`` at ``q_k = 2 pi k / L``.
    """
    h = np.asarray(h, float)
    h = h - h.mean()
    n = h.size
    L = n * dx
    F = np.fft.rfft(h * np.hanning(n) / np.sqrt(np.mean(np.hanning(n) ** 2)))
    k = np.arange(F.size)
    q = 2 * np.pi * k / L
    c1 = dx * dx / (2 * np.pi * L) * np.abs(F) ** 2
    return q[1:], c1[1:]


def convert_1d_to_2d(q: np.ndarray, C1: np.ndarray, n_u: int = 64) -> np.ndarray:
    """Isotropic 2D spectrum from the 1D (line-scan) spectrum.

    For an isotropic surface the 1D and 2D spectra are related by
    ``C1(q) = int dq_y C(sqrt(q^2 + q_y^2))``, inverted (Abel transform) as

        C(q) = -(1/pi) int_q^inf dq' C1'(q') / sqrt(q'^2 - q^2)
             = -(1/pi) int_0^inf du C1'(q cosh u)          (q' = q cosh u).

    C1' is taken by finite differences in log-log space of the (smoothed) input;
    beyond the last q, C1 is taken as zero. A power law
    ``C1 ~ q^-(2H+1)`` maps to ``C ~ q^-(2H+2)``.
    """
    q = np.asarray(q, float)
    C1 = np.asarray(C1, float)
    lq, lc = np.log(q), np.log(np.maximum(C1, 1e-300))
    slope = np.gradient(lc, lq)  # dlnC1/dlnq
    u_max = np.arccosh(q[-1] / q)  # upper limit for each q
    out = np.empty_like(q)
    xg, wg = np.polynomial.legendre.leggauss(n_u)
    for i in range(q.size):
        if u_max[i] <= 0:
            out[i] = 0.0
            continue
        u = 0.5 * u_max[i] * (xg + 1)
        w = 0.5 * u_max[i] * wg
        qq = q[i] * np.cosh(u)
        lqq = np.log(qq)
        c1 = np.exp(np.interp(lqq, lq, lc))
        dc1 = np.interp(lqq, lq, slope) * c1 / qq
        out[i] = -np.sum(w * dc1) / np.pi
    return np.maximum(out, 0.0)


def _log_bin(q: np.ndarray, c: np.ndarray, per_decade: int) -> tuple[np.ndarray, np.ndarray]:
    edges = 10 ** np.arange(np.floor(np.log10(q.min())), np.log10(q.max()) + 1.0 / per_decade, 1.0 / per_decade)
    idx = np.digitize(q, edges)
    qb, cb = [], []
    for b in np.unique(idx):
        m = idx == b
        if np.any(m) and np.all(c[m] > 0):
            qb.append(np.exp(np.mean(np.log(q[m]))))
            cb.append(np.mean(c[m]))
    return np.asarray(qb), np.asarray(cb)


def from_profile_1d(h_m, dx_m: float, per_decade: int = 10, q1_per_m: float | None = None) -> TabulatedRoughness:
    """Isotropic C(q) from a measured 1D height profile ``h_m`` (m) of spacing ``dx_m``.

    Periodogram (Hann window, see :func:`_periodogram_1d`), log-binned
    (``per_decade`` bins), then the 1D->2D conversion of :func:`convert_1d_to_2d`.
    """
    q, c1 = _periodogram_1d(np.asarray(h_m, float), float(dx_m))
    qb, cb = _log_bin(q, c1, per_decade)
    C = convert_1d_to_2d(qb, cb)
    keep = C > 0
    return TabulatedRoughness(tuple(qb[keep]), tuple(C[keep]), q1_per_m=q1_per_m)


def from_profile_2d(h_m, dx_m: float, dy_m: float | None = None, per_decade: int = 10,
                    q1_per_m: float | None = None) -> TabulatedRoughness:
    """Isotropic C(q) from a measured 2D height map ``h_m[ny, nx]`` (m).

    ``C(q) = dx^2 dy^2 / ((2 pi)^2 A) |FFT2(h)|^2`` with A the scanned area,
    averaged over the azimuth in log bins, so that ``h_rms^2 = int d^2q C``.
    """
    dy_m = dx_m if dy_m is None else dy_m
    h = np.asarray(h_m, float)
    h = h - h.mean()
    ny, nx = h.shape
    A = nx * dx_m * ny * dy_m
    F = np.fft.fft2(h)
    qx = 2 * np.pi * np.fft.fftfreq(nx, d=dx_m)
    qy = 2 * np.pi * np.fft.fftfreq(ny, d=dy_m)
    Q = np.sqrt(qx[None, :] ** 2 + qy[:, None] ** 2)
    C = (dx_m * dy_m) ** 2 / ((2 * np.pi) ** 2 * A) * np.abs(F) ** 2
    m = Q > 0
    qb, cb = _log_bin(Q[m], C[m], per_decade)
    return TabulatedRoughness(tuple(qb), tuple(cb), q1_per_m=q1_per_m)


def load_table(path: str, q1_per_m: float | None = None) -> TabulatedRoughness:
    """Load a (q [1/m], C [m^4]) table: two columns, comma or whitespace separated,
    ``#`` comments, an optional header row."""
    a = read_numeric_columns(path, 2, "roughness table")
    t = TabulatedRoughness(tuple(a[:, 0]), tuple(a[:, 1]), q1_per_m=q1_per_m)
    t.validate()
    return t


def passenger_asphalt() -> SelfAffineRoughness:
    """The default asphalt road (see docs/theory.md): H = 0.7, h_rms = 0.16 mm,
    q0 = 300 1/m, roll-off qr = 800 1/m (aggregate, 7.9 mm), q1 = 3e6 1/m (yield
    cut-off); rms slope 1.8."""
    return SelfAffineRoughness(H=0.7, h_rms_m=0.16e-3, q0_per_m=300.0, q1_per_m=3.0e6, qr_per_m=800.0)
