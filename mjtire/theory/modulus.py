"""Viscoelastic modulus E(omega, T) of the tread compound.

Time-temperature superposition: ``E(omega, T) = E_ref(omega * a_T(T))`` with the
master curve ``E_ref`` at the reference temperature ``T_ref_C`` and the shift
factor ``a_T`` (WLF or Arrhenius). The small entropic ``T/T_ref`` scaling of the
modulus is neglected.

Master curves:

* :class:`PronyModulus`: generalized Maxwell model,
  ``E(omega) = E_inf + sum_i E_i (i omega tau_i)/(1 + i omega tau_i)`` (Pa);
  the rubbery modulus is ``E_inf``, the glassy one ``E_inf + sum E_i``.
* :class:`TabulatedModulus`: measured DMA data ``E'(omega)``, ``E''(omega)`` at
  ``T_ref``, interpolated in log-log.

For the compiled friction kernels every modulus is turned into a dense table
(:meth:`table`) of E' and E'' on a uniform grid in log10(omega), interpolated
linearly in log10(omega).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..io import read_numeric_columns

__all__ = [
    "WLFShift",
    "ArrheniusShift",
    "WLFArrheniusShift",
    "PronyModulus",
    "TabulatedModulus",
    "ModulusTable",
    "passenger_tread",
    "load_dma_table",
]

R_GAS = 8.314462618  # J/(mol K)


@dataclass(frozen=True)
class WLFShift:
    """WLF shift ``log10 a_T = -C1 (T - T_ref) / (C2 + T - T_ref)``.

    ``T_ref_C`` in C, ``C1`` dimensionless, ``C2_K`` in K. Valid for
    ``T > T_ref - C2``; below that the shift is clamped.
    """

    T_ref_C: float
    C1: float = 17.44
    C2_K: float = 51.6

    def validate(self) -> None:
        if not (self.C1 > 0):
            raise ValueError("C1: must be positive")
        if not (self.C2_K > 0):
            raise ValueError("C2_K: must be positive")

    def log10_aT(self, T_C) -> np.ndarray:
        dT = np.asarray(T_C, float) - self.T_ref_C
        den = np.maximum(self.C2_K + dT, 1e-3 * self.C2_K)
        return -self.C1 * dT / den


@dataclass(frozen=True)
class ArrheniusShift:
    """Arrhenius shift ``ln a_T = (Ea/R)(1/T - 1/T_ref)`` (T in K; ``Ea_J_per_mol``)."""

    T_ref_C: float
    Ea_J_per_mol: float

    def validate(self) -> None:
        if not (self.Ea_J_per_mol > 0):
            raise ValueError("Ea_J_per_mol: must be positive")

    def log10_aT(self, T_C) -> np.ndarray:
        TK = np.asarray(T_C, float) + 273.15
        return self.Ea_J_per_mol / R_GAS * (1.0 / TK - 1.0 / (self.T_ref_C + 273.15)) / np.log(10.0)


@dataclass(frozen=True)
class WLFArrheniusShift:
    """WLF about ``T_ref_C`` (the glass transition) up to ``T_cross_C``, Arrhenius above.

    WLF holds from T_g to roughly T_g + 50..100 K (Ferry, Viscoelastic Properties of
    Polymers, 3rd ed., ch. 11); far above it WLF flattens towards ``log10 a_T = -C1``,
    while a filled rubber's shift goes on with an apparent activation energy.  Above
    ``T_cross_C`` the shift is Arrhenius with the activation energy that keeps it and
    its slope continuous there: ``Ea / (R ln 10) = C1 C2 T_x^2 / (C2 + T_x - T_ref)^2``
    (T_x in K).  ``C1`` dimensionless, ``C2_K`` in K.
    """

    T_ref_C: float
    T_cross_C: float
    C1: float = 17.44
    C2_K: float = 51.6

    def validate(self) -> None:
        WLFShift(self.T_ref_C, self.C1, self.C2_K).validate()
        if not (self.T_cross_C > self.T_ref_C):
            raise ValueError("T_cross_C: must lie above T_ref_C (the glass transition)")

    @property
    def Ea_J_per_mol(self) -> float:
        """The activation energy above T_cross_C (J/mol)."""
        dx, TxK = self.T_cross_C - self.T_ref_C, self.T_cross_C + 273.15
        return float(self.C1 * self.C2_K * TxK ** 2 / (self.C2_K + dx) ** 2 * R_GAS * np.log(10.0))

    def log10_aT(self, T_C) -> np.ndarray:
        T = np.asarray(T_C, float)
        wlf = WLFShift(self.T_ref_C, self.C1, self.C2_K)
        TxK = self.T_cross_C + 273.15
        hot = wlf.log10_aT(self.T_cross_C) + self.Ea_J_per_mol / (R_GAS * np.log(10.0)) * (1.0 / (T + 273.15) - 1.0 / TxK)
        return np.where(T <= self.T_cross_C, wlf.log10_aT(T), hot)


@dataclass(frozen=True)
class ModulusTable:
    """E' and E'' (Pa) at ``T_ref`` on a uniform log10(omega) grid:
    ``log10 omega_k = lw0 + k * dlw``, omega in rad/s."""

    lw0: float
    dlw: float
    E_storage: np.ndarray
    E_loss: np.ndarray


_LW_MIN, _LW_MAX, _PER_DEC = -40.0, 40.0, 40


class _MasterCurve:
    """E(omega, T) and the kernels' table from a subclass's E_ref(omega) and shift."""

    def E(self, omega, T_C) -> np.ndarray:
        """Complex modulus (Pa) at angular frequency omega (rad/s), temperature T_C (C)."""
        return self.E_ref(np.asarray(omega, float) * 10.0 ** self.shift.log10_aT(T_C))

    def table(self) -> ModulusTable:
        lw = np.arange(_LW_MIN, _LW_MAX + 0.5 / _PER_DEC, 1.0 / _PER_DEC)
        E = self.E_ref(10.0 ** lw)
        return ModulusTable(float(lw[0]), 1.0 / _PER_DEC, np.ascontiguousarray(E.real), np.ascontiguousarray(E.imag))


@dataclass(frozen=True)
class PronyModulus(_MasterCurve):
    """Generalized Maxwell (Prony) master curve at ``shift.T_ref_C``.

    ``E_inf_Pa`` rubbery modulus, ``E_i_Pa`` and ``tau_i_s`` the Maxwell
    strengths (Pa) and relaxation times (s) at the reference temperature.
    """

    E_inf_Pa: float
    E_i_Pa: tuple
    tau_i_s: tuple
    shift: WLFShift | ArrheniusShift | WLFArrheniusShift

    def validate(self) -> None:
        if not (self.E_inf_Pa >= 0):
            raise ValueError("E_inf_Pa: must be >= 0")
        e, t = np.asarray(self.E_i_Pa, float), np.asarray(self.tau_i_s, float)
        if e.ndim != 1 or e.shape != t.shape or e.size == 0:
            raise ValueError("E_i_Pa: needs as many entries as tau_i_s")
        if np.any(e < 0) or np.any(t <= 0):
            raise ValueError("tau_i_s: E_i >= 0 and tau_i > 0 required")
        self.shift.validate()

    @property
    def E_glassy_Pa(self) -> float:
        return float(self.E_inf_Pa + np.sum(self.E_i_Pa))

    def E_ref(self, omega) -> np.ndarray:
        """Complex modulus (Pa) at the reference temperature, omega in rad/s."""
        w = np.asarray(omega, float)[..., None]
        tau = np.asarray(self.tau_i_s, float)
        iwt = 1j * w * tau
        return self.E_inf_Pa + np.sum(np.asarray(self.E_i_Pa, float) * iwt / (1 + iwt), axis=-1)



@dataclass(frozen=True)
class TabulatedModulus(_MasterCurve):
    """Measured DMA master curve at ``shift.T_ref_C``.

    ``omega_rad_s`` increasing (rad/s), ``E_storage_Pa`` and ``E_loss_Pa`` (Pa).
    Interpolated linearly in (log omega, log E); outside the measured range E'
    is held constant and E'' follows the power law of the last decade of data
    (so that it tends to zero at low frequency as for a real solid).
    """

    omega_rad_s: tuple
    E_storage_Pa: tuple
    E_loss_Pa: tuple
    shift: WLFShift | ArrheniusShift | WLFArrheniusShift

    def validate(self) -> None:
        w = np.asarray(self.omega_rad_s, float)
        if w.ndim != 1 or w.size < 2 or np.any(np.diff(w) <= 0) or w[0] <= 0:
            raise ValueError("omega_rad_s: must be positive and increasing (>= 2 rows)")
        if len(self.E_storage_Pa) != w.size or len(self.E_loss_Pa) != w.size:
            raise ValueError("E_loss_Pa: columns must have equal length")
        if np.any(np.asarray(self.E_storage_Pa) <= 0) or np.any(np.asarray(self.E_loss_Pa) < 0):
            raise ValueError("E_storage_Pa: E' > 0 and E'' >= 0 required")
        self.shift.validate()

    def E_ref(self, omega) -> np.ndarray:
        lw = np.log10(np.asarray(omega, float))
        lx = np.log10(np.asarray(self.omega_rad_s, float))
        le1 = np.log10(np.asarray(self.E_storage_Pa, float))
        e2 = np.maximum(np.asarray(self.E_loss_Pa, float), 1e-300)
        le2 = np.log10(e2)
        Ep = 10 ** np.interp(lw, lx, le1)
        # power-law extrapolation of E'' outside the data (slopes from the end decades)
        i_lo = min(np.searchsorted(lx, lx[0] + 1.0), lx.size - 1)
        i_hi = max(np.searchsorted(lx, lx[-1] - 1.0) - 1, 0)
        s_lo = (le2[i_lo] - le2[0]) / max(lx[i_lo] - lx[0], 1e-12)
        s_hi = (le2[-1] - le2[i_hi]) / max(lx[-1] - lx[i_hi], 1e-12)
        le2i = np.interp(lw, lx, le2)
        le2i = np.where(lw < lx[0], le2[0] + max(s_lo, 0.0) * (lw - lx[0]), le2i)
        le2i = np.where(lw > lx[-1], le2[-1] + min(s_hi, 0.0) * (lw - lx[-1]), le2i)
        Epp = np.where(np.max(self.E_loss_Pa) > 0, 10 ** le2i, 0.0)
        return Ep + 1j * Epp


def load_dma_table(path: str, shift) -> TabulatedModulus:
    """Load a DMA master curve: columns ``omega [rad/s], E' [Pa], E'' [Pa]`` at
    ``shift.T_ref_C`` (comma/whitespace separated, ``#`` comments, optional header)."""
    a = read_numeric_columns(path, 3, "dma_table")
    m = TabulatedModulus(tuple(a[:, 0]), tuple(a[:, 1]), tuple(a[:, 2]), shift)
    m.validate()
    return m


def prony_from_spectrum(E_rubbery_Pa: float, E_glassy_Pa: float, E_knee_Pa: float, log10_tau_knee: float,
                        alpha_glass: float, alpha_tail: float, log10_tau_max: float, shift,
                        per_decade: int = 3) -> PronyModulus:
    """Prony series from a two-branch power-law relaxation spectrum.

    Maxwell strengths per decade of tau follow ``A (tau/tau_knee)^-alpha`` with
    ``alpha = alpha_tail`` for ``tau_knee < tau < tau_max`` (the broad, filler-dominated
    low-frequency tail: ``E ~ omega^alpha_tail``, ``tan delta ~ tan(alpha_tail pi/2)``)
    and ``alpha = alpha_glass`` for shorter times (the glass transition). ``A`` is set
    so that the storage modulus at ``omega = 1/tau_knee`` is about ``E_knee_Pa``
    (``A = (E_knee - E_rubbery) alpha_tail ln 10``); terms are added below
    ``tau_knee`` until the glassy modulus ``E_glassy_Pa`` is reached. Times are at
    the shift's reference temperature.
    """
    A = (E_knee_Pa - E_rubbery_Pa) * alpha_tail * np.log(10.0)
    lt_tail = np.arange(log10_tau_knee, log10_tau_max + 1e-9, 1.0 / per_decade)
    e_tail = A * 10.0 ** (-alpha_tail * (lt_tail - log10_tau_knee)) / per_decade
    remaining = E_glassy_Pa - E_rubbery_Pa - e_tail.sum()
    lts, es = [], []
    lt = log10_tau_knee
    while remaining > 0 and lt > -30:
        lt -= 1.0 / per_decade
        e = A * 10.0 ** (-alpha_glass * (lt - log10_tau_knee)) / per_decade
        e = min(e, remaining)
        lts.append(lt)
        es.append(e)
        remaining -= e
    tau = 10.0 ** np.concatenate([np.asarray(lts[::-1]), lt_tail])
    E = np.concatenate([np.asarray(es[::-1]), e_tail])
    return PronyModulus(float(E_rubbery_Pa), tuple(E), tuple(tau), shift)


def passenger_tread() -> PronyModulus:
    """Default filled passenger tread compound (see docs/theory.md).

    Rubbery modulus 3 MPa, glassy 1 GPa. Arrhenius shift referenced to 20 C with an
    apparent activation energy Ea = 200 kJ/mol (0.85 decades per 10 C at 80 C; fitted
    for the tire range 60-100 C, not valid near T_g). Relaxation spectrum (at 20 C):
    glass-transition branch alpha = 0.6 below tau = 10^2.7 s, a broad filler tail
    alpha = 0.2 (tan delta about 0.3) up to 10^14.7 s with E' about 20 MPa at the knee.
    """
    shift = ArrheniusShift(T_ref_C=20.0, Ea_J_per_mol=200.0e3)
    return prony_from_spectrum(3.0e6, 1.0e9, 20.0e6, 2.7, 0.6, 0.2, 14.7, shift)
