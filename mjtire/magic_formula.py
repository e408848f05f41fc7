"""A Magic Formula 6.1 evaluator (steady state, pure numpy), from `.tir` coefficients.

No well-kept Python package evaluates MF 6.1 `.tir` files (the package lists
hold a 0.1 "pacejka" with the four-coefficient formula and nothing else), so
this one follows the published equations: H. B. Pacejka, *Tire and Vehicle
Dynamics*, 3rd ed. (2012), section 4.3.2 with the inflation pressure terms of
I. J. M. Besselink, A. J. C. Schmeitz, H. B. Pacejka, "An improved Magic
Formula/Swift tyre model that can handle inflation pressure changes",
Vehicle System Dynamics 48 sup1 (2010) 337-352.  Covered: pure slip F_x0,
F_y0, M_z0 and combined slip F_x, F_y, M_z with load, camber and pressure
dependence.  Left out (all 1 / 0 here): turn slip (the zeta factors), the
low-speed corrections, speed dependence of friction (LMUV), M_x, M_y, the
relaxation behaviour and the radius model.

Sign convention: ISO / TYDEX W axes, as in every `.tir`: kappa > 0 driving,
alpha > 0 gives F_y < 0 (PKY1 < 0), M_z > 0 turns the heading towards the
velocity, gamma > 0 tilts the top of the wheel to the right seen from
behind (a rotation about +x, y pointing left), so that its camber thrust is
F_y < 0 (PKY6 < 0).  mjtire's convention differs in the slip ratio,
`kappa = -s` (mjtire's s > 0 is braking), and in the camber, `gamma =
-camber` (mjtire's camber > 0 leans left, thrust F_y > 0); alpha = mjtire's
slip angle theta, and F_x, F_y, M_z of mjtire are the MF ones
(`from_mjtire_slip`, `from_mjtire_camber`).

Units: N, rad, Pa, m.  Missing coefficients are 0, missing scaling factors
(names starting with L) 1; FNOMIN and UNLOADED_RADIUS are required.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .tir import TirError, TirFile, read_tir

EPS = 1e-9
"""Guards the divisions (the equations' epsilon)."""
A_MU = 10.0
"""The digressive friction scaling factor of MF 6.1 (LMUX' = A LMUX / (1 + (A - 1) LMUX))."""


@dataclass(frozen=True)
class MFForces:
    """Forces (N) and aligning moment (N m), arrays of the broadcast input shape."""

    fx_N: np.ndarray
    fy_N: np.ndarray
    mz_Nm: np.ndarray


def from_mjtire_slip(s):
    """MF longitudinal slip kappa of mjtire's slip s (s > 0 braking): kappa = -s."""
    return -np.asarray(s, float)


def from_mjtire_camber(camber_rad):
    """MF inclination gamma (rad) of mjtire's camber (rad, > 0 leaning left): gamma = -camber."""
    return -np.asarray(camber_rad, float)


class _Coeffs(dict):
    """Coefficients by name: scaling factors (L...) default to 1, the others to 0."""

    def __missing__(self, key):
        return 1.0 if key.startswith("L") else 0.0


def _lim1(e):
    return np.minimum(e, 1.0)  # curvature factors E <= 1 (MF 6.1)


def _mf(B, C, D, E, x):
    """The Magic Formula: D sin(C atan(B x - E (B x - atan(B x))))."""
    bx = B * x
    return D * np.sin(C * np.arctan(bx - E * (bx - np.arctan(bx))))


class MagicFormula:
    """MF 6.1 steady-state forces of one `.tir` (module docstring for scope and signs).

    `MagicFormula.from_tir(path)` or `MagicFormula(coefficients)` with a
    {NAME: value} mapping; `evaluate(Fz, kappa, alpha, gamma, pressure_Pa)`
    broadcasts over array inputs.
    """

    def __init__(self, coefficients: dict[str, float], name: str = ""):
        self.c = _Coeffs({k.upper(): float(v) for k, v in coefficients.items()})
        self.name = name
        for key in ("FNOMIN", "UNLOADED_RADIUS"):
            if not (key in self.c and self.c[key] > 0):
                raise TirError(f"{name or 'tir'}: {key}", "missing or not positive (needed by the Magic Formula)")

    @classmethod
    def from_tir(cls, tir: str | Path | TirFile) -> MagicFormula:
        t = tir if isinstance(tir, TirFile) else read_tir(tir)
        fittyp = t.get("FITTYP")
        if fittyp is not None and not isinstance(fittyp, str) and int(fittyp) not in (61, 62):
            raise TirError(f"{t.path}: FITTYP", f"{int(fittyp)} is not MF 6.1 (61) or 6.2 (62)")
        return cls(t.coefficients(), t.path)

    # -- shared quantities ---------------------------------------------------
    @property
    def fz0_N(self) -> float:
        return self.c["FNOMIN"] * self.c["LFZO"]

    def _base(self, Fz, gamma, pressure_Pa):
        c = self.c
        Fz = np.asarray(Fz, float)
        dfz = (Fz - self.fz0_N) / self.fz0_N
        if pressure_Pa is None or c["NOMPRES"] <= 0:
            dpi = np.zeros_like(Fz)
        else:
            dpi = (np.asarray(pressure_Pa, float) - c["NOMPRES"]) / c["NOMPRES"]
        gs = np.sin(np.asarray(gamma, float))  # gamma* = sin(gamma)
        return Fz, dfz, dpi, gs

    def _mu_scaled(self, L):
        return A_MU * L / (1.0 + (A_MU - 1.0) * L)

    # -- longitudinal -------------------------------------------------------
    def _fx0(self, Fz, dfz, dpi, gs, kappa):
        c = self.c
        SHx = (c["PHX1"] + c["PHX2"] * dfz) * c["LHX"]
        kx = kappa + SHx
        Cx = c["PCX1"] * c["LCX"]
        mux = (c["PDX1"] + c["PDX2"] * dfz) * (1 + c["PPX3"] * dpi + c["PPX4"] * dpi ** 2) \
            * (1 - c["PDX3"] * gs ** 2) * c["LMUX"]
        Dx = mux * Fz
        Ex = _lim1((c["PEX1"] + c["PEX2"] * dfz + c["PEX3"] * dfz ** 2) * (1 - c["PEX4"] * np.sign(kx)) * c["LEX"])
        Kxk = Fz * (c["PKX1"] + c["PKX2"] * dfz) * np.exp(c["PKX3"] * dfz) \
            * (1 + c["PPX1"] * dpi + c["PPX2"] * dpi ** 2) * c["LKX"]
        Bx = Kxk / (Cx * Dx + EPS)
        SVx = Fz * (c["PVX1"] + c["PVX2"] * dfz) * c["LVX"] * self._mu_scaled(c["LMUX"])
        return _mf(Bx, Cx, Dx, Ex, kx) + SVx, Kxk, mux

    # -- lateral --------------------------------------------------------------
    def _fy0(self, Fz, dfz, dpi, gs, alpha):
        c = self.c
        a_star = np.tan(alpha)
        Fz0 = self.fz0_N
        Kya = c["PKY1"] * Fz0 * (1 + c["PPY1"] * dpi) * (1 - c["PKY3"] * np.abs(gs)) * np.sin(
            c["PKY4"] * np.arctan(Fz / (Fz0 * (c["PKY2"] + c["PKY5"] * gs ** 2) * (1 + c["PPY2"] * dpi) + EPS))) * c["LKY"]
        Kya_p = Kya + EPS * np.where(Kya >= 0, 1.0, -1.0)
        muy = (c["PDY1"] + c["PDY2"] * dfz) * (1 + c["PPY3"] * dpi + c["PPY4"] * dpi ** 2) \
            * (1 - c["PDY3"] * gs ** 2) * c["LMUY"]
        SVyg = Fz * (c["PVY3"] + c["PVY4"] * dfz) * gs * c["LKYC"] * self._mu_scaled(c["LMUY"])
        Kyg0 = Fz * (c["PKY6"] + c["PKY7"] * dfz) * (1 + c["PPY5"] * dpi) * c["LKYC"]
        SHy = (c["PHY1"] + c["PHY2"] * dfz) * c["LHY"] + (Kyg0 * gs - SVyg) / Kya_p
        SVy = Fz * (c["PVY1"] + c["PVY2"] * dfz) * c["LVY"] * self._mu_scaled(c["LMUY"]) + SVyg
        ay = a_star + SHy
        Cy = c["PCY1"] * c["LCY"]
        Dy = muy * Fz
        Ey = _lim1((c["PEY1"] + c["PEY2"] * dfz) * (1 + c["PEY5"] * gs ** 2 - (c["PEY3"] + c["PEY4"] * gs) * np.sign(ay))
                   * c["LEY"])
        By = Kya / (Cy * Dy + EPS)
        Fy0 = _mf(By, Cy, Dy, Ey, ay) + SVy
        return Fy0, dict(Kya=Kya, Kya_p=Kya_p, muy=muy, SHy=SHy, SVy=SVy, By=By, Cy=Cy, a_star=a_star)

    # -- aligning moment ------------------------------------------------------
    def _trail_parts(self, Fz, dfz, dpi, gs, alpha, y):
        c = self.c
        R0 = c["UNLOADED_RADIUS"]
        cos_a = np.cos(alpha)
        a_star = y["a_star"]
        SHt = c["QHZ1"] + c["QHZ2"] * dfz + (c["QHZ3"] + c["QHZ4"] * dfz) * gs
        SHf = y["SHy"] + y["SVy"] / y["Kya_p"]
        at = a_star + SHt
        ar = a_star + SHf
        Bt = (c["QBZ1"] + c["QBZ2"] * dfz + c["QBZ3"] * dfz ** 2) * (1 + c["QBZ4"] * gs + c["QBZ5"] * np.abs(gs)) \
            * c["LKY"] / c["LMUY"]
        Ct = c["QCZ1"]
        Dt = Fz * (R0 / self.fz0_N) * (c["QDZ1"] + c["QDZ2"] * dfz) * (1 - c["PPZ1"] * dpi) * c["LTR"] \
            * (1 + c["QDZ3"] * np.abs(gs) + c["QDZ4"] * gs ** 2)
        Et = _lim1((c["QEZ1"] + c["QEZ2"] * dfz + c["QEZ3"] * dfz ** 2)
                   * (1 + (c["QEZ4"] + c["QEZ5"] * gs) * (2 / math.pi) * np.arctan(Bt * Ct * at)))
        Br = c["QBZ9"] * c["LKY"] / c["LMUY"] + c["QBZ10"] * y["By"] * y["Cy"]
        Dr = Fz * R0 * ((c["QDZ6"] + c["QDZ7"] * dfz) * c["LRES"]
                        + ((c["QDZ8"] + c["QDZ9"] * dfz) * (1 + c["PPZ2"] * dpi)
                           + (c["QDZ10"] + c["QDZ11"] * dfz) * np.abs(gs)) * gs * c["LKZC"]) * c["LMUY"] * cos_a
        return dict(at=at, ar=ar, Bt=Bt, Ct=Ct, Dt=Dt, Et=Et, Br=Br, Dr=Dr, cos_a=cos_a, R0=R0)

    @staticmethod
    def _trail(m, at):
        bt = m["Bt"] * at
        return m["Dt"] * np.cos(m["Ct"] * np.arctan(bt - m["Et"] * (bt - np.arctan(bt)))) * m["cos_a"]

    # -- public -----------------------------------------------------------------
    def evaluate(self, Fz, kappa=0.0, alpha=0.0, gamma=0.0, pressure_Pa=None, combined: bool = True) -> MFForces:
        """F_x, F_y, M_z at load Fz (N), slip kappa, slip angle alpha (rad), camber gamma (rad).

        `combined=False` gives the pure-slip values F_x0(kappa), F_y0(alpha),
        M_z0(alpha) (each ignoring the other slip).
        """
        c = self.c
        Fz, kappa, alpha, gamma = np.broadcast_arrays(*(np.asarray(v, float) for v in (Fz, kappa, alpha, gamma)))
        Fz, dfz, dpi, gs = self._base(Fz, gamma, pressure_Pa)
        fx0, Kxk, _ = self._fx0(Fz, dfz, dpi, gs, kappa)
        fy0, y = self._fy0(Fz, dfz, dpi, gs, alpha)
        # F_y0 without camber, for the trail term (as in the MF 6.1 aligning moment)
        fy0_g0 = self._fy0(Fz, dfz, dpi, np.zeros_like(gs), alpha)[0]
        m = self._trail_parts(Fz, dfz, dpi, gs, alpha, y)
        if not combined:
            t0 = self._trail(m, m["at"])
            mzr0 = m["Dr"] * np.cos(np.arctan(m["Br"] * m["ar"]))
            return MFForces(fx0, fy0, -t0 * fy0_g0 + mzr0)
        a_star = y["a_star"]
        # Combined F_x: weighting G_x,alpha
        SHxa = c["RHX1"]
        Exa = _lim1(c["REX1"] + c["REX2"] * dfz)
        Cxa = c["RCX1"]
        Bxa = (c["RBX1"] + c["RBX3"] * gs ** 2) * np.cos(np.arctan(c["RBX2"] * kappa)) * c["LXAL"]
        Gxa = self._weight(Bxa, Cxa, Exa, a_star + SHxa, SHxa)
        fx = Gxa * fx0
        # Combined F_y: weighting G_y,kappa and the kappa-induced side force S_Vy,kappa
        DVyk = y["muy"] * Fz * (c["RVY1"] + c["RVY2"] * dfz + c["RVY3"] * gs) * np.cos(np.arctan(c["RVY4"] * a_star))
        SVyk = DVyk * np.sin(c["RVY5"] * np.arctan(c["RVY6"] * kappa)) * c["LVYKA"]
        SHyk = c["RHY1"] + c["RHY2"] * dfz
        Eyk = _lim1(c["REY1"] + c["REY2"] * dfz)
        Cyk = c["RCY1"]
        Byk = (c["RBY1"] + c["RBY4"] * gs ** 2) * np.cos(np.arctan(c["RBY2"] * (a_star - c["RBY3"]))) * c["LYKA"]
        Gyk = self._weight(Byk, Cyk, Eyk, kappa + SHyk, SHyk)
        fy = Gyk * fy0 + SVyk
        # Combined M_z: equivalent slip angles, trail, residual torque, and the F_x lever s
        ratio2 = (Kxk / y["Kya_p"]) ** 2 * kappa ** 2
        at_eq = np.sqrt(m["at"] ** 2 + ratio2) * np.sign(m["at"])
        ar_eq = np.sqrt(m["ar"] ** 2 + ratio2) * np.sign(m["ar"])
        t = self._trail(m, at_eq)
        mzr = m["Dr"] * np.cos(np.arctan(m["Br"] * ar_eq))
        fy_p = Gyk * fy0_g0  # F'_y = G_y,kappa F_y0(gamma = 0): the side force without camber and S_Vy,kappa
        s = m["R0"] * (c["SSZ1"] + c["SSZ2"] * (fy / self.fz0_N) + (c["SSZ3"] + c["SSZ4"] * dfz) * gs) * c["LS"]
        mz = -t * fy_p + mzr + s * fx
        return MFForces(fx, fy, mz)

    @staticmethod
    def _weight(B, C, E, x, shift):
        """The combined-slip cosine weighting G = cos(C atan(B x - E(...))) / G at x = shift."""
        def g(v):
            bv = B * v
            return np.cos(C * np.arctan(bv - E * (bv - np.arctan(bv))))
        return g(x) / g(np.asarray(shift, float) + 0.0 * x)

    # -- headline figures --------------------------------------------------------
    def slip_stiffness(self, Fz, pressure_Pa=None):
        """K_x,kappa = B C D of F_x0 (N per unit slip) at load Fz, zero camber."""
        Fz, dfz, dpi, gs = self._base(np.asarray(Fz, float), 0.0, pressure_Pa)
        return self._fx0(Fz, dfz, dpi, gs, np.zeros_like(Fz))[1]

    def cornering_stiffness(self, Fz, pressure_Pa=None):
        """|K_y,alpha| = |B C D| of F_y0 (N/rad) at load Fz, zero camber (positive)."""
        Fz, dfz, dpi, gs = self._base(np.asarray(Fz, float), 0.0, pressure_Pa)
        return np.abs(self._fy0(Fz, dfz, dpi, gs, np.zeros_like(Fz))[1]["Kya"])

    def camber_stiffness(self, Fz, pressure_Pa=None, dgamma_rad: float = 1e-4):
        """(dF_y0/dgamma in N/rad, dM_z0/dgamma in N m/rad) at alpha = kappa = gamma = 0, load Fz:
        central differences of the pure-slip values, MF sign (gamma > 0 top of the wheel to the right)."""
        p, m = (self.evaluate(Fz, 0.0, 0.0, g, pressure_Pa, combined=False) for g in (dgamma_rad, -dgamma_rad))
        return (p.fy_N - m.fy_N) / (2 * dgamma_rad), (p.mz_Nm - m.mz_Nm) / (2 * dgamma_rad)

    def peak_mu(self, Fz, pressure_Pa=None):
        """(mu_x, mu_y) peak friction coefficients D/Fz at load Fz, zero camber."""
        Fz, dfz, dpi, gs = self._base(np.asarray(Fz, float), 0.0, pressure_Pa)
        return self._fx0(Fz, dfz, dpi, gs, np.zeros_like(Fz))[2], self._fy0(Fz, dfz, dpi, gs, np.zeros_like(Fz))[1]["muy"]
